name: torque_bandwidth
description: >
  Torque loop frequency response (§7.5.2): joint 2 locked by the calibration fixture, its servo in
  torque mode on the estimator's torque estimate; the commander sweeps the demand ±20 Nm,
  logarithmically from 1 to 200 Hz over 8 s. -3 dB bandwidth of estimate / demand from the median
  of the lowest decade; the same for the delivered motor torque beside.
source: "YT §7.5.2"
duration_s: 8.0
short_duration_s: 4.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -10.0], locked_joints: [joint2]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: torque, reference_source: topic, torque_source: commander}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: hold, start: immediate, torque_profile: chirp, chirp_sweep: logarithmic,
            torque_amplitude: [0.0, 20.0, 0.0], f0_hz: 1.0, f1_hz: 200.0, duration_s: 8.0}
estimator: {}
analyses:
  - {command: frequency, args: [--joint, joint2, --input, "/ddarm/commander/torque_references:effort",
                                --output, "/ddarm/torque_estimates:effort"]}
  - {command: frequency, label: frequency_true, args: [--joint, joint2,
                                                       --input, "/ddarm/commander/torque_references:effort",
                                                       --output, "/ddarm/sim/true_joint_states:effort"]}
rows:
  yt.torque.bandwidth: frequency
