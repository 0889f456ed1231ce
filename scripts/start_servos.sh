#!/usr/bin/env bash
# Start one servo process per joint in the background, each with its own log and PID file.
# Usage: scripts/start_servos.sh [-p name:=value ...]   (ROS parameters given to every servo,
#        e.g. -p mode:=position_accel -p reference_source:=topic)
# Joints: $DDARM_JOINTS (default "joint1 joint2 joint3"). Node /ddarm/<joint>/servo (no use_sim_time:
# a servo answers stamps and needs no ROS clock).
# Logs and PIDs go to $DDARM_RUN_DIR (default runs/current): servo_<joint>.log, servo_<joint>.pid.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
run_dir="${DDARM_RUN_DIR:-$root/runs/current}"
mkdir -p "$run_dir"
for joint in ${DDARM_JOINTS:-joint1 joint2 joint3}; do
  "$root/install/ddarm_control/lib/ddarm_control/servo_node" --ros-args -r __ns:=/ddarm/"$joint" \
    -p joint:="$joint" "$@" > "$run_dir/servo_$joint.log" 2>&1 &
  echo $! > "$run_dir/servo_$joint.pid"
  echo "servo_node $joint started: pid $!, log $run_dir/servo_$joint.log, ROS_DOMAIN_ID=$ROS_DOMAIN_ID"
done
