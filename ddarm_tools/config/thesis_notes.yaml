# Why a reproduction row differs from the thesis (ddarm_tools reproduce-thesis prints these
# beside the row). One entry per seed-row id of seed_values_analysis.yaml; each names a model
# choice or a seed inconsistency. Nothing here changes a result.

yt.step.delay.pv: >-
  Fitted (docs/IDENTIFICATION.md): the PV cascade rule of docs/CONTROL.md on the lag tau/0.1425,
  zeta 0.5 kept ('fairly slow and poor in damping'), fixes this row. At the rule (the design-rule
  arm beside) the 0.05 rad step is current-limited and both laws have about 29 ms.
yt.stiffness.base: >-
  Fitted: the base's PVA triple pole at 0.661 of the rule's (Kp = x^3 J / tau^2), at 0.75 m reach
  (the thesis does not say at which reach it measured). The rule gave 986 N/mm.
yt.stiffness.other: >-
  Fitted: joints 2-3's PVA triple pole at 1.077 of the rule's, confirmed in one run in identify's
  second pass (415.9 N/mm); the Kt(theta) ripple, refitted after it in that pass, moves the row to
  this table's value on the finished set.
yt.tip.accel: >-
  Measured as fig. 7-6 does, the slope of the speed ramp (20-80 % of the peak speed): 62.6 m/s^2,
  the trapezoid's own acceleration, 83.7 rad/s^2 at 0.75 m (62.8 m/s^2), which a stated rule sets
  to half the peak-torque acceleration 660 Nm / h11. The thesis's 52 m/s^2 (69.3 rad/s^2 at 0.75
  m) is a slower profile or a larger h11: the slew ran below the drive's limit (the report's
  check: the base bandwidth at 90 degrees span needs 3.18 times the slew's acceleration). Until
  2026-12-18 this row was the peak tangential acceleration, 98.8 m/s^2, the servo's transient when
  the trapezoid switches to braking, which fig. 7-6 does not measure.
yt.bw.base: >-
  Validation of the PV fit at about 90 degrees span (a 0.785 rad chirp), the law feeding back
  position and velocity only (docs/IDENTIFICATION.md). The fitted loop alone (linear, design model)
  has its -3 dB point at 3.06 Hz, and a 0.05 rad chirp read 2.88 Hz. At 90 degrees span the base
  is torque-limited: a sine at the measured -3 dB point, 2.951 Hz, would need 690 Nm at a peak speed
  of 10.3 rad/s (h11 = 3.61 kg m^2 here), above the bl35's 603 Nm at rest and its 411 Nm at 10 rad/s
  (docs/DRIVE_MODEL.md): the drive saturates over part of each cycle, and the -3 dB reading of such
  a response is not a sine's. The thesis's 3.17 Hz would need 797 Nm as a sine. With the
  reference's velocity fed forward (the rule's law, until 2026-12-22) this row read 2.695 Hz.
yt.cal.cw: >-
  Fitted: the estimator's ADC path gain (shunt x isolation amplifier) at 1.137 V/A, 3.79 times the
  catalogue's chosen 0.3 V/A (docs/IDENTIFICATION.md; docs/TORQUE_ESTIMATOR.md had estimated about
  1.2 V/A). At that gain the ±10 V ADC clips above about 8.8 A of phase current (67 Nm on bl25, 116
  Nm on bl35).
