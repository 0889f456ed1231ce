# The unbalanced arm (mit_3dof_unbalanced) with 0.5 Nm of dry friction on joint 2: a trial value, not
# identified, for what dry friction on the passive joint does to Table 7-II (ddarm_tools reproduce-thesis,
# section 'Dry friction on the passive joint'; issue 14). Everything else as in mit_3dof_unbalanced:
# UNBALANCED variant of mit_3dof for the coupling experiments: the forearm mass centre is 0.08 m
# ahead of the elbow (g6 != 0, violates (6.3)) and the coupler's balance half is lighter than the
# coupler (m4 != m5, violates (6.4) row 2 and the ratio (6.5)); total linkage mass unchanged.
# Everything else as in mit_3dof:
# The decoupled MIT 3-dof direct-drive arm (thesis ch. 6, figs 6-1..6-4; SOURCES §1C).
# Base joint on a vertical axis; joints 2 and 3 coaxial on a horizontal shoulder axis driving the
# six-bar parallelogram (links 2-6). The thesis gives no dimensions or masses: every number
# below is chosen (docs/ARM_MODEL.md says why) so that (6.4)/(6.5) hold exactly:
#   links 4 and 5 identical, g2 = g6 = 0 (and g3 = 0, which the spatial H of §6.2.3 assumes),
#   (m6/m4)(l2/g4)(a2/a3) = 2  ->  a2 = 2 m4 g4 a3 / (m6 l2) = 0.03125 m.
# Linkage (links 2-6) mass 15.0 kg; reach to the tip up to 1.02 m (>= 0.75 m).
name: mit_3dof_unbalanced_friction
description: MIT 3-dof arm with an unbalanced forearm (g6 != 0) and unequal coupler halves (m4 != m5)
kind: parallel_drive
plane: vertical
base_yaw: true
shoulder_height_m: 0.50
gravity_m_s2: 9.81

joints:
  joint1: {lower_deg: -170.0, upper_deg: 170.0, motor: bl35, motor_height_m: 0.05}
  joint2: {lower_deg: 20.0, upper_deg: 160.0, motor: bl25, motor_lateral_m: -0.22, coulomb_friction_nm: 0.5}
  joint3: {lower_deg: -80.0, upper_deg: 60.0, motor: bl25, motor_lateral_m: 0.30}
# alpha3 - alpha2 (forearm relative to the lower arm), kept away from the parallelogram's
# folded singularities and from forearm/lower-arm contact.
relative_limits_deg: [-150.0, -30.0]

links:
  link1:   # turntable and shoulder housing, without the motors
    role: base
    mass_kg: 8.0
    com_xyz_m: [0.0, 0.0, 0.30]
    inertia_kg_m2: [0.30, 0.30, 0.12]
  link2:   # lower arm, counterweighted so its mass centre is on the shoulder axis (g2 = 0)
    role: upper_arm
    length_m: 0.45        # l2
    mass_kg: 4.5
    com_m: 0.0            # g2
    lateral_m: -0.03125   # -a2
    inertia_kg_m2: [0.02, 0.60, 0.59]
  link3:   # crank, counterweighted (g3 = 0)
    role: crank
    length_m: 0.15        # l3
    mass_kg: 2.0
    com_m: 0.0            # g3
    lateral_m: 0.15       # +a3
    inertia_kg_m2: [0.004, 0.030, 0.028]
  link4:   # balance half of the coupler behind the crank pin, rigid with link 5
    role: counter_coupler
    length_m: 0.45
    mass_kg: 1.0
    com_m: 0.225          # g4, measured backwards from the crank pin
    lateral_m: -0.15      # -a3
    inertia_kg_m2: [0.0005, 0.0213, 0.0211]
  link5:   # coupler from the crank pin to the forearm, parallel to link 2
    role: coupler
    length_m: 0.45        # = l2 (parallelogram)
    mass_kg: 1.25
    com_m: 0.225          # g5
    lateral_m: 0.15       # +a3
    inertia_kg_m2: [0.0005, 0.0213, 0.0211]
  link6:   # forearm, counterweighted about the elbow (g6 = 0); the tip is 0.60 m ahead
    role: forearm
    length_m: 0.60        # elbow to tip
    mass_kg: 6.25
    com_m: 0.08           # g6 != 0
    lateral_m: -0.03125   # -a2
    inertia_kg_m2: [0.03, 0.65, 0.63]
