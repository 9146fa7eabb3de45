#!/usr/bin/env bash
# A private single-node Slurm cluster for the tests (the CTest fixture pose_slurm_cluster):
#   cluster.sh start RUN_DIR   munged, slurmctld and slurmd on loopback, all their files in
#                              RUN_DIR/ (created; its slurm.conf is what SLURM_CONF names);
#                              returns once the node takes jobs
#   cluster.sh stop RUN_DIR    cancels every job, shuts the daemons down and stops, by the PIDs
#                              recorded at start, whatever of them is left
#
# RUN_DIR must be short: munged's socket path (RUN_DIR/munge/munge.socket.2) has to fit in a
# Unix socket address (108 bytes). No cgroups, accounting or system configuration are used
# (Debian's slurmctld, slurmd, slurm-client and munge; nothing in /etc is read or written but
# /etc/slurm/plugstack.conf, which the packages ship). Both daemons run as the calling user, so
# it works as root and as an ordinary user.
set -euo pipefail

verb="${1:-}"
run="${2:-}"
if [[ -z "$verb" || -z "$run" ]]; then
  echo "usage: cluster.sh start|stop RUN_DIR" >&2
  exit 2
fi
conf="$run/slurm.conf"
node=pose1

say() { echo "slurm-fixture: $*"; }

# True when PID is alive and runs the daemon named (a PID file can be stale and its number
# reused; only processes this fixture started are ever signalled). Debian installs the
# daemons as alternatives (slurmctld -> slurmctld-wlm), so the resolved path is compared.
is_daemon() {
  local pid="$1" name="$2" exe want
  [[ "$pid" =~ ^[0-9]+$ && -e "/proc/$pid" ]] || return 1
  exe=$(readlink "/proc/$pid/exe" 2>/dev/null) || return 1
  want=$(readlink -f "$(PATH="$PATH:/usr/sbin" command -v "$name")") || return 1
  [[ "${exe% (deleted)}" == "$want" ]]
}

# The PID a daemon was recorded with at start (empty when it was not started).
recorded_pid() { sed -n "s/^$1 //p" "$run/fixture.pids" 2>/dev/null | tail -n 1; }

# Records the PID of the daemon just started (from its own PID file).
record_pid() {
  local name="$1" file="$2"
  for _ in $(seq 50); do
    [[ -s "$file" ]] && break
    sleep 0.1
  done
  echo "$name $(tr -dc '0-9' <"$file")" >>"$run/fixture.pids"
}

# Sends SIGTERM to a recorded daemon, then SIGKILL after 10 s.
stop_daemon() {
  local name="$1" pid
  pid=$(recorded_pid "$name")
  is_daemon "$pid" "$name" || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 100); do
    is_daemon "$pid" "$name" || return 0
    sleep 0.1
  done
  say "$name ($pid) ignored SIGTERM; killing it"
  kill -KILL "$pid" 2>/dev/null || true
}

stop_cluster() {
  if [[ -f "$conf" ]] && is_daemon "$(recorded_pid slurmctld)" slurmctld; then
    export SLURM_CONF="$conf"
    # Running jobs outlive slurmd, so cancel them first and give slurmd a moment to end them.
    timeout 10 scancel --quiet --full --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 50); do
      [[ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ]] && break
      sleep 0.2
    done
    timeout 10 scontrol shutdown >/dev/null 2>&1 || true
  fi
  stop_daemon slurmd
  stop_daemon slurmctld
  stop_daemon munged
}

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Waits up to $2 seconds for the command in $3... to succeed.
wait_for() {
  local what="$1" seconds="$2"
  shift 2
  for _ in $(seq $((seconds * 5))); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  say "$what did not come up in ${seconds} s; its log:"
  return 1
}

start_cluster() {
  for tool in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
    command -v "$tool" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin"
    if ! command -v "$tool" >/dev/null 2>&1; then
      say "'$tool' is missing: run scripts/install-deps.sh (slurmctld slurmd slurm-client munge)" >&2
      exit 1
    fi
  done
  if ((${#run} + 21 >= 108)); then
    say "run folder '$run' is too long for munge's socket path (108 bytes)" >&2
    exit 1
  fi
  if [[ -d "$run" ]]; then
    # Only a folder this script made is reused (and first emptied of an earlier cluster).
    if [[ -n "$(ls -A "$run")" && ! -f "$run/fixture.pids" ]]; then
      say "'$run' exists and is not a fixture run folder; not touching it" >&2
      exit 1
    fi
    stop_cluster
    rm -rf "$run"
  fi
  mkdir -p "$run"
  chmod 0711 "$run"
  : >"$run/fixture.pids"
  # A start that fails half-way stops what it started.
  trap 'say "start failed; stopping what was started"; stop_cluster' EXIT
  mkdir -m 0755 "$run/munge"
  mkdir -m 0700 "$run/ctld" "$run/d"
  local user
  user=$(id -un)

  mungekey -c -k "$run/munge.key"
  chmod 0600 "$run/munge.key"
  munged --socket="$run/munge/munge.socket.2" --key-file="$run/munge.key" --pid-file="$run/munged.pid" \
         --log-file="$run/munged.log" --seed-file="$run/munged.seed"
  record_pid munged "$run/munged.pid"
  wait_for munged 10 munge -n --socket="$run/munge/munge.socket.2" || { cat "$run/munged.log" >&2; exit 1; }

  local ctld_port slurmd_port cpus
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [[ "$slurmd_port" == "$ctld_port" ]]; do slurmd_port=$(free_port); done
  cpus=$(nproc)
  cat >"$conf" <<EOF
# A private single-node cluster (tests/slurm/cluster.sh); loopback only, no cgroups.
ClusterName=pose
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$run/munge/munge.socket.2
StateSaveLocation=$run/ctld
SlurmdSpoolDir=$run/d
SlurmctldPidFile=$run/slurmctld.pid
SlurmdPidFile=$run/slurmd.pid
SlurmctldLogFile=$run/slurmctld.log
SlurmdLogFile=$run/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
KillWait=5
MinJobAge=60
SchedulerParameters=sched_interval=2
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus RealMemory=4096 State=UNKNOWN
PartitionName=pose Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  chmod 0644 "$conf"
  export SLURM_CONF="$conf"
  slurmctld
  record_pid slurmctld "$run/slurmctld.pid"
  wait_for slurmctld 20 scontrol ping || { cat "$run/slurmctld.log" >&2; exit 1; }
  slurmd -N "$node"
  record_pid slurmd "$run/slurmd.pid"
  node_idle() { [[ "$(sinfo -h -n "$node" -o %t 2>/dev/null)" == idle* ]]; }
  wait_for "slurmd ($node idle)" 30 node_idle || { cat "$run/slurmd.log" >&2; sinfo -N -l >&2 || true; exit 1; }
  trap - EXIT
  say "up: SLURM_CONF=$conf (controller 127.0.0.1:$ctld_port, node $node with $cpus CPUs)"
}

case "$verb" in
  start) start_cluster ;;
  stop)
    stop_cluster
    say "stopped (logs in $run)" ;;
  *)
    echo "usage: cluster.sh start|stop RUN_DIR" >&2
    exit 2 ;;
esac
