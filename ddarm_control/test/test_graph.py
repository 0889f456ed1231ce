"""Closed loop over real DDS: the simulator, three servos and the commander as separate processes in
lockstep, brought up by scripts/bringup.sh and stopped by scripts/stop.sh."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from control_graph_kit import ROOT, RosSide, reserved_domain, ros_env
from sensor_msgs.msg import JointState

from ddarm_control.plant import step_metrics
from ddarm_description import load_arm
from ddarm_description.ros_node import QOS, stamp_ns

pytestmark = pytest.mark.integration
DOMAIN = reserved_domain()
STEP_RAD = 2.0e-3
"""21 counts of the 16-bit resolver (96 µrad each), so the ±5 % band is a resolvable count; at the
core's 0.5 mrad (5 counts) the band is below one count and the held position dithers out of it."""
STEP_AT_S = 0.3
"""The step comes after 0.3 s of holding (App. C file playback: two rows)."""
DURATION_S = STEP_AT_S + 0.25


def run_step(tmp: Path, mode: str) -> tuple[np.ndarray, np.ndarray, dict[str, str]]:
    """A STEP_RAD step of joint2's reference at STEP_AT_S, servos in ``mode``; (t, true q2, logs)."""
    q0 = load_arm("mit_3dof").nominal_configuration()
    target = q0 + [0.0, STEP_RAD, 0.0]
    run_dir = tmp / mode
    ref = tmp / "step.csv"
    ref.write_text("\n".join(",".join(repr(float(v)) for v in q) for q in (q0, target)) + "\n")
    env = dict(ros_env(DOMAIN), DDARM_RUN_DIR=str(run_dir), DDARM_RECORD="0", DDARM_ESTIMATOR="0",
               # the sim starts only once the test's reader is subscribed to every sim topic
               DDARM_SIM_ARGS=f"-p duration_s:={DURATION_S} -p startup_listeners:=[/ddarm_test]",
               DDARM_SERVO_ARGS=f"-p mode:={mode}",
               DDARM_COMMANDER_ARGS=f"-p profile:=file -p start:=immediate -p reference_file:={ref} "
                                    f"-p dwell_s:={STEP_AT_S} -p loops:=1")
    side = RosSide(DOMAIN)
    samples: dict[int, float] = {}
    side.node.create_subscription(JointState, "/ddarm/sim/true_joint_states",
                                  lambda m: samples.__setitem__(stamp_ns(m.header.stamp), m.position[1]), QOS)
    try:
        up = subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, capture_output=True, text=True,
                            timeout=120)
        assert up.returncode == 0, up.stdout + up.stderr
        n = round(DURATION_S * 1000)
        assert side.spin_until(lambda: len(samples) >= n - 1 or "reached duration_s" in
                               (run_dir / "sim.log").read_text(), 120.0)
        side.spin_until(lambda: len(samples) >= n, 2.0)
    finally:
        down = subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, capture_output=True, text=True,
                              timeout=60)
        side.close()
    assert down.returncode == 0, down.stdout + down.stderr
    logs = {p.stem: p.read_text() for p in run_dir.glob("*.log")}
    assert not list(run_dir.glob("*.pid")), "stop.sh removes the PID files"
    ks = sorted(samples)
    # every tick was received: the sim waited for the reader
    assert len(ks) >= round(DURATION_S * 1000) - 1, len(ks)
    return np.array(ks) * 1e-9, np.array([samples[k] for k in ks]), logs


def test_pva_steps_faster_and_better_damped_than_pv(tmp_path):
    q0 = load_arm("mit_3dof").nominal_configuration()
    metrics = {}
    for mode in ("position", "position_accel"):
        t, q2, logs = run_step(tmp_path, mode)
        assert "lockstep" in logs["sim"] and "no command stamped" not in logs["sim"], logs["sim"]
        metrics[mode] = step_metrics(t, q2, q0[1], STEP_RAD, STEP_AT_S, settle_band=0.05)
    pv, pva = metrics["position"], metrics["position_accel"]
    # settles: within ±5 % of the step by 0.1 s (PVA measured 17 ms, PV 37 ms on this graph)
    assert pv.settling_s <= 0.1 and pva.settling_s <= 0.1, metrics
    # the thesis's qualitative result, with margins: PVA markedly faster to settle (measured 2.2×;
    # required 1.4×) and better damped (overshoot measured 1.9 % vs 10 %; required half of PV's).
    # The 50 % delay is not a discriminator at 2 mrad: both laws reach the current clamp beyond
    # e_lin (0.8 mrad for PVA) and are slew-limited (CONTROL.md §2); PVA must only not be slower.
    assert pva.settling_s <= 0.7 * pv.settling_s, metrics
    assert pva.overshoot_fraction <= 0.5 * pv.overshoot_fraction, metrics
    assert pva.delay_s <= pv.delay_s, metrics


def readme_goal_snippet() -> str:
    """The README's Python goal command (so the README's first-contact path stays true)."""
    text = (ROOT / "README.md").read_text()
    code = re.search(r'the same goal from Python: `python -c "(.+?)"`', text, re.S).group(1)
    return " ".join(code.split())


def test_bringup_holds_the_arm_and_a_goal_moves_a_joint(tmp_path):
    """Bring-up with its defaults: the arm holds (it used to start passive and sag, joint 2 from
    1.571 to 0.349 rad); the README's goal command then moves joint 2 to 1.8 rad."""
    run_dir = tmp_path / "graph"
    # bring-up's defaults, except that the sim waits for this test's reader: without it the reader can
    # match after the first second under load and hear none of it (CI stop 16)
    env = dict(ros_env(DOMAIN), DDARM_RUN_DIR=str(run_dir), DDARM_RECORD="0", DDARM_ESTIMATOR="0",
               DDARM_SIM_ARGS="-p startup_listeners:=[/ddarm_test]")
    side = RosSide(DOMAIN)
    q2: dict[int, float] = {}
    side.node.create_subscription(JointState, "/ddarm/sim/true_joint_states",
                                  lambda m: q2.__setitem__(stamp_ns(m.header.stamp), m.position[1]), QOS)
    start = load_arm("mit_3dof").nominal_configuration()[1]
    try:
        up = subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, capture_output=True, text=True,
                            timeout=120)
        assert up.returncode == 0, up.stdout + up.stderr
        assert side.spin_until(lambda: len(q2) > 1000, 120.0), len(q2)
        # every node takes /clock once: a second reader (use_sim_time's) is one more delivery a tick
        readers = [(i.node_namespace, i.node_name) for i in side.node.get_subscriptions_info_by_topic("/clock")]
        assert ("/ddarm", "commander") in readers and len(readers) == len(set(readers)), readers
        # held: PVA keeps joint 2 within 0.5 mrad of where it started over the first second
        held = np.array([q2[k] for k in sorted(q2) if k <= 1_000_000_000])
        assert np.max(np.abs(held - start)) < 5e-4, np.max(np.abs(held - start))
        goal = subprocess.run([sys.executable, "-c", readme_goal_snippet()], env=env, capture_output=True,
                              text=True, timeout=60)
        assert goal.returncode == 0, goal.stderr
        assert side.spin_until(lambda: abs(q2[max(q2)] - 1.8) < 2e-3, 120.0), q2[max(q2)]
    finally:
        down = subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, capture_output=True, text=True,
                              timeout=60)
        side.close()
    assert down.returncode == 0, down.stdout + down.stderr
    assert "goal [" in (run_dir / "commander.log").read_text()
