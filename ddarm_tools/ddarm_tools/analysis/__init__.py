"""Analysis of recorded runs (rosbag2 MCAP) of the ddarm simulation: step and frequency
responses, open-loop identification, axis coupling, torque-estimator ripple, tip motion, servo
stiffness, motor constant and winding temperatures (thesis ch. 2 and 7). Pure numpy/scipy;
``bagio`` reads the bags, ``commands``/``cli`` write the reports (``ddarm-analyze``).
Definitions: docs/ANALYSIS.md.
"""
from .coupling import CouplingResult, coupling_ratio
from .errors import AnalysisInputError
from .frequency import Bandwidth, FrequencyResponse, TwoPoleFit, bandwidth_3db, estimate_frf, fit_two_pole
from .motor import MotorConstantFit, TemperatureSummary, dissipation_w, fit_motor_constant, temperature_summary
from .ripple import RippleResult, torque_ripple
from .step import StepMetrics, step_metrics, step_time_from_reference
from .tip import StiffnessResult, TipProfile, servo_stiffness, tip_profile

__all__ = [
    "AnalysisInputError", "Bandwidth", "CouplingResult", "FrequencyResponse", "MotorConstantFit", "RippleResult",
    "StepMetrics", "StiffnessResult", "TemperatureSummary", "TipProfile", "TwoPoleFit", "bandwidth_3db",
    "coupling_ratio", "dissipation_w", "estimate_frf", "fit_motor_constant", "fit_two_pole", "servo_stiffness",
    "step_metrics", "step_time_from_reference", "temperature_summary", "tip_profile", "torque_ripple",
]
