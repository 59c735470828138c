#!/usr/bin/env bash
# Merges the shards written by macc-array.sbatch into one report:
#
#   contrib/slurm/merge.sh OUTDIR SUITE [macc report options...]
#
# prints the summary and the runs' provenance, writes OUTDIR/merged.csv and OUTDIR/report.html,
# and exits 1 if a structure of SUITE is in no shard, 2 if two shards disagree or were run with
# different options (see `macc report --help`). The macc binary is $MACC, else `macc` on PATH.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 OUTDIR SUITE [macc report options...]" >&2
  exit 2
fi
outdir=$1
suite=$2
shift 2
shopt -s nullglob
shards=("$outdir"/shard-*.jsonl)
if [ ${#shards[@]} -eq 0 ]; then
  echo "$0: no shard-*.jsonl in $outdir" >&2
  exit 2
fi
exec "${MACC:-macc}" report "${shards[@]}" --suite "$suite" \
  --csv "$outdir/merged.csv" --html "$outdir/report.html" "$@"
