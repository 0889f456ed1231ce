# Written by `ddarm_tools identify` (docs/IDENTIFICATION.md): the base set with the unknowns
# fitted to the fit rows of ddarm_tools/config/thesis_roles.yaml; see provenance. Rerun, do not edit.
# The base set's comments say why each of its numbers is what it is.
name: mit_3dof_identified
description: Decoupled MIT 3-dof direct-drive arm (six-bar parallelogram, balanced forearm), with the servo loops
  and sensors fitted to the thesis's fit rows by `ddarm_tools identify` (provenance below)
kind: parallel_drive
plane: vertical
base_yaw: true
shoulder_height_m: 0.5
gravity_m_s2: 9.81
joints:
  joint1: {lower_deg: -170.0, upper_deg: 170.0, motor: bl35, motor_height_m: 0.05}
  joint2: {lower_deg: 20.0, upper_deg: 160.0, motor: bl25, motor_lateral_m: -0.22, coulomb_friction_nm: 0.022165}
  joint3: {lower_deg: -80.0, upper_deg: 60.0, motor: bl25, motor_lateral_m: 0.3}
relative_limits_deg: [-150.0, -30.0]
links:
  link1:
    role: base
    mass_kg: 8.0
    com_xyz_m: [0.0, 0.0, 0.3]
    inertia_kg_m2: [0.3, 0.3, 0.12]
  link2:
    role: upper_arm
    length_m: 0.45
    mass_kg: 4.5
    com_m: 0.13
    lateral_m: -0.03125
    inertia_kg_m2: [0.02, 0.6, 0.59]
  link3:
    role: crank
    length_m: 0.15
    mass_kg: 2.0
    com_m: 0.0
    lateral_m: 0.15
    inertia_kg_m2: [0.004, 0.03, 0.028]
  link4:
    role: counter_coupler
    length_m: 0.45
    mass_kg: 1.25
    com_m: 0.225
    lateral_m: -0.15
    inertia_kg_m2: [0.0005, 0.0213, 0.0211]
  link5:
    role: coupler
    length_m: 0.45
    mass_kg: 1.25
    com_m: 0.225
    lateral_m: 0.15
    inertia_kg_m2: [0.0005, 0.0213, 0.0211]
  link6:
    role: forearm
    length_m: 0.6
    mass_kg: 6.0
    com_m: 0.056118
    lateral_m: -0.03125
    inertia_kg_m2: [0.03, 0.65, 0.63]
    com_normal_m: 0.031325
servo_design:
  joint1: {pv_speed_factor: 0.142526, pv_velocity_feedforward: false, pva_pole_ratio_factor: 0.660914, torque_loop_gain_factor: 0.261619,
    torque_feedforward: false, torque_integral_time_factor: 0.327467}
  joint2: {pv_speed_factor: 0.142526, pv_velocity_feedforward: false, pva_pole_ratio_factor: 1.077284, torque_loop_gain_factor: 0.261619,
    torque_feedforward: false, torque_integral_time_factor: 0.327467}
  joint3: {pv_speed_factor: 0.142526, pv_velocity_feedforward: false, pva_pole_ratio_factor: 1.077284, torque_loop_gain_factor: 0.261619,
    torque_feedforward: false, torque_integral_time_factor: 0.327467}
catalogue_overrides:
  motors:
    bl25:
      torque_ripple:
      - {per_revolution: 18, amplitude: 0.062989, phase_rad: 0.3}
      - {per_revolution: 36, amplitude: 0.047242, phase_rad: 1.7}
  sensors: {isolation_gain_v_per_v: 113.69781}
