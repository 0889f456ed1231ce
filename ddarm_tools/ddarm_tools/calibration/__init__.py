"""Torque-estimator calibration tooling: the calibration run on the simulator recorded as a bag
(``run``), the fit from a bag (``calibrate``), and the acceptance sweeps (``sim_acceptance``).

It drives the simulator and reads and writes bags, so it lives here, above the packages it uses;
the estimator package itself (core, fit mathematics, node) depends on ddarm_description only.
"""
