#!/usr/bin/env bash
# The simulator core's cost per tick at two commits, measured alternately in one session (a shared
# machine's load drifts; alternating runs see the same drift):
#   bash scripts/setup.sh && bash bench/sim_core_ab.sh OLD_COMMIT [NEW_COMMIT (default: the working tree)] [ROUNDS]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
old="$1"; new="${2:-}"; rounds="${3:-3}"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
tmp="$(mktemp -d)"
trap 'git -C "$root" worktree remove --force "$tmp/old" >/dev/null 2>&1 || true; \
      [ -n "$new" ] && git -C "$root" worktree remove --force "$tmp/new" >/dev/null 2>&1; rm -rf "$tmp"' EXIT
git -C "$root" worktree add -q --detach "$tmp/old" "$old"
new_tree="$root"
if [ -n "$new" ]; then git -C "$root" worktree add -q --detach "$tmp/new" "$new"; new_tree="$tmp/new"; fi
measure='
import sys, time
import numpy as np
from ddarm_sim.simulation import SimConfig, Simulation
with Simulation(SimConfig()) as sim:
    request = np.array([0.5, 0.3, -0.2])
    for _ in range(300):
        sim.sample(); sim.advance(request)
    start = time.perf_counter()
    for _ in range(3000):
        sim.sample(); sim.advance(request)
    print(f"{sys.argv[1]}_tick_cost: {(time.perf_counter() - start) / 3000 * 1e6:.1f} us")
'
for _ in $(seq "$rounds"); do
  PYTHONPATH="$tmp/old/ddarm_sim:$PYTHONPATH" python -c "$measure" sim_core_old 2>/dev/null
  PYTHONPATH="$new_tree/ddarm_sim:$PYTHONPATH" python -c "$measure" sim_core_new 2>/dev/null
done
