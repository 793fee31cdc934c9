#!/usr/bin/env bash
# Start a real one-node SLURM cluster on this host, without systemd, for tests.
#
#   bash tests/slurm/start-local-slurm.sh      # install (if needed) + start
#   bash tests/slurm/stop-local-slurm.sh       # stop every daemon it started
#
# What it does (idempotent; safe to run again while the cluster is up):
#   1. installs Debian's slurmctld slurmd slurm-client slurmdbd munge mariadb-server
#      unless their binaries are already there (needs root and apt);
#   2. writes /etc/slurm/slurm.conf and /etc/slurm/slurmdbd.conf for this host
#      (one node, all CPUs, ~90% of RAM, partition "debug"), refusing to overwrite
#      files it did not write itself;
#   3. starts munged, a private MariaDB (datadir and TCP port on 127.0.0.1 under the
#      run dir), slurmdbd, slurmctld and slurmd, each in the foreground under setsid,
#      and records "name pid" lines in $RUN_DIR/pids;
#   4. registers cluster, account and user in the accounting database so that
#      `sacct` answers as on a real cluster (the Snakemake SLURM plugin polls it);
#   5. waits until the node is idle and a test job (`sbatch --wrap true`) shows
#      COMPLETED in `sacct`.
# A start that finds no running cluster clears the state a previous one left (saved
# jobs, spool, accounting DB): a cluster killed with its host must not block the next.
#
# Environment:
#   JAMSHEAR_SLURM_DIR      run dir (state, logs, pids)   [/tmp/jamshear-slurm]
#   JAMSHEAR_SLURM_DB_PORT  MariaDB TCP port on 127.0.0.1  [33061]
#   JAMSHEAR_SLURM_ACCOUNT  account created for the user  [jamshear]
#   JAMSHEAR_SLURM_NO_INSTALL=1   fail instead of running apt-get
#
# Logs: $RUN_DIR/log/{slurmctld,slurmd,slurmdbd,munged,mariadb}.log
# Known-good settings here (gVisor/containers): ProctrackType=proctrack/linuxproc,
# TaskPlugin=task/none, MinJobAge well above the plugin's first status check.
set -euo pipefail

RUN_DIR=${JAMSHEAR_SLURM_DIR:-/tmp/jamshear-slurm}
DB_PORT=${JAMSHEAR_SLURM_DB_PORT:-33061}
ACCOUNT=${JAMSHEAR_SLURM_ACCOUNT:-jamshear}
CLUSTER=jamshear
PARTITION=debug
CONF_DIR=/etc/slurm
MARKER="# written by jamshear tests/slurm/start-local-slurm.sh"
PIDS="$RUN_DIR/pids"
LOG="$RUN_DIR/log"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
T0=$(date +%s)

