#!/usr/bin/env bash
# Runs gads-bench on a Slurm cluster: a job array of N shards, then one merge
# job that starts when every shard succeeded (afterok). Prints the job ids.
# See docs/simulation.md, "Running on a cluster (Slurm)".
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

usage() {
  cat <<EOF
usage: $(basename "$0") -o OUT [options] [-- gads-bench arguments...]

Submits deploy/slurm/gads-bench-array.sbatch as a job array of N tasks; task I
runs 'gads-bench ARGS... --shard I/N --out OUT/shard_I'. Then submits
deploy/slurm/gads-bench-merge.sbatch with --dependency=afterok:<array job>, which
runs 'gads-bench merge --out OUT/merged OUT/shard_0 ... OUT/shard_(N-1)'.
OUT must be on a file system that every node sees.

options:
  -o, --out DIR           output folder (required); shard_I/, merged/ and logs/ go there
  -n, --shards N          number of shards = array tasks (default 4)
  -b, --bench PATH        gads-bench binary, as the nodes see it
                          (default: \$GADS_BENCH, else gads-bench on PATH, else
                          build/sim/gads-bench of this checkout)
  -c, --cpus-per-task C   CPUs per shard (default 1); gads-bench gets --jobs C
                          unless the arguments give --jobs
  -p, --partition P       Slurm partition (default: the cluster's default)
  -t, --time T            time limit per shard, in sbatch's format (e.g. 2:00:00)
  -m, --max-parallel M    at most M shards running at once (--array=0-(N-1)%M)
  -r, --rerun LIST        run only these shards of the N (sbatch --array syntax,
                          e.g. 3 or 1,5-6) into an existing OUT, then merge all N
                          again (for shards that failed; implies --force)
  -s, --sbatch-arg ARG    extra argument for both sbatch calls (repeatable),
                          e.g. -s --account=proj -s --qos=normal
  -f, --force             reuse an OUT that already holds shard_*/ or merged/
      --dry-run           print the sbatch commands instead of running them
  -h, --help              this message

Everything after '--' is passed to every shard's gads-bench (not --out/--shard).

stdout: 'array_job=ID', 'merge_job=ID', 'results=OUT/merged/results.md'.

example:
  $(basename "$0") -n 8 -c 4 -o /shared/gads/table1 -- --protocol paper --scenes 200
EOF
}

die() {
  echo "submit.sh: $*" >&2
  exit 2
}

OUT="" SHARDS=4 BENCH="${GADS_BENCH:-}" CPUS=1 PARTITION="" TIME="" MAXPAR="" RERUN="" FORCE=0 DRY=0
EXTRA_SBATCH=()
BENCH_ARGS=()
need() { [ $# -ge 2 ] || die "$1 needs a value (see --help)"; }
while [ $# -gt 0 ]; do
  case $1 in
    -o | --out) need "$@"; OUT=$2; shift 2 ;;
    -n | --shards) need "$@"; SHARDS=$2; shift 2 ;;
    -b | --bench) need "$@"; BENCH=$2; shift 2 ;;
    -c | --cpus-per-task) need "$@"; CPUS=$2; shift 2 ;;
    -p | --partition) need "$@"; PARTITION=$2; shift 2 ;;
    -t | --time) need "$@"; TIME=$2; shift 2 ;;
    -m | --max-parallel) need "$@"; MAXPAR=$2; shift 2 ;;
    -s | --sbatch-arg) need "$@"; EXTRA_SBATCH+=("$2"); shift 2 ;;
    -r | --rerun) need "$@"; RERUN=$2; FORCE=1; shift 2 ;;
    --out=* | --shards=* | --bench=* | --cpus-per-task=* | --partition=* | --time=* | \
      --max-parallel=* | --sbatch-arg=* | --rerun=*)
      opt=${1%%=*} val=${1#*=}
      shift
      set -- "$opt" "$val" "$@"
      ;;
    -f | --force) FORCE=1; shift ;;
    --dry-run) DRY=1; shift ;;
    -h | --help) usage; exit 0 ;;
    --) shift; BENCH_ARGS=("$@"); break ;;
    *) usage >&2; die "unknown option '$1' (gads-bench arguments go after '--')" ;;
  esac
done

