#!/usr/bin/env bash
# Start the simulator node in the background with its own log and PID file.
# Usage: scripts/start_sim.sh [--ros-args -p name:=value ...]   (e.g. -p mode:=realtime)
# Logs and PIDs go to $DDARM_RUN_DIR (default runs/current): sim.log, sim.pid.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
run_dir="${DDARM_RUN_DIR:-$root/runs/current}"
mkdir -p "$run_dir"
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--ros-args)
"$root/install/ddarm_sim/lib/ddarm_sim/sim_node" "${args[@]}" > "$run_dir/sim.log" 2>&1 &
echo $! > "$run_dir/sim.pid"
echo "sim_node started: pid $(cat "$run_dir/sim.pid"), log $run_dir/sim.log, ROS_DOMAIN_ID=$ROS_DOMAIN_ID"
