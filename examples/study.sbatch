#!/bin/bash
# A design study as a Slurm job array: each array task runs one shard (every n-th case), read
# by `microlancet study` from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (and _MIN, so
# --array=1-4 works too). A task that is requeued or rerun resumes its own shard table.
#
#   sbatch --array=0-3 examples/study.sbatch scenes/lumen-study.toml out/lumen-study
#   # when every task has finished:
#   microlancet study merge out/lumen-study.parquet out/lumen-study-shard-*-of-4.parquet
#
#SBATCH --job-name=microlancet-study
#SBATCH --cpus-per-task=2
#SBATCH --output=study-%A_%a.out
set -euo pipefail
STUDY=${1:-scenes/lumen-study.toml}
PREFIX=${2:-recordings/$(basename "$STUDY" .toml)}
BIN=${MICROLANCET:-microlancet}
INDEX=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
mkdir -p "$(dirname "$PREFIX")"
exec "$BIN" study "$STUDY" --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$PREFIX-shard-$INDEX-of-$SLURM_ARRAY_TASK_COUNT.parquet"
