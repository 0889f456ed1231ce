format: ddarm_torque_calibration/1
joints:
  joint1:
    motor: bl35
    pole_pairs: 15
    offsets_v:
    - -0.13517252604166666
    - -0.17899576822916666
    - -0.19310167100694445
    gain_corrections:
    - 0.9910720814103587
    - 1.010971489243806
    - 0.9979564293458348
    phase_order: -1
    commutation_offset_rad: -0.0010454220116329347
    kt_positive_nm_per_a: 13.162825661186078
    kt_negative_nm_per_a: 13.162393571630066
    ripple:
    - per_revolution: 30
      amplitude: 0.03499968945393282
      phase_rad: 0.40087086438259045
    - per_revolution: 60
      amplitude: 0.024993100881207965
      phase_rad: 1.1021310734494625
    residual_threshold_a: 0.1953125
    note: fitted from 7080 loaded and 360 zero-current samples; run calibration_run_seed0,
      arm mit_3dof
  joint2:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.1351318359375
    - -0.17869737413194445
    - -0.193359375
    gain_corrections:
    - 0.990935858794523
    - 1.011088255821582
    - 0.997975885383895
    phase_order: -1
    commutation_offset_rad: -0.0009554678047636322
    kt_positive_nm_per_a: 7.646346213682163
    kt_negative_nm_per_a: 7.64582212041513
    ripple:
    - per_revolution: 18
      amplitude: 0.040014311247545994
      phase_rad: 0.3019902980464573
    - per_revolution: 36
      amplitude: 0.030025291977567817
      phase_rad: 1.6993955649813797
    residual_threshold_a: 0.1953125
    note: fitted from 7080 loaded and 360 zero-current samples; run calibration_run_seed0,
      arm mit_3dof
  joint3:
    motor: bl25
    pole_pairs: 9
    offsets_v:
    - -0.13487413194444445
    - -0.1791449652777778
    - -0.19310167100694445
    gain_corrections:
    - 0.9910828836792263
    - 1.011117725368287
    - 0.9977993909524866
    phase_order: -1
    commutation_offset_rad: -0.0004428246857761664
    kt_positive_nm_per_a: 7.646298140161012
    kt_negative_nm_per_a: 7.645975523718657
    ripple:
    - per_revolution: 18
      amplitude: 0.040068604374995924
      phase_rad: 0.30203315308606327
    - per_revolution: 36
      amplitude: 0.029947584072809414
      phase_rad: 1.7013660271041018
    residual_threshold_a: 0.1978634771396237
    note: fitted from 7080 loaded and 360 zero-current samples; run calibration_run_seed0,
      arm mit_3dof
