#!/usr/bin/env bash
# Reproduce thesis chapter 7: run every experiment at full length, then print
# "quantity | seed value | ours | error % | verdict" and write runs/reproduction/thesis.csv and
# thesis.md. Takes a while (23 min on this project's 2-core machine).
# Arguments go to the experiment runs (e.g. experiment names to run only those, before the table).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
tools="$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools"
"$tools" reproduce-thesis --out "$root/runs" "$@" > /dev/null
exec "$tools" reproduce-thesis --out "$root/runs" --table-only
