#!/usr/bin/env bash
# Starts a real single-node Slurm on this machine (Debian's slurm-wlm and munge: munged,
# slurmctld and slurmd on localhost, configuration in a temporary folder), submits a batch as a
# job array (`sbatch --array=0-(N-1)`), and checks that the union of the array tasks' outputs is
# the one-process run, bit for bit. Needs root (the daemons); stops them on exit.
# Usage: sudo bash scripts/batch_slurm_check.sh [ISOINK] [SHARDS]   (setup: scripts/setup.sh --slurm)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
isoink=$(realpath "${1:-$root/build/isoink}")
shards=${2:-2}
fail() { echo "batch_slurm_check: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || fail "needs root to start munged, slurmctld and slurmd"
for c in munged slurmctld slurmd sbatch squeue; do
    command -v "$c" >/dev/null || fail "$c not found (bash scripts/setup.sh --slurm installs slurm-wlm and munge)"
done
work=$(mktemp -d /tmp/isoink_slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    sleep 1
    rm -rf "$work"
}
trap cleanup EXIT

# munge: the key Debian's package made, a socket of our own.
[ -s /etc/munge/munge.key ] || mungekey --create --keyfile /etc/munge/munge.key
mkdir -p "$work/munge" && chown munge:munge "$work/munge"
runuser -u munge -- munged --socket "$work/munge/socket" --pid-file "$work/munge/pid" \
    --log-file "$work/munge/log" --seed-file "$work/munge/seed"
pids+=("$(cat "$work/munge/pid")")

host=$(hostname -s)
cpus=$(nproc)
mem=$(($(awk '/MemTotal/{print $2}' /proc/meminfo) / 1024 - 1024))
mkdir -p "$work/state" "$work/spool" "$work/out"
cat >"$work/slurm.conf" <<CONF
ClusterName=isoink
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=batch Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF"
sleep 1
slurmd -f "$SLURM_CONF"
sleep 2
[ -f "$work/slurmctld.pid" ] && pids+=("$(cat "$work/slurmctld.pid")")
[ -f "$work/slurmd.pid" ] && pids+=("$(cat "$work/slurmd.pid")")
for _ in $(seq 30); do
    sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break
    sleep 1
done
sinfo -h -o %T | grep -qE "idle|mixed" ||
    { tail -20 "$work/slurmctld.log" "$work/slurmd.log" >&2 || true; fail "the node did not come up (logs above)"; }

/usr/bin/python3 - "$root/data/scenes/demo.json" "$work/scene.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["image"].update({"width": 96, "height": 96, "samples": 1})
s.pop("output", None)
json.dump(s, open(sys.argv[2], "w"))
PY
grid=(--grid "camera.orbit.azimuth_deg=0,60,120,180,240,300" --grid "surfaces[0].isovalue=25,35")
"$isoink" batch "$work/scene.json" "${grid[@]}" -o "$work/one/{index:04d}.png" -q

# The array script of docs/batch.md: the shard comes from Slurm's environment.
cat >"$work/array.sh" <<JOB
#!/bin/bash
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/task_%a.log
"$isoink" batch "$work/scene.json" ${grid[*]@Q} -o "$work/out/{index:04d}.png" --resume -q \\
    --threads "\$SLURM_CPUS_PER_TASK" --summary "$work/summary_\${SLURM_ARRAY_TASK_ID}.json"
JOB
sbatch --wait --parsable "$work/array.sh" >"$work/jobid" ||
    { cat "$work"/task_*.log >&2 || true; fail "the array job failed (task logs above)"; }
one=$(cd "$work/one" && ls *.png | sort)
arrayed=$(cd "$work/out" && ls *.png | sort)
[ "$one" = "$arrayed" ] || fail "the array tasks wrote other files than the one-process run"
for f in $one; do
    cmp -s "$work/one/$f" "$work/out/$f" || fail "$f differs between one process and the Slurm array"
done
# Re-submitting some tasks (as after a node failure): the outputs of the last shard are removed
# and only that task is submitted again, --array=K with --shard-count N; it must render exactly
# that shard's jobs again, and the whole folder must equal the one-process run once more.
last=$((shards - 1))
n=0
for f in $one; do
    [ $((n % shards)) -eq "$last" ] && rm -f "$work/out/$f" "$work/out/$f.job"
    n=$((n + 1))
done
sed -e "s/^#SBATCH --array=.*/#SBATCH --array=$last/" \
    -e "s/--resume -q/--resume -q --shard-count $shards/" "$work/array.sh" >"$work/again.sh"
sbatch --wait --parsable "$work/again.sh" >/dev/null ||
    { cat "$work"/task_*.log >&2 || true; fail "the re-submitted task failed (task logs above)"; }
for f in $one; do
    cmp -s "$work/one/$f" "$work/out/$f" ||
        fail "$f differs from the one-process run after re-submitting task $last alone"
done
again=$(/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['done'], s['skipped'], s['shard']['index'], s['shard']['count'])" "$work/summary_$last.json")
expected="$(( ($(echo "$one" | wc -l) + shards - 1 - last) / shards )) 0 $last $shards"
[ "$again" = "$expected" ] ||
    fail "the re-submitted task $last rendered/skipped/index/count '$again', expected '$expected'"
from=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['shard']['from'])" "$work/summary_0.json")
echo "batch_slurm_check: $(echo "$one" | wc -l) outputs from a $shards-task Slurm array (job $(cat "$work/jobid"), shard from: $from; $(sbatch --version)) equal the one-process run bit for bit, also after re-submitting task $last alone with --shard-count $shards"
