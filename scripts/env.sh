# Sourced by every ddarm script: the project's venv, the colcon install space, and DDS kept on
# this machine. Callers may preset ROS_DOMAIN_ID; the default keeps interactive use on one domain.
_ddarm_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export DDARM_ROOT="$_ddarm_root"
if [ -f "$DDARM_ROOT/.venv/bin/activate" ]; then
  # shellcheck disable=SC1091
  . "$DDARM_ROOT/.venv/bin/activate"
fi
if [ -f "$DDARM_ROOT/install/setup.bash" ]; then
  # colcon's setup scripts read unset variables; relax nounset while sourcing them.
  _ddarm_nounset=0; case $- in *u*) _ddarm_nounset=1; set +u;; esac
  # shellcheck disable=SC1091
  . "$DDARM_ROOT/install/setup.bash"
  [ "$_ddarm_nounset" = 1 ] && set -u
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# decided where env.sh is first sourced: did the caller choose the domain? (experiment runs hold a
# free one of the shared pool otherwise, docs/EXPERIMENTS.md)
if [ -z "${DDARM_DOMAIN_PRESET:-}" ]; then
  if [ -n "${ROS_DOMAIN_ID:-}" ]; then DDARM_DOMAIN_PRESET=1; else DDARM_DOMAIN_PRESET=0; fi
  export DDARM_DOMAIN_PRESET
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
