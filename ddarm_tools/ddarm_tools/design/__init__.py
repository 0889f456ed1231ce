"""Design analysis of direct-drive arms (Youcef-Toumi 1985 ch. 2-6, Kim & Desa 1989 Part II).

Pure numpy/scipy/matplotlib over ddarm_description's arm models; no ROS imports. Modules:
``power`` (dissipation matrix, force ellipses, lambda_m), ``decoupling`` (inertia survey and
mass redistribution), ``accel_sets`` (start-up/in-motion/local sets, isotropic and maximum
accelerations, Case-1 sizing), ``sizing`` (fig. 7 loop), ``replay`` (KD §6 from a bag),
``seeds`` and ``reproduce`` (seed-vs-ours table), ``analyses``/``cli`` (reports).
"""
from .accel_sets import (
                         AccelerationSet,
                         acceleration_matrix,
                         inmotion_set,
                         local_set,
                         minimum_torques,
                         startup_set,
                         velocity_term,
)
from .errors import DesignInputError, SingularConfigurationError
from .power import crossover_elbow_angle, dissipation_matrix, force_ellipse, mean_dissipation_ratio
from .sizing import ActuatorMassModel, size_actuators

__all__ = [
    "AccelerationSet", "ActuatorMassModel", "DesignInputError", "SingularConfigurationError",
    "acceleration_matrix", "crossover_elbow_angle", "dissipation_matrix", "force_ellipse", "inmotion_set",
    "local_set", "mean_dissipation_ratio", "minimum_torques", "size_actuators", "startup_set", "velocity_term",
]
