name: coupling_m2base_110_0p5hz_unbalanced
description: >
  Table 7-II coupling on mit_3dof_unbalanced: motor 2 (joint 3) drives, the base (joint 1) is not servoed (its servo's velocity loop only, -K_v q', as for joint 2 in the motor 2 -> motor 1 rows), configuration alpha2 - alpha1 = 110 deg in the
  thesis's naming (here lower arm at 90 deg, forearm at -20 deg); a 0.1 rad sine at
  0.5 Hz on the active joint (PV law), joint2 holding. Row: the thesis's measure, peak-to-peak of the passive over the active axis's resolver
  angle (YT §7.4); beside it (coupling_truth) the ratio at the excitation frequency (sine fit) on
  the ground-truth angles, the arm's coupling below the resolver's floor (docs/IDENTIFICATION.md).
source: "YT §7.4, Table 7-II"
duration_s: 6.0
short_duration_s: 4.0
sim: {arm: mit_3dof_unbalanced, initial_positions_deg: [0.0, 90.0, -20.0]}
servos:
  joint1: {mode: passive, passive_velocity_loop: true, reference_source: topic}
  joint3: {mode: position, reference_source: commander}
  joint2: {mode: hold, reference_source: topic}
commander: {profile: sine, start: immediate, amplitude: [0.0, 0.0, 0.1], frequency_hz: 0.5, duration_s: 6.0}
analyses:
  - {command: coupling, args: [--active, joint3, --passive, joint1, --skip-s, "1.0", --signal, "/ddarm/joint_states:position"]}
  - {command: coupling, label: coupling_truth, args: [--active, joint3, --passive, joint1, --skip-s, "1.0", --signal, "/ddarm/sim/true_joint_states:position"]}
rows:
  yt.t72.m2base.110.0p5hz.unbalanced: coupling:passive.joint1.ratio_db
