#!/usr/bin/env bash
# Run every experiment and print "quantity | seed value | ours | error % | verdict"; writes
# runs/reproduction/thesis.csv and thesis.md. Takes a while (every experiment at full length).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
exec "$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools" reproduce-thesis "$@"
