"""Drive (amplifier + brushless motor + brake) against the fig. 7-3 model and first-principles bounds."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ddarm_description.errors import ParameterError
from ddarm_description.motors import load_catalogue
from ddarm_sim.drive import PHASE_ANGLES_RAD, BrakeParams, DriveBank, DriveFault, JointDriveConfig, PhaseSequence

CAT = load_catalogue()
MOTORS = sorted(CAT.motors)
DT = 2.0e-4            # physics step the lead runs
STEPS_PER_TICK = 5     # 1 kHz control
ADC_LSB_A = 1.0 / (CAT.sensors.adc_counts_per_v * CAT.sensors.current_sense_v_per_a)


def bank(*configs: JointDriveConfig, enabled: bool = True, **kw) -> DriveBank:
    b = DriveBank(list(configs), physics_dt_s=DT, **kw)
    b.set_enabled([enabled] * len(configs))
    return b


def loop_constants(model):
    """(k_a K_i, r, L, K_phase, kt) of one drive from the catalogue."""
    m = model.motor
    return (model.pwm_gain_v_per_v * model.current_feedback_gain_v_per_a, m.phase_resistance_ohm,
            model.phase_inductance_h, m.phase_torque_constant_nm_per_a, m.kt_nm_per_a)


def simulate_rotor(b: DriveBank, requests: np.ndarray, inertia: np.ndarray, angle0: float = 0.3) -> np.ndarray:
    """Rotor-only mechanics ω' = τ/J (semi-implicit Euler at DT, as the physics does); ω at each tick."""
    n = b.n_joints
    angle = np.full(n, angle0)
    speed = np.zeros(n)
    out = np.empty((len(requests), n))
    for k, req in enumerate(requests):
        out[k] = speed
        for _ in range(STEPS_PER_TICK):
            torque = b.step(req, angle, speed).motor_torque_nm
            speed = speed + torque / inertia * DT
            angle = angle + speed * DT
    return out


def arx_poles_hz(u: np.ndarray, y: np.ndarray, ts: float) -> np.ndarray:
    """Second-order ARX fit y[k] = -a1 y[k-1] - a2 y[k-2] + b1 u[k-1] + b2 u[k-2]; |s-plane poles| in Hz.

    Exact for a second-order plant driven through a zero-order hold at the sampling instants.
    """
    phi = np.column_stack([-y[1:-1], -y[:-2], u[1:-1], u[:-2]])
    a1, a2, _, _ = np.linalg.lstsq(phi, y[2:], rcond=None)[0]
    z = np.roots([1.0, a1, a2]).astype(complex)
    return np.sort(np.abs(np.log(z) / ts)) / (2.0 * math.pi)


# ----------------------------------------------------------------------------- (a) open-loop poles
def test_open_loop_poles_from_chirp_match_catalogue_and_slow_pole_moves_with_load():
    """Current request -> rotor speed, log chirp 0.1-200 Hz at the 1 kHz control rate, ARX-identified.

    Tolerance 10 % (acceptance criterion). Sources of deviation from the linear fig. 7-3 model, all
    small at this amplitude: Kt ripple (±4 %), the d-axis coupling of the stationary-frame P loop
    (relative loop-resistance change (ω_e L/(r+k_a K_i))² < 1 % at ≤ 2 rad/s) and 10-bit commutation.
    """
    models = [CAT.drive(m) for m in MOTORS]
    loads = [0.0] * len(models) + [3.0 * m.motor.rotor_inertia_kg_m2 for m in models]
    models = models + models
    b = bank(*(JointDriveConfig(m) for m in models))
    inertia = np.array([m.motor.rotor_inertia_kg_m2 + jl for m, jl in zip(models, loads)])
    ts = DT * STEPS_PER_TICK
    t = np.arange(int(12.0 / ts)) * ts
    f0, f1 = 0.1, 200.0
    phase = 2 * math.pi * f0 * t[-1] / math.log(f1 / f0) * (np.exp(t / t[-1] * math.log(f1 / f0)) - 1.0)
    # amplitude for ~2 rad/s at DC: the DC gain is k_a K_i / k_b rad/s per A of request
    amp = np.array([2.0 * m.kb_v_s_per_rad / (m.pwm_gain_v_per_v * m.current_feedback_gain_v_per_a)
                    for m in models])
    u = np.sin(phase)[:, None] * amp
    y = simulate_rotor(b, u, inertia)
    for j, (m, jl) in enumerate(zip(models, loads)):
        slow, fast = arx_poles_hz(u[:, j], y[:, j], ts)
        want_slow, want_fast = m.open_loop_poles_hz(jl)
        if jl == 0.0:
            assert (want_slow, want_fast) == pytest.approx(m.amplifier.no_load_poles_hz, rel=1e-9)
        assert slow == pytest.approx(want_slow, rel=0.10), (m.motor.name, jl, slow)
        assert fast == pytest.approx(want_fast, rel=0.10), (m.motor.name, jl, fast)
        if jl > 0.0:
            # J x4 moves the slow pole to about a quarter; the fast pole barely moves (SOURCES §1D)
            assert slow < 0.5 * m.amplifier.no_load_poles_hz[0]


