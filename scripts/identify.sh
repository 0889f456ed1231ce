#!/usr/bin/env bash
# Fit the identified MIT arm: run the fit experiments on mit_3dof, fit each unknown to its declared
# fit row (ddarm_tools/config/thesis_roles.yaml), write ddarm_description/config/mit_3dof_identified.yaml
# with its provenance and the estimator's calibration of it, then reinstall (docs/IDENTIFICATION.md).
# Arguments go to `ddarm_tools identify` (e.g. --only pv_speed, --short, --composed).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
cd "$root"
# runs/ relative to the root: the calibration it ships names its run's set inside the repository
"$root/install/ddarm_tools/lib/ddarm_tools/ddarm_tools" identify --out runs/identify "$@"
bash "$root/scripts/setup.sh" >/dev/null
