name: open_loop_drive
description: >
  Amplifier + motor open loop (fig. 7-3, §7.3.1) of the base joint: its servo in open_loop mode
  passes the commander's torque chirp, ±4 Nm swept logarithmically from 0.05 to 200 Hz over 80 s,
  to the drive as a current request without feedback, as the thesis's analyser drove the amplifier;
  the response is the tach velocity. The base axis is vertical, so the joint carries no gravity and
  runs free (it starts at -120 deg: the chirp's start drifts it by up to about 4 rad); joints 2 and
  3 hold. The shaft carries the arm, which moves the slow pole a decade down; the thesis's no-load
  poles are inferred from the fit (a0 × J/J_m) and the DC gain does not depend on the load. Every
  catalogue motor's amplifier is designed for the thesis's no-load poles (docs/ARM_MODEL.md).
source: "YT §7.3.1, fig. 7-3"
duration_s: 80.0
short_duration_s: 20.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [-120.0, 90.0, -10.0]}
servos:
  joint1: {mode: open_loop, reference_source: topic, torque_source: commander}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: hold, start: immediate, torque_profile: chirp, chirp_sweep: logarithmic,
            torque_amplitude: [4.0, 0.0, 0.0], f0_hz: 0.05, f1_hz: 200.0, duration_s: 80.0}
analyses:
  - {command: open-loop, args: [--joint, joint1, --segment-s, "20"]}
rows:
  yt.ol.slow: open-loop
  yt.ol.fast: open-loop
  yt.ol.dc: open-loop