# ------------------------------------------------------------------ (b) phase currents sum to zero
def test_phase_currents_sum_to_zero_without_saturation():
    """The three loop forcings sum to zero identically, so the zero-sequence current stays exactly 0;
    what is left is floating-point rounding of Im(X e^{jφ_p}) (~1e-16 |X|): bound 1e-12 I_inst."""
    rng = np.random.default_rng(7)
    configs = [JointDriveConfig(CAT.drive(m), phase_sequence=s, commutation_offset_rad=o)
               for m, s, o in zip(MOTORS, [PhaseSequence.FORWARD, PhaseSequence.REVERSED], [0.4, -1.1])]
    b = bank(*configs)
    i_inst = np.array([c.model.motor.instantaneous_current_a for c in configs])
    angle = np.array([0.2, -0.5])
    largest = 0.0
    for k in range(3000):
        speed = np.array([3.0 * math.sin(k * 1e-3), -2.0])
        req = 0.05 * i_inst * rng.standard_normal(2)
        b.step(req, angle, speed)
        angle = angle + speed * DT
        i = b.phase_currents_a()
        assert np.all(np.abs(i.sum(axis=1)) < 1e-12 * i_inst)
        largest = max(largest, np.abs(i).max())
    assert largest > 0.05 * i_inst.min()   # currents were flowing


def test_zero_sequence_from_rail_clipping_decays_with_the_loop_pole():
    """Each phase has its own H-bridge, so clipping the three voltages unequally leaves a net current.
    Once no phase is at the rail it obeys L di0/dt = -(r + k_a K_i) i0: checked to 1e-6 relative."""
    model = CAT.drive("bl25")
    ka_ki, r, l, _, _ = loop_constants(model)
    b = bank(JointDriveConfig(model))
    angle, speed = np.array([0.05]), np.array([0.0])
    for _ in range(10):
        b.step([model.motor.instantaneous_current_a], angle, speed)
    s0 = b.phase_currents_a().sum()
    assert abs(s0) > 0.01                      # the rail clipping did unbalance the phases
    for _ in range(100):                       # let the request settle far from the rail
        b.step([1.0], angle, speed)
    s_a = b.phase_currents_a().sum()
    for _ in range(20):
        b.step([1.0], angle, speed)
    s_b = b.phase_currents_a().sum()
    assert abs(s_a) > 1e-9
    assert s_b / s_a == pytest.approx(math.exp(-(r + ka_ki) / l * 20 * DT), rel=1e-6)


