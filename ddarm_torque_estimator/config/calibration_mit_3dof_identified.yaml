# The estimator's calibration of mit_3dof_identified: written by `calibrate` in the torque_calibration run that fixed its ADC gain (ddarm_tools identify)
format: ddarm_torque_calibration/1
joints:
  joint1:
    motor: bl35
    pole_pairs: 15
    offsets_v:
    - -0.13398736829501914
    - -0.17837699802442528
    - -0.19454079112787356
    gain_corrections:
    - 0.9910730060161913
    - 1.0110024841479681
    - 0.9979245098358407
    phase_order: -1
    commutation_offset_rad: 0.0072053312886415375
    kt_positive_nm_per_a: 13.16144768022864
    kt_negative_nm_per_a: 13.161319762477731
    ripple:
    - per_revolution: 30
      amplitude: 0.03503413256043268
      phase_rad: 0.4001009630232615
    - per_revolution: 60
      amplitude: 0.0249957870127903
      phase_rad: 1.1013325791665132
    residual_threshold_a: 0.05214211667448253
    even_torque_nm_per_a2: -5.8593625304581565e-05
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13510985392720307
    - -0.17883534632423373
    - -0.1930862368295019
    gain_corrections:
    - 0.9910368752016431
    - 1.0110176527308754
    - 0.9979454720674812
    phase_order: -1
    commutation_offset_rad: 0.001319450189420479
    kt_positive_nm_per_a: 7.644328864951174
    kt_negative_nm_per_a: 7.6444477934715165
    ripple:
    - per_revolution: 18
      amplitude: 0.06299008537335574
      phase_rad: 0.30066372047483625
    - per_revolution: 36
      amplitude: 0.04725747505257947
      phase_rad: 1.7010402414214314
    residual_threshold_a: 0.05153463378054511
    even_torque_nm_per_a2: 2.432751715630843e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.1348432635895594
    - -0.17920015415469348
    - -0.1930862368295019
    gain_corrections:
    - 0.9910276758355476
    - 1.011023387488805
    - 0.9979489366756473
    phase_order: -1
    commutation_offset_rad: 0.001316697173789905
    kt_positive_nm_per_a: 7.644502928948306
    kt_negative_nm_per_a: 7.644401536624947
    ripple:
    - per_revolution: 18
      amplitude: 0.06299156111678053
      phase_rad: 0.30089467498774514
    - per_revolution: 36
      amplitude: 0.047242744599892646
      phase_rad: 1.7009622576354928
    residual_threshold_a: 0.05153463378054511
    even_torque_nm_per_a2: 2.043307326005106e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
