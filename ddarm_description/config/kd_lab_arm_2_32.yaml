# Kim & Desa 1989 (2.32): the §5.4 laboratory arm with motor 2 added to link 1, AS PRINTED:
# link 1 (0.303, 0.196, 2.259, 0.129), link 2 (0.254, 0.094, 1.129, 0.003).
# The printed m2 = 1.129 differs from the initial 1.120 without explanation (SOURCES §2C);
# `ddarm-design sizing` derives its own loaded arm from kd_lab_arm.yaml instead, and the
# reproduction table shows both. Also the arm of the §6 experiment (Table 4).
# Axial/normal inertias: chosen, as in kd_lab_arm.yaml.
name: kd_lab_arm_2_32
description: Kim & Desa (2.32) laboratory serial 2R arm with motor 2 at the elbow, as printed
kind: serial_2r
plane: horizontal
base_yaw: false
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -180.0, upper_deg: 180.0}
  joint2: {lower_deg: -170.0, upper_deg: 170.0}
links:
  link1: {role: proximal, length_m: 0.303, mass_kg: 2.259, com_m: 0.196, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.129, 0.129]}
  link2: {role: distal, length_m: 0.254, mass_kg: 1.129, com_m: 0.094, lateral_m: 0.0, inertia_kg_m2: [0.0005, 0.003, 0.003]}
