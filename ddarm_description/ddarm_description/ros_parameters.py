"""ROS 2 side of ``ddarm_description.parameters``: declare a parameter dataclass on a node, and
refuse ``ros2 param set`` values that break its declaration or its ``validate()`` with the reason.

The one module of ddarm_description that imports rclpy; every node uses it so that all
parameters are declared the same way (type, range, description, read-only flag).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from .parameters import ParameterSpec, parameter_specs, with_changes

T = TypeVar("T")

_ROS_TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
              float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
              tuple[float, ...]: ParameterType.PARAMETER_DOUBLE_ARRAY,
              tuple[str, ...]: ParameterType.PARAMETER_STRING_ARRAY}
_PARAMETER_TYPES = {ParameterType.PARAMETER_DOUBLE_ARRAY: Parameter.Type.DOUBLE_ARRAY,
                    ParameterType.PARAMETER_STRING_ARRAY: Parameter.Type.STRING_ARRAY}


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    text = spec.description + (f" [{spec.unit}]" if spec.unit else "")
    if spec.choices:
        text += f" (one of: {', '.join(spec.choices)})"
    d = ParameterDescriptor(description=text, type=_ROS_TYPES[spec.type], read_only=spec.read_only)
    # ROS ranges are closed; open bounds and array bounds are enforced by spec.check instead
    if spec.type is float and spec.minimum is not None and spec.maximum is not None and not spec.minimum_open:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.minimum), to_value=float(spec.maximum))]
    if spec.type is int and spec.minimum is not None and spec.maximum is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)]
    return d


def _from_ros(spec: ParameterSpec, value: Any) -> Any:
    if spec.is_array:
        return tuple(value)
    if spec.type is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)       # `ros2 param set x 2` sends an integer
    return value


def declare(node: Node, cls: type[T]) -> T:
    """Declare every field of ``cls`` on ``node`` and return the values it starts with.
    Raises ValueError naming the parameter when a start-up value breaks its declaration."""
    values = {}
    for spec in parameter_specs(cls):
        try:
            values[spec.name] = _declare_one(node, spec)
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise ValueError(f"parameter {spec.name}: {exc}") from None
    result = cls(**values)
    validate = getattr(result, "validate", None)
    reason = validate() if validate else None
    if reason:
        raise ValueError(f"parameters: {reason}")
    return result


def _declare_one(node: Node, spec: ParameterSpec) -> Any:
    descriptor = _descriptor(spec)
    if spec.is_array and not spec.default:
        # an empty default has no type of its own in rclpy: declare the type, then fill in
        node.declare_parameter(spec.name, _PARAMETER_TYPES[descriptor.type], descriptor)
        try:
            value = node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            node.set_parameters([Parameter(spec.name, _PARAMETER_TYPES[descriptor.type], [])])
            value = []
    else:
        default = list(spec.default) if spec.is_array else spec.default
        value = node.declare_parameter(spec.name, default, descriptor).value
    value = _from_ros(spec, value)
    reason = spec.check(value)
    if reason:
        raise ValueError(f"parameter {reason}")
    return value


def on_change(node: Node, current: Callable[[], T], apply: Callable[[T], str | None]) -> None:
    """Validate parameter changes against the declarations and ``validate()`` of the current
    values; ``apply(new)`` may still refuse with a reason. Refusals are logged and returned."""
    def callback(params: list[Parameter]) -> SetParametersResult:
        old = current()
        specs = {s.name: s for s in parameter_specs(type(old))}
        changes = {}
        for p in params:
            spec = specs.get(p.name)
            if spec is None:
                continue           # not ours (e.g. use_sim_time)
            value = _from_ros(spec, p.value)
            reason = spec.check(value)
            if reason:
                return _refuse(node, reason)
            changes[p.name] = value
        if not changes:
            return SetParametersResult(successful=True)
        new = with_changes(old, **changes)
        validate = getattr(new, "validate", None)
        reason = (validate() if validate else None) or apply(new)
        if reason:
            return _refuse(node, reason)
        return SetParametersResult(successful=True)
    node.add_on_set_parameters_callback(callback)


def _refuse(node: Node, reason: str) -> SetParametersResult:
    node.get_logger().error(f"parameter change refused: {reason}")
    return SetParametersResult(successful=False, reason=reason)


__all__ = ["declare", "on_change"]
