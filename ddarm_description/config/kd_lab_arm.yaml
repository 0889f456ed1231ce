# Kim & Desa 1989 §5.4: the CMU laboratory 2-dof serial arm (type 1, q2 RELATIVE, horizontal),
# initial link parameters of the actuator-sizing example, actuator weights set to zero.
# Seed: (l, a, m, I) = link 1 (0.303, 0.088, 1.126, 0.103), link 2 (0.254, 0.094, 1.120, 0.003);
# I centroidal, a = mass-centre distance from the proximal joint (SOURCES §2C).
# The axial and normal inertias are not in the seed and do not enter the planar dynamics:
# chosen only to be physical (triangle inequality). A user-supplied arm in ddarm_description's
# format, used by `ddarm-design sizing` and `replay`.
name: kd_lab_arm
description: Kim & Desa §5.4 laboratory serial 2R arm, initial parameters (massless actuators)
kind: serial_2r
plane: horizontal
base_yaw: false
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -180.0, upper_deg: 180.0}
  joint2: {lower_deg: -170.0, upper_deg: 170.0}
links:
  link1: {role: proximal, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
  link2: {role: distal, length_m: 0.254, mass_kg: 1.120, com_m: 0.094, lateral_m: 0.0, inertia_kg_m2: [0.0005, 0.003, 0.003]}
