# Thesis prototype I (ch. 2, fig. 2-5): five-bar parallel drive in a vertical plane.
# Seed: l1 = 0.40 m (link driven by theta1), l4 = 0.65 m (forearm, elbow to tip, absolute
# angle theta2), interior elbow angle 35°..170°, motor constant 2.366 Nm/sqrt(W) measured.
# The interior elbow angle is 180° - |theta2 - theta1|, so theta2 - theta1 in [10°, 145°].
# Crank length and all masses are not in the seed: chosen (they do not enter ch. 2's statics).
name: prototype1_fivebar
description: Thesis prototype I five-bar parallel-drive arm (ch. 2)
kind: parallel_drive
plane: vertical
base_yaw: false
shoulder_height_m: 0.0
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -90.0, upper_deg: 270.0, motor_constant_nm_per_sqrt_w: 2.366}
  joint2: {lower_deg: -180.0, upper_deg: 360.0, motor_constant_nm_per_sqrt_w: 2.366}
relative_limits_deg: [10.0, 145.0]
links:
  link1: {role: upper_arm, length_m: 0.40, mass_kg: 2.0, com_m: 0.20, lateral_m: 0.0, inertia_kg_m2: [0.002, 0.027, 0.027]}
  link2: {role: crank, length_m: 0.15, mass_kg: 0.5, com_m: 0.075, lateral_m: 0.05, inertia_kg_m2: [0.0002, 0.001, 0.001]}
  link3: {role: forearm, length_m: 0.65, mass_kg: 2.5, com_m: 0.25, lateral_m: 0.0, inertia_kg_m2: [0.003, 0.09, 0.09]}
  link4: {role: coupler, length_m: 0.40, mass_kg: 0.8, com_m: 0.20, lateral_m: 0.05, inertia_kg_m2: [0.0003, 0.011, 0.011]}
