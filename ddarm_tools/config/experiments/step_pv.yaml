name: step_pv
description: >
  Joint 2 ("motor 1 driving the six-bar linkage") answers a 0.05 rad position step with
  position + velocity feedback (PV); joints 1 and 3 hold. Delay time = step to 50 % of the final change.
source: "YT §7.3.2, fig. 7-5"
duration_s: 1.5
short_duration_s: 0.9
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -10.0]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: position, reference_source: commander}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: file, start: immediate, reference_file: step_joint2.csv, dwell_s: 0.1, loops: 1}
analyses:
  - {command: step, args: [--joint, joint2]}
rows:
  yt.step.delay.pv: step
