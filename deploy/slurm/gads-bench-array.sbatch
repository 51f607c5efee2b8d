#!/usr/bin/env bash
# One shard of a gads-bench run as one task of a Slurm job array.
#
#   sbatch --array=0-(N-1) gads-bench-array.sbatch GADS_BENCH OUT [gads-bench arguments...]
#
# Task I of N runs `GADS_BENCH ARGS... --shard I/N --out OUT/shard_I` (a
# deterministic I-th of the work; see docs/simulation.md, "Running on a
# cluster (Slurm)"). N is $GADS_SHARDS when set (submit.sh sets it, so that a
# single failed task can be resubmitted alone with --array=I), else the
# array's size $SLURM_ARRAY_TASK_COUNT. Normally started by submit.sh, which
# also queues the merge job; the directives below are defaults that sbatch's
# command line overrides.
#SBATCH --job-name=gads-bench
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=gads-bench-%A_%a.log
set -euo pipefail

usage() {
  echo "usage: sbatch --array=0-(N-1) $0 GADS_BENCH OUT [gads-bench arguments...]" >&2
  exit 2
}
[ $# -ge 2 ] || usage
BENCH=$1 OUT=$2
shift 2

ID=${SLURM_ARRAY_TASK_ID:?not started as a Slurm array task (use sbatch --array=...)}
N=${GADS_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}}
if ! [[ $ID =~ ^[0-9]+$ && $N =~ ^[0-9]+$ ]] || [ "$ID" -ge "$N" ]; then
  echo "gads-bench-array: task id $ID is not a shard of $N (ids are 0..N-1)" >&2
  exit 2
fi

echo "gads-bench-array: job ${SLURM_ARRAY_JOB_ID:-?}_$ID on $(hostname): shard $ID/$N -> $OUT/shard_$ID"
echo "gads-bench-array: the same run unsharded: $BENCH $* --out DIR"
exec "$BENCH" "$@" --shard "$ID/$N" --out "$OUT/shard_$ID"
