name: coupling_m2m1_95_0p5hz_friction
description: >
  Table 7-II coupling on mit_3dof_unbalanced_friction (the unbalanced arm with 0.5 Nm of dry
  friction on joint 2, a trial value): motor 2 (joint 3) drives, motor 1 (joint 2) is not servoed,
  configuration alpha2 - alpha1 = 95 deg in the thesis's naming (here lower arm at 90 deg,
  forearm at -5 deg); a 0.1 rad sine at 0.5 Hz on joint 3 (PV law), the base holding.
  Joint 2 sits in the vertical plane: its passive mode outputs the arm model's gravity torque
  at its measured angle and the PV law's velocity loop, -K_v q', with no position feedback (the
  reading of 'not servoing' that reads like the thesis, docs/IDENTIFICATION.md); with the
  gravity torque alone it would drift, free it would fall within a second. Row: the thesis's measure, peak-to-peak of the passive over the active axis's resolver
  angle (YT §7.4); beside it (coupling_truth) the ratio at the excitation frequency (sine fit) on
  the ground-truth angles, the arm's coupling below the resolver's floor (docs/IDENTIFICATION.md).
source: "YT §7.4, Table 7-II"
duration_s: 6.0
short_duration_s: 4.0
sim: {arm: mit_3dof_unbalanced_friction, initial_positions_deg: [0.0, 90.0, -5.0]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: passive, passive_gravity_compensation: true, passive_velocity_loop: true, reference_source: topic}
  joint3: {mode: position, reference_source: commander}
commander: {profile: sine, start: immediate, amplitude: [0.0, 0.0, 0.1], frequency_hz: 0.5, duration_s: 6.0}
analyses:
  - {command: coupling, args: [--active, joint3, --passive, joint2, --skip-s, "1.0", --signal, "/ddarm/joint_states:position"]}
  - {command: coupling, label: coupling_truth, args: [--active, joint3, --passive, joint2, --skip-s, "1.0", --signal, "/ddarm/sim/true_joint_states:position"]}
rows:
  yt.t72.m2m1.95.0p5hz.friction: coupling:passive.joint2.ratio_db
