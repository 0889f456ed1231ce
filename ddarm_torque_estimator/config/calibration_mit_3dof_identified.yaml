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
    kt_positive_nm_per_a: 13.161447680228603
    kt_negative_nm_per_a: 13.161319762477738
    ripple:
    - per_revolution: 30
      amplitude: 0.035034132560432626
      phase_rad: 0.4001009630233013
    - per_revolution: 60
      amplitude: 0.024995787012790368
      phase_rad: 1.1013325791665958
    residual_threshold_a: 0.05214211667448253
    even_torque_nm_per_a2: -5.859362530280521e-05
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13510517690373564
    - -0.17883534632423373
    - -0.19308155980603448
    gain_corrections:
    - 0.9910348083663292
    - 1.011018437160486
    - 0.9979467544731846
    phase_order: -1
    commutation_offset_rad: 0.001314745495897052
    kt_positive_nm_per_a: 7.644309785237118
    kt_negative_nm_per_a: 7.644461286319892
    ripple:
    - per_revolution: 18
      amplitude: 0.0657437573582352
      phase_rad: 0.3006880034806663
    - per_revolution: 36
      amplitude: 0.049323716884517775
      phase_rad: 1.7010743192487474
    residual_threshold_a: 0.05153463378054511
    even_torque_nm_per_a2: 5.134637966364153e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13483390954262453
    - -0.17920015415469348
    - -0.19310026789990423
    gain_corrections:
    - 0.9910276977057255
    - 1.0110215579265378
    - 0.9979507443677371
    phase_order: -1
    commutation_offset_rad: 0.0013237547695932328
    kt_positive_nm_per_a: 7.6444775812569885
    kt_negative_nm_per_a: 7.644460086030233
    ripple:
    - per_revolution: 18
      amplitude: 0.06574671247843873
      phase_rad: 0.3009102548530275
    - per_revolution: 36
      amplitude: 0.04930611216663813
      phase_rad: 1.7010020700635284
    residual_threshold_a: 0.05153463378054511
    even_torque_nm_per_a2: 5.027220771225416e-06
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
