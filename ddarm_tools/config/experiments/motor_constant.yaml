name: motor_constant
description: >
  Motor constant of joint 2's 25 cm motor (fig. 2-4): the arm holds position while a known
  external torque of 40 Nm acts on joint 2 from 0.3 s; k_m is the least-squares slope of
  |torque| against sqrt(P), P = sum R i_p² from the measured, flow-corrected phase currents.
  40 Nm, not 60: through the identified ADC path (1.14 V/A) 60 Nm's phase currents reach the
  ±10 V ADC at the low-Kt(θ) angles, and clipped peaks understate P (k_m read +13 %).
source: "YT §2.3.2, fig. 2-4"
duration_s: 1.5
short_duration_s: 1.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -10.0], external_torque_nm: [0.0, 40.0, 0.0], load_start_s: 0.3}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: hold, reference_source: topic}
analyses:
  - {command: motor-constant, args: [--joint, joint2]}
rows:
  yt.km: motor-constant