# --------------------------------------------------------------------------- (c) ripple harmonics
@pytest.mark.parametrize("motor", MOTORS)
def test_torque_ripple_spectrum_at_constant_request(motor):
    """Constant request, rotor swept at 0.5 rad/s through exactly one revolution (N steps).

    Torque/mean at order n must be a_n e^{jψ_n} from the catalogue. The back-emf carries the same
    Kt ripple and the current loop answers it, lowering the relative ripple by K ω/((r + k_a K_i) i_q)
    (computed below, ~1 %); the tolerance is twice that. Other orders must stay below 1e-3 (the only
    other source is the 10-bit commutation at >= 1024/rev, which changes |i_q| by < 1e-4).
    """
    model = CAT.drive(motor)
    ka_ki, r, l, k_phase, kt = loop_constants(model)
    b = bank(JointDriveConfig(model, commutation_offset_rad=0.7))
    n_steps = 62832
    speed = 2.0 * math.pi / (n_steps * DT)
    request = model.motor.continuous_current_a
    warm = 200                                   # 40 ms = 18 electrical time constants
    torque = np.empty(n_steps)
    mid_angle = np.empty(n_steps)
    for k in range(-warm, n_steps):
        angle = 0.1 + speed * k * DT
        tau = b.step([request], [angle], [speed]).motor_torque_nm[0]
        if k >= 0:
            torque[k] = tau
            mid_angle[k] = angle + 0.5 * speed * DT
    i_q = (ka_ki * request - k_phase * speed) / (r + ka_ki)
    mean = torque.mean()
    # proportional loop: DC current short of the request by r/(r + k_a K_i), minus the emf share
    assert mean == pytest.approx(kt * i_q, rel=1e-3)
    spectrum = 2.0 / n_steps * np.array([(torque * np.exp(-1j * n * mid_angle)).sum() for n in range(1, 130)]) / mean
    emf_share = k_phase * speed / ((r + ka_ki) * i_q)
    expected = {h.per_revolution: h for h in model.motor.torque_ripple}
    for n, c in enumerate(spectrum, start=1):
        if n in expected:
            h = expected[n]
            assert abs(c) == pytest.approx(h.amplitude, rel=2.0 * emf_share)
            assert abs(np.angle(c * np.exp(-1j * h.phase_rad))) < 2.0 * emf_share
        else:
            assert abs(c) < 1e-3, n


# ------------------------------------------------------------- accuracy of the electrical integration
def reference_phase_currents(model, sequence, offset, requests, angle0, speed):
    """Independent fine solution of the per-phase ODE with rail clipping, 10-bit commutation and ripple."""
    ka_ki, r, l, k_phase, _ = loop_constants(model)
    v_bus = model.amplifier.bus_voltage_v
    pp = sequence.sign * model.motor.pole_pairs
    lsb = 2 * math.pi / (1 << model.sensors.commutation_bits)
    harm = model.motor.torque_ripple

    def rhs(t, i, req):
        th = angle0 + speed * t
        ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * th + h.phase_rad) for h in harm)
        th_cmd = (math.floor(th / lsb) + 0.5) * lsb
        v = np.clip(ka_ki * (req * np.sin(pp * th_cmd + offset + PHASE_ANGLES_RAD) - i), -v_bus, v_bus)
        return (v - r * i - k_phase * speed * ripple * np.sin(pp * th + offset + PHASE_ANGLES_RAD)) / l

    i = np.zeros(3)
    out = []
    for k, req in enumerate(requests):
        i = solve_ivp(rhs, (k * DT, (k + 1) * DT), i, args=(req,), max_step=1e-6, rtol=1e-9, atol=1e-9).y[:, -1]
        out.append(i)
    return np.array(out)


@pytest.mark.parametrize("speed_fraction,sequence", [(0.0, PhaseSequence.REVERSED), (0.45, PhaseSequence.FORWARD),
                                                     (0.8, PhaseSequence.REVERSED)])
