name: torque_ripple_corrected
description: >
  Torque-estimator ripple with the pole/slot correction (§7.5.1, fig. 7-8): the run of
  torque_ripple (46 Nm external torque on joint 3, turned slowly from -50 deg to +50 deg by its
  position servo) with the estimator's calibrated Kt(theta) correction on. The servo does not use
  the estimate, so the motion and the delivered torque are those of torque_ripple.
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
estimator: {}
analyses:
  - {command: torque-ripple, args: [--joint, joint3, --angle, "/ddarm/sim/true_joint_states:position",
                                    --skip-s, "0.5"]}
rows:
  yt.ripple.corrected: torque-ripple
