"""Single-joint plant for designing and testing the servo without the simulator.

One joint of inertia J (G_ii from the arm model) on the fig. 7-3 drive in its DC-equivalent form
(ddarm_description.DriveModel):

    L di/dt = clip(k_a K_i (i_cmd − i), ±V_bus) − r i − k_b ω,   J dω/dt = k_t i − τ_load(θ),

integrated with classical RK4 at ``substep_s`` (default 0.2 ms, 1/11 of τ_e = 2.2 ms) while the
current request is held between servo samples (zero-order hold). Measurements follow
docs/CONVENTIONS.md: resolver angle floor-quantised to 16 bits, tach velocity = tach volts / 2.2
with ripple (< 1 %, periodic in the angle) and noise, current amplitude with the ADC-referred noise.

``python -m ddarm_control.plant`` prints the PV vs PVA step-response figures of every joint.
"""
from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ddarm_description import DriveModel, load_arm

from .laws import JointServo
from .params import Mode, ServoParameters
from .ticks import Measurement, TickInputs

DEFAULT_SUBSTEP_S = 2.0e-4


@dataclass(frozen=True)
class SensorOptions:
    """Which measurement imperfections the plant applies (all on: the simulator's sensor chain)."""
    quantise_resolver: bool = True
    tach_ripple: bool = True
    noise: bool = True


class SingleJointPlant:
    """Current, velocity and angle of one joint; see the module docstring for the equations."""

    def __init__(self, drive: DriveModel, inertia_kg_m2: float, *, angle_rad: float = 0.0,
                 load_torque: Callable[[float], float] | None = None,
                 sensors: SensorOptions = SensorOptions(), rng: np.random.Generator | None = None,
                 substep_s: float = DEFAULT_SUBSTEP_S):
        if not inertia_kg_m2 > 0.0 or not substep_s > 0.0:
            raise ValueError("inertia and substep must be > 0")
        self.drive = drive
        self.inertia_kg_m2 = inertia_kg_m2
        self.load_torque = load_torque or (lambda _theta: 0.0)
        self.sensor_options = sensors
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.substep_s = substep_s
        self.angle_rad = angle_rad
        self.velocity_rad_s = 0.0
        self.current_a = 0.0
        m = drive.motor
        self._kaki = drive.pwm_gain_v_per_v * drive.current_feedback_gain_v_per_a
        self._r = m.phase_resistance_ohm
        self._l = drive.phase_inductance_h
        self._kb = drive.kb_v_s_per_rad
        self._kt = drive.kt_nm_per_a
        self._v_bus = drive.amplifier.bus_voltage_v
        self._tach_phase = self.rng.uniform(0.0, 2.0 * math.pi)

    def _derivative(self, x: np.ndarray, current_command_a: float) -> np.ndarray:
        theta, omega, i = x
        v = min(max(self._kaki * (current_command_a - i), -self._v_bus), self._v_bus)
        di = (v - self._r * i - self._kb * omega) / self._l
        domega = (self._kt * i - self.load_torque(theta)) / self.inertia_kg_m2
        return np.array([omega, domega, di])

    def advance(self, current_command_a: float, duration_s: float) -> None:
        """Integrate over ``duration_s`` with the request held constant."""
        n = max(1, int(round(duration_s / self.substep_s)))
        h = duration_s / n
        x = np.array([self.angle_rad, self.velocity_rad_s, self.current_a])
        for _ in range(n):
            k1 = self._derivative(x, current_command_a)
            k2 = self._derivative(x + 0.5 * h * k1, current_command_a)
            k3 = self._derivative(x + 0.5 * h * k2, current_command_a)
            k4 = self._derivative(x + h * k3, current_command_a)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        self.angle_rad, self.velocity_rad_s, self.current_a = (float(v) for v in x)

    @property
    def motor_torque_nm(self) -> float:
        return self._kt * self.current_a

    def measure(self) -> tuple[float, float, float, float]:
        """(resolver angle rad, tach velocity rad/s, current amplitude A, torque Nm)."""
        s, o = self.drive.sensors, self.sensor_options
        per_rad = s.resolver_counts_per_rev / (2.0 * math.pi)
        angle = math.floor(self.angle_rad * per_rad) / per_rad if o.quantise_resolver else self.angle_rad
        ripple = (1.0 + s.tach_ripple_fraction * math.sin(s.tach_ripple_per_revolution * self.angle_rad
                                                          + self._tach_phase)) if o.tach_ripple else 1.0
        tach_v = s.tach_gain_v_per_rad_s * self.velocity_rad_s * ripple
        current = self.current_a
        if o.noise:
            tach_v += s.tach_noise_v_rms * self.rng.standard_normal()
            current += s.current_noise_v_rms / s.current_sense_v_per_a * self.rng.standard_normal()
        return angle, tach_v / s.tach_gain_v_per_rad_s, current, self._kt * current


@dataclass(frozen=True)
class Trace:
    """Servo-rate samples of a closed-loop run."""
    t_s: np.ndarray
    angle_rad: np.ndarray          # true angle at the sample instant
    current_command_a: np.ndarray
    saturated: np.ndarray


