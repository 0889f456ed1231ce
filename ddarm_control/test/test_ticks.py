"""The servo's tick assembler, alone: which ticks it answers, when, and with what."""
from __future__ import annotations

import math

from ddarm_control.ticks import REFERENCES, TORQUE_ESTIMATES, Measurement, TickAssembler

MS = 1_000_000


def assembler(*required, stale_periods=5):
    a = TickAssembler(MS, stale_periods, frozenset(required))
    a.ready = True
    return a


def state(k, position=1.0, current=1.0):
    return Measurement(k * MS, position, 0.0, current)


def test_a_tick_is_answered_once_when_every_required_input_of_its_stamp_is_in():
    a = assembler(REFERENCES)
    assert a.joint_state(0, state(0, current=2.0)) == []
    (tick,) = a.offer(REFERENCES, 0, (1.5, 0.1, 0.0))
    assert (tick.stamp_ns, tick.current_amplitude_a, tick.reference, tick.held) == (0, 2.0, (1.5, 0.1, 0.0), ())
    assert a.offer(REFERENCES, 0, (9.0, 0.0, 0.0)) == [], "answered once"
    # inputs of different ticks are never mixed: tick 1's reference does not complete tick 2
    a.offer(REFERENCES, 1 * MS, (1.6, 0.0, 0.0))
    assert a.joint_state(2 * MS, state(2)) == []


def test_a_joint_state_alone_is_a_tick_when_nothing_else_is_required():
    a = assembler()
    (tick,) = a.joint_state(0, state(0, current=2.5))
    assert tick.stamp_ns == 0 and tick.current_amplitude_a == 2.5 and tick.reference is None


def test_a_non_finite_current_amplitude_is_answered_with_the_last_good_one():
    a = assembler()
    a.joint_state(0, state(0, current=2.5))
    (tick,) = a.joint_state(1 * MS, state(1, current=math.nan))
    assert tick.current_amplitude_a == 2.5
    (tick,) = a.joint_state(2 * MS, state(2, current=math.inf))
    assert tick.current_amplitude_a == 2.5
    (tick,) = a.joint_state(3 * MS, state(3, current=0.5))
    assert tick.current_amplitude_a == 0.5


def test_the_newest_tick_is_answered_and_older_ones_dropped():
    a = assembler(REFERENCES)
    a.joint_state(0, state(0))
    a.joint_state(1 * MS, state(1))
    (tick,) = a.offer(REFERENCES, 1 * MS, (1.0, 0.0, 0.0))
    assert tick.stamp_ns == 1 * MS
    assert a.offer(REFERENCES, 0, (1.0, 0.0, 0.0)) == []


def test_a_stopped_reference_is_held_as_its_position_at_rest_after_stale_periods():
    a = assembler(REFERENCES, stale_periods=5)
    a.joint_state(0, state(0))
    a.offer(REFERENCES, 0, (1.5, 0.2, 3.0))
    for k in range(1, 6):                        # within 5 periods: waited for
        assert a.joint_state(k * MS, state(k)) == []
    (tick,) = a.joint_state(6 * MS, state(6))
    assert tick.reference == (1.5, 0.0, 0.0) and tick.held == ((REFERENCES, 6 * MS),)


def test_a_torque_estimate_that_stops_is_none_so_the_servo_holds_but_a_malformed_one_keeps_the_last():
    a = assembler(TORQUE_ESTIMATES, stale_periods=2)
    a.joint_state(0, state(0))
    (tick,) = a.offer(TORQUE_ESTIMATES, 0, 4.0)
    a.joint_state(1 * MS, state(1))
    (tick,) = a.offer(TORQUE_ESTIMATES, 1 * MS, None)
    assert tick.torque_estimate_nm == 4.0, "malformed: the last good one"
    for k in (2, 3):
        assert a.joint_state(k * MS, state(k)) == []
    (tick,) = a.joint_state(4 * MS, state(4))
    assert tick.torque_estimate_nm is None


def test_joint_states_that_stop_leave_the_clock_tick_answered_from_the_old_measurement():
    a = assembler(stale_periods=5)
    a.joint_state(0, state(0, position=0.7, current=1.5))
    assert all(a.clock(k * MS) == [] for k in range(1, 6))
    (tick,) = a.clock(6 * MS)
    assert tick.stamp_ns == 6 * MS and tick.measurement.stamp_ns == 0 and tick.measurement.position_rad == 0.7
    assert tick.current_amplitude_a == 1.5


def test_a_malformed_joint_state_is_still_a_tick_with_a_nan_measurement():
    a = assembler()
    a.joint_state(0, state(0, current=3.0))
    (tick,) = a.joint_state(1 * MS, None)
    assert math.isnan(tick.measurement.position_rad) and tick.current_amplitude_a == 3.0


def test_stamps_going_back_start_over():
    a = assembler(REFERENCES)
    for k in range(3):
        a.joint_state(k * MS, state(k))
        a.offer(REFERENCES, k * MS, (1.0, 0.0, 0.0))
    (tick,) = a.joint_state(0, state(0)) or a.offer(REFERENCES, 0, (1.0, 0.0, 0.0))
    assert tick.stamp_ns == 0 and a.restarts == 1 and a.went_back == (2 * MS, 0)


def test_before_ready_only_the_newest_joint_state_is_kept():
    a = TickAssembler(MS, 5, frozenset({REFERENCES}))
    for k in range(3):
        a.joint_state(k * MS, state(k))
        a.offer(REFERENCES, k * MS, (1.0, 0.0, 0.0))
    a.ready = True
    (tick,) = a.offer(REFERENCES, 2 * MS, (1.0, 0.0, 0.0))
    assert tick.stamp_ns == 2 * MS
