#!/usr/bin/env bash
# One-command setup: .venv (Python 3.11) with the pinned requirements, then colcon build into
# install/. Idempotent: each step is skipped when its inputs have not changed since it last ran.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

python_bin="${DDARM_PYTHON:-python3.11}"
command -v "$python_bin" >/dev/null || { echo "setup: $python_bin not found (ddarm needs Python 3.11)" >&2; exit 1; }

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $python_bin"
  "$python_bin" -m venv .venv
fi
touch .venv/COLCON_IGNORE

req_hash="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ "$(cat .venv/.ddarm_requirements 2>/dev/null)" != "$req_hash" ]; then
  echo "setup: installing pinned requirements"
  .venv/bin/python -m pip install --quiet -r requirements.txt
  echo "$req_hash" > .venv/.ddarm_requirements
fi

# The build stamp hashes every file colcon would install, so any edit triggers a rebuild.
src_hash="$(find ddarm_* -type f -not -path '*/__pycache__/*' -not -path '*/test/*' -print0 \
  | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)"
if [ "$(cat install/.ddarm_build 2>/dev/null)" != "$src_hash" ]; then
  echo "setup: colcon build"
  # from a clean install space: colcon leaves the installed copies of deleted files behind
  rm -rf build install
  # shellcheck disable=SC1091
  . .venv/bin/activate
  colcon --log-base log build --base-paths ddarm_* --build-base build --install-base install \
    --event-handlers console_cohesion- summary+ > "$root/.colcon-build.txt" 2>&1 \
    || { cat "$root/.colcon-build.txt" >&2; echo "setup: colcon build failed" >&2; exit 1; }
  echo "$src_hash" > install/.ddarm_build
fi
echo "setup: ready ($root)"
