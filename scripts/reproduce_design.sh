#!/usr/bin/env bash
# Writes the design-analysis seed-vs-ours table to runs/reproduction/design.csv and design.md
# (plus report.md, metrics.json). Exits non-zero if a row the seed supports is not reproduced.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec "$root/install/ddarm_tools/lib/ddarm_tools/ddarm-design" reproduce --out "$root/runs/reproduction" "$@"
