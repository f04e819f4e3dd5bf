#!/usr/bin/env bash
# A real Slurm run on this machine: installs Debian's slurm-wlm and munge if
# needed, starts munged, slurmctld and slurmd on localhost with a minimal
# slurm.conf, submits examples/slurm/sweep.sbatch as a 3-task array and
# merge.sbatch with an afterok dependency, waits, and compares the merged files
# with an unsharded run of the same spec (wall-clock columns aside).
#
#   bash tests/slurm_single_node.sh [path/to/quadplan]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/debug/quadplan}")
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge
fi
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  if [[ -f "$work/munge/munged.pid" ]]; then kill "$(cat "$work/munge/munged.pid")" 2>/dev/null || true; fi
}
trap cleanup EXIT

# munge, as the munge user.
mkdir -p /run/munge /var/log/munge /var/lib/munge /etc/munge
[[ -f /etc/munge/munge.key ]] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; chmod 400 /etc/munge/munge.key; }
chown -R munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  # Started here, so stopped here (by the pid it writes), not by name.
  chmod 755 "$work"
  mkdir -p "$work/munge"
  chown munge:munge "$work/munge"
  su -s /bin/sh munge -c "munged --pid-file=$work/munge/munged.pid"
fi
for _ in $(seq 50); do munge -n 2>/dev/null | unmunge 2>/dev/null | grep -q "STATUS: *Success" && break; sleep 0.1; done
munge -n | unmunge | grep -q "STATUS: *Success"

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=quadplan
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$work/ctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/d.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.5; done
sinfo -h -o %T | grep -q idle || { echo "the node never came up"; cat "$work"/*.log; exit 1; }

# A small sweep: 2 maps x 2 algorithms x 3 seeds = 12 jobs in 3 shards.
cat > "$work/spec.toml" <<SPEC
maps = ["$PWD/maps/map1.toml", "$PWD/maps/map3.toml"]
algorithms = ["pso", "cma-es"]
seeds = 3
agents = 10
iterations = 20
SPEC
out="$work/sweep"
export SPEC="$work/spec.toml" OUT="$out" QUADPLAN="$bin"
cd "$work"
jid=$(sbatch --parsable --array=0-2 --export=ALL "$OLDPWD/examples/slurm/sweep.sbatch")
mid=$(sbatch --parsable --dependency=afterok:"$jid" --export=ALL "$OLDPWD/examples/slurm/merge.sbatch")
for _ in $(seq 600); do
  [[ -z "$(squeue -h -j "$jid,$mid" 2>/dev/null)" ]] && break
  sleep 0.5
done
cd "$OLDPWD"
[[ -f "$out/merged/records.csv" ]] || { echo "no merged output; the jobs said:"; cat "$work"/slurm-*.out 2>/dev/null | tail -40; exit 1; }
"$bin" reproduce --spec "$work/spec.toml" --out "$work/unsharded" 2>/dev/null
strip() { sed 's/,[^,]*$//' "$1"; }
for f in records.csv rows.csv; do
  diff <(strip "$work/unsharded/$f") <(strip "$out/merged/$f") >/dev/null || { echo "$f differs"; exit 1; }
done
diff <(grep -v plan_ms "$work/unsharded/rows.json") <(grep -v plan_ms "$out/merged/rows.json") >/dev/null || { echo "rows.json differs"; exit 1; }
echo "slurm: array $jid (3 tasks) and merge $mid ran; merged output equals the unsharded run ($(($(wc -l <"$out/merged/records.csv") - 1)) records)"