yt.cal.ccw: >-
  Fitted and not kept: CCW/CW is 1.000 in our chain against the thesis's 1.166. The drive model has
  the one even-in-current term it needs (the reluctance torque of a misadjusted commutation,
  docs/DRIVE_MODEL.md), and fitted with the ADC gain it puts both slopes on the thesis at 0.0921
  Nm/A² on bl25; but at that size it drifts joint 3 in the bandwidth chirp (0.67 Hz against 3.1) and
  moves k_m to -20 %, so the identified set keeps it at 0 (docs/IDENTIFICATION.md, "What is not
  fitted"). Without it our chain shows the asymmetry only with isolation offsets left in the
  currents, which the calibration removes (docs/TORQUE_ESTIMATOR.md §4).
yt.ripple.raw: >-
  Fitted: the bl25's Kt(theta) harmonics at 1.575 times the catalogue's chosen 4 % + 3 % (6.3 % pole
  + 4.7 % slot).
yt.ripple.corrected: >-
  Beats the thesis as intended: the calibration fits the same harmonic orders the simulated motor
  has, so what is left is noise and quantisation (target was <= ±2 %). The row is the
  angle-binned curve (0.5° bins, which average the noise); single samples stay within ±0.28 %.
yt.coupling.worst: >-
  The worst of the identified arm's Table 7-II rows is the 95° motor 2 → motor 1 row at 5 Hz, a fit
  row, inside the thesis's envelope. On the ideal arm (the table beside) the passive axes barely
  move: read as the thesis did, its rows are the resolver's floor (about −60 dB of the drive).
# Table 7-II rows: the same model choice (the decoupled arm)
yt.t72.m2m1.95.0p5hz: >-
  Fitted with the 110° 5 Hz row and joint 2's friction (one coupled fit of three values,
  docs/IDENTIFICATION.md): the forearm's mass centre 31.3 mm across its axis and 56.1 mm along it,
  one offset of 64 mm, makes G23 = c23 cos(α3 − α2) + s23 sin(α3 − α2) a sinusoid of the
  configuration that passes zero at −119°; the 95° rows fix its size, the 110° 5 Hz row its
  direction. 0.022 Nm of dry friction on joint 2 sticks the passive joint for part of each 0.5 Hz
  cycle, where the coupling torque is about 0.07 Nm, and barely shows at 5 Hz, so it sets the 95°
  rows' spread. Read as the thesis did (peak to peak of the resolver angles); joint 2 passive in
  its servo's velocity loop with the gravity feed-forward, the reading of 'not servoing' that
  gives the thesis's 5 Hz-over-0.5 Hz trend.
yt.t72.m2m1.95.5hz: >-
  Fitted with the 110° 5 Hz row and joint 2's friction (one coupled fit of three values,
  docs/IDENTIFICATION.md): the forearm's mass centre 31.3 mm across its axis and 56.1 mm along it,
  one offset of 64 mm, makes G23 = c23 cos(α3 − α2) + s23 sin(α3 − α2) a sinusoid of the
  configuration that passes zero at −119°; the 95° rows fix its size, the 110° 5 Hz row its
  direction. 0.022 Nm of dry friction on joint 2 sticks the passive joint for part of each 0.5 Hz
  cycle, where the coupling torque is about 0.07 Nm, and barely shows at 5 Hz, so it sets the 95°
  rows' spread. Read as the thesis did (peak to peak of the resolver angles); joint 2 passive in
  its servo's velocity loop with the gravity feed-forward, the reading of 'not servoing' that
  gives the thesis's 5 Hz-over-0.5 Hz trend.
yt.t72.m2m1.110.0p5hz: >-
  Predicted from the fit of the 95° rows and the 110° 5 Hz row: near G23's zero (−119°) the
  coupling torque at 0.5 Hz is 0.027 Nm (|G23| = 0.028 kg m²), hardly above joint 2's fitted
  0.022 Nm of friction, which holds the joint still for most of each cycle: the row reads the
  resolver's floor, the true angles' fundamental −70.9 dB. With the forearm's offset across its axis only (until
  2026-12-22) this row read −50.83 dB, 6.2 dB above the thesis (docs/IDENTIFICATION.md).
yt.t72.m2m1.110.5hz: >-
  Fitted (a validation row until 2026-12-22, moved to fit after the validation results, with the
  reason in thesis_roles.yaml): it fixes the direction of the forearm's mass offset, where G23
  passes zero (−119°), which the 95° rows alone cannot; the offset across the axis alone put 110°
  within 1 dB of 95° (−31.45 dB, 8.5 dB above the thesis), where the thesis's row is 9 dB lower
  (docs/IDENTIFICATION.md).