def test_matches_fine_ode_reference(speed_fraction, sequence):
    """Rail-saturating request steps (±I_inst, then a small one) at standstill and up to 80 % of the
    no-load speed. Tolerance: one ADC count in amperes (16 mA): finer than anything downstream can see.
    The error left comes from regime switches resolved to the 50 µs substep."""
    model = CAT.drive("bl25")
    i_inst = model.motor.instantaneous_current_a
    speed = speed_fraction * model.amplifier.bus_voltage_v / model.kb_v_s_per_rad
    offset, angle0 = 0.3, 0.1
    requests = [i_inst] * 25 + [-i_inst] * 25 + [0.15 * i_inst] * 25
    want = reference_phase_currents(model, sequence, offset, requests, angle0, speed)
    b = bank(JointDriveConfig(model, phase_sequence=sequence, commutation_offset_rad=offset))
    got = []
    for k, req in enumerate(requests):
        b.step([req], [angle0 + speed * k * DT], [speed])
        got.append(b.phase_currents_a()[0])
    assert np.abs(np.array(got) - want).max() < ADC_LSB_A


# -------------------------------------------------------------------- (f) voltage saturation / slew
@pytest.mark.parametrize("speed_fraction", [0.3, 0.7])
def test_bus_voltage_limits_current_slew_and_more_so_at_speed(speed_fraction):
    """Step 0 -> I_inst (the unclipped loop would slew k_a K_i I_inst/L, 5.6x the rail's V_bus/L).

    - Every step: |Δi_p| <= (V_bus + |e_p| + r|i_p|) dt / L, the most a phase at the rail can do.
    - Standstill: the phase with the largest reference sits at the rail through the first step and
      must rise exactly as L di/dt = V_bus - r i, to (V_bus/r)(1 - e^{-r dt/L}) (1e-9 relative).
    - At speed, with all phases at the rail, di_q/dt = (2/3L)(V_bus Σ|sin(θ_e+φ_p)| - 1.5 E): the
      first-step i_q relative to standstill must match that ratio within 0.03 (the step turns θ_e by
      up to 0.1 rad and r i grows); the back-emf E takes its share of the bus.
    """
    model = CAT.drive("bl25")
    ka_ki, r, l, k_phase, _ = loop_constants(model)
    v_bus = model.amplifier.bus_voltage_v
    i_inst = model.motor.instantaneous_current_a
    pp = PhaseSequence.REVERSED.sign * model.motor.pole_pairs
    angle0 = 0.5 * math.pi / pp                            # θ_e = 90°: |sin| = (1, 1/2, 1/2)
    sines = np.abs(np.sin(pp * angle0 + PHASE_ANGLES_RAD))
    assert np.all(ka_ki * i_inst * sines > 2.0 * v_bus)     # all three phases start at the rail

    def first_steps(speed):
        b = bank(JointDriveConfig(model))
        prev = np.zeros(3)
        ripple_max = 1 + sum(h.amplitude for h in model.motor.torque_ripple)
        out = []
        for k in range(50):
            b.step([i_inst], [angle0 + speed * k * DT], [speed])
            i = b.phase_currents_a()[0]
            bound = (v_bus + k_phase * abs(speed) * ripple_max + r * np.maximum(np.abs(i), np.abs(prev))) / l * DT
            assert np.all(np.abs(i - prev) <= bound * (1 + 1e-9))
            out.append(i)
            prev = i
        return np.array(out)

    still = first_steps(0.0)
    assert np.abs(still[0]).max() == pytest.approx(v_bus / r * -math.expm1(-r * DT / l), rel=1e-9)
    speed = speed_fraction * v_bus / model.kb_v_s_per_rad
    moving = first_steps(speed)
    ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * angle0 + h.phase_rad) for h in model.motor.torque_ripple)
    emf = k_phase * speed * ripple

    def iq(i, angle):
        return 2.0 / 3.0 * float(np.sum(i * np.sin(pp * angle + PHASE_ANGLES_RAD)))

    ratio = iq(moving[0], angle0 + speed * DT) / iq(still[0], angle0)
    assert ratio == pytest.approx(1.0 - 1.5 * emf / (v_bus * sines.sum()), abs=0.03)