[ -n "$OUT" ] || { usage >&2; die "--out is required"; }
[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || die "--shards must be a positive integer, not '$SHARDS'"
[[ $CPUS =~ ^[1-9][0-9]*$ ]] || die "--cpus-per-task must be a positive integer, not '$CPUS'"
[ -z "$MAXPAR" ] || [[ $MAXPAR =~ ^[1-9][0-9]*$ ]] || die "--max-parallel must be a positive integer"
if [ -n "$RERUN" ]; then
  [[ $RERUN =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] || die "--rerun takes ids like 3 or 1,5-6, not '$RERUN'"
  for id in ${RERUN//[,-]/ }; do
    [ "$id" -lt "$SHARDS" ] || die "--rerun: shard $id is not one of the $SHARDS shards (0..$((SHARDS - 1)))"
  done
fi
for a in "${BENCH_ARGS[@]}"; do
  case $a in
    --out | --out=* | --shard | --shard=*) die "'$a' is set by submit.sh; give the folder with -o" ;;
  esac
done
[ "${BENCH_ARGS[0]:-}" != merge ] || die "'merge' is run by the merge job; pass only benchmark options after '--'"
# As many scenes in parallel as a shard has CPUs, unless the arguments say.
has_jobs=0
for a in "${BENCH_ARGS[@]}"; do
  case $a in --jobs | --jobs=*) has_jobs=1 ;; esac
done
[ "$has_jobs" -eq 1 ] || BENCH_ARGS+=(--jobs "$CPUS")

# The binary, as an absolute path (jobs do not start in this shell's folder).
if [ -z "$BENCH" ]; then
  if command -v gads-bench >/dev/null 2>&1; then
    BENCH=gads-bench
  else
    BENCH="$HERE/../../build/sim/gads-bench"
  fi
fi
if [[ $BENCH != */* ]]; then
  resolved=$(command -v "$BENCH" 2>/dev/null) || die "'$BENCH' is not on PATH (give -b PATH)"
  BENCH=$resolved
fi
BENCH=$(realpath -m "$BENCH")
[ -x "$BENCH" ] || [ "$DRY" -eq 1 ] || die "gads-bench binary '$BENCH' is not executable (give -b PATH)"

OUT=$(realpath -m "$OUT")
[ -z "$RERUN" ] || [ -d "$OUT" ] || [ "$DRY" -eq 1 ] || die "--rerun: $OUT does not exist"
if [ "$FORCE" -eq 0 ] && { compgen -G "$OUT/shard_*" >/dev/null || [ -e "$OUT/merged" ]; }; then
  die "$OUT already holds shard_*/ or merged/ of an earlier run (choose a new --out, or --force)"
fi

ARRAY_SCRIPT="$HERE/gads-bench-array.sbatch"
MERGE_SCRIPT="$HERE/gads-bench-merge.sbatch"
RANGE="${RERUN:-0-$((SHARDS - 1))}${MAXPAR:+%$MAXPAR}"

COMMON=(--parsable)
[ -z "$PARTITION" ] || COMMON+=(--partition="$PARTITION")
COMMON+=("${EXTRA_SBATCH[@]}")
# shellcheck disable=SC2054 # the comma is part of --export=ALL,GADS_SHARDS=N
ARRAY_CMD=(sbatch "${COMMON[@]}" --job-name=gads-bench --array="$RANGE" --ntasks=1
  --cpus-per-task="$CPUS" --export=ALL,GADS_SHARDS="$SHARDS" --output="$OUT/logs/shard_%a.log")
[ -z "$TIME" ] || ARRAY_CMD+=(--time="$TIME")
ARRAY_CMD+=("$ARRAY_SCRIPT" "$BENCH" "$OUT" "${BENCH_ARGS[@]}")
# --kill-on-invalid-dep: when a shard fails the merge job is cancelled rather
# than left pending forever with DependencyNeverSatisfied.
merge_cmd() {
  MERGE_CMD=(sbatch "${COMMON[@]}" --job-name=gads-bench-merge --dependency="afterok:$1"
    --kill-on-invalid-dep=yes --ntasks=1 --cpus-per-task=1 --output="$OUT/logs/merge.log"
    "$MERGE_SCRIPT" "$BENCH" "$OUT" "$SHARDS")
}

if [ "$DRY" -eq 1 ]; then
  printf '%q ' "${ARRAY_CMD[@]}"; echo
  merge_cmd '<array job id>'
  printf '%q ' "${MERGE_CMD[@]}"; echo
  exit 0
fi

command -v sbatch >/dev/null 2>&1 || die "sbatch not found (install slurm-client / slurm-wlm)"
# Slurm does not create the folders of --output files; the nodes need them.
mkdir -p "$OUT/logs"

array_job=$("${ARRAY_CMD[@]}")
array_job=${array_job%%;*} # --parsable prints ID or ID;CLUSTER
[[ $array_job =~ ^[0-9]+$ ]] || die "sbatch printed '$array_job', not a job id"
merge_cmd "$array_job"
if ! merge_job=$("${MERGE_CMD[@]}"); then
  echo "submit.sh: the merge job was not accepted; cancelling array job $array_job" >&2
  scancel "$array_job" || true
  exit 1
fi
merge_job=${merge_job%%;*}

echo "array_job=$array_job"
echo "merge_job=$merge_job"
echo "results=$OUT/merged/results.md"
echo "submit.sh: shards $RANGE of $SHARDS in array job $array_job (logs in $OUT/logs/)," \
  "merge job $merge_job after them; watch with: squeue -j $array_job,$merge_job" >&2
