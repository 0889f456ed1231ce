"""Arm model of the MIT 3-dof direct-drive arm: parameter sets, motor catalogue, kinematics,
inertia tensor, decoupling conditions and URDF generator. Pure Python + numpy."""
from .decoupling import DecouplingResiduals, decoupling_residuals
from .errors import ParameterError, UnreachableError
from .model import ArmModel, Body, load_arm
from .motors import DriveModel, MotorCatalogue, MotorSpec, SensorSpec, load_catalogue
from .params import ArmParameters, JointParams, LinkParams, list_arms, load_arm_parameters

__all__ = [
    "ArmModel", "ArmParameters", "Body", "DecouplingResiduals", "DriveModel", "JointParams",
    "LinkParams", "MotorCatalogue", "MotorSpec", "ParameterError", "SensorSpec", "UnreachableError",
    "decoupling_residuals", "list_arms", "load_arm", "load_arm_parameters", "load_catalogue",
]
