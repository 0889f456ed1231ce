#!/usr/bin/env bash
# Sets up (if needed) and runs the main demo.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
ros2_run() { "$root/install/$1/lib/$1/$2" "${@:3}"; }
ros2_run ddarm_description ddarm_description "${1:-mit_3dof}"
