#!/usr/bin/env bash
# Stop exactly the processes recorded in $DDARM_RUN_DIR/*.pid (default runs/current), in three
# stages: the simulator first (the time master: once it stops nobody waits for anybody), then the
# servos, commander and estimator, then the recorder (so it records everything the others sent).
# Each stage: SIGINT; SIGTERM to those still running after $DDARM_STOP_GRACE_S seconds (default 5;
# every node exits within 2 s of SIGINT); SIGKILL 2 s later. One line per process says how it
# ended. A PID is signalled only while its command line is still a ddarm executable (not a recycled
# PID). Exit status 0 when every process ended on SIGINT or SIGTERM (or had already exited), 1 when
# one had to be killed, 2 when one survived even SIGKILL.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
run_dir="${DDARM_RUN_DIR:-$root/runs/current}"
grace="${DDARM_STOP_GRACE_S:-5}"
term_grace=2
shopt -s nullglob
pid_files=("$run_dir"/*.pid)
[ ${#pid_files[@]} -eq 0 ] && { echo "stop: no PID files in $run_dir"; exit 0; }

ours() {  # is $1 still one of our processes (alive, not a zombie, a ddarm command line)?
  [ -r "/proc/$1/cmdline" ] || return 1
  [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != "Z" ] || return 1
  tr '\0' ' ' < "/proc/$1/cmdline" | grep -e "$root/install/" -e ddarm > /dev/null
}
declare -A name_of how
status=0
stage() {  # stop the processes of the PID files "$@"
  name_of=(); how=()
  local f pid name
  for f in "$@"; do
    pid="$(cat "$f")"; name="$(basename "$f" .pid)"
    if ours "$pid"; then
      name_of[$pid]="$name"; how[$pid]="SIGINT"; kill -INT "$pid" 2>/dev/null
    else
      echo "stop: $name (pid $pid) had already exited"
    fi
    rm -f "$f"
  done
  wait_all "$grace" || escalate SIGTERM "$term_grace" || escalate SIGKILL "$term_grace"
  for pid in "${!name_of[@]}"; do
    if ours "$pid"; then
      echo "stop: ${name_of[$pid]} (pid $pid) survived SIGKILL" >&2; status=2
    elif [ "${how[$pid]}" = SIGKILL ]; then
      echo "stop: ${name_of[$pid]} (pid $pid) killed (SIGKILL)"; [ $status = 0 ] && status=1
    else
      echo "stop: ${name_of[$pid]} (pid $pid) stopped (${how[$pid]})"
    fi
  done
}
wait_all() {  # wait up to $1 s for every remaining PID to end
  local deadline=$((SECONDS + $1))
  while [ $SECONDS -lt $deadline ]; do
    local left=0
    for pid in "${!name_of[@]}"; do ours "$pid" && left=1; done
    [ $left -eq 0 ] && return 0
    sleep 0.1
  done
  return 1
}
escalate() {  # send $1 to every survivor, note it, wait $2 s
  for pid in "${!name_of[@]}"; do
    if ours "$pid"; then
      echo "stop: ${name_of[$pid]} (pid $pid) still running after ${how[$pid]}; sending $1" >&2
      how[$pid]="$1"; kill "-${1#SIG}" "$pid" 2>/dev/null
    fi
  done
  wait_all "$2"
}
first=() middle=() last=()
for f in "${pid_files[@]}"; do
  case "$(basename "$f" .pid)" in
    sim) first+=("$f");;
    recorder) last+=("$f");;
    *) middle+=("$f");;
  esac
done
[ ${#first[@]} -gt 0 ] && stage "${first[@]}"
[ ${#middle[@]} -gt 0 ] && stage "${middle[@]}"
[ ${#last[@]} -gt 0 ] && stage "${last[@]}"
exit $status