# ------------------------------------------------------------------------------- current limit
def test_request_is_clipped_at_the_instantaneous_limit():
    """Steady current of the P loop at standstill is k_a K_i I/(r + k_a K_i) of the clipped request,
    turned by the 10-bit ROM's angle error δ = pp·LSB (1/2 - frac(θ/LSB)) (torque x cos δ), times Kt(θ)."""
    model = CAT.drive("bl35")
    ka_ki, r, _, _, kt = loop_constants(model)
    angle = 0.4
    b = bank(JointDriveConfig(model))
    for _ in range(300):                        # 60 ms = 27 electrical time constants
        tau = b.step([-3.0 * model.motor.instantaneous_current_a], [angle], [0.0]).motor_torque_nm[0]
    lsb = 2 * math.pi / (1 << model.sensors.commutation_bits)
    delta = model.motor.pole_pairs * lsb * (0.5 - (angle / lsb - math.floor(angle / lsb)))
    ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * angle + h.phase_rad) for h in model.motor.torque_ripple)
    want = -kt * ka_ki * model.motor.instantaneous_current_a / (r + ka_ki) * math.cos(delta) * ripple
    assert tau == pytest.approx(want, rel=1e-6)
    assert b.status().current_limit_a == (model.motor.instantaneous_current_a,)


# ------------------------------------------------------------------- open bridge and the brake
def test_disabled_bridge_freewheels_to_zero_then_carries_nothing():
    """Opening the bridge puts -V_bus on each conducting winding: at standstill phase p reaches zero
    after t_p = (L/r) ln(1 + r|i_p|/V_bus); checked to the physics step, then no torque, brake on.
    "Zero" is < 1e-12 A while other phases still conduct: the phasor form reconstructs a clamped phase
    to rounding (~1e-16 of the others)."""
    model = CAT.drive("bl25")
    _, r, l, _, _ = loop_constants(model)
    v_bus = model.amplifier.bus_voltage_v
    b = bank(JointDriveConfig(model))
    for _ in range(200):
        b.step([model.motor.instantaneous_current_a], [0.3], [0.0])
    i_start = b.phase_currents_a()[0]
    t_zero = l / r * np.log1p(r * np.abs(i_start) / v_bus)
    b.set_enabled([False])
    assert b.status().brake_engaged == (True,)
    first_zero = np.full(3, -1)
    for k in range(1, 200):
        res = b.step([model.motor.instantaneous_current_a], [0.3], [0.0])
        i = b.phase_currents_a()[0]
        first_zero = np.where((first_zero < 0) & (np.abs(i) < 1e-12), k, first_zero)
    assert np.all(first_zero > 0)
    assert np.all(np.abs(first_zero * DT - t_zero) <= DT)
    assert res.motor_torque_nm[0] == 0.0 and np.all(b.phase_currents_a() == 0.0)


def brake_run(model, brake, external_torque, speed0, seconds, load_inertia=0.0):
    b = bank(JointDriveConfig(model, brake=brake), enabled=False)
    inertia = model.motor.rotor_inertia_kg_m2 + load_inertia
    angle, speed = 0.0, speed0
    log = []
    for _ in range(int(seconds / DT)):
        tau_b = b.step([0.0], [angle], [speed]).brake_torque_nm[0]
        speed += (tau_b + external_torque) / inertia * DT
        angle += speed * DT
        log.append((angle, speed, tau_b))
    return np.array(log)


def test_brake_holds_a_static_load_without_creep_or_chatter():
    """Load 40 % of the holding torque, applied as a step, on rotor + a 1 kg m² link. A damped spring
    overshoots less than 2x, so the lining never slips: it deflects to exactly τ/k and stays; over the
    last second the brake torque equals -τ_ext to 1e-6 and the rotor is still."""
    model = CAT.drive("bl25")
    brake = BrakeParams()
    hold = brake.holding_torque_ratio * model.motor.continuous_torque_nm
    k = model.motor.rotor_inertia_kg_m2 * (2 * math.pi * brake.stick_frequency_hz) ** 2
    log = brake_run(model, brake, 0.4 * hold, 0.0, 2.0, load_inertia=1.0)
    last = log[-int(1.0 / DT):]
    assert np.all(np.abs(last[:, 2] + 0.4 * hold) < 1e-6 * hold)
    assert last[-1, 0] == pytest.approx(0.4 * hold / k, rel=1e-6)
    assert np.abs(last[:, 1]).max() < 1e-6