yt.t72.m2m1.130.0p5hz: >-
  Predicted from the fit of the 95° rows and the 110° 5 Hz row (the forearm's mass offset, G23
  passing zero at −119°; joint 2 in its velocity loop with its fitted friction; docs/IDENTIFICATION.md).
yt.t72.m2m1.130.5hz: >-
  Predicted from the fit of the 95° rows and the 110° 5 Hz row (the forearm's mass offset, G23
  passing zero at −119°; joint 2 in its velocity loop with its fitted friction; docs/IDENTIFICATION.md).
yt.t72.m2m1.140.0p5hz: >-
  Predicted from the fit of the 95° rows and the 110° 5 Hz row (the forearm's mass offset, G23
  passing zero at −119°; joint 2 in its velocity loop with its fitted friction; docs/IDENTIFICATION.md).
yt.t72.m2m1.140.5hz: >-
  Predicted from the fit of the 95° rows and the 110° 5 Hz row (the forearm's mass offset, G23
  passing zero at −119°; joint 2 in its velocity loop with its fitted friction; docs/IDENTIFICATION.md).
yt.t72.m2base.95.0p5hz: >-
  At the resolver's floor: read as the thesis did (peak to peak of the 16-bit angles) a base that
  dithers over a count or two reads about −60.4 dB of the 0.1 rad drive on any arm, the ideal one
  too; the true coupling is −71 dB. The thesis's 0.5 Hz base rows (−57, −59, −59 dB) lie within
  2.6 dB of such a floor (docs/IDENTIFICATION.md). The base passive in its servo's velocity loop.
yt.t72.m2base.95.5hz: >-
  Not met: the base moves a few resolver counts (the true coupling about −60 dB). At α3 = −5° the thesis's
  value wants |G13| ≈ 0.094 kg m² (0.047 for −40 dB), where the fitted forearm gives 0.0049. A tilted
  shoulder axis gives it at 2.9° but couples motor 1 to the base 2.6 times as strongly (the motor 1
  → base rows then 12-18 dB above the thesis's, measured); a principal direction off the forearm's
  or the crank's axis is bounded by their second moments to 0.011 + 0.002 kg m²
  (docs/IDENTIFICATION.md). The base passive in its servo's velocity loop.
yt.t72.m2base.110.0p5hz: >-
  At the resolver's floor, and a count below it: in this run the base moved one count (96 µrad,
  −66.4 dB of the 0.1 rad drive) where on the set before and on the ideal arm it read two
  (−60.4 dB). Its true angles swing 1.17 counts peak to peak (1.30 on the set before), −73.8 dB at
  the drive's frequency, and the resolver rounds that swing to one count or two by where it
  falls on the count grid; the sensor noise's seed does not change it (seeds 1, 2, 3: one count
  each). The thesis's −59 dB is 2.2 counts at this drive. At the floor the row says the base moved
  less than the resolver shows, not how much (docs/IDENTIFICATION.md). The base passive in its
  servo's velocity loop.
yt.t72.m2base.110.5hz: >-
  Not met: the base moves a few resolver counts (the true coupling about −60 dB). At α3 = −5° the thesis's
  value wants |G13| ≈ 0.094 kg m² (0.047 for −40 dB), where the fitted forearm gives 0.0049. A tilted
  shoulder axis gives it at 2.9° but couples motor 1 to the base 2.6 times as strongly (the motor 1
  → base rows then 12-18 dB above the thesis's, measured); a principal direction off the forearm's
  or the crank's axis is bounded by their second moments to 0.011 + 0.002 kg m²
  (docs/IDENTIFICATION.md). The base passive in its servo's velocity loop.
yt.t72.m1base.95.0p5hz: >-
  Fitted: |c12| = 0.0183 kg m², the (6.4) row that decouples joint 2 from the base, as the upper
  arm's mass centre 130 mm along its axis (a 6.8 mm lateral error of the forearm's mass would read
  the same); one value for both rows on their mean in dB; read as the thesis did, the 0.5 Hz row
  is at the resolver's floor, so the 5 Hz row fixes it, to a count (since the PV law stopped feeding
  the reference velocity forward, no value puts the mean within the fit's 0.5 dB: the 5 Hz row
  steps between −48.8 and −45.3 dB; 130 mm kept at −0.78 dB); the base passive in its servo's
  velocity loop (docs/IDENTIFICATION.md).