say() { printf '[start-local-slurm %3ss] %s\n' "$(( $(date +%s) - T0 ))" "$*"; }
die() {
  say "ERROR: $*" >&2
  for f in "$LOG"/*.log; do
    [ -f "$f" ] || continue
    echo "----- $f (last 40 lines) -----" >&2
    tail -n 40 "$f" >&2 || true
  done
  exit 1
}

# wait_for SECONDS DESCRIPTION COMMAND...: poll COMMAND every 0.5 s until it succeeds.
wait_for() {
  local timeout=$1 what=$2; shift 2
  local deadline=$(( $(date +%s) + timeout ))
  until "$@" >/dev/null 2>&1; do
    if [ "$(date +%s)" -ge "$deadline" ]; then
      die "timed out after ${timeout}s waiting for $what"
    fi
    sleep 0.5
  done
}

pid_alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }

# --------------------------------------------------------------------------- checks
[ "$(id -u)" -eq 0 ] || die "must run as root (it installs packages and runs slurmd)"
mkdir -p "$RUN_DIR" "$LOG"

# Already up? (every recorded pid alive and the node answers)
if [ -s "$PIDS" ]; then
  all_alive=1
  while read -r _name pid; do pid_alive "$pid" || all_alive=0; done < "$PIDS"
  if [ "$all_alive" = 1 ] && sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    say "already running (pids in $PIDS)"
    exit 0
  fi
  say "stale or partial cluster found; stopping it first"
  bash "$HERE/stop-local-slurm.sh" || true
fi

# --------------------------------------------------------------------------- install
need_install=0
for bin in slurmctld slurmd slurmdbd sbatch sacct sacctmgr munged mariadbd mariadb-install-db; do
  command -v "$bin" >/dev/null 2>&1 || [ -x "/usr/sbin/$bin" ] || need_install=1
done
# the MySQL accounting plugin is a separate package on Debian (pulled in by slurmdbd)
ls /usr/lib/x86_64-linux-gnu/slurm-wlm/accounting_storage_mysql.so >/dev/null 2>&1 \
  || ls /usr/lib/*/slurm-wlm/accounting_storage_mysql.so >/dev/null 2>&1 || need_install=1
if [ "$need_install" = 1 ]; then
  [ "${JAMSHEAR_SLURM_NO_INSTALL:-0}" = 1 ] && die "SLURM packages missing and JAMSHEAR_SLURM_NO_INSTALL=1"
  command -v apt-get >/dev/null || die "apt-get not found: install slurmctld slurmd slurm-client slurmdbd munge mariadb-server yourself"
  say "installing slurmctld slurmd slurm-client slurmdbd munge mariadb-server (apt)"
  # keep package scripts from trying to start services (there is no init system)
  made_policy=0
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
    chmod +x /usr/sbin/policy-rc.d
    made_policy=1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt_ok=0
  for attempt in 1 2 3; do
    if apt-get update -qq >"$LOG/apt.log" 2>&1 \
       && apt-get install -y -qq --no-install-recommends \
            slurmctld slurmd slurm-client slurmdbd munge mariadb-server >>"$LOG/apt.log" 2>&1; then
      apt_ok=1; break
    fi
    say "apt attempt $attempt failed; retrying"; sleep 5
  done
  [ "$made_policy" = 1 ] && rm -f /usr/sbin/policy-rc.d
  [ "$apt_ok" = 1 ] || { tail -n 30 "$LOG/apt.log" >&2; die "apt-get install failed"; }
  say "installed"
else
  say "packages already installed"
fi

# --------------------------------------------------------------------------- config
HOST=$(hostname -s)
NCPU=$(nproc)
MEM_MB=$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
STATE="$RUN_DIR/state"; SPOOL="$RUN_DIR/spool"; DBDATA="$RUN_DIR/mysql"
# Every start begins from an empty cluster. A cluster that ended without
# stop-local-slurm.sh (its host killed, e.g.) leaves jobs "running" in slurmctld's saved
# state: recovered, they hold the node, and a new job pends for ever behind them. Its
# accounting DB goes with it, so that job ids (restarting at 1) are never ambiguous in sacct.
if [ -e "$STATE" ] || [ -e "$SPOOL" ] || [ -e "$DBDATA" ]; then
  rm -rf "$STATE" "$SPOOL" "$DBDATA"
  say "cleared the previous cluster's job state and accounting DB"
fi
mkdir -p "$STATE" "$SPOOL/$HOST" "$CONF_DIR"
# Passwords only guard a database on 127.0.0.1 of a test machine.
DB_PASS=${JAMSHEAR_SLURM_DB_PASS:-jamshear-test}

guard_conf() {  # refuse to overwrite a config file somebody else wrote
  if [ -e "$1" ] && ! grep -qF "$MARKER" "$1"; then
    die "$1 exists and was not written by this script; move it away first"
  fi
}
guard_conf "$CONF_DIR/slurm.conf"
guard_conf "$CONF_DIR/slurmdbd.conf"

cat > "$CONF_DIR/slurm.conf" <<EOF
$MARKER
# One-node test cluster on $HOST; run dir $RUN_DIR.
ClusterName=$CLUSTER
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$STATE
SlurmdSpoolDir=$SPOOL/%n
SlurmctldPidFile=$RUN_DIR/slurmctld.pid
SlurmdPidFile=$RUN_DIR/slurmd.pid
SlurmctldLogFile=$LOG/slurmctld.log
SlurmdLogFile=$LOG/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups in containers/gVisor: track processes via /proc, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
MailProg=/bin/true
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# Keep finished jobs visible to squeue/scontrol far longer than the plugin's first
# status check; sacct (slurmdbd) is the primary source anyway.
MinJobAge=600
ReturnToService=2
SlurmctldTimeout=60
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
Waittime=0
# Accounting through slurmdbd, as on real clusters: sacct must answer.
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=6819
AccountingStorageEnforce=associations
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=30
JobCompType=jobcomp/none
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$NCPU RealMemory=$MEM_MB State=UNKNOWN
PartitionName=$PARTITION Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

cat > "$CONF_DIR/slurmdbd.conf" <<EOF
$MARKER
AuthType=auth/munge
DbdHost=localhost
DbdPort=6819
SlurmUser=root
DebugLevel=info
LogFile=$LOG/slurmdbd.log
PidFile=$RUN_DIR/slurmdbd.pid
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$DB_PORT
StorageUser=slurm
StoragePass=$DB_PASS
StorageLoc=slurm_acct_db
EOF
chmod 600 "$CONF_DIR/slurmdbd.conf"
say "wrote $CONF_DIR/slurm.conf (node $HOST: CPUs=$NCPU RealMemory=$MEM_MB) and slurmdbd.conf"

: > "$PIDS"
# start NAME LOGFILE COMMAND...: run in the foreground of a new session, record the pid
start() {
  local name=$1 logfile=$2; shift 2
  setsid "$@" >>"$logfile" 2>&1 < /dev/null &
  local pid=$!
  echo "$name $pid" >> "$PIDS"
  say "started $name (pid $pid)"
}

# --------------------------------------------------------------------------- munge
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  say "munged already answering; reusing it"
else
  install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
  install -d -o munge -g munge -m 0755 /run/munge
  if [ ! -s /etc/munge/munge.key ]; then
    if command -v mungekey >/dev/null; then
      setpriv --reuid=munge --regid=munge --init-groups mungekey --create --keyfile=/etc/munge/munge.key
    else
      dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    fi
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  rm -f /run/munge/munge.socket.2 /run/munge/munge.socket.2.lock
  start munged "$LOG/munged.log" setpriv --reuid=munge --regid=munge --init-groups \
    /usr/sbin/munged --foreground \
    --log-file="$LOG/munged.log" --force
  wait_for 30 "munged" bash -c 'munge -n | unmunge'
fi

# --------------------------------------------------------------------------- MariaDB
MYSOCK="$RUN_DIR/mysql.sock"
if [ ! -d "$DBDATA/mysql" ]; then
  say "initialising MariaDB datadir $DBDATA"
  mkdir -p "$DBDATA"
  mariadb-install-db --no-defaults --user=root --datadir="$DBDATA" \
    --auth-root-authentication-method=socket --skip-test-db >"$LOG/mariadb-install.log" 2>&1 \
    || { cat "$LOG/mariadb-install.log" >&2; die "mariadb-install-db failed"; }
fi
start mariadb "$LOG/mariadb.log" /usr/sbin/mariadbd --no-defaults --user=root \
  --datadir="$DBDATA" --socket="$MYSOCK" --pid-file="$RUN_DIR/mariadb.pid" \
  --port="$DB_PORT" --bind-address=127.0.0.1 --skip-name-resolve \
  --performance-schema=OFF --innodb-buffer-pool-size=64M --innodb-log-file-size=64M \
  --innodb-lock-wait-timeout=900 --log-error="$LOG/mariadb.log"
wait_for 60 "MariaDB" mariadb-admin --no-defaults --socket="$MYSOCK" -u root ping
mariadb --no-defaults --socket="$MYSOCK" -u root <<EOF
CREATE DATABASE IF NOT EXISTS slurm_acct_db;
CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY '$DB_PASS';
CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY '$DB_PASS';
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';
FLUSH PRIVILEGES;
EOF
say "MariaDB up on 127.0.0.1:$DB_PORT"

# --------------------------------------------------------------------------- slurmdbd
start slurmdbd "$LOG/slurmdbd.log" /usr/sbin/slurmdbd -D
wait_for 90 "slurmdbd" sacctmgr -n list cluster
sacctmgr -i add cluster "$CLUSTER" >/dev/null 2>&1 || true
sacctmgr -i add account "$ACCOUNT" Cluster="$CLUSTER" Description="jamshear tests" \
  Organization=jamshear >/dev/null 2>&1 || true
sacctmgr -i add user "$(id -un)" Account="$ACCOUNT" DefaultAccount="$ACCOUNT" \
  Cluster="$CLUSTER" >/dev/null 2>&1 || true
sacctmgr -n -P list assoc cluster="$CLUSTER" format=account,user | grep -q "^$ACCOUNT|$(id -un)\$" \
  || die "could not register account $ACCOUNT for $(id -un) in slurmdbd"
say "slurmdbd up; cluster $CLUSTER, account $ACCOUNT registered"

# --------------------------------------------------------------------------- slurmctld, slurmd
start slurmctld "$LOG/slurmctld.stdout" /usr/sbin/slurmctld -D -i
wait_for 60 "slurmctld" scontrol ping
start slurmd "$LOG/slurmd.stdout" /usr/sbin/slurmd -D -N "$HOST"
node_idle() { sinfo -h -n "$HOST" -o %T | grep -qE '^(idle|mixed|allocated)$'; }
wait_for 90 "node $HOST to become idle" node_idle
say "node $HOST idle in partition $PARTITION"

# --------------------------------------------------------------------------- smoke job
jobid=$(sbatch --parsable -A "$ACCOUNT" -p "$PARTITION" -t 1 --mem 50 -o /dev/null --wrap true) \
  || die "sbatch failed"
job_done() { sacct -n -X -P -j "$jobid" -o State | grep -qx COMPLETED; }
wait_for 90 "test job $jobid to show COMPLETED in sacct" job_done
say "test job $jobid COMPLETED (sacct works); cluster ready in $(( $(date +%s) - T0 ))s"
