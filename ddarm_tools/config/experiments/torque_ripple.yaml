name: torque_ripple
description: >
  Torque-estimator ripple without correction (§7.5.1, fig. 7-8): "a constant torque was applied
  externally to the motor shaft for various rotor positions". A constant 46 Nm external torque
  (0.6 kt I_continuous of the 25 cm motor) acts on joint 3 while its position servo turns it slowly
  from -50 deg to +50 deg (minimum jerk, 20 s: 2.5 electrical periods, inertial torque < 0.05 Nm);
  joint 3 because its gravity torque varies by only about 1.3 Nm over that range. The estimator
  runs without its Kt(theta) correction (ripple_compensation false); the analysis bins the
  estimate's error against the delivered motor torque by rotor angle, as a fraction of the mean.
source: "YT §7.5.1, fig. 7-8"
duration_s: 21.0
short_duration_s: 5.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -50.0], external_torque_nm: [0.0, 0.0, 46.0]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: position, reference_source: commander}
commander: {profile: minimum_jerk, start: immediate, target: [0.0, 1.5707963267948966, 0.8726646259971648],
            move_duration_s: 20.0}
estimator: {ripple_compensation: false}
analyses:
  - {command: torque-ripple, args: [--joint, joint3, --angle, "/ddarm/sim/true_joint_states:position",
                                    --skip-s, "0.5"]}
rows:
  yt.ripple.raw: torque-ripple