yt.t72.m1base.95.5hz: >-
  Fitted: |c12| = 0.0183 kg m², the (6.4) row that decouples joint 2 from the base, as the upper
  arm's mass centre 130 mm along its axis (a 6.8 mm lateral error of the forearm's mass would read
  the same); one value for both rows on their mean in dB; read as the thesis did, the 0.5 Hz row
  is at the resolver's floor, so the 5 Hz row fixes it, to a count (since the PV law stopped feeding
  the reference velocity forward, no value puts the mean within the fit's 0.5 dB: the 5 Hz row
  steps between −48.8 and −45.3 dB; 130 mm kept at −0.78 dB); the base passive in its servo's
  velocity loop (docs/IDENTIFICATION.md).
yt.torque.delay: >-
  Fitted with the bandwidth row (one coupled fit, docs/IDENTIFICATION.md): the servo's torque PI on
  the estimate without the demand fed forward, gain 0.131 (0.262 of the rule's 0.5) and integral
  time 0.327 of the design lag. With the demand fed forward (the rule) the step follows the current
  loop whatever the gain: 1.15 ms at the rule's gain, 1.64 ms at 1/100 of it.
yt.torque.settling: >-
  Validation of the coupled fit: the PI that meets 6 ms and 30 Hz settles in 18.1 ms (its integral
  acts within a few lags, no slow tail). The thesis's 60 ms with its 6 ms delay and 30 Hz needs a
  loop with a slow tail and a dead time of about 2.5 ms (the report's check of the three figures);
  the report's scan of this PI law finds none that meets the delay and the bandwidth and settles
  in more than 32 ms, so the row is the check of what the law lacks (docs/IDENTIFICATION.md).
yt.torque.bandwidth: >-
  Fitted with the delay row: the torque PI's integral time (0.327 of the design lag) and its gain
  fix delay and bandwidth together; with the integral time of the rule the gain that gives 6 ms
  reaches only 18.7 Hz.
yt.ol.slow: >-
  Inferred, not measured at no load: the simulated motor cannot leave the arm, so the base joint's
  drive is identified with the arm on its shaft (fitted 0.160 Hz and 74.5 Hz; the catalogue model
  with that load gives 0.175 and 71.5 Hz) and the no-load poles are those of s² + a1 s + a0 J/J_m,
  since in fig. 7-3 only a0 depends on the inertia. Every catalogue motor's amplifier is designed
  for the thesis's no-load poles (docs/ARM_MODEL.md), so the row checks the simulated drive
  against that design through a real run.
yt.ol.fast: >-
  Inferred from the loaded fit as for the slow pole; the fast pole barely moves with the load
  (the thesis says the same), here 74.5 Hz loaded against 71.4 Hz inferred.
yt.bw.other: >-
  Validation of the PV fit (position and velocity fed back), torque-limited at about 90 degrees
  span: joint 2 (h22 = 2.09 kg m^2) at 3.1 Hz would need 439 Nm as a sine, twice what its bl25
  drive gives (209 Nm at rest, 174 Nm at 10 rad/s); at the measured 2.10 Hz it needs 202 Nm. Joint
  3 (h33 = 0.79 kg m^2) reads 3.55 Hz, above the fitted loop's linear 3.06 Hz, where a sine would
  need 217 Nm at 12.4 rad/s, more than its drive gives at that speed (the -3 dB reading of a
  saturated response is not a sine's): the chirp's error passes the PV law's e_lin (0.80 rad)
  before the drive saturates, and beyond it the law's braking curve drives the joint to its torque limit
  (2.91 Hz with the braking curve patched out, on the set of 2026-12-22 with h33 = 0.76; docs/IDENTIFICATION.md). With our inertias (chosen, docs/ARM_MODEL.md: the thesis gives none) one bandwidth for 'the
  other motors' at this span cannot hold for both. With the reference's velocity fed forward (until
  2026-12-22) they read 2.076 and 3.816 Hz.
