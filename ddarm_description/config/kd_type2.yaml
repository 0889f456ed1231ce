# Kim & Desa 1989 type 2: five-bar parallel drive, both actuators at the base, horizontal plane,
# q2 ABSOLUTE (SOURCES §1G). Table 1: links 1-4 identical (0.303, 0.088, 1.126, 0.103);
# l5 = 0.303 does not enter any equation. Link 1 is driven by q1, link 2 (crank) by q2,
# link 3 (rotates with q2) pivots at the tip of link 1 and carries the tip P at its far end,
# link 4 (rotates with q1) pivots at the tip of link 2.
name: kd_type2
description: Kim & Desa type 2 five-bar parallel-drive arm (Table 1), horizontal plane
kind: parallel_drive
plane: horizontal
base_yaw: false
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -180.0, upper_deg: 180.0}
  joint2: {lower_deg: -180.0, upper_deg: 180.0}
relative_limits_deg: [-170.0, 170.0]
links:
  link1: {role: upper_arm, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
  link2: {role: crank, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
  link3: {role: forearm, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
  link4: {role: coupler, length_m: 0.303, mass_kg: 1.126, com_m: 0.088, lateral_m: 0.0, inertia_kg_m2: [0.005, 0.103, 0.103]}
