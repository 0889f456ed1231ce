name: torque_calibration
description: >
  Torque-estimator calibration (§7.5.1, fig. 7-7) through the ROS graph, on a dynamometer: every
  joint is held by the calibration fixture, which turns it slowly over its range (joint 1 at
  12.5 deg/s, joints 2 and 3 at 5 deg/s, 26 s), while each servo in open_loop mode passes the
  commander's torque staircase to its drive: zero, then 1/5 ... 5/5 of 100 Nm (joint 1) or 60 Nm
  (joints 2, 3) in each direction, 25 ms per level (20 ms to settle and 5 recorded samples, as in
  calibration_run), repeated every 0.3 s. The known torque is what the fixture reacts, the
  delivered motor torque; the zero-demand holds give the zero-current samples. `calibrate` fits
  offsets, gains, phase order, commutation offset, kt per direction and the Kt(theta) ripple from
  the bag (calibrate/calibration.yaml, which the estimator node loads with calibration_file), and
  reports the App. B sum's sensitivity per direction (fig. 7-7). Joint 1 to 100 Nm, not 150: with the
  identified ADC path (1.14 V/A) the ±10 V ADC clips bl35's currents above about 116 Nm, and a
  calibration through clipped samples is wrong by up to 16 % (docs/IDENTIFICATION.md).
source: "YT §7.5.1, fig. 7-7"
duration_s: 26.0
short_duration_s: 6.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [-165.0, 25.0, -75.0], locked_joints: [joint1, joint2, joint3],
      fixture_velocity_deg_s: [12.5, 5.0, 5.0]}
servos:
  joint1: {mode: open_loop, reference_source: topic, torque_source: commander}
  joint2: {mode: open_loop, reference_source: topic, torque_source: commander}
  joint3: {mode: open_loop, reference_source: topic, torque_source: commander}
commander: {profile: hold, start: immediate, torque_profile: staircase, torque_amplitude: [100.0, 60.0, 60.0],
            torque_levels: 5, torque_hold_s: 0.025, duration_s: 26.0}
analyses:
  - {command: calibrate, package: ddarm_tools}
rows:
  yt.cal.cw: calibrate
  yt.cal.ccw: calibrate
