#!/usr/bin/env bash
# Start the trajectory commander in the background with its own log and PID file.
# Usage: scripts/start_commander.sh [-p name:=value ...]   (e.g. -p profile:=sine -p start:=immediate)
# Node /ddarm/commander (no use_sim_time: it reads simulated time from /clock itself and needs no ROS
# clock). Logs and PIDs go to $DDARM_RUN_DIR (default runs/current): commander.log, commander.pid.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
run_dir="${DDARM_RUN_DIR:-$root/runs/current}"
mkdir -p "$run_dir"
"$root/install/ddarm_control/lib/ddarm_control/commander_node" --ros-args "$@" \
  > "$run_dir/commander.log" 2>&1 &
echo $! > "$run_dir/commander.pid"
echo "commander_node started: pid $!, log $run_dir/commander.log, ROS_DOMAIN_ID=$ROS_DOMAIN_ID"
