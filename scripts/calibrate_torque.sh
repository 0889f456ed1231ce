#!/usr/bin/env bash
# Torque-estimator calibration against the simulator, end to end (docs/TORQUE_ESTIMATOR.md §7):
#   1. calibration run (joints locked by the sim's fixture, ± current holds, zero-current samples)
#      recorded as a rosbag2 MCAP bag;
#   2. `calibrate` fits offsets, gains, phase order, commutation offset, Kt± and the ripple and writes
#      the YAML, printing before/after error statistics;
#   3. unless --no-check: the fig. 7-8 sweep and the fig. 7-7 asymmetry study with another seed.
# Usage: scripts/calibrate_torque.sh [--seed N] [--out DIR] [--positions N] [--no-check]
#        [-- extra calibration_run arguments, e.g. --commutation-offsets 0.3 1.1 -0.7]
# The shipped ddarm_torque_estimator/config/calibration_mit_3dof.yaml is the YAML of the default run
# (seed 0, 120 positions, the simulator's default wiring).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seed=0; out="$root/runs/calibration"; positions=120; check=1; extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --positions) positions="$2"; shift 2;;
    --no-check) check=0; shift;;
    --) shift; extra=("$@"); break;;
    *) echo "calibrate_torque: unknown argument $1" >&2; exit 2;;
  esac
done
bash "$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
bin="$root/install/ddarm_tools/lib/ddarm_tools"
mkdir -p "$out"
bag="$out/calibration_run_seed$seed"
yaml="$out/calibration_seed$seed.yaml"
rm -rf "$bag"
"$bin/calibration_run" --output "$bag" --seed "$seed" --positions "$positions" "${extra[@]}"
"$bin/calibrate" "$bag" --output "$yaml"
if [ "$check" = 1 ]; then
  "$bin/sim_acceptance" --calibration "$yaml" --seed $((seed + 1)) "${extra[@]}"
fi
echo "calibrate_torque: calibration in $yaml"
