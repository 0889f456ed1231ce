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
  Model choice: the slew's acceleration limit follows a stated rule, half the peak-torque
  acceleration 660 Nm / h11 (83.7 rad/s^2, i.e. 63 m/s^2 along the path at 0.75 m); the peak is set
  by the servo's transient when the trapezoid switches from cruise to braking. The thesis's
  52 m/s^2 is read as the acceleration along the path (SOURCES §3B-13).
yt.bw.base: >-
  The base's sweep ripples by about ±2 dB below the roll-off (the 0.5 rad chirp reaches the
  current clamp), so the half-power crossing sits between 3.4 Hz (first touch) and 4.2 Hz (the
  sustained fall that ddarm-analyze reports).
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
  Model choice: the simulated linkage is rigid, frictionless and exactly balanced, so the decoupled
  arm's H is diagonal to rounding and the passive axis does not move at all. The thesis's -31 to
  -59 dB come from what a real arm adds (friction, flexibility, cables, imperfect balance). The
  unbalanced variant shows the coupling that a mass-balance error produces.
# Table 7-II rows: the same model choice
yt.t72.m2m1.95.0p5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.95.5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.110.0p5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.110.5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.130.0p5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.130.5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.140.0p5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2m1.140.5hz: The decoupled linkage itself does not couple; what is measured is the unservoed joint 2's own slow drift (held only by gravity feed-forward, neutral equilibrium) leaking into the excitation bin. The unbalanced arm's runs are 21-73 dB higher (table of the unbalanced arm).
yt.t72.m2base.95.0p5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
yt.t72.m2base.95.5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
yt.t72.m2base.110.0p5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
yt.t72.m2base.110.5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
yt.t72.m1base.95.0p5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
yt.t72.m1base.95.5hz: The rigid, exactly balanced simulated linkage does not couple (see the worst-coupling row); the unbalanced arm's runs show what an imbalance gives.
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
