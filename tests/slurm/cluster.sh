#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the tests: munge and Slurm configured in DIR,
# daemons run as root in the foreground of background jobs, no systemd.
#   cluster.sh start DIR     prints the environment to use (SLURM_CONF=...)
#   cluster.sh stop DIR
# Needs root and Debian's slurm-wlm and munge (exits 77 without them, 1 under CI=true). Memory limits are enforced by polling
# (jobacct_gather/linux with OverMemoryKill): no cgroups needed, so it works in containers.
set -euo pipefail

readonly action="$1"
readonly dir="$(realpath -m "$2")"

stop_cluster() {
  # Jobs first, so that no bake outlives its cluster (slurmstepd would keep it running).
  if [[ -f "$dir/slurm.conf" ]]; then
    SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --user=root 2>/dev/null || true
    sleep 1
  fi
  for pidfile in "$dir"/run/*.pid; do
    [[ -f "$pidfile" ]] || continue
    kill "$(cat "$pidfile")" 2>/dev/null || true
  done
  sleep 1
  for pidfile in "$dir"/run/*.pid; do
    [[ -f "$pidfile" ]] || continue
    kill -9 "$(cat "$pidfile")" 2>/dev/null || true
    rm -f "$pidfile"
  done
}

if [[ "$action" == "stop" ]]; then
  stop_cluster
  exit 0
fi

# shellcheck source=../skip.sh
source "$(dirname "${BASH_SOURCE[0]}")/../skip.sh"
[[ "$(id -u)" -eq 0 ]] || skip "cluster.sh: needs root (slurmd and munged run as root here)"
for tool in munged slurmctld slurmd sbatch squeue scontrol scancel; do
  command -v "$tool" >/dev/null || skip "cluster.sh: $tool not installed (apt-get install slurm-wlm munge)"
done

mkdir -p "$dir"/{run,log,state,spool,munge}
chmod 700 "$dir/munge"
readonly host="$(hostname -s)"
readonly cpus="$(nproc)"
readonly memory_mb="$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))"

# munge: its own key, socket and state; -f because the folders are not owned by a munge user.
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged -f --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed"

cat > "$dir/slurm.conf" <<CONF
ClusterName=radiosity-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd-%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
# Pending jobs are tried every 2 s (defaults: 60 s main loop, 30 s backfill), so a job that waits
# for a cancelled one's memory does not wait out a test's deadline.
SchedulerParameters=sched_interval=2,bf_interval=2
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# A job without --mem gets 1 GiB per CPU, not the whole node, so jobs run side by side.
DefMemPerCPU=1024
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF="$dir/slurm.conf"
slurmctld -c -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1
slurmd -f "$SLURM_CONF" >"$dir/log/slurmd.out" 2>&1
for _ in $(seq 1 60); do
  if sinfo -h -o "%T" 2>/dev/null | grep -qE "^(idle|mixed|allocated)"; then
    echo "SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 1
done
echo "cluster.sh: the node did not become idle; see $dir/log" >&2
sinfo >&2 || true
tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
exit 1
