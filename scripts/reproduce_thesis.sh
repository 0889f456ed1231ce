#!/usr/bin/env bash
# Reproduce thesis chapter 7: run every experiment at full length, the torque-estimator fig. 7-8
# sweep on the simulator, then print "quantity | seed value | ours | error % | verdict" and write
# runs/reproduction/thesis.csv and thesis.md. Takes a while (about half an hour on 2 cores).
# Arguments go to the experiment runs (e.g. experiment names to run only those, before the table).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
tools="$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools"
"$root/install/ddarm_torque_estimator/lib/ddarm_torque_estimator/sim_acceptance" \
  --calibration "$root/install/ddarm_torque_estimator/share/ddarm_torque_estimator/config/calibration_mit_3dof.yaml" \
  --out "$root/runs" > /dev/null
"$tools" reproduce-thesis --out "$root/runs" "$@" > /dev/null
exec "$tools" reproduce-thesis --out "$root/runs" --table-only
