# Kim & Desa 1989 type 3: Newman steel-belt arm, horizontal plane, q2 ABSOLUTE: link 2 is driven
# from the base through a 1:1 belt (SOURCES §1G). Table 1 as printed; SOURCES §3A notes that
# the paper's Table 2 type-3 values need an extra ~0.104 kg m² at joint 1 that the Appendix lacks.
# We keep the printed data; the design report shows the discrepancy.
name: kd_type3
description: Kim & Desa type 3 belt-driven 2R arm (Table 1), horizontal plane
kind: belt_2r
plane: horizontal
base_yaw: false
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -180.0, upper_deg: 180.0}
  joint2: {lower_deg: -180.0, upper_deg: 180.0}
relative_limits_deg: [-170.0, 170.0]
links:
  link1: {role: proximal, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
  link2: {role: distal, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
