name: base_slew
description: >
  Base slew from -90° to +90° with the tip at 0.75 m (joints 2, 3 holding at 60°, -29°), a
  trapezoidal velocity profile whose limits follow one rule from the models, not the thesis's
  numbers: acceleration = half the peak-torque acceleration 660 Nm / h11 (h11 = 3.94 kg m² here:
  83.7 rad/s²), speed = where the bl35 drive still delivers half its peak torque against its
  back-emf (11.5 rad/s, DriveBank at full request). Tip speed and tangential acceleration from the
  FK of the measured angles.
source: "YT §7.3.2, fig. 7-6"
duration_s: 1.2
short_duration_s: 1.2
sim: {arm: mit_3dof_identified, initial_positions_deg: [-90.0, 60.0, -28.96]}
servos:
  joint1: {mode: position_accel, reference_source: commander}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: hold, reference_source: topic}
commander:
  profile: trapezoidal
  start: immediate
  target: [1.5707963, 1.0471976, -0.5054597]
  max_velocity: [11.5, 1.0, 1.0]
  max_acceleration: [83.7, 10.0, 10.0]
analyses:
  - {command: tip-profile}
rows:
  yt.tip.speed: tip-profile
  yt.tip.accel: tip-profile