def test_brake_slips_as_coulomb_friction_above_the_holding_torque_and_stops_a_spinning_rotor():
    """Load 1.5x holding torque: acceleration (1.5 - 1) τ_hold / J once slipping (to 1e-9).
    Spinning at 5 rad/s, no load: the rotor stops after J ω0 / τ_hold (± 2 steps) and stays stopped."""
    model = CAT.drive("bl35")
    brake = BrakeParams()
    hold = brake.holding_torque_ratio * model.motor.continuous_torque_nm
    j = model.motor.rotor_inertia_kg_m2 + 2.0
    log = brake_run(model, brake, 1.5 * hold, 0.0, 0.5, load_inertia=2.0)
    accel = np.diff(log[-1000:, 1]) / DT
    assert accel == pytest.approx(np.full(accel.shape, 0.5 * hold / j), rel=1e-9)
    log = brake_run(model, brake, 0.0, 5.0, 0.5, load_inertia=2.0)
    t_stop = np.argmax(log[:, 1] <= 0.0) * DT
    assert t_stop == pytest.approx(j * 5.0 / hold, abs=2 * DT)
    assert np.abs(log[-int(0.2 / DT):, 1]).max() < 1e-3


def test_brake_stick_frequency_must_suit_the_physics_step():
    with pytest.raises(ValueError, match="stick frequency"):
        DriveBank([JointDriveConfig(CAT.drive("bl25"), brake=BrakeParams(stick_frequency_hz=1000.0))],
                  physics_dt_s=DT)


# ---------------------------------------------------------------------------------- (h) bad input
def test_non_finite_request_faults_only_that_joint_and_never_reaches_the_state():
    configs = [JointDriveConfig(CAT.drive(m)) for m in ("bl35", "bl35", "bl25")]
    b = bank(*configs)
    for _ in range(50):
        b.step([5.0, 5.0, 5.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0])
    res = b.step([5.0, math.nan, 5.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0])
    res = b.step([5.0, math.inf, 5.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0])
    st = b.status()
    assert st.faults == (DriveFault.NONE, DriveFault.INVALID_REQUEST, DriveFault.NONE)
    assert st.brake_engaged == (False, True, False) and st.current_limit_a[1] == 0.0
    assert np.all(np.isfinite(res.motor_torque_nm)) and np.all(np.isfinite(b.phase_currents_a()))
    assert res.motor_torque_nm[0] > 0.0
    b.reset_faults()
    assert b.status().faults == (DriveFault.NONE,) * 3


@pytest.mark.parametrize("angle,speed", [([0.0, math.nan], [0.0, 0.0]), ([0.0, 0.0], [math.inf, 0.0])])
def test_non_finite_rotor_state_is_rejected(angle, speed):
    b = bank(JointDriveConfig(CAT.drive("bl25")), JointDriveConfig(CAT.drive("bl25")))
    with pytest.raises(ValueError, match="non-finite rotor state"):
        b.step([1.0, 1.0], angle, speed)
    assert np.all(b.phase_currents_a() == 0.0)


def test_wrong_shapes_and_parameters_are_rejected():
    b = bank(JointDriveConfig(CAT.drive("bl25")))
    with pytest.raises(ValueError, match="shape"):
        b.step([1.0, 2.0], [0.0], [0.0])
    with pytest.raises(ValueError, match="enable"):
        b.set_enabled([True, False])
    with pytest.raises(ValueError, match="finite"):
        b.set_winding_temperature_c([math.nan])
    with pytest.raises(ValueError, match="physics_dt_s"):
        DriveBank([JointDriveConfig(CAT.drive("bl25"))], physics_dt_s=0.0)
    with pytest.raises(ValueError, match="offset"):
        DriveBank([JointDriveConfig(CAT.drive("bl25"), commutation_offset_rad=math.inf)])


