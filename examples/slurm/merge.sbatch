#!/usr/bin/env bash
# Joins the shards of sweep.sbatch once every array task has succeeded:
#
#   jid=$(SPEC=sweep.toml OUT=/scratch/sweep sbatch --parsable --array=0-15 --export=ALL sweep.sbatch)
#   OUT=/scratch/sweep sbatch --dependency=afterok:$jid --export=ALL merge.sbatch
#
# `quadplan merge` checks that every shard comes from the same spec and that
# no job is missing or duplicated, then writes $OUT/merged/records.csv,
# rows.json and rows.csv: the files one unsharded `reproduce --out` writes.
#SBATCH --job-name=quadplan-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j.out
set -euo pipefail
: "${OUT:?set OUT to the output folder of the sweep}"
"${QUADPLAN:-quadplan}" merge "$OUT"/shard-*.jsonl --out "$OUT/merged"
