#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests and trying the cluster
# scripts without a cluster (facts: ../shared/reference/CLUSTER_LOCAL.md).
#   scripts/cluster/local_slurm.sh start DIR   # munged + slurmctld + slurmd; prints `export SLURM_CONF=...`
#   scripts/cluster/local_slurm.sh stop DIR
# Needs root (the daemons run as root, munged as the munge user) and the
# Debian packages slurmd, slurmctld, slurm-client and munge (scripts/setup.sh).
set -euo pipefail
cmd="${1:?usage: $0 start|stop DIR}"
dir="$(mkdir -p "${2:?usage: $0 start|stop DIR}" && cd "$2" && pwd)"
conf="$dir/slurm.conf"

stop_pid() {  # stop_pid FILE: TERM, then wait up to 10 s
  [ -f "$1" ] || return 0
  local pid; pid=$(cat "$1")
  kill "$pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
  rm -f "$1"
}

case "$cmd" in
  start)
    for b in munged slurmctld slurmd sbatch sinfo; do
      command -v "$b" >/dev/null || { echo "local_slurm: $b not found (bash scripts/setup.sh installs it)" >&2; exit 2; }
    done
    mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
    # munge: its key, socket and pid in $dir so a system munged is untouched.
    if [ ! -f /etc/munge/munge.key ]; then
      mkdir -p /etc/munge
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
      chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
    fi
    chown munge:munge "$dir/munge"
    socket="$dir/munge/munge.socket"
    su -s /bin/sh munge -c "/usr/sbin/munged --socket=$socket --pid-file=$dir/munge/munged.pid --log-file=$dir/munge/munged.log --seed-file=$dir/munge/munged.seed --force"
    host=$(hostname -s)
    cpus=$(nproc)
    mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
    cat > "$conf" <<CONF
ClusterName=local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    slurmctld -f "$conf"
    slurmd -f "$conf"
    export SLURM_CONF="$conf"
    for _ in $(seq 100); do
      if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
        echo "export SLURM_CONF=$conf"
        exit 0
      fi
      sleep 0.2
    done
    echo "local_slurm: the node did not become idle (logs in $dir/log)" >&2
    sinfo >&2 || true
    exit 1
    ;;
  stop)
    stop_pid "$dir/slurmd.pid"
    stop_pid "$dir/slurmctld.pid"
    stop_pid "$dir/munge/munged.pid"
    ;;
  *) echo "usage: $0 start|stop DIR" >&2; exit 2 ;;
esac
