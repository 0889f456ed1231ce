"""Joint torque estimator from measured motor phase currents, and its calibration tool."""
