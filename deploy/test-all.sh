#!/usr/bin/env bash
# Builds and runs every test GADS has, in stages, and prints how long each took:
#   release  the whole ctest suite on the release build (preset `release`)
#   asan     the whole suite again under AddressSanitizer + UBSan (preset `asan`)
#   tsan     the daemon, mailbox, thread-pool and concurrent-planner tests under
#            ThreadSanitizer (preset `tsan`)
#   fuzz     the libFuzzer targets built with clang (preset `fuzz`), each fuzzed
#            for GADS_FUZZ_SECONDS (default 20) from its seed corpus
# A stage that fails stops the run (nonzero exit). GADS_TEST_STAGES selects
# stages, e.g. GADS_TEST_STAGES="release asan". Run deploy/install-deps.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."

stages=${GADS_TEST_STAGES:-release asan tsan fuzz}
summary=()

# The free space on this checkout's file system: a full sanitizer build takes
# gigabytes, and a build that fills the disk fails in the linker.
free_disk() {
  df -Ph . | awk 'NR == 2 {print $4 " free"}'
}

run_stage() {
  local name=$1; shift
  local t0=$SECONDS
  echo "== test-all: stage ${name} ($(free_disk)) =="
  "$@"
  summary+=("${name}: $((SECONDS - t0)) s")
  echo "== test-all: stage ${name} passed in $((SECONDS - t0)) s ($(free_disk)) =="
}

preset_stage() {
  local preset=$1
  cmake --preset "$preset" && cmake --build --preset "$preset" && ctest --preset "$preset"
}

fuzz_stage() {
  cmake --preset fuzz && cmake --build --preset fuzz
  bash tests/fuzz/run_fuzzers.sh build-fuzz "${GADS_FUZZ_SECONDS:-20}"
}

for s in $stages; do
  case "$s" in
    release|asan|tsan) run_stage "$s" preset_stage "$s" ;;
    fuzz) run_stage fuzz fuzz_stage ;;
    *) echo "test-all: unknown stage '$s' (expected release, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done
printf 'test-all: all stages passed: %s\n' "$(IFS=';'; echo "${summary[*]}")"
printf 'test-all: build trees: %s\n' "$(du -sh build build-asan build-tsan build-fuzz 2>/dev/null | awk '{printf "%s %s; ", $2, $1}')"
