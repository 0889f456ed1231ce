"""The commander's parameters and its profiles, registered once. Pure Python + numpy, no ROS.

A new profile is one builder decorated with ``@position_profile("name")`` (or ``@torque_profile``):
the ``profile`` parameter's choices, its validation and ``build_profile`` all follow. The node
(``commander_node``) only maps topics and ticks onto this.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ddarm_description import ArmModel
from ddarm_description.parameters import declared

from .profiles import (
    CHIRP_SWEEPS,
    ChirpProfile,
    DelayedStep,
    FilePlayback,
    MinimumJerkMove,
    Profile,
    ProfileError,
    SineProfile,
    StaircaseProfile,
    StepProfile,
    TrapezoidalMove,
    cartesian_move,
    load_reference_csv,
)

PositionBuilder = Callable[["CommanderParameters", ArmModel, np.ndarray, np.ndarray], Profile]
TorqueBuilder = Callable[["CommanderParameters"], Profile]
POSITION_PROFILES: dict[str, PositionBuilder] = {}
"""Every position profile, registered once (``@position_profile``): the ``profile`` parameter's
choices and ``build_profile`` both come from here."""
TORQUE_PROFILE_BUILDERS: dict[str, TorqueBuilder] = {}
"""Every torque profile (``@torque_profile``); ``none`` publishes no torque demand."""
NEEDS_TARGET_IN_RANGE = {"step", "trapezoidal", "minimum_jerk", "sine", "chirp"}


def position_profile(name: str) -> Callable[[PositionBuilder], PositionBuilder]:
    def register(builder: PositionBuilder) -> PositionBuilder:
        POSITION_PROFILES[name] = builder
        return builder
    return register


def torque_profile(name: str) -> Callable[[TorqueBuilder], TorqueBuilder]:
    def register(builder: TorqueBuilder) -> TorqueBuilder:
        TORQUE_PROFILE_BUILDERS[name] = builder
        return builder
    return register


@position_profile("hold")
def _hold(p, arm, start_q, target):
    return StepProfile(start_q)


@position_profile("step")
def _step(p, arm, start_q, target):
    return StepProfile(target)


def _periodic_centre(p, arm, target) -> np.ndarray:
    amplitude = np.array(p.amplitude)
    for q in (target - amplitude, target + amplitude):
        if not np.all((arm.lower <= q) & (q <= arm.upper)):
            raise ProfileError(f"centre {target.tolist()} ± amplitude {amplitude.tolist()} rad leaves the "
                               f"joint ranges")
    return amplitude


@position_profile("sine")
def _sine(p, arm, start_q, target):
    return SineProfile(target, _periodic_centre(p, arm, target), p.frequency_hz, p.duration_s)


@position_profile("chirp")
def _chirp(p, arm, start_q, target):
    return ChirpProfile(target, _periodic_centre(p, arm, target), p.f0_hz, p.f1_hz, p.duration_s, p.chirp_sweep)


@position_profile("trapezoidal")
def _trapezoidal(p, arm, start_q, target):
    return TrapezoidalMove(start_q, target, p.max_velocity, p.max_acceleration)


@position_profile("minimum_jerk")
def _minimum_jerk(p, arm, start_q, target):
    return MinimumJerkMove(start_q, target, p.max_velocity, p.max_acceleration,
                           p.move_duration_s if p.move_duration_s > 0.0 else None)


@position_profile("file")
def _file(p, arm, start_q, target):
    return FilePlayback(load_reference_csv(p.reference_file, arm.n, arm), p.dwell_s, p.loops)


@position_profile("cartesian")
def _cartesian(p, arm, start_q, target):
    return cartesian_move(arm, p.tip_target, start_q, p.max_velocity, p.max_acceleration)


@torque_profile("step")
def _torque_step(p):
    offset = np.array(p.torque_offset)
    return DelayedStep(offset, offset + np.array(p.torque_amplitude), p.torque_step_delay_s)


@torque_profile("sine")
def _torque_sine(p):
    return SineProfile(np.array(p.torque_offset), np.array(p.torque_amplitude), p.frequency_hz, p.duration_s)


@torque_profile("staircase")
def _torque_staircase(p):
    return StaircaseProfile(np.array(p.torque_offset), np.array(p.torque_amplitude), p.torque_levels,
                            p.torque_hold_s, p.duration_s)


@torque_profile("chirp")
def _torque_chirp(p):
    return ChirpProfile(np.array(p.torque_offset), np.array(p.torque_amplitude), p.f0_hz, p.f1_hz, p.duration_s,
                        p.chirp_sweep)


PROFILES = tuple(POSITION_PROFILES)
TORQUE_PROFILES = ("none", *TORQUE_PROFILE_BUILDERS)
MAX_TORQUE_NM = 1000.0
NO_FILE = "none"
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class CommanderParameters:
    arm: str = declared("mit_3dof", "", "ddarm_description parameter set (name or YAML path)", read_only=True)
    profile: str = declared("minimum_jerk", "", "reference profile", choices=PROFILES)
    start: str = declared("goal", "", "immediate: the profile begins at the first tick and again on every "
                                      "parameter change; goal: it begins when a goal arrives",
                          choices=("immediate", "goal"))
    target: tuple[float, ...] = declared((), "rad", "step, trapezoidal and minimum-jerk goal, sine and chirp "
                                                    "centre, one per joint (empty: the current reference)",
                                         -_TWO_PI, _TWO_PI)
    amplitude: tuple[float, ...] = declared((0.0, 0.0, 0.0), "rad", "sine and chirp amplitude per joint",
                                            0.0, math.pi, length=3)
    frequency_hz: float = declared(1.0, "Hz", "sine frequency", 0.0, 500.0, minimum_open=True)
    f0_hz: float = declared(0.5, "Hz", "chirp start frequency", 0.0, 500.0, minimum_open=True)
    f1_hz: float = declared(20.0, "Hz", "chirp end frequency", 0.0, 500.0, minimum_open=True)
    duration_s: float = declared(5.0, "s", "sine and chirp duration (position and torque), and torque "
                                           "staircase duration", 0.0, 1.0e5, minimum_open=True)
    chirp_sweep: str = declared("linear", "", "how the chirps (position and torque) sweep f0 → f1: linear in "
                                              "time, or logarithmic (equal time per decade)", choices=CHIRP_SWEEPS)
    move_duration_s: float = declared(0.0, "s", "minimum-jerk: shortest duration (0: as fast as the limits "
                                                "allow)", 0.0, 1.0e5)
    max_velocity: tuple[float, ...] = declared((1.0, 1.0, 1.0), "rad/s", "trapezoidal, minimum-jerk and "
                                               "Cartesian moves: speed limit per joint", 0.0, 100.0,
                                               minimum_open=True, length=3)
    max_acceleration: tuple[float, ...] = declared((10.0, 10.0, 10.0), "rad/s²", "trapezoidal, minimum-jerk "
                                                   "and Cartesian moves: acceleration limit per joint", 0.0,
                                                   1.0e4, minimum_open=True, length=3)
    reference_file: str = declared(NO_FILE, "", f"file: App. C reference CSV, rad, one column per joint "
                                                f"({NO_FILE!r}: no file)")
    dwell_s: float = declared(0.5, "s", "file: time each row is held (App. C TS)", 0.0, 1.0e4, minimum_open=True)
    loops: int = declared(1, "", "file: times the file is played (App. C LOOPS)", 1, 1_000_000)
    tip_target: tuple[float, ...] = declared((0.5, 0.0, 0.3), "m", "cartesian: tip target, world frame",
                                             -10.0, 10.0, length=3)
    progress_period_s: float = declared(0.1, "s", "period of /ddarm/commander/progress, simulated time",
                                        0.001, 10.0)
    torque_profile: str = declared("none", "", "torque demand published on /ddarm/commander/torque_references "
                                               "(for servos with torque_source commander in torque or open_loop "
                                               "mode), on the profile's clock; none: not published",
                                   choices=TORQUE_PROFILES)
    torque_offset: tuple[float, ...] = declared((0.0, 0.0, 0.0), "Nm", "torque demand before the step, and the "
                                                "torque sine and chirp centre, per joint", -MAX_TORQUE_NM,
                                                MAX_TORQUE_NM, length=3)
    torque_amplitude: tuple[float, ...] = declared((0.0, 0.0, 0.0), "Nm", "torque step change, or torque sine "
                                                   "and chirp amplitude, per joint", -MAX_TORQUE_NM,
                                                   MAX_TORQUE_NM, length=3)
    torque_step_delay_s: float = declared(0.2, "s", "torque step: time from the profile's start to the step "
                                                    "(the record before it gives the initial value)", 0.0, 1.0e5)
    torque_levels: int = declared(5, "", "torque staircase: levels per direction (0, 1/L ... 1, 0, -1/L "
                                         "... -1 of torque_amplitude above torque_offset)", 1, 1000)
    torque_hold_s: float = declared(0.025, "s", "torque staircase: time each level is held", 0.0, 1.0e4,
                                    minimum_open=True)

    def validate(self) -> str | None:
        if self.target and len(self.target) != 3:
            return f"target needs one value per joint (3) or none, got {len(self.target)}"
        if self.profile == "file" and self.reference_file == NO_FILE:
            return "profile file needs reference_file"
        return None


def build_profile(p: CommanderParameters, arm: ArmModel, start_q: np.ndarray,
                  goal: np.ndarray | None = None) -> Profile:
    """The profile ``p`` describes, starting from the reference ``start_q``; ``goal`` replaces
    ``target``. Raises ProfileError (a ValueError) with the reason when it cannot be built or would
    leave the joint ranges."""
    target = goal if goal is not None else (np.array(p.target) if p.target else start_q.copy())
    if p.profile in NEEDS_TARGET_IN_RANGE and not arm.within_limits(target):
        raise ProfileError(f"target {target.tolist()} rad is outside the joint limits")
    return POSITION_PROFILES[p.profile](p, arm, start_q, target)


def build_torque_profile(p: CommanderParameters) -> Profile | None:
    """The torque demand (Nm per joint, in the samples' ``position``) that ``p`` describes, or None."""
    return None if p.torque_profile == "none" else TORQUE_PROFILE_BUILDERS[p.torque_profile](p)
