name: torque_step
description: >
  Torque loop step (§7.5.2): joint 2 is held by the calibration fixture (locked) and its servo runs
  in torque mode, closing the loop on the estimator's torque estimate (from the measured phase
  currents and the resolver angle); the commander steps the demand from 0 to 40 Nm 0.2 s after the
  start, stamped per tick. The thesis does not say how the joint was held; a locked joint measures
  the loop itself, without the arm's motion. Delay time = step to 50 % of the final change,
  settling into the ±2 % band; the same metrics of the delivered motor torque (ground truth) beside.
source: "YT §7.5.2"
duration_s: 0.6
short_duration_s: 0.5
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -10.0], locked_joints: [joint2]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: torque, reference_source: topic, torque_source: commander}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: hold, start: immediate, torque_profile: step, torque_amplitude: [0.0, 40.0, 0.0],
            torque_step_delay_s: 0.2}
estimator: {}
analyses:
  - {command: step, args: [--joint, joint2, --response, "/ddarm/torque_estimates:effort",
                           --reference, "/ddarm/commander/torque_references:effort", --pre-window-s, "0.15"]}
  - {command: step, label: step_true, args: [--joint, joint2, --response, "/ddarm/sim/true_joint_states:effort",
                                             --reference, "/ddarm/commander/torque_references:effort",
                                             --pre-window-s, "0.15"]}
rows:
  yt.torque.delay: step
  yt.torque.settling: step
