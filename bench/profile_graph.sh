#!/usr/bin/env bash
# Where the full graph's CPU goes: py-spy records every node of the graph (scripts/bringup.sh, the
# commander's sine on every joint) for 20 s at 200 Hz, idle excluded, then bench/profile_summary.py
# sorts each node's samples into rclpy's executor (take, convert, dispatch), publishing, message
# construction and the node's own code. Not part of bench/run.sh.
#   bash scripts/setup.sh && source scripts/env.sh
#   python -m ddarm_description.testing bash bench/profile_graph.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
export DDARM_RUN_DIR="$out/run"
export DDARM_COMMANDER_ARGS="-p profile:=sine -p start:=immediate -p amplitude:=[0.3,0.3,0.3] -p frequency_hz:=0.5 -p duration_s:=100000.0"
bash "$root/scripts/bringup.sh" >/dev/null
trap 'bash "$root/scripts/stop.sh" >/dev/null' EXIT
sleep 15
for pid_file in "$DDARM_RUN_DIR"/*.pid; do
  node="$(basename "$pid_file" .pid)"
  py-spy record -p "$(cat "$pid_file")" -d 20 -r 200 -f raw -o "$out/$node.txt" --nonblocking >/dev/null 2>&1 &
done
wait
python "$root/bench/profile_summary.py" "$out"
