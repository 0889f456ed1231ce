"""The simulator node's parameters, declared once (docs/INTERFACES.md lists them, generated)."""
from __future__ import annotations

from dataclasses import dataclass

from ddarm_description.parameters import declared

JOINTS = ("joint1", "joint2", "joint3")


@dataclass(frozen=True)
class SimNodeParameters:
    arm: str = declared("mit_3dof", "", "ddarm_description parameter set (name or YAML path)", read_only=True)
    seed: int = declared(0, "", "seed of the one random generator (sensor noise)", 0, 2 ** 31 - 1, read_only=True)
    physics_dt_s: float = declared(2.0e-4, "s", "physics and drive integration step", 1.0e-5, 5.0e-3,
                                   read_only=True)
    steps_per_tick: int = declared(5, "", "physics steps per control tick (tick = steps × physics_dt_s)", 1, 100,
                                   read_only=True)
    mode: str = declared("lockstep", "", "lockstep: wait each tick for every expected servo; realtime: pace "
                                         "to the wall clock with the latest commands",
                         choices=("lockstep", "realtime"), read_only=True)
    speed_factor: float = declared(1.0, "", "real-time mode: simulated seconds per wall second", 0.0, 100.0,
                                   minimum_open=True)
    lockstep_timeout_s: float = declared(1.0, "s", "lockstep: wall time to wait for a servo's command before "
                                                   "faulting it (it then holds its last command)",
                                         0.0, 600.0, minimum_open=True)
    recorder_window_ticks: int = declared(50, "ticks", "lockstep: no tick more than this many ticks after the newest "
                                                   "/clock a startup listener reports recorded (<node>/clock, the "
                                                   "recorder): a recorder starved of CPU slows the graph instead of "
                                                   "losing messages, as long as the window is under the writers' "
                                                   "keep-last depth (100); 0: do not wait", 0, 100000)
    recorder_timeout_s: float = declared(10.0, "s", "lockstep: wall time to wait for a recorder behind by more than "
                                                    "recorder_window_ticks before going on without it (a stalled "
                                                    "recorder catches up; a dead one must not stop the graph)",
                                         0.0, 3600.0, minimum_open=True)
    startup_timeout_s: float = declared(60.0, "s", "lockstep: wall time to wait at start for the expected "
                                                   "servos to be discovered", 0.0, 3600.0)
    startup_listeners: tuple[str, ...] = declared((), "", "lockstep: fully qualified nodes (e.g. /ddarm/recorder) "
                                                  "that must be subscribed to every simulator topic and to "
                                                  "every /ddarm topic published in the graph before tick 0 "
                                                  "(a recorder of everything); one that reports its readers' "
                                                  "matches on <node>/subscriptions must have matched every "
                                                  "publisher")
    startup_sensor_listeners: tuple[str, ...] = declared((), "", "lockstep: fully qualified nodes (e.g. "
                                                         "/ddarm/estimator) that must be subscribed to "
                                                         "/ddarm/joint_states and /ddarm/phase_currents "
                                                         "before tick 0, and whose readers have matched them "
                                                         "if the node reports it on <node>/subscriptions "
                                                         "(a torque servo waits for the estimate of each tick)")
    startup_state_listeners: tuple[str, ...] = declared((), "", "lockstep: fully qualified nodes (e.g. "
                                                        "/ddarm/commander) that must be subscribed to /clock "
                                                        "and /ddarm/joint_states before tick 0 (servos that "
                                                        "follow the commander wait for its reference of each "
                                                        "tick)")
    expected_joints: tuple[str, ...] = declared(JOINTS, "", "joints whose stamped commands lockstep waits for",
                                                choices=JOINTS)
    passive_joints: tuple[str, ...] = declared((), "", "joints not servoed: bridge disabled, brake released",
                                               choices=JOINTS)
    passive_windings: str = declared("open", "", "windings of the passive joints: open (the current freewheels "
                                                 "out, then no torque) or shorted (every phase closed through the "
                                                 "bridge's low side: dynamic braking, a drag that grows with "
                                                 "speed)", choices=("open", "shorted"))
    locked_joints: tuple[str, ...] = declared((), "", "joints held by the calibration fixture", choices=JOINTS)
    fixture_velocity_deg_s: tuple[float, ...] = declared((0.0, 0.0, 0.0), "deg/s", "speed at which the "
                                                         "fixture turns each locked joint (a dynamometer: "
                                                         "the calibration sweeps rotor angles; 0: held "
                                                         "still)", -90.0, 90.0, length=3)
    payload_kg: float = declared(0.0, "kg", "point payload at the tip", 0.0, 100.0, read_only=True)
    initial_positions_deg: tuple[float, ...] = declared((), "deg", "initial joint angles (empty: mid-range)",
                                                        -360.0, 360.0, read_only=True)
    phase_sequence: str = declared("reversed", "", "motor wiring relative to the resolver count (App. B: reversed)",
                                   choices=("reversed", "forward"), read_only=True)
    commutation_offsets_deg: tuple[float, ...] = declared((0.0, 0.0, 0.0), "deg", "electrical commutation offset "
                                                          "per joint (resolver mounting)", -360.0, 360.0, length=3,
                                                          read_only=True)
    external_torque_nm: tuple[float, ...] = declared((0.0, 0.0, 0.0), "Nm", "constant external torque per joint "
                                                     "(stiffness and calibration experiments)", -2000.0, 2000.0,
                                                     length=3)
    tip_force_n: tuple[float, ...] = declared((0.0, 0.0, 0.0), "N", "constant force at the tip, world frame",
                                              -5000.0, 5000.0, length=3)
    load_start_s: float = declared(0.0, "s", "simulated time from which external_torque_nm and tip_force_n act "
                                              "(a step load at a known tick)", 0.0, 1.0e6)
    absurd_command_factor: float = declared(2.0, "", "a current request beyond this multiple of the motor's "
                                                     "instantaneous current is rejected (the drive clamps "
                                                     "anything below it)", 1.0, 100.0)
    watchdog_timeout_s: float = declared(0.5, "s", "Float64-commanded joints: wall time without a command "
                                                   "after which the drive is disabled and the brake engages",
                                         0.0, 600.0, minimum_open=True)
    status_rate_hz: float = declared(100.0, "Hz", "rate of /ddarm/sim/drive_status (simulated time)", 0.0, 1000.0,
                                     minimum_open=True)
    duration_s: float = declared(0.0, "s", "stop after this simulated time (0: run until shut down)", 0.0, 1.0e6)
    progress_period_s: float = declared(10.0, "s", "wall time between the log lines `progress: <t> s of <duration> "
                                                   "s simulated` (the experiment runner follows them; 0: none)",
                                        0.0, 3600.0)
    gui: bool = declared(False, "", "PyBullet GUI instead of DIRECT", read_only=True)

    def validate(self) -> str | None:
        for name in ("expected_joints", "passive_joints", "locked_joints"):
            values = getattr(self, name)
            if len(set(values)) != len(values):
                return f"{name} lists a joint twice: {list(values)}"
        both = set(self.expected_joints) & set(self.passive_joints)
        if both:
            return f"a passive joint cannot be an expected (servoed) joint: {sorted(both)}"
        if self.initial_positions_deg and len(self.initial_positions_deg) != len(JOINTS):
            return f"initial_positions_deg needs {len(JOINTS)} values (or none), got {len(self.initial_positions_deg)}"
        return None
