#!/usr/bin/env bash
# Sets up (if needed) and runs every test of the suite. Extra arguments go to pytest.
# Exits non-zero when a test fails or when no test ran (pytest exit code 5).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
set +e
python -m pytest "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "test: no tests were collected; failing" >&2
  exit 1
fi
exit "$rc"
