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
    - 0.9910730060161912
    - 1.0110024841479686
    - 0.9979245098358401
    phase_order: -1
    commutation_offset_rad: 0.0072053312886415375
    kt_positive_nm_per_a: 13.161448259019322
    kt_negative_nm_per_a: 13.16132034126282
    ripple:
    - per_revolution: 30
      amplitude: 0.03503413256043283
      phase_rad: 0.4001009630232655
    - per_revolution: 60
      amplitude: 0.02499578701279029
      phase_rad: 1.101332579166512
    residual_threshold_a: 0.05214211438146945
    even_torque_nm_per_a2: -5.8593630457792756e-05
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/adc_gain-1.yaml
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13510517690373564
    - -0.17883534632423373
    - -0.19308155980603448
    gain_corrections:
    - 0.9910347743857258
    - 1.011019220496477
    - 0.9979460051177975
    phase_order: -1
    commutation_offset_rad: 0.0013208643181155113
    kt_positive_nm_per_a: 7.644328689394598
    kt_negative_nm_per_a: 7.644461536383465
    ripple:
    - per_revolution: 18
      amplitude: 0.06574494174120092
      phase_rad: 0.3006936103544336
    - per_revolution: 36
      amplitude: 0.04932350570845119
      phase_rad: 1.7010377297133645
    residual_threshold_a: 0.051534631514246775
    even_torque_nm_per_a2: 1.704663677770668e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/adc_gain-1.yaml
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13483390954262453
    - -0.17920015415469348
    - -0.19310026789990423
    gain_corrections:
    - 0.991028709102533
    - 1.0110181033582906
    - 0.9979531875391762
    phase_order: -1
    commutation_offset_rad: 0.0013342623048884228
    kt_positive_nm_per_a: 7.644554330066826
    kt_negative_nm_per_a: 7.644385030772139
    ripple:
    - per_revolution: 18
      amplitude: 0.0657458783072479
      phase_rad: 0.300856393839494
    - per_revolution: 36
      amplitude: 0.0493079192308046
      phase_rad: 1.700971559238632
    residual_threshold_a: 0.051534631514246775
    even_torque_nm_per_a2: -4.919864300845234e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/adc_gain-1.yaml
