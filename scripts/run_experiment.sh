#!/usr/bin/env bash
# Run one named experiment: bring the graph up, run, record, stop cleanly, analyse.
# Usage: scripts/run_experiment.sh NAME [--short]     (list them: scripts/run_experiment.sh --list)
# Leaves runs/NAME-<time>/ with the bag, metrics.json, plots and report.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
exec "$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools" experiment "$@"