provenance:
  base: mit_3dof
  fitted_at: '2026-12-24T10:50:12Z'
  command: ddarm_tools identify
  tolerance_pct: 2.0
  tolerance_db: 0.5
  max_runs: 10
  roles: ddarm_tools/config/thesis_roles.yaml
  unknowns:
    pv_speed:
      sets: 'servo_design.<every joint>.pv_speed_factor with pv_velocity_feedforward false: the PV cascade rule
        on the lag τ/factor, ζ = 0.5 kept (the thesis: ''fairly slow and poor in damping''), position and velocity
        fed back (''position and velocity are fed back'', §7.3.2); one factor for every joint, measured on joint
        2'
      row: yt.step.delay.pv
      experiment: step_pv
      thesis: 82.0
      measured: 81.740833
      value: 0.142526
      residual_pct: -0.316
      converged: true
      runs:
      - {value: 0.142526, measured: 81.740833}
    pva_base:
      sets: 'servo_design.joint1.pva_pole_ratio_factor: the base''s PVA triple pole (K_p ∝ its cube)'
      row: yt.stiffness.base
      experiment: stiffness_base
      thesis: 300.0
      measured: 299.935299
      value: 0.660914
      residual_pct: -0.022
      converged: true
      runs:
      - {value: 0.672469, measured: 316.011863}
      - {value: 0.660914, measured: 299.935299}
    pva_arm:
      sets: 'servo_design.joint2/joint3.pva_pole_ratio_factor: joints 2-3''s PVA triple pole'
      row: yt.stiffness.other
      experiment: stiffness_arm
      thesis: 416.0
      measured: 415.944725
      value: 1.077284
      residual_pct: -0.013
      converged: true
      runs:
      - {value: 1.077284, measured: 415.944725}
    torque_gain:
      sets: 'servo_design.<every joint>.torque_loop_gain_factor with torque_feedforward false: the torque PI''s
        gain, acting alone (with the demand fed forward the step is the current loop''s whatever the gain: 1.15
        ms at the rule''s gain, 1.64 ms at 1/100 of it; docs/IDENTIFICATION.md)'
      row: yt.torque.delay
      experiment: torque_step
      thesis: 6.0
      measured: 5.99871
      value: 0.261619
      residual_pct: -0.021
      converged: true
      runs:
      - {value: 0.260122, measured: 6.114321}
      - {value: 0.261619, measured: 5.99871}
      fitted_with: [torque_integral]
    torque_integral:
      sets: 'servo_design.<every joint>.torque_integral_time_factor: the torque PI''s integral time, τ x factor
        (the rule: on the lag τ); with the gain it fixes delay and bandwidth together'
      row: yt.torque.bandwidth
      experiment: torque_bandwidth
      thesis: 30.0
      measured: 30.036154
      value: 0.327467
      residual_pct: 0.121
      converged: true
      runs:
      - {value: 0.33367, measured: 29.109481}
      - {value: 0.327467, measured: 30.036154}
      fitted_with: [torque_gain]
    ripple:
      sets: 'catalogue_overrides.motors.bl25.torque_ripple: every Kt(θ) harmonic''s amplitude times the factor'
      row: yt.ripple.raw
      experiment: torque_ripple
      thesis: 10.0
      measured: 9.969782
      value: 1.574718
      residual_pct: -0.302
      converged: true
      runs:
      - {value: 1.643603, measured: 10.437443}
      - {value: 1.574718, measured: 9.969782}
    adc_gain:
      sets: 'catalogue_overrides.sensors.isolation_gain_v_per_v: the estimator''s ADC path gain times the factor
        (the servo''s own current signal, the amplifier''s K_i feedback, is not this path)'
      row: yt.cal.cw
      experiment: torque_calibration
      thesis: 0.223
      measured: 0.223066
      value: 3.789927
      residual_pct: 0.029
      converged: true
      runs:
      - {value: 3.789927, measured: 0.223066}
    upper_arm_balance:
      sets: 'links.<upper_arm>.com_m (m, g2): the upper arm''s mass centre along its axis, which breaks (6.4)''s
        c12 = m2 y2 g2 - m4 y4 g4 + m5 y5 g5 + m6 y6 l2 and couples joint 2 to the base as c12 sin α2; the rows
        fix |c12|, not which term of it is off (the forearm''s mass off its design lateral position by |c12| / (m6
        l2) would read the same) nor g2''s sign; the base in its velocity loop'
      row: yt.t72.m1base.95.0p5hz
      experiment: coupling_m1base_95_0p5hz
      thesis: -59.0
      measured: -60.728585
      value: 0.13
      residual_pct: -8.602
      converged: false
      runs:
      - {value: 0.13, measured: -54.781244}
      - {value: 0.142235, measured: -53.024323}
      - {value: 0.135305, measured: -53.022328}
      - {value: 0.128699, measured: -54.781244}
      - {value: 0.131592, measured: -54.781244}
      - {value: 0.134551, measured: -53.022328}
      - {value: 0.131555, measured: -54.781244}
      - {value: 0.133943, measured: -53.022328}
      - {value: 0.130962, measured: -54.781244}
      - {value: 0.133339, measured: -53.020331}
      residual_db: -0.781
      fitted_on: geometric mean of the rows as amplitude ratios
      rows:
        yt.t72.m1base.95.0p5hz: {experiment: coupling_m1base_95_0p5hz, thesis: -59.0, measured: -60.728585}
        yt.t72.m1base.95.5hz: {experiment: coupling_m1base_95_5hz, thesis: -49.0, measured: -48.833903}
    forearm_balance:
      sets: 'links.<forearm>.com_normal_m (m, n6): the forearm''s mass centre across its axis, which couples joints
        2 and 3 as s23 sin(α3 - α2), s23 = -m6 l2 n6, largest near the 95° configuration; the passive joint in its
        velocity loop (the coupling experiments)'
      row: yt.t72.m2m1.95.5hz
      experiment: coupling_m2m1_95_5hz
      thesis: -31.0
      measured: -31.301207
      value: 0.031325
      residual_pct: -3.408
      converged: true
      runs:
      - {value: 0.031325, measured: -31.301207}
      residual_db: -0.301
      fitted_with: [forearm_balance_along, joint2_friction]
    forearm_balance_along:
      sets: 'links.<forearm>.com_m (m, g6): the forearm''s mass centre along its axis, (6.1)''s c23 = m6 l2 g6 ((6.3)
        broken). With n6 it is one mass offset whose direction sets where G23 = c23 cos(α3 - α2) + s23 sin(α3 -
        α2) passes zero: the 110° 5 Hz row, 9 dB below the 95° one in the thesis, fixes it, which the 95° rows alone
        cannot'
      row: yt.t72.m2m1.110.5hz
      experiment: coupling_m2m1_110_5hz
      thesis: -40.0
      measured: -40.0
      value: 0.056118
      residual_pct: -0.0
      converged: true
      runs:
      - {value: 0.056118, measured: -40.0}
      residual_db: -0.0
      fitted_with: [forearm_balance, joint2_friction]
    joint2_friction:
      sets: 'joints.joint2.coulomb_friction_nm (Nm): dry friction on the passive joint of those rows. At 0.5 Hz
        the coupling torque, |G23| A ω², is 0.065 Nm at 95°, so a few hundredths of a Nm stick the joint for part
        of each cycle; at 5 Hz it is 100 times larger and the friction barely shows. The 95° rows'' spread (5 Hz
        over 0.5 Hz) fixes the friction, their level the offset'
      row: yt.t72.m2m1.95.0p5hz
      experiment: coupling_m2m1_95_0p5hz
      thesis: -48.0
      measured: -48.43619
      value: 0.022165
      residual_pct: -4.898
      converged: true
      runs:
      - {value: 0.022165, measured: -48.43619}
      residual_db: -0.436
      fitted_with: [forearm_balance, forearm_balance_along]
  passes: 2
