#!/usr/bin/env bash
# The main demo: set up if needed, print the arm model, bring the whole node graph up in lockstep
# (simulator, three servos, torque estimator, commander, recorder; one process each), let it run a
# minimum-jerk move of the arm for 3 s of simulated time, stop it cleanly, then run the short
# form of the step_pva experiment and point at its report. Outputs go to $DDARM_RUNS (default
# runs/). No step pipes into a reader that may close early (head): under pipefail its writer's
# broken pipe would be the demo's exit status.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
runs="${DDARM_RUNS:-$root/runs}"
echo "== arm model =="
"$root/install/ddarm_description/lib/ddarm_description/ddarm_description" mit_3dof --samples 500

echo "== node graph: a 3 s minimum-jerk move, recorded =="
export DDARM_RUN_DIR="$runs/demo-$(date -u +%Y%m%d-%H%M%S)"
export DDARM_SIM_ARGS="-p duration_s:=3.0"
export DDARM_SERVO_ARGS="-p mode:=position_accel"
export DDARM_COMMANDER_ARGS="-p profile:=minimum_jerk -p start:=immediate -p target:=[0.6,1.9,-0.5]"
trap 'bash "$root/scripts/stop.sh" >/dev/null 2>&1 || true' EXIT
bash "$root/scripts/bringup.sh"
python - "$DDARM_RUN_DIR/sim.log" <<'PY'
import sys, time
log, end = sys.argv[1], time.monotonic() + 600
while "lockstep tick wall time" not in open(log).read():    # the simulator's last line
    if time.monotonic() > end:
        sys.exit(f"demo: the simulator did not reach its duration within 600 s; see {log}")
    time.sleep(0.2)
print(open(log).read().strip().splitlines()[-1])
PY
bash "$root/scripts/stop.sh"
trap - EXIT
bags=("$DDARM_RUN_DIR"/bags/*/)
python - "${bags[0]}" <<'PY'
import json, sys
counts = json.load(open(sys.argv[1] + "counts.json"))
ticks = counts["topics"]["/clock"]["messages"]
print(f"recorded {counts['message_count']} messages on {len(counts['topics'])} topics ({ticks} ticks) "
      f"into {sys.argv[1]}")
PY

echo "== experiment step_pva (short form) =="
"$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools" experiment step_pva --short --out "$runs"
