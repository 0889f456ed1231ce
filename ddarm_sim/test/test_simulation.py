"""The simulation core (linkage + drives + sensors + thermal) tick by tick, without ROS."""
import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from ddarm_sim.drive import DriveFault
from ddarm_sim.simulation import SimConfig, Simulation


@pytest.fixture
def sim():
    with Simulation(SimConfig()) as s:
        yield s


def _run(sim, ticks, request):
    samples = []
    for _ in range(ticks):
        samples.append(sim.sample())
        sim.advance(request)
    return samples


def test_same_seed_same_run_and_other_seed_differs():
    request = np.array([0.4, -0.3, 0.2])
    runs = []
    for seed in (7, 7, 8):
        with Simulation(SimConfig(seed=seed)) as s:
            runs.append([(x.position_rad, x.velocity_rad_s, x.phase_adc_counts) for x in _run(s, 200, request)])
    for a, b in zip(runs[0], runs[1]):
        for u, v in zip(a, b):
            np.testing.assert_array_equal(u, v)
    assert any(not np.array_equal(a[1], c[1]) for a, c in zip(runs[0], runs[2]))


def test_reset_reproduces_the_run(sim):
    request = np.array([0.3, 0.2, -0.2])
    first = [x.phase_adc_counts for x in _run(sim, 50, request)]
    sim.reset()
    second = [x.phase_adc_counts for x in _run(sim, 50, request)]
    np.testing.assert_array_equal(np.array(first), np.array(second))


def test_sample_is_drawn_once_per_tick(sim):
    a, b = sim.sample(), sim.sample()
    assert a is b
    sim.advance(np.zeros(3))
    assert sim.sample().tick == 1 and sim.sample().time_s == pytest.approx(1e-3)


def test_zero_current_reads_the_isolation_offsets(sim):
    """At zero current the measured amperes are App. B's offsets over the nominal 0.3 V/A
    (±3 ADC counts of noise and quantisation)."""
    s = sim.sample()
    spec = sim.arm.catalogue.sensors
    expected = np.array(spec.isolation_offsets_v) / spec.current_sense_v_per_a
    np.testing.assert_allclose(s.phase_currents_a, np.tile(expected, (3, 1)),
                               atol=3 / spec.adc_counts_per_v / spec.current_sense_v_per_a)
    assert np.all(np.abs(s.true_phase_currents_a.sum(axis=1)) < 1e-9)


def test_base_drive_poles_in_the_full_simulation():
    """Acceptance (drive): current-request step on the base joint, the other joints on their
    brakes. In fig. 7-3, i = (J/k_t) s ω, so a step gives i(t) ∝ e^(-at) - e^(-bt) with a, b the
    open-loop poles; its fast rise shows the 71 Hz pole that the speed barely does. The identified
    poles match DriveModel.open_loop_poles_hz with the arm's h11 as load within 10 % (1 kHz
    sampling of a 2.2 ms rise), and the slow pole drops when a payload is added."""
    poles = []
    for payload in (0.0, 10.0):
        with Simulation(SimConfig(payload_kg=payload)) as s:
            s.set_enabled([True, False, False])          # joints 2, 3 on their brakes
            samples = _run(s, 3000, np.array([0.1, 0.0, 0.0]))
            t = np.array([x.time_s for x in samples])
            # phase-current amplitude of balanced sinusoids: sqrt(2/3 Σ i_p²)
            amplitude = np.array([np.sqrt(2 / 3 * np.sum(x.true_phase_currents_a[0] ** 2)) for x in samples])
            model = s.arm.catalogue.drive("bl35")
            load = s.arm.inertia_matrix(samples[0].true_position_rad)[0, 0] - model.motor.rotor_inertia_kg_m2
            predicted = model.open_loop_poles_hz(load)

            def response(t, gain, p1, p2):
                return gain * (np.exp(-2 * np.pi * p1 * t) - np.exp(-2 * np.pi * p2 * t))
            fit, _ = curve_fit(response, t, amplitude, p0=[amplitude.max(), 0.5 * predicted[0], 2 * predicted[1]],
                               maxfev=20000)
            identified = np.sort(np.abs(fit[1:]))
            np.testing.assert_allclose(identified, predicted, rtol=0.10)
            poles.append(identified)
    assert poles[1][0] < 0.9 * poles[0][0]


def test_disabled_drive_brake_holds_against_gravity(sim):
    sim.set_enabled([True, True, False])
    q0 = sim.sample().true_position_rad
    _run(sim, 500, np.zeros(3))
    s = sim.sample()
    assert s.brake_engaged == (False, False, True)
    assert abs(s.true_position_rad[2] - q0[2]) < 1e-3


def test_passive_joint_is_free(sim):
    """Passive (not servoed): bridge open, brake released; joint 3 of the balanced arm still
    carries the coupler's gravity torque (m4 + m5) l3 g cos α3, so it moves."""
    sim.set_passive([False, False, True])
    q0 = sim.sample().true_position_rad
    _run(sim, 300, np.array([0.0, 0.0, 25.0]))             # a request on a passive joint is ignored
    s = sim.sample()
    assert s.brake_engaged[2] is False and s.enabled[2] is False
    assert np.all(s.true_phase_currents_a[2] == 0.0)
    assert s.true_position_rad[2] < q0[2] - 0.01            # it falls


