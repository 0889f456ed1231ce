"""Servo parameters, declared once: type, default, range, unit and description of every field.

The table is the single source for three consumers: ``ServoParameters.validate`` (refuses bad values
with a reason), the servo node's ``declare_parameter`` calls (``parameter_specs()`` gives name,
default, description and range) and the parameter table of docs/CONTROL.md
(``parameter_table_markdown()``; a test keeps the document in step with the code).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from enum import Enum
from typing import Any

from ddarm_description import topics as T
from ddarm_description.parameters import ParameterSpec, check_fields, declared, with_changes
from ddarm_description.parameters import parameter_specs as _specs
from ddarm_description.parameters import parameter_table_markdown as _table

from .design import PVA_MIN_POLE_RATIO


class Mode(str, Enum):
    """Servo modes (issue 4): run-time switchable, bumpless except into ``passive``."""
    PASSIVE = "passive"                  # zero current: "not servoing"
    POSITION = "position"                # position + velocity feedback (PV)
    POSITION_ACCEL = "position_accel"    # PV + synthesised acceleration feedback (PVA)
    TORQUE = "torque"                    # closed loop on the torque estimate, with feedforward
    OPEN_LOOP = "open_loop"              # current = torque demand / k_t, no feedback (drive identification)
    HOLD = "hold"                        # PVA about the position captured on entry


class ReferenceSource(str, Enum):
    """Where the position reference comes from."""
    COMMANDER = "commander"   # /ddarm/commander/references, waited for by stamp
    TOPIC = "topic"           # /ddarm/<joint>/reference, the latest value


class TorqueSource(str, Enum):
    """Where the torque demand of the torque and open-loop modes comes from."""
    TOPIC = "topic"           # /ddarm/<joint>/torque_reference, the latest value
    COMMANDER = "commander"   # /ddarm/commander/torque_references, waited for by stamp


class PositionLaw(str, Enum):
    """How the position term of the PV/PVA laws is formed."""
    LINEAR = "linear"    # Kp e in floating point
    APP_C = "app_c"      # thesis App. C: resolver counts, error clamp, saturating gain, 12-bit D/A


_p = declared

_MODES = tuple(m.value for m in Mode)
_LAWS = tuple(l.value for l in PositionLaw)


@dataclass(frozen=True)
class ServoParameters:
    """Everything a JointServo is configured with. Gains are not stored: they follow from the
    design rule (ddarm_control.design) and the arm model; the ``*_scale`` fields scale them."""
    arm: str = _p("mit_3dof", "", "ddarm_description parameter set (name or YAML path)")
    joint: str = _p("joint1", "", "joint this servo drives (a joint name of the arm)")
    period_s: float = _p(0.001, "s", "sampling period of the servo, simulated time", 0.0, 0.1,
                         minimum_open=True)
    mode: str = _p(Mode.PASSIVE.value, "", "servo mode at start-up; the servo node also switches to a new "
                                           "value at run time (`ros2 param set`), bumpless", choices=_MODES)
    position_law: str = _p(PositionLaw.LINEAR.value, "",
                           "position term of the PV/PVA laws: floating point, or the App. C counts law",
                           choices=_LAWS)
    pva_pole_ratio: float = _p(1.0, "", "PVA closed-loop triple pole times the design lag τ (ω_c τ); "
                                        "below 1/3 the acceleration gain would be negative",
                               PVA_MIN_POLE_RATIO, 3.0)
    kp_scale: float = _p(1.0, "", "multiplies the designed position gain Kp", 0.0, 10.0)
    kv_scale: float = _p(1.0, "", "multiplies the designed velocity gain Kv", 0.0, 10.0)
    ka_scale: float = _p(1.0, "", "multiplies the designed acceleration gain Ka (PVA only)", 0.0, 10.0)
    braking_accel_fraction: float = _p(0.5, "", "linear law: braking acceleration of the velocity-demand "
                                                "bound √(2 a_b |e|), as a fraction of what the current clamp "
                                                "gives the scheduled inertia", 0.0, 1.0, minimum_open=True)
    accel_filter_time_s: float = _p(0.005, "s",
                                    "time constant of the quasi-derivative of the tach (low-frequency "
                                    "part of the acceleration estimate)", 0.0, 1.0, minimum_open=True)
    schedule_gains: bool = _p(True, "", "scale gains with G_ii(q) of the current configuration "
                                        "(GAIN(IPOS,KP)); false: G_ii at the nominal configuration")
    passive_gravity_compensation: bool = _p(False, "", "passive mode outputs the arm model's gravity torque at the "
                                                       "measured configuration and nothing else (no feedback), as "
                                                       "a counterbalance would: an unservoed joint in the vertical "
                                                       "plane that does not fall")
    passive_velocity_loop: bool = _p(False, "", "passive mode also closes the PV law's velocity loop, −K_v q̇ "
                                                "at the scheduled inertia, without position feedback: a damped "
                                                "joint that is not servoed to a position (one reading of "
                                                "Table 7-II's 'not servoing')")
    torque_loop_gain: float = _p(0.5, "", "torque mode: PI gain on the torque-estimate error "
                                          "(Nm per Nm), integral time = design lag τ", 0.0, 10.0)
    current_limit_fraction: float = _p(1.0, "", "current-command clamp as a fraction of the motor's "
                                                "instantaneous current", 0.0, 1.0, minimum_open=True)
    bumpless_time_s: float = _p(0.05, "s", "decay time of the transfer offset after a mode switch "
                                           "(0: switch without bumpless transfer)", 0.0, 10.0)
    stale_periods: int = _p(5, "periods", "joint state older than this many periods puts the joint in hold",
                            1, 100000)
    appc_gain_min_ratio: float = _p(1.0, "", "App. C: gain below the low error limit, times the designed Kp",
                                    0.0, 10.0, minimum_open=True)
    appc_gain_max_ratio: float = _p(2.0, "", "App. C: gain above the high error limit, times the designed Kp",
                                    0.0, 10.0, minimum_open=True)
    appc_error_low_counts: int = _p(16, "counts", "App. C: error (16-bit resolver counts) up to which "
                                                  "the minimum gain applies", 0, 2047)
    appc_error_high_counts: int = _p(256, "counts", "App. C: error from which the maximum gain applies",
                                     1, 2047)
    reference_source: str = _p(ReferenceSource.COMMANDER.value, "", f"position reference: "
                               f"{T.COMMANDER_REFERENCES.name} (waited for by stamp) or the user topic "
                               f"{T.REFERENCE.documented_name}", choices=tuple(r.value for r in ReferenceSource))
    torque_source: str = _p(TorqueSource.TOPIC.value, "", f"torque demand of the torque and open_loop modes: the "
                            f"user topic {T.TORQUE_REFERENCE.documented_name}, or "
                            f"{T.COMMANDER_TORQUE_REFERENCES.name} (waited for by stamp)",
                            choices=tuple(t.value for t in TorqueSource))
    schedule_step_rad: float = _p(0.01, "rad", "re-evaluate the gain schedule G_ii(q) when a joint has moved this "
                                  "far since the last evaluation (it costs about half a period in Python; G_ii "
                                  "changes < 0.5 % per 0.01 rad on the MIT arm)", 0.0, 1.0)

    def validate(self) -> str | None:
        """Reason why this parameter set is refused, or None when it is acceptable."""
        reason = check_fields(self)
        if reason:
            return reason
        if self.appc_error_high_counts <= self.appc_error_low_counts:
            return (f"appc_error_high_counts ({self.appc_error_high_counts}) must exceed "
                    f"appc_error_low_counts ({self.appc_error_low_counts})")
        if self.appc_gain_max_ratio < self.appc_gain_min_ratio:
            return (f"appc_gain_max_ratio ({self.appc_gain_max_ratio}) must be >= "
                    f"appc_gain_min_ratio ({self.appc_gain_min_ratio})")
        return None

    def with_changes(self, **changes: Any) -> ServoParameters:
        return with_changes(self, **changes)


@dataclass(frozen=True)
class ServoNodeParameters(ServoParameters):
    """The servo's parameters plus the node's own (all declared ROS parameters)."""
    status_period_s: float = declared(0.1, "s", "period of servo_status, simulated time", 0.001, 10.0)
    monitor_period_s: float = declared(0.01, "s", "period (simulated time) of the two per-tick duplicates "
                                                  "meant for people: the Float64 current_command and "
                                                  "servo_state (0: every tick); the stamped command, which "
                                                  "the simulator and the analyses use, is every tick",
                                       0.0, 10.0)
    simulator_timeout_s: float = declared(2.0, "s", "wall time without /clock or joint states after which the "
                                                    "servo logs that it waits for the simulator and reports it "
                                                    "in servo_status once a second", 0.0, 3600.0,
                                          minimum_open=True)

    def core(self) -> ServoParameters:
        return ServoParameters(**{f.name: getattr(self, f.name) for f in fields(ServoParameters)})


def parameter_specs() -> tuple[ParameterSpec, ...]:
    """The declarative table, in declaration order."""
    return _specs(ServoParameters)


def parameter_table_markdown() -> str:
    """The parameter table of docs/CONTROL.md, generated from the declarations."""
    return _table(ServoParameters)
