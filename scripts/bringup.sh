#!/usr/bin/env bash
# Start the whole graph, each node its own process with its own log and PID file in
# $DDARM_RUN_DIR (default runs/current): the simulator, the three servos, the torque estimator and
# the recorder when they are installed, and the commander. Then wait (over DDS, no fixed sleep)
# until every node is up and report readiness; on failure stop what was started and exit 1.
# The servos start in DDARM_SERVO_MODE (default position_accel) following the commander, which holds
# the configuration it measures first: the arm holds where it is. DDARM_SERVO_MODE=passive leaves
# every joint unservoed (the arm sags onto its stops under gravity).
# ROS parameters per node: DDARM_SIM_ARGS, DDARM_SERVO_ARGS, DDARM_COMMANDER_ARGS, DDARM_RECORDER_ARGS
# (words of "-p name:=value" pairs; a mode in DDARM_SERVO_ARGS wins over DDARM_SERVO_MODE).
# DDARM_COMPOSED=1: every node in one process (ddarm_tools composed_graph, one executor, as a ROS 2
# component container hosts nodes), with the same parameters; its log and PID are graph.log/graph.pid;
# its nodes exchange messages in the process (DDARM_INTRA_PROCESS=0: through DDS, as between processes). DDARM_RECORD=0 / DDARM_ESTIMATOR=0 leave the recorder / estimator out. DDARM_READY_TIMEOUT_S
# (default 60). Stop with scripts/stop.sh (same DDARM_RUN_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" >/dev/null
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
export DDARM_RUN_DIR="${DDARM_RUN_DIR:-$root/runs/current}"
mkdir -p "$DDARM_RUN_DIR"
if compgen -G "$DDARM_RUN_DIR/*.pid" > /dev/null; then
  echo "bringup: $DDARM_RUN_DIR has PID files of a running graph; scripts/stop.sh first" >&2; exit 1
fi
if [ "${DDARM_COMPOSED:-0}" = 1 ]; then
  params="$(python -m ddarm_tools.composed bringup-params "$DDARM_RUN_DIR/graph_params.yaml")"
  flags=(--joints ${DDARM_JOINTS:-joint1 joint2 joint3})
  [ "${DDARM_RECORD:-1}" = 1 ] || flags+=(--no-recorder)
  [ "${DDARM_ESTIMATOR:-1}" = 1 ] || flags+=(--no-estimator)
  [ "${DDARM_INTRA_PROCESS:-1}" = 1 ] || flags+=(--no-intra-process)
  "$root/install/ddarm_tools/lib/ddarm_tools/composed_graph" "${flags[@]}" --ros-args --params-file "$params" \
    > "$DDARM_RUN_DIR/graph.log" 2>&1 &
  echo $! > "$DDARM_RUN_DIR/graph.pid"
  echo "composed_graph started: pid $!, log $DDARM_RUN_DIR/graph.log, ROS_DOMAIN_ID=$ROS_DOMAIN_ID"
  if python -m ddarm_control.ros_ready_probe --timeout "${DDARM_READY_TIMEOUT_S:-60}" --pids "$(cat "$DDARM_RUN_DIR/graph.pid")" \
       --publisher /clock /ddarm/commander/references; then
    echo "bringup: graph ready, composed in one process (ROS_DOMAIN_ID=$ROS_DOMAIN_ID, log $DDARM_RUN_DIR/graph.log)"
    exit 0
  fi
  echo "bringup: graph not ready; see $DDARM_RUN_DIR/graph.log; stopping it" >&2
  bash "$root/scripts/stop.sh" >&2 || true
  exit 1
fi
joints=(${DDARM_JOINTS:-joint1 joint2 joint3})
publishers=(/clock /ddarm/commander/references)
nodes=()

recording=0
if [ "${DDARM_RECORD:-1}" = 1 ] && [ -x "$root/install/ddarm_tools/lib/ddarm_tools/recorder_node" ]; then
  recording=1
fi
estimating=0
if [ "${DDARM_ESTIMATOR:-1}" = 1 ] && python -c "import importlib.util as u, sys
sys.exit(u.find_spec('ddarm_torque_estimator.estimator_node') is None)" 2>/dev/null; then
  estimating=1
fi
# who must hear tick 0 before lockstep starts, from the one table of it (ddarm_description.topics)
graph=(/ddarm/commander)
[ $recording = 1 ] && graph+=(/ddarm/recorder)
[ $estimating = 1 ] && graph+=(/ddarm/estimator)
# shellcheck disable=SC2207
sim_args=($(python -m ddarm_description.topics startup-args "${graph[@]}"))
# shellcheck disable=SC2086
bash "$root/scripts/start_sim.sh" --ros-args "${sim_args[@]}" ${DDARM_SIM_ARGS:-}
# shellcheck disable=SC2086
bash "$root/scripts/start_servos.sh" -p "mode:=${DDARM_SERVO_MODE:-position_accel}" ${DDARM_SERVO_ARGS:-}
for j in "${joints[@]}"; do publishers+=("/ddarm/$j/current_command/stamped"); done
if [ $estimating = 1 ]; then
  "$root/install/ddarm_torque_estimator/lib/ddarm_torque_estimator/estimator_node" --ros-args \
    -p use_sim_time:=true > "$DDARM_RUN_DIR/estimator.log" 2>&1 &
  echo $! > "$DDARM_RUN_DIR/estimator.pid"
  echo "estimator_node started: pid $!, log $DDARM_RUN_DIR/estimator.log"
  publishers+=(/ddarm/torque_estimates)
fi
# shellcheck disable=SC2086
bash "$root/scripts/start_commander.sh" ${DDARM_COMMANDER_ARGS:-}
if [ $recording = 1 ]; then
  # shellcheck disable=SC2086
  "$root/install/ddarm_tools/lib/ddarm_tools/recorder_node" --ros-args -p output_dir:="$DDARM_RUN_DIR/bags" \
    ${DDARM_RECORDER_ARGS:-} > "$DDARM_RUN_DIR/recorder.log" 2>&1 &
  echo $! > "$DDARM_RUN_DIR/recorder.pid"
  echo "recorder_node started: pid $!, log $DDARM_RUN_DIR/recorder.log"
  nodes+=(/ddarm/recorder)
fi

pids=()
for f in "$DDARM_RUN_DIR"/*.pid; do pids+=("$(cat "$f")"); done
if python -m ddarm_control.ros_ready_probe --timeout "${DDARM_READY_TIMEOUT_S:-60}" --pids "${pids[@]}" \
     --publisher "${publishers[@]}" --node "${nodes[@]}"; then
  echo "bringup: graph ready (ROS_DOMAIN_ID=$ROS_DOMAIN_ID, logs in $DDARM_RUN_DIR)"
else
  echo "bringup: graph not ready; see the logs in $DDARM_RUN_DIR; stopping it" >&2
  bash "$root/scripts/stop.sh" >&2 || true
  exit 1
fi