def test_over_temperature_faults_and_brakes(sim):
    sim.set_winding_temperature_c([25.0, 170.0, 25.0])
    _run(sim, 20, np.array([0.0, 5.0, 0.0]))
    s = sim.sample()
    assert s.faults[1] & DriveFault.OVER_TEMPERATURE and s.brake_engaged[1]
    assert np.all(s.true_phase_currents_a[1] == 0.0)
    sim.set_winding_temperature_c([25.0, 25.0, 25.0])
    sim.reset_faults()
    assert sim.sample().faults[1] == DriveFault.NONE


def test_nan_request_faults_only_that_joint(sim):
    _run(sim, 5, np.array([0.0, np.nan, 0.0]))
    s = sim.sample()
    assert s.faults[1] & DriveFault.INVALID_REQUEST and s.faults[0] == DriveFault.NONE
    assert np.all(np.isfinite(s.true_position_rad)) and np.all(np.isfinite(s.phase_currents_a))


def test_passive_joint_with_shorted_windings_drags_to_its_terminal_speed(sim):
    """Passive base with its windings shorted (dynamic braking), a 20 Nm external torque, the other
    joints locked: the base settles (mechanical time constant h11 r / (1.5 K²) = 64 ms, here 0.6 s)
    at the speed where the drag (3/2) K² k(θ)² ω r / (r² + (ω_e L)²) balances 20 Nm, k(θ) at the
    angle reached (the ripple turns over in 0.6 s, 10× slower: quasi-static): 2 %. With open
    windings the same torque just accelerates it (no drag)."""
    from scipy.optimize import brentq
    model = sim.arm.catalogue.drive("bl35")
    k, r, l, pp = (model.motor.phase_torque_constant_nm_per_a, model.motor.phase_resistance_ohm,
                   model.phase_inductance_h, model.motor.pole_pairs)
    sim.set_locked([False, True, True])
    sim.set_external_torque([20.0, 0.0, 0.0])
    sim.set_passive([True, False, False], shorted=True)
    _run(sim, 600, np.zeros(3))
    s = sim.sample()
    angle = s.true_position_rad[0]
    ripple = 1 + sum(h.amplitude * math.cos(h.per_revolution * angle + h.phase_rad) for h in model.motor.torque_ripple)
    terminal = brentq(lambda w: 1.5 * k**2 * ripple**2 * w * r / (r**2 + (pp * w * l) ** 2) - 20.0, 1e-6, 5.0)
    assert s.true_velocity_rad_s[0] == pytest.approx(terminal, rel=0.02)
    assert s.brake_engaged[0] is False and s.enabled[0] is False
    sim.reset()
    sim.set_locked([False, True, True])
    sim.set_external_torque([20.0, 0.0, 0.0])
    sim.set_passive([True, False, False])
    _run(sim, 600, np.zeros(3))
    assert sim.sample().true_velocity_rad_s[0] > 5 * terminal


def test_fixture_and_external_torque(sim):
    """Calibration fixture: the locked joint carries the known external torque."""
    sim.set_locked([False, True, False])
    sim.set_external_torque([0.0, 40.0, 0.0])
    _run(sim, 100, np.zeros(3))
    s = sim.sample()
    gravity = sim.arm.gravity_torque(s.true_position_rad)[1]
    assert s.fixture_torque_nm[1] == pytest.approx(-(40.0 - gravity), abs=0.5)


@pytest.mark.parametrize("velocity", [[0.0, 0.1], [0.0, math.nan, 0.0], [math.inf, 0.0, 0.0]])
def test_turning_fixture_refuses_bad_velocities(sim, velocity):
    with pytest.raises(ValueError, match="fixture velocity"):
        sim.set_locked([False, True, False], velocity)


@pytest.mark.parametrize("bad", [dict(steps_per_tick=0), dict(payload_kg=-1.0), dict(phase_sequence="sideways"),
                                 dict(initial_positions_rad=(0.0, 0.0)), dict(initial_positions_rad=(0.0, 3.0, 0.0)),
                                 dict(physics_dt_s=0.0)])
def test_bad_configuration_rejected(bad):
    with pytest.raises(ValueError):
        Simulation(SimConfig(**bad))


def test_bad_inputs_rejected(sim):
    with pytest.raises(ValueError, match="3 current requests"):
        sim.advance([0.0, 0.0])
    with pytest.raises(ValueError, match="external torque"):
        sim.set_external_torque([0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="tip force"):
        sim.set_tip_force([1.0, 2.0])
    with pytest.raises(ValueError, match="3 flags"):
        sim.set_passive([True])


def test_arm_without_motors_is_refused():
    with pytest.raises(ValueError, match="catalogue motor on every joint"):
        Simulation(SimConfig(arm="kd_type1"))


def test_parameter_table_in_docs_is_current():
    from pathlib import Path

    from ddarm_description.parameters import parameter_table_markdown
    from ddarm_sim.parameters import SimNodeParameters
    doc = Path(__file__).resolve().parents[2] / "docs" / "SIM.md"
    assert parameter_table_markdown(SimNodeParameters) in doc.read_text(), "regenerate the table in docs/SIM.md"
