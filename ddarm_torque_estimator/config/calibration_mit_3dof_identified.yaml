# The estimator's calibration of mit_3dof_identified: written by `calibrate` in the torque_calibration run that fixed its ADC gain (ddarm_tools identify)
format: ddarm_torque_calibration/1
joints:
  joint1:
    motor: bl35
    pole_pairs: 15
    offsets_v:
    - -0.13391721294300765
    - -0.17825539541427204
    - -0.19472319504310345
    gain_corrections:
    - 0.9910746423605008
    - 1.01099736639189
    - 0.9979279912476089
    phase_order: -1
    commutation_offset_rad: 0.0072112079254422765
    kt_positive_nm_per_a: 13.161335483631388
    kt_negative_nm_per_a: 13.161279555767221
    ripple:
    - per_revolution: 30
      amplitude: 0.035031732445819835
      phase_rad: 0.3999114798470377
    - per_revolution: 60
      amplitude: 0.02499652980442513
      phase_rad: 1.1013952179701807
    residual_threshold_a: 0.04856377385209478
    even_torque_nm_per_a2: -5.1129162045526755e-05
    note: fitted from 5195 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/calibration-0.yaml
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13513323904454022
    - -0.17880260715996169
    - -0.1930722057590996
    gain_corrections:
    - 0.9910339305449458
    - 1.0110124753802066
    - 0.9979535940748477
    phase_order: -1
    commutation_offset_rad: 0.0013179787234620655
    kt_positive_nm_per_a: 7.644437092149063
    kt_negative_nm_per_a: 7.644243109062117
    ripple:
    - per_revolution: 18
      amplitude: 0.06570367587364072
      phase_rad: 0.3005627294705173
    - per_revolution: 36
      amplitude: 0.04929160099227946
      phase_rad: 1.7012509796471509
    residual_threshold_a: 0.047858535009965605
    even_torque_nm_per_a2: 0.0915928917187463
    note: fitted from 5153 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/calibration-0.yaml
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.1348432635895594
    - -0.17919080010775862
    - -0.19313768408764367
    gain_corrections:
    - 0.9910391328592136
    - 1.0110220000091354
    - 0.9979388671316503
    phase_order: -1
    commutation_offset_rad: 0.0013508436164046955
    kt_positive_nm_per_a: 7.644345384851749
    kt_negative_nm_per_a: 7.644445730461076
    ripple:
    - per_revolution: 18
      amplitude: 0.06572027524159404
      phase_rad: 0.30095001018972745
    - per_revolution: 36
      amplitude: 0.04928197938199186
      phase_rad: 1.701083220606294
    residual_threshold_a: 0.047858535009965605
    even_torque_nm_per_a2: 0.09162549241568468
    note: fitted from 5153 loaded and 1044 zero-current samples; run bag, arm /work/main/runs/identify/sets/calibration-0.yaml
