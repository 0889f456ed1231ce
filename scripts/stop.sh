#!/usr/bin/env bash
# Stop exactly the processes recorded in $DDARM_RUN_DIR/*.pid (default runs/current): SIGINT to
# each, SIGTERM to those still running after $DDARM_STOP_GRACE_S seconds (default 10), then report.
# A PID is signalled only while its command line is still a ddarm executable (not a recycled PID).
# Exit status 0 when every recorded process has ended, 1 otherwise.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
run_dir="${DDARM_RUN_DIR:-$root/runs/current}"
grace="${DDARM_STOP_GRACE_S:-10}"
shopt -s nullglob
pid_files=("$run_dir"/*.pid)
[ ${#pid_files[@]} -eq 0 ] && { echo "stop: no PID files in $run_dir"; exit 0; }

ours() {  # is $1 still one of our processes (alive, not a zombie, a ddarm command line)?
  [ -r "/proc/$1/cmdline" ] || return 1
  [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != "Z" ] || return 1
  tr '\0' ' ' < "/proc/$1/cmdline" | grep -q -e "$root/install/" -e ddarm
}
declare -A name_of
for f in "${pid_files[@]}"; do
  pid="$(cat "$f")"; name="$(basename "$f" .pid)"
  if ours "$pid"; then name_of[$pid]="$name"; kill -INT "$pid" 2>/dev/null; fi
  rm -f "$f"
done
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
if ! wait_all "$grace"; then
  for pid in "${!name_of[@]}"; do
    if ours "$pid"; then echo "stop: ${name_of[$pid]} (pid $pid) ignored SIGINT for ${grace} s; SIGTERM"; kill -TERM "$pid"; fi
  done
  wait_all 5
fi
status=0
for pid in "${!name_of[@]}"; do
  if ours "$pid"; then echo "stop: ${name_of[$pid]} (pid $pid) still running" >&2; status=1
  else echo "stop: ${name_of[$pid]} (pid $pid) stopped"; fi
done
exit $status
