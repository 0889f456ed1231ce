name: bandwidth_base
description: >
  Closed-loop position frequency response of joint1 (PV law) from a 0.785 rad (45°) chirp, 0.2 to
  12 Hz, the other joints holding: "about 90 degrees span" as the thesis measured (§7.3.2), so
  the sweep reaches the drive's current limit as the thesis's did. -3 dB bandwidth from the median
  of the lowest decade.
source: "YT §7.3.2"
duration_s: 20.0
short_duration_s: 6.0
sim: {arm: mit_3dof_identified, initial_positions_deg: [0.0, 90.0, -10.0]}
servos:
  joint1: {mode: position, reference_source: commander}
  joint2: {mode: hold, reference_source: topic}
  joint3: {mode: hold, reference_source: topic}
commander: {profile: chirp, start: immediate, amplitude: [0.785, 0.0, 0.0], f0_hz: 0.2, f1_hz: 12.0, duration_s: 20.0}
analyses:
  - {command: frequency, args: [--joint, joint1]}
rows:
  yt.bw.base: frequency
