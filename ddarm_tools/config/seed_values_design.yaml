# Seed values the design analysis is compared against (`ddarm-design reproduce`).
# One row per printed number: id (the key the computing code uses), quantity, unit, seed_value,
# resolution (one unit of the printed last digit: reproduced = within one unit, since the
# seeds both round and truncate),
# source (seed, section/table/equation), and seed_consistent: false + note where SOURCES §3
# shows the printed number cannot follow from the seed's own data. Tests pin our values, never
# these. KD = Kim & Desa 1989 Part II; YT = Youcef-Toumi 1985 thesis.
# `inputs` are printed seed data used to compute a row (not compared themselves).

inputs:
  kd.t4.exp.A: {value: [-4.08, 6.02], source: "KD Table 4, experimental A'"}
  kd.t4.exp.B: {value: [2.96, 6.31], source: "KD Table 4, experimental B'"}
  kd.s6.torque: {value: [8.12, 0.17], source: "KD §6.2, applied torque limits (Nm)"}

rows:
  # --- Kim & Desa Table 2 (30 Nm, 5 rad/s; types 1/2/3 as in ddarm_description) ---
  - {id: kd.t2.type1.su45, quantity: "a_iso start-up type 1 q=(0,45°)", unit: m/s^2, seed_value: 24.4, resolution: 0.1, source: "KD Table 2"}
  - {id: kd.t2.type1.su90, quantity: "a_iso start-up type 1 q=(0,90°)", unit: m/s^2, seed_value: 26.9, resolution: 0.1, source: "KD Table 2"}
  - {id: kd.t2.type2.su45, quantity: "a_iso start-up type 2 q=(0,45°)", unit: m/s^2, seed_value: 21.5, resolution: 0.1, source: "KD Table 2"}
  - {id: kd.t2.type2.su90, quantity: "a_iso start-up type 2 q=(0,90°)", unit: m/s^2, seed_value: 27.8, resolution: 0.1, source: "KD Table 2"}
  - {id: kd.t2.type3.su45, quantity: "a_iso start-up type 3 q=(0,45°)", unit: m/s^2, seed_value: 21.1, resolution: 0.1, source: "KD Table 2", seed_consistent: false,
     note: "Not reproducible from the Appendix D of type 3 with Table 1 (SOURCES §3A)."}
  - {id: kd.t2.type3.su90, quantity: "a_iso start-up type 3 q=(0,90°)", unit: m/s^2, seed_value: 28.5, resolution: 0.1, source: "KD Table 2", seed_consistent: false,
     note: "As type 3 at 45° (SOURCES §3A)."}
  - {id: kd.t2.type1.im, quantity: "a_iso in-motion type 1 qd=(5,-5) rel.", unit: m/s^2, seed_value: 20.8, resolution: 0.1, source: "KD Table 2"}
  - {id: kd.t2.type2.im, quantity: "a_iso in-motion type 2 qd=(5,-5)", unit: m/s^2, seed_value: 5.14, resolution: 0.01, source: "KD Table 2", seed_consistent: false,
     note: "No sign or scaling of V/E, rate convention or D12 sign gives 5.14 while start-up matches (SOURCES §3A)."}
  - {id: kd.t2.type3.im, quantity: "a_iso in-motion type 3 qd=(5,-5)", unit: m/s^2, seed_value: 8.83, resolution: 0.01, source: "KD Table 2", seed_consistent: false,
     note: "Printed type-3 D (SOURCES §3A)."}
  - {id: kd.t2.type1.local, quantity: "a_iso local type 1 |qd_i|<=5 (signed margin)", unit: m/s^2, seed_value: 5.74, resolution: 0.01, source: "KD Table 2", seed_consistent: false,
     note: "The sign was dropped: the origin lies outside the set at qd = ±(5,5), so no local isotropic acceleration exists (SOURCES §3A)."}
  - {id: kd.t2.type2.local, quantity: "a_iso local type 2 |qd_i|<=5", unit: m/s^2, seed_value: 5.14, resolution: 0.01, source: "KD Table 2", seed_consistent: false,
     note: "As type 2 in-motion (SOURCES §3A)."}
  - {id: kd.t2.type3.local, quantity: "a_iso local type 3 |qd_i|<=5", unit: m/s^2, seed_value: 8.83, resolution: 0.01, source: "KD Table 2", seed_consistent: false,
     note: "Printed type-3 D (SOURCES §3A)."}
  # --- Table 3: both actuators doubled (60 Nm) ---
  - {id: kd.t3.type2.su45, quantity: "a_iso start-up type 2 60 Nm q=(0,45°)", unit: m/s^2, seed_value: 43.0, resolution: 0.1, source: "KD Table 3"}
  - {id: kd.t3.type2.su90, quantity: "a_iso start-up type 2 60 Nm q=(0,90°)", unit: m/s^2, seed_value: 55.6, resolution: 0.1, source: "KD Table 3"}
  - {id: kd.t3.type3.su45, quantity: "a_iso start-up type 3 60 Nm q=(0,45°)", unit: m/s^2, seed_value: 42.2, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "Printed type-3 D (SOURCES §3A)."}
  - {id: kd.t3.type3.su90, quantity: "a_iso start-up type 3 60 Nm q=(0,90°)", unit: m/s^2, seed_value: 57.0, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "Printed type-3 D (SOURCES §3A)."}
  - {id: kd.t3.type2.im, quantity: "a_iso in-motion type 2 60 Nm qd=(5,-5)", unit: m/s^2, seed_value: 10.2, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "Doubling tau gives a_iso,im(2tau) >= 2 a_iso,im(tau); the paper doubled the velocity offset too (SOURCES §3A)."}
  - {id: kd.t3.type3.im, quantity: "a_iso in-motion type 3 60 Nm qd=(5,-5)", unit: m/s^2, seed_value: 17.6, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "As type 2, and printed type-3 D (SOURCES §3A)."}
  - {id: kd.t3.type2.local, quantity: "a_iso local type 2 60 Nm", unit: m/s^2, seed_value: 10.2, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "As Table 3 in-motion (SOURCES §3A)."}
  - {id: kd.t3.type3.local, quantity: "a_iso local type 3 60 Nm", unit: m/s^2, seed_value: 17.6, resolution: 0.1, source: "KD Table 3", seed_consistent: false,
     note: "As Table 3 in-motion (SOURCES §3A)."}
  # --- §5.4 actuator sizing, a' = 3 m/s^2 at q = (0, 90°) on the lab arm ---
  - {id: kd.s.it1.tau1, quantity: "tau1o,min start-up iteration 1", unit: Nm, seed_value: 2.13, resolution: 0.01, source: "KD (2.31)"}
  - {id: kd.s.it1.tau2, quantity: "tau2o,min start-up iteration 1", unit: Nm, seed_value: 0.15, resolution: 0.01, source: "KD (2.31)"}
  - {id: kd.s.232.a1, quantity: "(2.32) link-1 a1 after adding motor 2", unit: m, seed_value: 0.196, resolution: 0.001, source: "KD (2.32)"}
  - {id: kd.s.232.I1, quantity: "(2.32) link-1 I1 after adding motor 2", unit: kg m^2, seed_value: 0.129, resolution: 0.001, source: "KD (2.32)"}
  - {id: kd.s.232.m2, quantity: "(2.32) link-2 m2 after adding motor 2", unit: kg, seed_value: 1.129, resolution: 0.001, source: "KD (2.32)", seed_consistent: false,
     note: "m2 changes from 1.120 to 1.129 without explanation; a motor at the elbow leaves link 2 unchanged (SOURCES §2C)."}
  - {id: kd.s.su.tau1, quantity: "tau1o,min start-up, eta as printed (2.32)", unit: Nm, seed_value: 3.17, resolution: 0.01, source: "KD (2.33)"}
  - {id: kd.s.su.tau2, quantity: "tau2o,min start-up, eta as printed (2.32)", unit: Nm, seed_value: 0.15, resolution: 0.01, source: "KD (2.33)"}
  - {id: kd.s.im.tau1, quantity: "tau1o,min in-motion, absolute link rates (1,1)", unit: Nm, seed_value: 3.42, resolution: 0.01, source: "KD (2.35)"}
  - {id: kd.s.im.tau2, quantity: "tau2o,min in-motion, absolute link rates (1,1)", unit: Nm, seed_value: 0.17, resolution: 0.01, source: "KD (2.35)"}
  - {id: kd.s.local.tau1, quantity: "tau1o,min local, |qd_i|<=1 rad/s relative", unit: Nm, seed_value: 4.12, resolution: 0.01, source: "KD (2.36)"}
  - {id: kd.s.local.tau2, quantity: "tau2o,min local, |qd_i|<=1 rad/s relative", unit: Nm, seed_value: 0.17, resolution: 0.01, source: "KD (2.36)"}
  - {id: kd.s.loop.su.tau1, quantity: "tau1o,min start-up, fig. 7 loop (our eta)", unit: Nm, seed_value: 3.17, resolution: 0.01, source: "KD (2.33)", seed_consistent: false,
     note: "Our loop puts motor 2 (1.133 kg) at the elbow and keeps m2 = 1.120; with the printed m2 = 1.129 see the row above."}
  - {id: kd.s.loop.im.tau1, quantity: "tau1o,min in-motion, fig. 7 loop (our eta)", unit: Nm, seed_value: 3.42, resolution: 0.01, source: "KD (2.35)", seed_consistent: false,
     note: "As the start-up loop row (m2)."}
  - {id: kd.s.loop.local.tau1, quantity: "tau1o,min local, fig. 7 loop (our eta)", unit: Nm, seed_value: 4.12, resolution: 0.01, source: "KD (2.36)", seed_consistent: false,
     note: "As the start-up loop row (m2)."}
  # --- §6 experiment ---
  - {id: kd.t4.cal.A.x, quantity: "Table 4 calculated A' x", unit: m/s^2, seed_value: -3.91, resolution: 0.01, source: "KD Table 4", seed_consistent: false,
     note: "With (2.32) and the stated (8.12, 0.17) Nm; the printed vertices need tau2o ~ 0.20 for x and tau1o ~ 7.19 for y (SOURCES §3A)."}
  - {id: kd.t4.cal.A.y, quantity: "Table 4 calculated A' y", unit: m/s^2, seed_value: 6.65, resolution: 0.01, source: "KD Table 4", seed_consistent: false, note: "As A' x."}
  - {id: kd.t4.cal.B.x, quantity: "Table 4 calculated B' x", unit: m/s^2, seed_value: 3.91, resolution: 0.01, source: "KD Table 4", seed_consistent: false, note: "As A' x."}
  - {id: kd.t4.cal.B.y, quantity: "Table 4 calculated B' y", unit: m/s^2, seed_value: 6.98, resolution: 0.01, source: "KD Table 4", seed_consistent: false, note: "As A' x."}
  - {id: kd.t5.aiso.exp, quantity: "Table 5 a_iso,su experimental (from Table 4 vertices)", unit: m/s^2, seed_value: 3.63, resolution: 0.01, source: "KD Table 5", seed_consistent: false,
     note: "The printed experimental vertices give 3.52, so the error is 10 %, not 7 % (SOURCES §3A)."}
  - {id: kd.t5.amax.exp, quantity: "Table 5 a_max,su experimental (from Table 4 vertices)", unit: m/s^2, seed_value: 7.27, resolution: 0.01, source: "KD Table 5"}
  # --- Youcef-Toumi ch. 2, prototype I ---
  - {id: yt.lambda.parallel, quantity: "lambda_m parallel drive", unit: W/N^2, seed_value: 0.0520, resolution: 0.0001, source: "YT (2.7); value SOURCES §2A"}
  - {id: yt.lambda.serial35, quantity: "lambda_m serial drive, elbow 35°", unit: W/N^2, seed_value: 0.0517, resolution: 0.0001, source: "YT (2.8); value SOURCES §2A"}
  - {id: yt.lambda.serial60, quantity: "lambda_m serial drive, elbow 60°", unit: W/N^2, seed_value: 0.0665, resolution: 0.0001, source: "YT (2.8); value SOURCES §2A"}
  - {id: yt.lambda.serial90, quantity: "lambda_m serial drive, elbow 90°", unit: W/N^2, seed_value: 0.0898, resolution: 0.0001, source: "YT (2.8); value SOURCES §2A"}
  - {id: yt.lambda.serial170, quantity: "lambda_m serial drive, elbow 170°", unit: W/N^2, seed_value: 0.1355, resolution: 0.0001, source: "YT (2.8); value SOURCES §2A"}
  - {id: yt.crossover, quantity: "serial/parallel crossover elbow angle", unit: deg, seed_value: 35.66, resolution: 0.01, source: "YT §2.3.3 acos(l4/2l1); value SOURCES §2A"}
  - {id: yt.fmax.1kw, quantity: "max tip force at 1 kW (weakest major axis)", unit: N, seed_value: 190, resolution: 10, source: "YT §2.3.3",
     note: "Printed as 'estimated 190 N'; 187 N with the measured km = 2.366 (SOURCES §3B-4)."}
