#!/usr/bin/env bash
# Stop the local test SLURM started by tests/slurm/start-local-slurm.sh.
# Cancels the cluster's remaining jobs, then stops every daemon listed in
# $JAMSHEAR_SLURM_DIR/pids (reverse start order), by pid: SIGTERM, then SIGKILL after
# a grace period. Never kills by name. Safe to run when nothing is running.
# Keeps the run dir (logs, accounting DB, for a look after a failure) unless
# JAMSHEAR_SLURM_PURGE=1; the next start clears the state in it anyway.
set -uo pipefail

RUN_DIR=${JAMSHEAR_SLURM_DIR:-/tmp/jamshear-slurm}
PIDS="$RUN_DIR/pids"
GRACE=${JAMSHEAR_SLURM_STOP_GRACE:-20}

say() { printf '[stop-local-slurm] %s\n' "$*"; }

if [ ! -s "$PIDS" ]; then
  say "nothing recorded in $PIDS; nothing to stop"
  exit 0
fi

alive() { kill -0 "$1" 2>/dev/null; }

# Cancel jobs still in the queue so their slurmstepd processes end with them.
if command -v scancel >/dev/null && scontrol ping >/dev/null 2>&1; then
  if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
    say "cancelling remaining jobs: $(squeue -h -o %i | tr '\n' ' ')"
    squeue -h -o %i | xargs -r scancel -f 2>/dev/null || true
    for _ in $(seq 1 30); do
      [ -z "$(squeue -h -o %i -t R,CG 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
fi

# reverse order: slurmd, slurmctld, slurmdbd, mariadb, munged
mapfile -t entries < <(tac "$PIDS")
for entry in "${entries[@]}"; do
  name=${entry% *}; pid=${entry##* }
  [ -n "$pid" ] || continue
  if ! alive "$pid"; then
    say "$name (pid $pid) already gone"
    continue
  fi
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 1 $((GRACE * 2))); do
    alive "$pid" || break
    sleep 0.5
  done
  if alive "$pid"; then
    say "$name (pid $pid) ignored SIGTERM for ${GRACE}s; sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    sleep 0.5
  fi
  say "stopped $name (pid $pid)"
done
: > "$PIDS"

if [ "${JAMSHEAR_SLURM_PURGE:-0}" = 1 ]; then
  rm -rf "$RUN_DIR"
  say "removed $RUN_DIR"
fi
