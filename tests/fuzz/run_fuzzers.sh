#!/usr/bin/env bash
# Bounded fuzzing of every libFuzzer target (tests/fuzz/README.md):
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
#
# BUILD_DIR: a build with GADS_BUILD_FUZZERS (cmake --preset fuzz &&
# cmake --build --preset fuzz: build-fuzz). TARGETs: names without _fuzz
# (default: all). For each target, one after the other: replays its
# regression inputs, then fuzzes for SECONDS_PER_TARGET seconds
# (-max_total_time, with dict/<target>.dict when there is one) starting from
# a temporary copy of its seed corpus and regressions, so the repository is
# never modified. Prints one line per
# target (executions, executions per second, corpus size) and exits 1 on the
# first finding, with the reproducer's path and the end of the log; the
# temporary directory is then kept. Extra libFuzzer flags: FUZZ_FLAGS.
# A target takes SECONDS_PER_TARGET plus about 1 s.
set -euo pipefail

usage() { echo "usage: $0 BUILD_DIR SECONDS_PER_TARGET [TARGET...]" >&2; exit 2; }
[ $# -ge 2 ] || usage
build=$1
seconds=$2
shift 2
[[ $seconds =~ ^[1-9][0-9]*$ ]] || usage
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(lcm_frame yaml_config depth_npy depth_png depth_tiff depth_exr intrinsics pose_json
           pose_tf)
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/gads-fuzz.XXXXXX")
keep=0
cleanup() { if [ $keep -eq 0 ]; then rm -rf "$work"; fi; }
trap cleanup EXIT

# "<key>: <value>" of libFuzzer's -print_final_stats, or "?".
stat() { sed -n "s/^stat::$1: *//p" "$2" | tail -1 | grep . || echo "?"; }

finding() {  # target, log, what
  keep=1
  echo "run_fuzzers: FINDING in $1: $3" >&2
  local repro
  repro=$(ls -1 "$work/$1/artifacts/" 2>/dev/null | head -1 || true)
  if [ -n "$repro" ]; then
    echo "run_fuzzers: reproducer: $work/$1/artifacts/$repro" >&2
    echo "run_fuzzers: replay it: $bin $work/$1/artifacts/$repro" >&2
    echo "run_fuzzers: keep it: copy it to $here/regressions/$1/ (README.md)" >&2
  fi
  echo "run_fuzzers: log: $2; its end:" >&2
  tail -n 40 "$2" >&2
  exit 1
}

for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/${t}_fuzz
  [ -x "$bin" ] || { echo "run_fuzzers: $bin not built (cmake --build --preset fuzz)" >&2; exit 2; }
  [ -d "$here/corpus/$t" ] || { echo "run_fuzzers: no corpus $here/corpus/$t" >&2; exit 2; }
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  cp "$here/corpus/$t"/* "$work/$t/corpus/"
  regressions=()
  if [ -d "$here/regressions/$t" ]; then
    while IFS= read -r -d '' f; do regressions+=("$f"); done \
      < <(find "$here/regressions/$t" -maxdepth 1 -type f ! -name '.*' -print0 | sort -z)
  fi
  log=$work/$t/fuzz.log
  if [ ${#regressions[@]} -gt 0 ]; then
    # Given files, libFuzzer runs each once and stops.
    "$bin" "${regressions[@]}" > "$work/$t/regressions.log" 2>&1 ||
      finding "$t" "$work/$t/regressions.log" "a regression input fails again"
    cp "${regressions[@]}" "$work/$t/corpus/"
  fi
  dict=()
  if [ -f "$here/dict/$t.dict" ]; then dict=(-dict="$here/dict/$t.dict"); fi
  # shellcheck disable=SC2086  # FUZZ_FLAGS is a list of flags
  if ! "$bin" -max_total_time="$seconds" -timeout=25 -print_final_stats=1 "${dict[@]}" \
        -artifact_prefix="$work/$t/artifacts/" ${FUZZ_FLAGS:-} "$work/$t/corpus" > "$log" 2>&1; then
    finding "$t" "$log" "the fuzzer stopped on an input (crash, sanitizer report, timeout or out-of-memory)"
  fi
  runs=$(stat number_of_executed_units "$log")
  rate=$(stat average_exec_per_sec "$log")
  corpus=$(find "$work/$t/corpus" -type f | wc -l)
  printf 'run_fuzzers: %-15s ok  %10s executions  %7s exec/s  %5d corpus inputs  (%ss)\n' \
    "$t" "$runs" "$rate" "$corpus" "$seconds"
done
echo "run_fuzzers: ${#targets[@]} targets, no finding"
