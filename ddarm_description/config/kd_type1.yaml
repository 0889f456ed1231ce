# Kim & Desa 1989 type 1: serial 2R arm (CMU style), horizontal plane, q2 RELATIVE (SOURCES §1G).
# Table 1: link 1 includes motor 2 as a point mass at the elbow; I centroidal, a = COM distance.
# Out-of-plane inertias (axial, normal) are not in the seed and do not enter planar dynamics;
# they are chosen only so the bodies are physical for the URDF.
name: kd_type1
description: Kim & Desa type 1 serial 2R arm (Table 1), horizontal plane
kind: serial_2r
plane: horizontal
base_yaw: false
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -180.0, upper_deg: 180.0}
  joint2: {lower_deg: -170.0, upper_deg: 170.0}
links:
  link1: {role: proximal, length_m: 0.303, mass_kg: 2.259, com_m: 0.196, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.129, 0.129]}
  link2: {role: distal, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
