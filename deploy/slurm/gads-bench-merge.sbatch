#!/usr/bin/env bash
# The merge step of a sharded gads-bench run, queued by submit.sh after the
# array with --dependency=afterok:<array job id>:
#
#   sbatch gads-bench-merge.sbatch GADS_BENCH OUT N
#
# runs `GADS_BENCH merge --out OUT/merged OUT/shard_0 ... OUT/shard_(N-1)`,
# which writes exactly what one unsharded run writes (results.md/csv/json).
# The shard folders are named one by one (not OUT/shard_*), so that a stale
# shard_7 of an earlier, larger run can never slip into the merge.
#SBATCH --job-name=gads-bench-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=gads-bench-merge-%j.log
set -euo pipefail

if [ $# -ne 3 ] || ! [[ $3 =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: sbatch $0 GADS_BENCH OUT N" >&2
  exit 2
fi
BENCH=$1 OUT=$2 N=$3

SHARDS=()
missing=0
for ((i = 0; i < N; i++)); do
  d="$OUT/shard_$i"
  if [ ! -f "$d/results.json" ]; then
    echo "gads-bench-merge: $d/results.json is missing (did array task $i fail?)" >&2
    missing=1
  fi
  SHARDS+=("$d")
done
[ "$missing" -eq 0 ] || exit 1

echo "gads-bench-merge: job ${SLURM_JOB_ID:-?} on $(hostname): $N shards -> $OUT/merged"
"$BENCH" merge --out "$OUT/merged" "${SHARDS[@]}"
echo "gads-bench-merge: results in $OUT/merged/results.md"
