#!/usr/bin/env bash
# One shard of a suite per task of a Slurm array job.
#
#   sbatch --array=0-(N-1) contrib/slurm/macc-array.sbatch SUITE OUTDIR [macc batch options...]
#
# Task K of N runs `macc batch SUITE --shard K/N --out OUTDIR/shard-K.jsonl --resume`, on the
# task's CPUs. The shards of N tasks together cover the suite once; `--resume` lets a task that
# was requeued or resubmitted continue where it stopped. Merge them with contrib/slurm/merge.sh
# (or `macc report OUTDIR/shard-*.jsonl --suite SUITE`), e.g. in a job submitted with
# `--dependency=afterok:<array job id>`. The macc binary is $MACC, else `macc` on PATH.
#SBATCH --job-name=macc-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=macc-batch-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SUITE OUTDIR [macc batch options...]" >&2
  exit 2
fi
suite=$1
outdir=$2
shift 2
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1)}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=0-(N-1)}"
# The shard index counts from the array's first index, so --array=1-3 works as 0-2 does.
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
count=$SLURM_ARRAY_TASK_COUNT
mkdir -p "$outdir"
exec "${MACC:-macc}" batch "$suite" \
  --shard "$index/$count" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$outdir/shard-$index.jsonl" \
  --resume \
  "$@"
