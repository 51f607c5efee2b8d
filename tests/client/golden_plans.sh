#!/usr/bin/env bash
# Plans stay bit-identical: re-plans a fixed set of inputs (3 synthetic
# scenes x 6 methods, plus the shared real PrimeSense frames when present)
# and compares every plan JSON with the recorded one in
# tests/data/golden_plans/, timing_ms aside. Refactors of the planner must
# keep this green; a deliberate change of the plans re-records them with
#   tests/client/golden_plans.sh GADS_BIN --record
set -euo pipefail
gads="$1"
mode="${2:-check}"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
golden="$root/tests/data/golden_plans"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
real="$root/../shared/data/real-depth/clutter-primesense"

cases=()
for seed in 1 2 3; do
  "$gads" synth --out "$work/synth$seed" --seed "$seed" > /dev/null
  for m in gads cem-random smoothed-normals normal-histogram random top-down; do
    cases+=("synth${seed}_$m|--depth $work/synth$seed/depth.npy --intrinsics $work/synth$seed/intrinsics.json --camera-pose $work/synth$seed/camera_pose.json --method $m")
  done
done
if [ -d "$real" ]; then
  for i in 0 1 2; do
    cases+=("primesense${i}_gads|--depth $real/depth_$i.npy --intrinsics $real/primesense.intr --camera-pose $real/primesense.tf --config $root/deploy/primesense.yaml")
  done
else
  echo "golden_plans: $real absent: real-frame cases skipped"
fi

strip() {  # the plan JSON without its timings, keys sorted
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("timing_ms",None); print(json.dumps(d,sort_keys=True,indent=1))' "$1"
}

fail=0
for c in "${cases[@]}"; do
  name="${c%%|*}"
  args="${c#*|}"
  # shellcheck disable=SC2086
  "$gads" plan $args --json "$work/$name.json" > /dev/null
  if [ "$mode" = "--record" ]; then
    strip "$work/$name.json" > "$golden/$name.json"
  elif [ ! -f "$golden/$name.json" ]; then
    echo "golden_plans: $name: no recorded plan"; fail=1
  elif ! diff -q <(strip "$work/$name.json") "$golden/$name.json" > /dev/null; then
    echo "golden_plans: $name: plan differs from the recorded one:"
    diff <(strip "$work/$name.json") "$golden/$name.json" | head -20
    fail=1
  fi
done
[ "$mode" = "--record" ] && echo "golden_plans: recorded ${#cases[@]} plans in $golden"
if [ "$fail" -ne 0 ]; then exit 1; fi
echo "golden_plans: ${#cases[@]} plans bit-identical to the recorded ones"