def run_closed_loop(servo: JointServo, plant: SingleJointPlant, duration_s: float,
                    reference: Callable[[float], tuple[float, float, float]],
                    mode_schedule: Sequence[tuple[float, Mode]] = ()) -> Trace:
    """Lockstep run: measure at t_k, servo answers, the plant integrates the request to t_{k+1}.

    The servo gets its ticks as the node's assembler gives them (``JointServo.tick``): the current's
    amplitude only (its sign from the servo's current-loop model), the reference as the commander's,
    the plant's k_t i as the torque estimate. ``reference(t)`` gives (position, velocity,
    acceleration); ``mode_schedule`` lists (time, mode) switches applied before the sample at or
    after that time.
    """
    period = servo.params.period_s
    n = int(round(duration_s / period))
    schedule = sorted(mode_schedule, key=lambda e: e[0])
    ts, angles, commands, sat = (np.empty(n) for _ in range(4))
    for k in range(n):
        t = k * period
        while schedule and schedule[0][0] <= t + 1e-12:
            reason = servo.set_mode(schedule.pop(0)[1])
            if reason:
                raise RuntimeError(reason)
        pos, vel, cur, torque = plant.measure()
        stamp = round(t * 1e9)
        out = servo.tick(TickInputs(stamp, Measurement(stamp, pos, vel), abs(cur), reference(t), None, torque))
        ts[k], angles[k], commands[k], sat[k] = t, plant.angle_rad, out.current_command_a, out.saturated
        plant.advance(out.current_command_a, period)
    return Trace(ts, angles, commands, sat.astype(bool))


@dataclass(frozen=True)
class StepMetrics:
    """Step-response figures; delay = first time at 50 % of the step (SOURCES §3B-12 leaves the
    thesis's definition open; the issue fixes it as this)."""
    delay_s: float
    overshoot_fraction: float
    settling_s: float
    rise_s: float


def step_metrics(t_s: np.ndarray, angle_rad: np.ndarray, start_rad: float, step_rad: float,
                 step_time_s: float, settle_band: float = 0.02) -> StepMetrics:
    """Delay (50 %), overshoot, rise (10-90 %) and settling into ±``settle_band`` of the step."""
    y = (angle_rad - start_rad) / step_rad
    after = t_s >= step_time_s
    t, y = t_s[after] - step_time_s, y[after]

    def first(level: float) -> float:
        idx = np.nonzero(y >= level)[0]
        return float(t[idx[0]]) if idx.size else math.inf

    outside = np.nonzero(np.abs(y - 1.0) > settle_band)[0]
    settling = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < t.size else (
        0.0 if not outside.size else math.inf)
    return StepMetrics(first(0.5), max(0.0, float(y.max()) - 1.0), settling, first(0.9) - first(0.1))


def step_response(joint: str, mode: Mode, step_rad: float, *, arm_name: str = "mit_3dof",
                  duration_s: float = 0.3, sensors: SensorOptions = SensorOptions(),
                  seed: int = 0, params: ServoParameters | None = None) -> tuple[StepMetrics, Trace]:
    """Step of ``step_rad`` at 20 ms from the nominal configuration, on the single-joint plant with
    J = G_ii(nominal) and no gravity (the decoupled arm's joint seen alone)."""
    arm = load_arm(arm_name)
    params = (params or ServoParameters()).with_changes(arm=arm_name, joint=joint, mode=mode.value)
    servo = JointServo(params, arm)
    q0 = arm.nominal_configuration()
    start = float(q0[servo.index])
    plant = SingleJointPlant(servo.drive, servo.inertia_kg_m2, angle_rad=start, sensors=sensors,
                             rng=np.random.default_rng(seed))
    step_time = 0.02
    trace = run_closed_loop(servo, plant, duration_s,
                            lambda t: (start + (step_rad if t >= step_time else 0.0), 0.0, 0.0))
    return step_metrics(trace.t_s, trace.angle_rad, start, step_rad, step_time), trace


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="PV vs PVA step responses on the single-joint plant")
    ap.add_argument("--arm", default="mit_3dof")
    ap.add_argument("--step-rad", type=float, default=5.0e-4)
    ap.add_argument("--ideal-sensors", action="store_true", help="no quantisation, ripple or noise")
    args = ap.parse_args(argv)
    sensors = SensorOptions(False, False, False) if args.ideal_sensors else SensorOptions()
    arm = load_arm(args.arm)
    print(f"step {args.step_rad} rad, sensors {sensors}")
    print("joint   J kg m2  mode             Kp Nm/rad  Kv Nm s/rad  Ka kg m2  delay ms  overshoot %  "
          "settling ms  saturated")
    for joint in arm.joint_names:
        for mode in (Mode.POSITION, Mode.POSITION_ACCEL):
            m, trace = step_response(joint, mode, args.step_rad, arm_name=args.arm, sensors=sensors)
            servo = JointServo(ServoParameters(arm=args.arm, joint=joint), arm)
            kp, kv, ka = servo.torque_gains_nm(mode)
            print(f"{joint}  {servo.inertia_kg_m2:7.3f}  {mode.value:15s}  {kp:10.4g}  {kv:11.4g}  "
                  f"{ka:8.3f}  {1e3 * m.delay_s:8.2f}  {100 * m.overshoot_fraction:11.1f}  "
                  f"{1e3 * m.settling_s:11.1f}  {bool(trace.saturated.any())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
