"""The estimator node's parameters, declared once (type, default, unit, range, description).
Pure Python: the node declares them, docs/TORQUE_ESTIMATOR.md §7 is generated from them, and the
experiment definitions are checked against them."""
from __future__ import annotations

from dataclasses import dataclass

from ddarm_description.parameters import declared


@dataclass(frozen=True)
class EstimatorParameters:
    calibration_file: str = declared(
        "calibration_mit_3dof.yaml", "",
        "calibration YAML written by `calibrate`; a bare file name is looked up in "
        "share/ddarm_torque_estimator/config")
    allow_uncalibrated: bool = declared(
        False, "", "start with the catalogue calibration (App. B offsets and phase order, catalogue Kt, no "
        "ripple) when the calibration file is missing or malformed; the status then says UNCALIBRATED",
        read_only=True)
    arm: str = declared("mit_3dof", "", "arm parameter set giving each joint's catalogue motor", read_only=True)
    joints: tuple[str, ...] = declared(("joint1", "joint2", "joint3"), "", "joints to estimate", read_only=True)
    residual_threshold_a: float = declared(
        0.0, "A", "KCL residual (magnitude of i_a + i_b + i_c) above which a sample is a sensor fault; "
        "0 = the calibration file's value",
        0.0, 100.0)
    residual_persistence_samples: int = declared(
        10, "samples", "a KCL residual above the threshold is a sensor fault only after this many consecutive "
        "samples (a broken channel persists; the zero-sequence current of unequal rail clipping in the "
        "per-phase H-bridges decays in a few ms and carries no torque); 1: at once", 1, 10000, read_only=True)
    flow_correction: bool = declared(True, "", "apply the flow correction (A.i) to the phase currents")
    ripple_compensation: bool = declared(True, "", "correct the Kt(θ) ripple with the calibrated harmonics")
    match_window: int = declared(
        50, "stamps", "an incomplete stamp set (a topic's message missing) is dropped and counted once this "
        "many newer stamps have arrived",
        1, 10000, read_only=True)
    qos_depth: int = declared(100, "messages", "keep-last depth of every subscription and publisher", 1, 10000,
                              read_only=True)
    status_period_s: float = declared(0.1, "s", "period of /ddarm/estimator/status", 0.01, 10.0, read_only=True)
    monitor_period_s: float = declared(0.01, "s", "period (of the estimates' stamps) of the per-joint Float64 "
                                                  "torque_estimate, a duplicate for people (0: every estimate); "
                                                  "/ddarm/torque_estimates carries every one", 0.0, 10.0)

    def validate(self) -> str | None:
        if not self.joints:
            return "joints must name at least one joint"
        if len(set(self.joints)) != len(self.joints):
            return f"joints must be distinct, got {list(self.joints)}"
        return None