def test_manual_brake_release_frees_a_disabled_joint_but_not_a_faulted_one():
    cat = load_catalogue()
    bank = DriveBank([JointDriveConfig(cat.drive("bl25"))])
    assert bank.status().brake_engaged == (True,)
    held = bank.step([0.0], [0.0], [0.5]).brake_torque_nm[0]
    assert held < 0.0                                  # a disabled drive brakes a moving rotor
    bank.set_brake_released([True])
    assert bank.status().brake_engaged == (False,)
    assert bank.step([0.0], [0.0], [0.5]).brake_torque_nm[0] == 0.0
    bank.step([float("nan")], [0.0], [0.5])            # latches INVALID_REQUEST
    assert bank.status().brake_engaged == (True,)      # a fault applies the brake despite the release


def test_shorted_windings_drag_as_the_winding_circuit_says():
    """Dynamic braking: a disabled bridge with its windings shorted, the rotor turned slowly
    (0.5 rad/s). Once the L/r transient has died (10 time constants), every phase carries
    -e_p/(r + jω_e L), so the drag is (3/2) K² k(θ)² ω r / (r² + (ω_e L)²), k(θ) the ripple at
    the step's mid angle: 1 % (at this speed the ripple barely changes over the current's lag).
    The open bridge, the default, drags nothing once its current has freewheeled out."""
    model = CAT.drive("bl25")
    _, r, l, k_phase, _ = loop_constants(model)
    speed = 0.5
    w_e = model.motor.pole_pairs * speed
    b = bank(JointDriveConfig(model), enabled=False)
    b.set_brake_released([True])
    b.set_shorted([True])
    angle = 0.2
    steps = int(10 * l / r / DT) + 1
    for _ in range(steps):
        torque = b.step([0.0], [angle], [speed]).motor_torque_nm[0]
        angle += speed * DT
    mid = angle - 0.5 * speed * DT
    ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * mid + h.phase_rad) for h in model.motor.torque_ripple)
    expected = -1.5 * k_phase ** 2 * ripple ** 2 * speed * r / (r ** 2 + (w_e * l) ** 2)
    assert torque == pytest.approx(expected, rel=0.01)
    b.set_shorted([False])
    for _ in range(steps):
        torque = b.step([0.0], [angle], [speed]).motor_torque_nm[0]
        angle += speed * DT
    assert torque == 0.0


@pytest.mark.parametrize("speed_fraction", [0.1, 0.45])
def test_shorted_windings_match_a_fine_ode_reference(speed_fraction):
    """At speed the ripple changes faster than the current follows, so the closed form above no
    longer holds: the phase currents against an independent fine solution of L di_p/dt = -r i_p -
    e_p(t) from rest, within one ADC count (16 mA), as the driven bridge's test."""
    model = CAT.drive("bl25")
    _, r, l, k_phase, _ = loop_constants(model)
    speed = speed_fraction * model.amplifier.bus_voltage_v / model.kb_v_s_per_rad
    pp = PhaseSequence.REVERSED.sign * model.motor.pole_pairs
    harm = model.motor.torque_ripple
    angle0 = 0.1

    def rhs(t, i):
        th = angle0 + speed * t
        ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * th + h.phase_rad) for h in harm)
        return (-r * i - k_phase * speed * ripple * np.sin(pp * th + PHASE_ANGLES_RAD)) / l

    steps = 60
    want = solve_ivp(rhs, (0.0, steps * DT), np.zeros(3), t_eval=DT * np.arange(1, steps + 1), max_step=1e-6,
                     rtol=1e-9, atol=1e-9).y.T
    b = bank(JointDriveConfig(model), enabled=False)
    b.set_shorted([True])
    got = []
    for k in range(steps):
        b.step([0.0], [angle0 + speed * k * DT], [speed])
        got.append(b.phase_currents_a()[0])
    assert np.abs(want).max() > 20 * ADC_LSB_A, "the test must see a braking current"
    assert np.abs(np.array(got) - want).max() < ADC_LSB_A


