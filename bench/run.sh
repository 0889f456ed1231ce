#!/usr/bin/env bash
# The one entry point for every benchmark: runs bench/*_bench.py in turn, prints one line per
# figure ("name: value unit"), and writes the same figures to bench/results.json.
# Figures are wall-clock measurements on a shared machine: compare ratios, not absolutes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
out="$(mktemp)"
for bench in "$root"/bench/*_bench.py; do
  echo "# $(basename "$bench")" >&2
  # each benchmark on a free domain of the shared pool, away from any test suite's traffic
  python -m ddarm_description.testing python "$bench" | tee -a "$out"
done
python - "$out" "$root/bench/results.json" <<'PY'
import json, re, sys
figures = {}
for line in open(sys.argv[1]):
    m = re.match(r"^(.+?): ([-+0-9.eE]+) ?(.*)$", line.strip())
    if m:
        name, value, unit = m.groups()
        try:
            figures[name] = {"value": float(value), "unit": unit}
        except ValueError:
            pass
json.dump(figures, open(sys.argv[2], "w"), indent=2)
print(f"wrote {len(figures)} figures to {sys.argv[2]}", file=sys.stderr)
PY
rm -f "$out"
