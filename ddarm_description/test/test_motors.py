"""Motor catalogue and the fig. 7-3 amplifier model."""
import math

import numpy as np
import pytest
import yaml

from ddarm_description import ParameterError, load_catalogue
from ddarm_description.paths import config_dir


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def _state_space_poles_hz(drive, load=0.0):
    """Independent of transfer_function(): eigenvalues of the fig. 7-3 loop in state form
    x = (i, ω): L di/dt = -(r + K_i k_a) i - k_b ω (+ input), J dω/dt = k_t i."""
    j = drive.motor.rotor_inertia_kg_m2 + load
    l, r = drive.phase_inductance_h, drive.motor.phase_resistance_ohm
    a = np.array([[-(r + drive.current_feedback_gain_v_per_a * drive.pwm_gain_v_per_v) / l, -drive.kb_v_s_per_rad / l],
                  [drive.kt_nm_per_a / j, 0.0]])
    eig = np.linalg.eigvals(a)
    assert np.all(np.abs(eig.imag) < 1e-9), "the thesis measured real poles"
    return np.sort(-eig.real) / (2 * math.pi)


@pytest.mark.parametrize("motor", ["bl25", "bl35"])
def test_no_load_poles_are_the_measured_ones(catalogue, motor):
    drive = catalogue.drive(motor)
    poles = _state_space_poles_hz(drive)
    np.testing.assert_allclose(poles, [3.65, 68.0], rtol=0.02)     # acceptance: ±2 %
    np.testing.assert_allclose(drive.open_loop_poles_hz(), poles, rtol=1e-9)


def test_slow_pole_moves_with_load_fast_pole_barely(catalogue):
    drive = catalogue.drive("bl25")
    base = _state_space_poles_hz(drive)
    loaded = _state_space_poles_hz(drive, load=drive.motor.rotor_inertia_kg_m2)   # double the inertia
    assert loaded[0] < 0.6 * base[0]
    assert abs(loaded[1] - base[1]) / base[1] < 0.05


def test_dc_gain_is_35_db_tach_volts_per_volt(catalogue):
    for motor in ("bl25", "bl35"):
        drive = catalogue.drive(motor)
        num, den = drive.transfer_function()
        tach_per_volt = num[0] / den[-1] * catalogue.sensors.tach_gain_v_per_rad_s
        assert 20 * math.log10(tach_per_volt) == pytest.approx(35.0, abs=1e-9)


def test_derived_electrical_constants_reproduce_table_7_1(catalogue):
    for m in catalogue.motors.values():
        i0 = m.instantaneous_current_a
        torque = 1.5 * m.phase_torque_constant_nm_per_a * i0       # (7.1) with balanced sinusoids
        assert torque == pytest.approx(m.peak_torque_nm, rel=1e-12)
        # k_m = τ/√P with P the copper loss of three sinusoidal phases of amplitude i0
        phases = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
        power = sum(np.mean(m.phase_resistance_ohm * (i0 * np.sin(phases + k * 2 * np.pi / 3)) ** 2) for k in range(3))
        assert torque / math.sqrt(power) == pytest.approx(m.motor_constant_nm_per_sqrt_w, rel=1e-9)
    assert catalogue.motor("bl25").pole_pairs == 9          # App. B: "9 pairs of poles"


def test_voltage_headroom_at_peak_current(catalogue):
    """The 340 V bus must drive peak current against back-emf at the slew's top speed (12.5 rad/s)."""
    for m in catalogue.motors.values():
        needed = m.phase_resistance_ohm * m.instantaneous_current_a + m.back_emf_v_s_per_rad * 12.5
        assert needed < catalogue.amplifier.bus_voltage_v


def test_thermal_steady_state_at_continuous_current(catalogue):
    for m in catalogue.motors.values():
        rise = m.dissipation_w(m.continuous_current_a) * m.thermal_resistance_k_per_w
        assert m.thermal.ambient_c + rise == pytest.approx(m.thermal.insulation_limit_c, rel=1e-12)


def test_transfer_function_rejects_bad_load(catalogue):
    with pytest.raises(ValueError):
        catalogue.drive("bl25").transfer_function(float("nan"))
    with pytest.raises(ValueError):
        catalogue.drive("bl25").transfer_function(-1.0)


def _catalogue_with(tmp_path, edit):
    data = yaml.safe_load((config_dir() / "motors.yaml").read_text())
    edit(data)
    path = tmp_path / "motors.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("edit, field, match", [
    (lambda d: d["motors"]["bl25"].pop("rotor_inertia_kg_m2"), "motors.bl25.rotor_inertia_kg_m2", "missing"),
    (lambda d: d["motors"]["bl25"].update(poles=17), "motors.bl25.poles", "even"),
    (lambda d: d["motors"]["bl35"].update(mass_kg=-2.0), "motors.bl35.mass_kg", "> 0"),
    (lambda d: d["motors"]["bl25"]["torque_ripple"][0].pop("amplitude"), "motors.bl25.torque_ripple[0].amplitude",
     "missing"),
    (lambda d: d["amplifier"].update(no_load_poles_hz=[68.0, 3.65]), "amplifier.no_load_poles_hz", "slow pole"),
    (lambda d: d["sensors"].update(isolation_offsets_v=[0.1, 0.2]), "sensors.isolation_offsets_v", "3 numbers"),
    (lambda d: d["sensors"].update(adc_bits="twelve"), "sensors.adc_bits", "integer"),
])
def test_bad_catalogue(tmp_path, edit, field, match):
    path = _catalogue_with(tmp_path, edit)
    with pytest.raises(ParameterError) as err:
        load_catalogue(path)
    assert err.value.field == field and match in str(err.value) and str(path) in str(err.value)


def test_unknown_motor_name(catalogue):
    with pytest.raises(ParameterError, match="unknown motor"):
        catalogue.drive("bl10")