def test_a_fault_opens_a_shorted_bridge():
    b = bank(JointDriveConfig(CAT.drive("bl25")), enabled=False)
    b.set_shorted([True])
    b.step([float("nan")], [0.0], [1.0])               # latches INVALID_REQUEST
    for _ in range(50):
        torque = b.step([0.0], [0.0], [1.0]).motor_torque_nm[0]
    assert torque == 0.0 and b.status().brake_engaged == (True,)
    with pytest.raises(ValueError, match="shorted-winding flags"):
        b.set_shorted([True, False])


# ------------------------------------------------------------- even-in-current reluctance term
def reluctance_catalogue(k_r: float):
    return load_catalogue(overrides={"motors": {"bl25": {"reluctance_torque_nm_per_a2": k_r}}})


def test_reluctance_term_adds_the_same_torque_in_both_directions():
    """k_r |i|² is even in the current: at standstill, after the loop has settled (60 ms, 27 time
    constants), τ(+I) + τ(−I) = 2 k_r |i|², |i| the phase-current amplitude, and τ(+I) − τ(−I) is
    the k_r = 0 drive's. 1e-9 relative: the same exact step, only the torque read-out differs. This
    is what makes the fig. 7-7 sensitivities differ by direction (docs/DRIVE_MODEL.md)."""
    k_r = 0.05
    torques = {}
    for k in (0.0, k_r):
        model = reluctance_catalogue(k).drive("bl25")
        for sign in (1.0, -1.0):
            b = bank(JointDriveConfig(model))
            for _ in range(300):
                tau = b.step([sign * 6.0], [0.4], [0.0]).motor_torque_nm[0]
            torques[k, sign] = tau
            amplitude = float(np.sqrt(np.sum(b.phase_currents_a()[0] ** 2) / 1.5))
    assert torques[k_r, 1.0] + torques[k_r, -1.0] == pytest.approx(2.0 * k_r * amplitude ** 2, rel=1e-9)
    assert torques[k_r, 1.0] - torques[k_r, -1.0] == pytest.approx(torques[0.0, 1.0] - torques[0.0, -1.0],
                                                                   rel=1e-9)
    assert torques[0.0, 1.0] + torques[0.0, -1.0] == pytest.approx(0.0, abs=1e-9)


def test_reluctance_term_at_the_rail_and_not_on_a_shorted_winding():
    """On the substep path (a step to I_inst puts the phases at the rail), the term is k_r times the
    step's mean |i|² = (2/3) Σ_p i_p²: the difference from the k_r = 0 drive (whose currents are the
    same: k_r does not enter the winding's circuit) lies between k_r |i|² at the step's two ends.
    A shorted winding's current is not at the commutation's angle: no term there."""
    k_r = 0.05
    runs = []
    for k in (0.0, k_r):
        b = bank(JointDriveConfig(reluctance_catalogue(k).drive("bl25")))
        prev = 0.0
        out = []
        for _ in range(5):
            tau = b.step([30.0], [0.1], [0.0]).motor_torque_nm[0]
            now = float(np.sum(b.phase_currents_a()[0] ** 2) / 1.5)
            out.append((tau, prev, now))
            prev = now
        runs.append(out)
    for (t0, lo, hi), (t1, _, _) in zip(*runs):
        assert k_r * lo <= t1 - t0 <= k_r * hi
    shorted = []
    for k in (0.0, k_r):
        b = bank(JointDriveConfig(reluctance_catalogue(k).drive("bl25")), enabled=False)
        b.set_brake_released([True])
        b.set_shorted([True])
        shorted.append([b.step([0.0], [0.2 + 0.5 * DT * i], [0.5]).motor_torque_nm[0] for i in range(200)])
    assert shorted[0] == shorted[1] and min(shorted[0]) < 0.0


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "big", 0.3])
def test_reluctance_coefficient_must_be_finite_and_keep_the_torque_sign(value):
    """0.3 Nm/A² at bl25's 30 A would be 9 Nm/A against K_t = 7.67: the torque would turn against
    the current; NaN, inf and strings are refused with the field's name."""
    with pytest.raises(ParameterError, match="reluctance_torque_nm_per_a2"):
        reluctance_catalogue(value)
