"""One-node winding thermal model and its coupling to the drive: resistance, derating, latched fault."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ddarm_description.motors import load_catalogue
from ddarm_sim.drive import DriveBank, DriveFault, JointDriveConfig
from ddarm_sim.thermal import ThermalBank

CAT = load_catalogue()
MOTORS = [CAT.motor(m) for m in sorted(CAT.motors)]
DT = 2.0e-4


def test_exact_discretisation_matches_the_closed_form_for_any_step():
    """Piecewise-constant power: T(t) = T_inf + (T0 - T_inf) e^{-t/τ} exactly, so 1 step of 3000 s and
    300 steps of 10 s agree with it to rounding (1e-9 K)."""
    power = np.array([400.0, 900.0])
    t0 = np.array([30.0, 80.0])
    coarse = ThermalBank(MOTORS, t0)
    fine = ThermalBank(MOTORS, t0)
    coarse.step(3000.0, power)
    for _ in range(300):
        fine.step(10.0, power)
    tau = np.array([m.thermal.time_constant_s for m in MOTORS])
    r_th = np.array([m.thermal_resistance_k_per_w for m in MOTORS])
    t_inf = np.array([m.thermal.ambient_c for m in MOTORS]) + power * r_th
    want = t_inf + (t0 - t_inf) * np.exp(-3000.0 / tau)
    assert np.abs(coarse.temperature_c - want).max() < 1e-9
    assert np.abs(fine.temperature_c - want).max() < 1e-9


def test_continuous_current_at_ambient_resistance_settles_at_the_insulation_limit():
    """The catalogue sizes R_th so that the continuous current's copper loss (at ambient resistance)
    holds the winding at the insulation limit: after 30 τ the gap is e^{-30} x 130 K, i.e. rounding."""
    bank = ThermalBank(MOTORS)
    power = np.array([m.dissipation_w(m.continuous_current_a) for m in MOTORS])
    for _ in range(30):
        bank.step(max(m.thermal.time_constant_s for m in MOTORS), power)
    assert bank.temperature_c == pytest.approx([m.thermal.insulation_limit_c for m in MOTORS], abs=1e-6)


def test_self_heating_at_continuous_request_derates_and_settles_below_the_fault():
    """Drive at stall, continuous-current request, resistance rising 0.393 %/K: without derating the
    winding would pass fault_c (the copper loss grows with r). The current limit falls linearly to 0 at
    fault_c, so it starts to bind at T* = fault - (fault - derate_start) I_cont/I_inst and the winding
    settles between T* and fault_c, with no fault. Quasi-static co-simulation: 1 s thermal steps,
    each with 25 physics steps (5 ms; the current follows the slowly moving limit
    within the 2.2 ms loop time constant, so the 25-step mean loss is the steady one)."""
    model = CAT.drive("bl25")
    motor = model.motor
    th = motor.thermal
    drive = DriveBank([JointDriveConfig(model)], physics_dt_s=DT)
    drive.set_enabled([True])
    thermal = ThermalBank([motor], [120.0])
    drive.set_winding_temperature_c(thermal.temperature_c)
    request = [motor.continuous_current_a]
    # premise: without derating, the copper loss at fault_c would hold the winding above fault_c
    ka_ki = model.pwm_gain_v_per_v * model.current_feedback_gain_v_per_a
    r_fault = motor.phase_resistance_ohm * (1 + th.resistance_tempco_per_k * (th.fault_c - th.ambient_c))
    p_fault = 1.5 * r_fault * (ka_ki * request[0] / (r_fault + ka_ki)) ** 2
    assert thermal.steady_state_c([p_fault])[0] > th.fault_c
    t_max = 0.0
    for _ in range(6000):
        for _ in range(25):
            drive.step(request, [0.3], [0.0])
        power = drive.drain_mean_dissipation_w()
        temp = thermal.step(1.0, power)
        drive.set_winding_temperature_c(temp)
        t_max = max(t_max, temp[0])
    st = drive.status()
    t_bind = th.fault_c - (th.fault_c - th.derate_start_c) * motor.continuous_current_a / motor.instantaneous_current_a
    assert st.faults == (DriveFault.NONE,)
    assert t_bind < temp[0] < th.fault_c and t_max < th.fault_c
    assert st.current_limit_a[0] < motor.continuous_current_a
    assert st.winding_resistance_ohm[0] == pytest.approx(
        motor.phase_resistance_ohm * (1 + th.resistance_tempco_per_k * (temp[0] - th.ambient_c)), rel=1e-12)
    # settled: the winding sheds what the copper dissipates
    assert temp[0] == pytest.approx(thermal.steady_state_c(power)[0], abs=0.05)


def test_derated_limit_sets_the_steady_current():
    """Inside the derate band the request is clipped at f I_inst, f = (fault - T)/(fault - start); the P
    loop then holds |I| = k_a K_i f I_inst/(r(T) + k_a K_i) at standstill (1e-9 relative)."""
    model = CAT.drive("bl35")
    th = model.motor.thermal
    drive = DriveBank([JointDriveConfig(model)], physics_dt_s=DT)
    drive.set_enabled([True])
    temp = th.derate_start_c + 0.8 * (th.fault_c - th.derate_start_c)
    drive.set_winding_temperature_c([temp])
    st = drive.status()
    assert st.derate_factor[0] == pytest.approx(0.2, rel=1e-12)
    assert st.current_limit_a[0] == pytest.approx(0.2 * model.motor.instantaneous_current_a, rel=1e-12)
    for _ in range(400):
        drive.step([model.motor.instantaneous_current_a], [0.2], [0.0])
    i = drive.phase_currents_a()[0]
    amplitude = math.sqrt(2.0 / 3.0 * float(np.sum(i * i)))
    ka_ki = model.pwm_gain_v_per_v * model.current_feedback_gain_v_per_a
    assert amplitude == pytest.approx(ka_ki * st.current_limit_a[0] / (st.winding_resistance_ohm[0] + ka_ki), rel=1e-9)


def test_over_temperature_fault_latches_until_reset_below_the_limit():
    """Above fault_c: bridge open (currents freewheel to zero within L I/V_bus = 15 ms), brake on; cooling
    alone does not clear it; reset clears it only once the winding is back below fault_c."""
    model = CAT.drive("bl25")
    th = model.motor.thermal
    drive = DriveBank([JointDriveConfig(model)], physics_dt_s=DT)
    drive.set_enabled([True])
    for _ in range(100):
        drive.step([20.0], [0.1], [0.0])
    drive.set_winding_temperature_c([th.fault_c + 0.5])
    st = drive.status()
    assert st.faults == (DriveFault.OVER_TEMPERATURE,) and st.brake_engaged == (True,)
    bound = model.phase_inductance_h * model.motor.instantaneous_current_a / model.amplifier.bus_voltage_v
    for _ in range(int(bound / DT) + 1):
        res = drive.step([20.0], [0.1], [0.0])
    assert np.all(drive.phase_currents_a() == 0.0) and res.motor_torque_nm[0] == 0.0
    drive.reset_faults()
    assert drive.status().faults == (DriveFault.OVER_TEMPERATURE,)
    drive.set_winding_temperature_c([th.ambient_c])
    assert drive.status().faults == (DriveFault.OVER_TEMPERATURE,)
    drive.reset_faults()
    st = drive.status()
    assert st.faults == (DriveFault.NONE,) and st.brake_engaged == (False,)
    assert drive.step([20.0], [0.1], [0.0]).motor_torque_nm[0] > 0.0


def test_bad_inputs_are_rejected():
    bank = ThermalBank(MOTORS)
    for dt, power in [(math.nan, [1.0, 1.0]), (0.0, [1.0, 1.0]), (1.0, [math.nan, 1.0]), (1.0, [-1.0, 1.0]),
                      (1.0, [1.0])]:
        with pytest.raises(ValueError):
            bank.step(dt, power)
    with pytest.raises(ValueError):
        bank.set_temperature_c([math.inf, 25.0])
    with pytest.raises(ValueError):
        bank.set_temperature_c([-300.0, 25.0])
    assert np.all(np.isfinite(bank.temperature_c))
    with pytest.raises(ValueError):
        ThermalBank([])
