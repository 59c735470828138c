#!/usr/bin/env sh
# Prints the paths of the 36 "anchored" structures: the random structures of dars24-random-200 that
# the published planner solves in published-planner-measured.csv (docs/data.md). The published data
# folder is $MACC_SHARED, else ../shared beside the repository.
# Usage: macc batch $(scripts/anchored36-paths.sh) --world 10x10x5 --out anchored36.jsonl
set -eu
shared=${MACC_SHARED:-$(dirname "$0")/../../shared}
csv=$shared/anchors/published-planner-measured.csv
if [ ! -f "$csv" ]; then
    echo "anchored36-paths.sh: $csv is absent (set MACC_SHARED to the published data folder)" >&2
    exit 2
fi
awk -F, -v dir="$shared/suites/dars24-random-200" \
    'NR > 1 && $2 == "SUCCESS" && $1 ~ /^(random|struct)_/ { print dir "/" $1 ".npy" }' "$csv"
