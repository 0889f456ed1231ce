# Thesis figures the bag analyses (`ddarm-analyze`) print beside their own results.
# Same format as seed_values_design.yaml (ddarm_tools.design.seeds): id, quantity, unit,
# seed_value, resolution (one unit of the printed last digit), source. These are measurements of
# the real arm, so a report shows the difference in % and no verdict: how close a simulation must
# come is the role of the row (thesis_roles.yaml), not the analysis's. YT = Youcef-Toumi 1985 (SOURCES §2A).

rows:
  - {id: yt.step.delay.pv, quantity: "position step delay time, P+V feedback", unit: ms, seed_value: 82, resolution: 1, source: "YT §7.3.2, fig. 7-5"}
  - {id: yt.step.delay.pva, quantity: "position step delay time, P+V+A feedback", unit: ms, seed_value: 27, resolution: 1, source: "YT §7.3.2, fig. 7-5"}
  - {id: yt.torque.delay, quantity: "torque-loop step delay time", unit: ms, seed_value: 6, resolution: 1, source: "YT §7.5.2"}
  - {id: yt.torque.settling, quantity: "torque-loop step settling time", unit: ms, seed_value: 60, resolution: 1, source: "YT §7.5.2"}
  - {id: yt.torque.bandwidth, quantity: "torque-loop bandwidth", unit: Hz, seed_value: 30, resolution: 1, source: "YT §7.5.2"}
  - {id: yt.bw.base, quantity: "closed-loop position bandwidth (-3 dB), base", unit: Hz, seed_value: 3.17, resolution: 0.01, source: "YT §7.3.2"}
  - {id: yt.bw.other, quantity: "closed-loop position bandwidth (-3 dB), joint 2 (of joints 2-3)", unit: Hz, seed_value: 3.1, resolution: 0.1, source: "YT §7.3.2"}
  - {id: yt.bw.joint3, quantity: "closed-loop position bandwidth (-3 dB), joint 3 (of joints 2-3)", unit: Hz, seed_value: 3.1, resolution: 0.1, source: "YT §7.3.2"}
  - {id: yt.ol.slow, quantity: "open-loop slow pole (no load)", unit: Hz, seed_value: 3.65, resolution: 0.01, source: "YT §7.3.1"}
  - {id: yt.ol.fast, quantity: "open-loop fast pole (no load)", unit: Hz, seed_value: 68, resolution: 1, source: "YT §7.3.1"}
  - {id: yt.ol.dc, quantity: "open-loop DC gain, tach V per command V", unit: dB, seed_value: 35, resolution: 1, source: "YT §7.3.1 (units unstated, SOURCES §3B-12)"}
  - {id: yt.coupling.worst, quantity: "coupling, worst of Table 7-II", unit: dB, seed_value: -31, resolution: 1, source: "YT §7.4, Table 7-II"}
  - {id: yt.cal.cw, quantity: "estimator linear calibration, CW (App. B sum per torque)", unit: V/Nm, seed_value: 0.223, resolution: 0.001, source: "YT §7.5.1, fig. 7-7"}
  - {id: yt.cal.ccw, quantity: "estimator linear calibration, CCW (App. B sum per torque)", unit: V/Nm, seed_value: 0.260, resolution: 0.001, source: "YT §7.5.1, fig. 7-7"}
  - {id: yt.ripple.raw, quantity: "torque-estimate ripple, uncorrected (± of mean)", unit: "%", seed_value: 10, resolution: 1, source: "YT §7.5.1, fig. 7-8"}
  - {id: yt.ripple.corrected, quantity: "torque-estimate ripple, pole/slot corrected (± of mean)", unit: "%", seed_value: 6, resolution: 1, source: "YT §7.5.1, fig. 7-8"}
  - {id: yt.tip.accel, quantity: "base slew tip acceleration, slope of the speed ramp (0.75 m reach)", unit: m/s^2, seed_value: 52, resolution: 1, source: "YT §7.3.2, fig. 7-6"}
  - {id: yt.tip.speed, quantity: "base slew top tip speed (0.75 m reach)", unit: m/s, seed_value: 9.36, resolution: 0.01, source: "YT §7.3.2, fig. 7-6"}
  - {id: yt.stiffness.base, quantity: "tip servo stiffness, base joint", unit: N/mm, seed_value: 300, resolution: 1, source: "YT §7.3.2 (reach unstated)"}
  - {id: yt.stiffness.other, quantity: "tip servo stiffness, joints 2-3", unit: N/mm, seed_value: 416, resolution: 1, source: "YT §7.3.2 (reach unstated)"}
  - {id: yt.km, quantity: "motor constant, least squares of sqrt(P) vs torque", unit: Nm/sqrt(W), seed_value: 2.366, resolution: 0.001, source: "YT §2.3.2, fig. 2-4"}
  # --- Table 7-II: passive/active peak-to-peak ratio (configuration = alpha2 - alpha1, thesis naming) ---
  - {id: yt.t72.m2m1.95.0p5hz, quantity: "coupling motor 2 → motor 1, 95°, 0.5 Hz", unit: dB, seed_value: -48, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.95.5hz, quantity: "coupling motor 2 → motor 1, 95°, 5 Hz", unit: dB, seed_value: -31, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.110.0p5hz, quantity: "coupling motor 2 → motor 1, 110°, 0.5 Hz", unit: dB, seed_value: -57, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.110.5hz, quantity: "coupling motor 2 → motor 1, 110°, 5 Hz", unit: dB, seed_value: -40, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.130.0p5hz, quantity: "coupling motor 2 → motor 1, 130°, 0.5 Hz", unit: dB, seed_value: -53, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.130.5hz, quantity: "coupling motor 2 → motor 1, 130°, 5 Hz", unit: dB, seed_value: -39, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.140.0p5hz, quantity: "coupling motor 2 → motor 1, 140°, 0.5 Hz", unit: dB, seed_value: -52, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2m1.140.5hz, quantity: "coupling motor 2 → motor 1, 140°, 5 Hz", unit: dB, seed_value: -32, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2base.95.0p5hz, quantity: "coupling motor 2 → base, 95°, 0.5 Hz", unit: dB, seed_value: -57, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2base.95.5hz, quantity: "coupling motor 2 → base, 95°, 5 Hz", unit: dB, seed_value: -34, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2base.110.0p5hz, quantity: "coupling motor 2 → base, 110°, 0.5 Hz", unit: dB, seed_value: -59, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m2base.110.5hz, quantity: "coupling motor 2 → base, 110°, 5 Hz", unit: dB, seed_value: -38, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m1base.95.0p5hz, quantity: "coupling motor 1 → base, 95°, 0.5 Hz", unit: dB, seed_value: -59, resolution: 1, source: "YT Table 7-II"}
  - {id: yt.t72.m1base.95.5hz, quantity: "coupling motor 1 → base, 95°, 5 Hz", unit: dB, seed_value: -49, resolution: 1, source: "YT Table 7-II"}
