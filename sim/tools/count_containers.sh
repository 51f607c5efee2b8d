#!/bin/bash
# How many of the frames `gads-sim --frames` wrote into DIR hold a container,
# by gads plan's "scene.containers" (docs/plan-json.md) with CONFIG (optional).
# Each frame is planned on its own: a second sight without its overview.
# Run from the repository root after building (./build/client/gads).
# usage: sim/tools/count_containers.sh DIR [CONFIG]
set -euo pipefail
n=0; k=0
for f in "$1"/*_frame*.npy; do
  s=${f%.npy}
  c=$(./build/client/gads plan --depth "$f" --intrinsics "$s.intr" --camera-pose "${s}_pose.json" ${2:+--config "$2"} --json - 2>/dev/null |
      python3 -c "import json,sys; print(json.load(sys.stdin)['scene']['containers'])")
  n=$((n+1))
  if [ "$c" -gt 0 ]; then k=$((k+1)); fi
done
echo "$1: $k of $n frames with a container"
