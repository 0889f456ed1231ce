name: bandwidth_joint3
description: >
  Closed-loop position frequency response of joint3 (PV law) from a 0.785 rad (45°) chirp, 0.2 to
  12 Hz, the other joints holding: "about 90 degrees span" as the thesis measured on "the other
  motors" (§7.3.2). The lower arm holds at 80° so that the relative angle (-90° at the centre) and
  joint 3 (-67° to 47° with a 2 dB resonant rise) stay inside their ranges. -3 dB bandwidth from
  the median of the lowest decade.
source: "YT §7.3.2"
duration_s: 20.0
short_duration_s: 6.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 80.0, -10.0]}
servos:
  joint1: {mode: hold, reference_source: topic}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: position, reference_source: commander}
commander: {profile: chirp, start: immediate, amplitude: [0.0, 0.0, 0.785], f0_hz: 0.2, f1_hz: 12.0, duration_s: 20.0}
analyses:
  - {command: frequency, args: [--joint, joint3]}
rows:
  yt.bw.joint3: frequency
