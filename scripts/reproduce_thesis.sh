#!/usr/bin/env bash
# Reproduce thesis chapter 7: run every experiment at full length, then print
# "quantity | seed value | ours | error % | verdict" and write runs/reproduction/thesis.csv and
# thesis.md. Takes a while (docs/REPRODUCTION.md gives the last run's wall time); progress and an
# estimate of the time left go to stderr. An experiment that fails does not stop the others: its
# rows are in the table as failed, with the reason, and the exit status is 1.
# Arguments go to `ddarm_tools reproduce-thesis` (e.g. experiment names to run only those).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
tools="$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools"
exec "$tools" reproduce-thesis --out "$root/runs" "$@"
