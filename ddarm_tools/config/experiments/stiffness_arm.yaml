name: stiffness_arm
description: >
  Servo stiffness at the tip: all joints hold (PVA about the captured position) with the tip at
  0.75 m; a 300 N downward tip force (joints 2 and 3) is applied at 0.5 s.
  Stiffness = force / tip displacement along the force, from the FK of the measured angles.
source: "YT §7.3.2 (reach not stated; 0.75 m as in the slew)"
duration_s: 1.5
short_duration_s: 1.2
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 60.0, -28.96], tip_force_n: [0.0, 0.0, -300.0], load_start_s: 0.5}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: hold, reference_source: topic}
analyses:
  - {command: stiffness, args: [--force, "0,0,-300", --load-start, "0.5", --window-s, "0.3"]}
rows:
  yt.stiffness.other: stiffness
