#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for `make slurm-check` and for trying
# eval/slurm/ before a real cluster (docs/eval.md "Running on Slurm").
#
#   scripts/slurm-local.sh up       install slurm-wlm + munge if missing, write the config,
#                                   start munged, slurmctld and slurmd (idempotent)
#   scripts/slurm-local.sh down     stop the three daemons this script started
#   scripts/slurm-local.sh status   daemons, node and queue
#   scripts/slurm-local.sh env      print the `export SLURM_CONF=...` the clients need
#
# Everything lives in one state dir, SLURM_LOCAL_DIR (default /tmp/sirvio-slurm): slurm.conf,
# its own munge key and socket, the controller's state, the spool, pid files and logs. The
# system's /etc/slurm and /etc/munge are not touched, so the clients (sbatch, squeue, ...)
# need SLURM_CONF=$SLURM_LOCAL_DIR/slurm.conf. The daemons are started by hand (no systemd)
# and run as root: this is a test cluster, not a shared one.
set -euo pipefail

STATE=${SLURM_LOCAL_DIR:-/tmp/sirvio-slurm}
CONF=$STATE/slurm.conf
MUNGE_SOCKET=$STATE/munge/munge.socket
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

die() { echo "slurm-local: $*" >&2; exit 1; }

# The pid in FILE, if that process is alive.
alive() { [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# The node line from the machine itself: slurmd -C reports this host's name, CPUs, sockets,
# cores, threads and RealMemory (MB). 512 MB are left to the OS and the daemons.
node_line() {
  local line mem
  line=$(slurmd -C | head -n 1)
  [[ $line == NodeName=* ]] || die "slurmd -C gave no node line: $line"
  mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$line")
  line=${line/RealMemory=$mem/RealMemory=$((mem > 1024 ? mem - 512 : mem))}
  echo "$line NodeAddr=127.0.0.1 State=UNKNOWN"
}

write_conf() {
  local host node
  host=$(hostname -s)
  node=$(node_line)
  local name=${node%% *}
  name=${name#NodeName=}
  cat >"$CONF.new" <<EOF
# Written by scripts/slurm-local.sh for $host; rewritten by every 'up'.
ClusterName=sirvio-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
# No cgroups (no systemd here): processes are tracked through /proc, tasks are not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# Cores and memory are the consumable resources: one shard per core.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=2048
SchedulerType=sched/backfill
# A merge whose shards failed (afterok never satisfiable) is cancelled, not left pending.
DependencyParameters=kill_invalid_depend
# No accounting daemon; finished jobs stay visible to 'scontrol show job' for an hour, and
# every job's end state is appended to jobcomp.txt.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/log/jobcomp.txt
MinJobAge=3600
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
$node
PartitionName=local Nodes=$name Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$CONF.new" "$CONF"
}

start_munged() {
  alive "$STATE/munge/munged.pid" && return 0
  if [[ ! -f $STATE/munge/munge.key ]]; then
    mungekey --create --keyfile="$STATE/munge/munge.key"
  fi
  chmod 0600 "$STATE/munge/munge.key"
  munged --socket="$MUNGE_SOCKET" --key-file="$STATE/munge/munge.key" \
    --pid-file="$STATE/munge/munged.pid" --log-file="$STATE/log/munged.log" \
    --seed-file="$STATE/munge/munged.seed"
}

# Waits up to $2 seconds for the command $1 to succeed.
wait_for() {
  local i
  for ((i = 0; i < $2 * 4; ++i)); do
    if eval "$1" >/dev/null 2>&1; then return 0; fi
    sleep 0.25
  done
  return 1
}

# Stops the daemon whose pid file is $STATE/$1.pid, if it runs.
stop() {
  local pid
  alive "$STATE/$1.pid" || return 0
  pid=$(cat "$STATE/$1.pid")
  kill "$pid"
  wait_for "! kill -0 $pid" 10 || die "$1 (pid $pid) does not stop"
}

up() {
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    bash "$here/install-deps.sh" --slurm
  fi
  mkdir -p "$STATE"/{ctld,spool,log,munge}
  chmod 0755 "$STATE"
  chmod 0755 "$STATE/munge"  # munged requires its socket dir to be searchable by all
  local old=""
  [[ -f $CONF ]] && old=$(cat "$CONF")
  write_conf
  export SLURM_CONF=$CONF
  start_munged
  wait_for "[[ -S $MUNGE_SOCKET ]]" 10 || die "munged did not start (see $STATE/log/munged.log)"
  local changed=0
  [[ $old == "$(cat "$CONF")" ]] || changed=1
  if alive "$STATE/slurmctld.pid" && ((changed == 0)); then :; else
    stop slurmctld
    slurmctld -f "$CONF" || die "slurmctld did not start (see $STATE/log/slurmctld.log)"
  fi
  wait_for "scontrol ping | grep -q UP" 20 ||
    die "slurmctld does not answer (see $STATE/log/slurmctld.log)"
  if alive "$STATE/slurmd.pid" && ((changed == 0)); then :; else
    stop slurmd
    slurmd -f "$CONF" || die "slurmd did not start (see $STATE/log/slurmd.log)"
  fi
  wait_for "sinfo -h -N -o %t | grep -Eq '^(idle|mix|alloc)$'" 30 ||
    die "the node did not come up: $(sinfo -N 2>&1) (see $STATE/log/slurmd.log)"
  echo "slurm-local: up, $(sinfo -h -N -o '%N %c CPUs %m MB %t'); export SLURM_CONF=$CONF"
}

down() {
  local name
  for name in slurmd slurmctld munge/munged; do stop "$name"; done
  echo "slurm-local: down (state and logs kept in $STATE)"
}

status() {
  local name
  for name in munge/munged slurmctld slurmd; do
    if alive "$STATE/$name.pid"; then echo "$name: running (pid $(cat "$STATE/$name.pid"))"
    else echo "$name: not running"; fi
  done
  if [[ -f $CONF ]] && alive "$STATE/slurmctld.pid"; then
    SLURM_CONF=$CONF sinfo -N
    SLURM_CONF=$CONF squeue
  fi
}

root() { [[ $(id -u) -eq 0 ]] || die "must run as root (it starts slurmd, which runs the jobs)"; }
case "${1:-}" in
  up) root; up ;;
  down) root; down ;;
  status) status ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  *) echo "usage: $0 up|down|status|env" >&2; exit 2 ;;
esac
