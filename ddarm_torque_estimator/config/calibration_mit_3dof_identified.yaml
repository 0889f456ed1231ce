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
    - 0.9910720388263293
    - 1.0110026552097877
    - 0.9979253059638832
    phase_order: -1
    commutation_offset_rad: 0.0072056421565385165
    kt_positive_nm_per_a: 13.161097134046598
    kt_negative_nm_per_a: 13.161678387036838
    ripple:
    - per_revolution: 30
      amplitude: 0.03503307556860664
      phase_rad: 0.40011824531864376
    - per_revolution: 60
      amplitude: 0.02499650694663792
      phase_rad: 1.1013322639903071
    residual_threshold_a: 0.05214230037528014
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13510517690373564
    - -0.17883534632423373
    - -0.19308155980603448
    gain_corrections:
    - 0.9910349797381522
    - 1.0110194574086997
    - 0.9979455628531478
    phase_order: -1
    commutation_offset_rad: 0.0013212104061925967
    kt_positive_nm_per_a: 7.644350025410372
    kt_negative_nm_per_a: 7.644444967867908
    ripple:
    - per_revolution: 18
      amplitude: 0.06571405735212836
      phase_rad: 0.30068640307289135
    - per_revolution: 36
      amplitude: 0.04930129425266088
      phase_rad: 1.7010257028244313
    residual_threshold_a: 0.05153471536741794
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.1348292325191571
    - -0.17920015415469348
    - -0.19310026789990423
    gain_corrections:
    - 0.9910292289508288
    - 1.0110169716778168
    - 0.9979537993713545
    phase_order: -1
    commutation_offset_rad: 0.0013346146254586966
    kt_positive_nm_per_a: 7.64451957768208
    kt_negative_nm_per_a: 7.644426549491128
    ripple:
    - per_revolution: 18
      amplitude: 0.06571511929201165
      phase_rad: 0.3008532116771533
    - per_revolution: 36
      amplitude: 0.04928399873006413
      phase_rad: 1.700989074639372
    residual_threshold_a: 0.05153471536741794
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm runs/identify/sets/adc_gain-0.yaml
