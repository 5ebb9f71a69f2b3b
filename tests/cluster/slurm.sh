#!/bin/bash
# Opt-in, outside `cargo test`: a real one-node Slurm cluster on localhost runs a design study
# as a 4-task job array; the merged shards must equal a local run of the same study row for row.
#
#   cargo build --release && sudo tests/cluster/slurm.sh [STUDY.toml]
#
# Needs root and a Debian mirror (installs slurm-wlm and munge, about 90 s, if absent). Runs the
# daemons as plain processes (no systemd), in a scratch folder, and stops them at the end.
# Environment: MICROLANCET (the binary; default $CARGO_TARGET_DIR or target/, release),
# SLURM_PORT_BASE (default 16817). Exit 0 when the tables are equal.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
STUDY=$(realpath "${1:-$ROOT/scenes/lumen-study.toml}")
BIN=$(realpath "${MICROLANCET:-${CARGO_TARGET_DIR:-$ROOT/target}/release/microlancet}")
PORT=${SLURM_PORT_BASE:-16817}
WORK=$(mktemp -d /tmp/microlancet-slurm.XXXXXX)
HOST=$(hostname -s)
PIDS=()

log() { echo "[slurm.sh] $*"; }
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for f in "$WORK"/slurmctld.pid "$WORK"/slurmd.pid /run/munge/munged.pid; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
  done
  log "daemons stopped; work folder $WORK"
}
trap cleanup EXIT

[ -x "$BIN" ] || { echo "no binary at $BIN: run cargo build --release (or set MICROLANCET)"; exit 2; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

log "munge"
mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
chmod 400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- munged
fi
munge -n | unmunge | grep -q "STATUS: *Success"

log "slurm.conf for node $HOST ($(nproc) CPUs)"
mkdir -p /etc/slurm "$WORK/state" "$WORK/spool"
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=microlancet
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$HOST CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

log "starting slurmctld and slurmd"
slurmctld
slurmd
for _ in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo

log "local run of $STUDY"
"$BIN" study "$STUDY" --threads "$(nproc)" --out "$WORK/local.parquet" --csv "$WORK/local.csv"

log "submitting a 4-task array"
cat > "$WORK/task.sh" <<TASK
#!/bin/bash
set -euo pipefail
echo "task \$SLURM_ARRAY_TASK_ID of \$SLURM_ARRAY_TASK_COUNT on \$(hostname -s)"
exec "$BIN" study "$STUDY" --threads 1 --out "$WORK/shard-\$SLURM_ARRAY_TASK_ID.parquet"
TASK
chmod +x "$WORK/task.sh"
JOB=$(sbatch --parsable --array=0-3 --cpus-per-task=1 --output="$WORK/t_%a.out" "$WORK/task.sh")
log "job $JOB"
START=$(date +%s)
while squeue -h -j "$JOB" 2>/dev/null | grep -q .; do sleep 2; done
log "array finished in $(( $(date +%s) - START )) s"
cat "$WORK"/t_*.out

"$BIN" study merge "$WORK/merged.parquet" "$WORK"/shard-{0,1,2,3}.parquet --csv "$WORK/merged.csv"
if cmp -s "$WORK/local.csv" "$WORK/merged.csv"; then
  log "PASS: merged table of 4 Slurm array tasks equals the local run, row for row ($(($(wc -l < "$WORK/merged.csv") - 1)) cases)"
else
  log "FAIL: the merged table differs from the local run"
  diff "$WORK/local.csv" "$WORK/merged.csv" | head -20
  exit 1
fi
