#!/usr/bin/env bash
# One shard of a quadplan sweep per array task.
#
#   SPEC=sweep.toml OUT=/scratch/sweep sbatch --array=0-15 --export=ALL sweep.sbatch
#
# Task K of an array of N writes $OUT/shard-K.jsonl, the records of the jobs
# j with j mod N = K (a self-describing file: the spec and its hash, then one
# record per line); merge.sbatch joins them. QUADPLAN names the binary
# (default: quadplan on PATH).
#SBATCH --job-name=quadplan-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${SPEC:?set SPEC to the experiment spec (TOML)}"
: "${OUT:?set OUT to the output folder}"
: "${SLURM_ARRAY_TASK_ID:?submit as an array job (sbatch --array=0-N)}"
mkdir -p "$OUT"
"${QUADPLAN:-quadplan}" reproduce --spec "$SPEC" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --json "$OUT/shard-${SLURM_ARRAY_TASK_ID}.jsonl"
