# Why a reproduction row differs from the thesis (ddarm_tools reproduce-thesis prints these
# beside the row). One entry per seed-row id of seed_values_analysis.yaml; each names a model
# choice or a seed inconsistency. Nothing here changes a result.

yt.step.delay.pv: >-
  Model choice: our PV law comes from a stated design rule on the fig. 7-3 current loop
  (docs/CONTROL.md: Kv = J/(2 tau), Kp = J/(8 tau^2)). The thesis's PV loop had an analog velocity
  compensator (fig. C-1, missing from the text) and is described only as "slow and poorly damped".
  At 0.05 rad both our laws hit the current clamp and the bus-voltage slew limit, so their delay
  times agree (about 29 ms) and the PV/PVA difference is in overshoot and settling, not delay.
yt.stiffness.base: >-
  Model choice: servo stiffness is Kp / r^2 at the tip. Our hold mode is the PVA law with
  Kp = x^3 J / tau^2 from the design rule (4.9e5 Nm/rad on the base). The thesis's loop gains are
  not given, and it does not say at which reach it measured; we used 0.75 m.
yt.stiffness.other: >-
  Model choice, as for the base: Kp from the design rule, reach 0.75 m assumed; this is the
  stiffness along the downward force at that configuration.
yt.tip.accel: >-
  Measured as fig. 7-6 does, the slope of the speed ramp (20-80 % of the peak speed): 62.7 m/s^2,
  the trapezoid's own acceleration, 83.7 rad/s^2 at 0.75 m (62.8 m/s^2), which a stated rule sets
  to half the peak-torque acceleration 660 Nm / h11. The thesis's 52 m/s^2 (69.3 rad/s^2 at 0.75
  m) is a slower profile or a larger h11: the slew ran below the drive's limit (the report's
  check: the base bandwidth at 90 degrees span needs 3.18 times the slew's acceleration). Until
  2026-12-18 this row was the peak tangential acceleration, 98.8 m/s^2, the servo's transient when
  the trapezoid switches to braking, which fig. 7-6 does not measure.
yt.bw.base: >-
  At about 90 degrees span (a 0.785 rad chirp) the base is torque-limited: a sine at the measured
  -3 dB point, 2.54 Hz, needs 508 Nm at a peak speed of 8.9 rad/s (h11 = 3.59 kg m^2 here), about
  what the bl35 drive gives at that speed (603 Nm at rest, 411 Nm at 10 rad/s,
  docs/DRIVE_MODEL.md); the thesis's 3.17 Hz would need 792 Nm. At 0.5 rad (the row until
  2026-12-18) it read 4.18 Hz.
yt.cal.cw: >-
  Seed inconsistency in the units: the thesis never gives its current sensors' V/A gain (SOURCES
  §3B-10); our catalogue's 0.3 V/A gives 1.5 · 0.3 V/A / 7.67 Nm/A = 0.0587 V/Nm for the 25 cm
  motor, and the thesis's ~0.24 V/Nm would need about 1.2 V/A, with which 30 A would exceed the
  ±10 V ADC (docs/TORQUE_ESTIMATOR.md §4). The calibration itself (kt per direction) is what the
  estimator uses, not this slope.
yt.cal.ccw: >-
  As the CW row; and CCW/CW is 1.000 in our run against the thesis's 1.166: a commutation
  misadjustment alone scales both directions alike (cos of the error), so our chain shows the
  thesis's asymmetry only with isolation offsets left in the currents, which the calibration
  removes (docs/TORQUE_ESTIMATOR.md §4).
yt.ripple.raw: >-
  Model choice: the raw ripple is the catalogue's chosen Kt(theta) harmonics (4 % pole + 3 % slot
  on the 25 cm motor) plus the sensor chain; the thesis's motor had about ±10 %.
yt.ripple.corrected: >-
  Beats the thesis as intended: the calibration fits the same harmonic orders the simulated motor
  has, so what is left is noise and quantisation (target was <= ±2 %). The row is the
  angle-binned curve (0.5° bins, which average the noise); single samples stay within ±0.89 %.
yt.coupling.worst: >-
  Model choice: the simulated linkage is rigid, frictionless and exactly balanced, so the
  decoupled arm's H is diagonal to rounding. The worst row, -46.8 dB, is the unservoed joint 2's
  own drift at 130 and 140 degrees (held only by gravity feed-forward), not coupling. The thesis's
  -31 to -59 dB come from what a real arm adds; the report's checks show that a balance error
  alone gives neither Table 7-II's configuration trend nor its frequency trend, and the unbalanced
  variant shows what a balance error gives.
# Table 7-II rows: the same model choice (the decoupled arm)
yt.t72.m2m1.95.0p5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.95.5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.110.0p5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.110.5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.130.0p5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.130.5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.140.0p5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2m1.140.5hz: >-
  The decoupled linkage itself does not couple. Where the unservoed joint 2 (held only by gravity
  feed-forward, neutral equilibrium) does not move at all in the ground truth, the row is the
  bound at the double's spacing, about -300 dB (the 95 degree rows, 110 degrees at 5 Hz: with the
  exact solver since 2026-12-18 the joint is perfectly still); where it drifts, the drift leaks
  into the excitation bin (about -47 dB at 0.5 Hz and -95 dB at 5 Hz at 130 and 140 degrees, -127
  dB at 110 degrees, 0.5 Hz). The unbalanced arm's runs are 23-270 dB higher (table of the
  unbalanced arm).
yt.t72.m2base.95.0p5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.t72.m2base.95.5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.t72.m2base.110.0p5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.t72.m2base.110.5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.t72.m1base.95.0p5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.t72.m1base.95.5hz: >-
  The rigid, exactly balanced simulated linkage does not couple: the passive base does not move at
  all in the ground truth, so the row is the bound at the double's spacing (about -300 dB; -150 to
  -230 dB before the exact solver of 2026-12-18, the solver's residual). The unbalanced arm's runs
  show what an imbalance gives.
yt.torque.delay: >-
  Model choice: our torque loop is the servo's PI on the torque estimate (torque_loop_gain 0.5,
  integral time = the design lag of docs/CONTROL.md) at the 1 ms servo period, around the fig. 7-3
  current loop (2.2 ms time constant), measured with joint 2 locked by the calibration fixture. The
  thesis's loop ran in the App. B program, whose control law (CONTROL(TOREST,IERR)) and period are
  not given, so its gains cannot be reproduced; ours is faster on all three figures (delay, settling,
  bandwidth), consistently.
yt.torque.settling: >-
  Model choice, as for the delay: our PI settles in about 20 ms with 16 % overshoot; the thesis's
  law and loop period are not given.
yt.torque.bandwidth: >-
  Model choice, as for the delay: the estimate follows the demand up to 135 Hz (the delivered torque
  to 130 Hz), set by the 1 ms loop and the 2.2 ms current loop; the thesis's slower digital loop
  (period not given) reached about 30 Hz.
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
  Torque-limited at about 90 degrees span: joint 2 (h22 = 2.01 kg m^2) at 3.1 Hz would need 424
  Nm, twice what its bl25 drive gives (209 Nm at rest, 174 Nm at 10 rad/s); at the measured 2.22
  Hz it needs 218 Nm. Joint 3 (h33 = 0.76 kg m^2) needs 161 Nm at 3.1 Hz and reaches 3.42 Hz. The
  thesis gives neither inertia; with ours one bandwidth for 'the other motors' at this span cannot
  hold for both. At 0.5 rad from (0, 90, -10) degrees (the row until 2026-12-18) joint 2 read 2.57
  Hz.
