name: coupling_m1base_95_5hz
description: >
  Table 7-II coupling on mit_3dof: motor 1 (joint 2) drives, the base (joint 1) is not servoed (its servo's velocity loop only, -K_v q', as for joint 2 in the motor 2 -> motor 1 rows), configuration alpha2 - alpha1 = 95 deg in the
  thesis's naming (here lower arm at 90 deg, forearm at -5 deg); a 0.08 rad sine at
  5 Hz on the active joint (PV law), joint3 holding. Row: the thesis's measure, peak-to-peak of the passive over the active axis's resolver
  angle (YT §7.4); beside it (coupling_truth) the ratio at the excitation frequency (sine fit) on
  the ground-truth angles, the arm's coupling below the resolver's floor (docs/IDENTIFICATION.md).
source: "YT §7.4, Table 7-II"
duration_s: 2.0
short_duration_s: 1.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -5.0]}
servos:
  joint1: {mode: passive, passive_velocity_loop: true, reference_source: topic}
  joint2: {mode: position, reference_source: commander}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: sine, start: immediate, amplitude: [0.0, 0.08, 0.0], frequency_hz: 5.0, duration_s: 2.0}
analyses:
  - {command: coupling, args: [--active, joint2, --passive, joint1, --skip-s, "0.5", --signal, "/ddarm/joint_states:position"]}
  - {command: coupling, label: coupling_truth, args: [--active, joint2, --passive, joint1, --skip-s, "0.5", --signal, "/ddarm/sim/true_joint_states:position"]}
rows:
  yt.t72.m1base.95.5hz: coupling:passive.joint1.ratio_db
