#!/usr/bin/env bash
# The main job on built-in defaults: install what is needed, build, render a
# synthetic clutter scene, write a virtual view and the seed directions, plan
# a 6-DoF grasp on it, then run a few simulated grasp attempts with gadsd and
# gads-sim talking LCM (deploy/run-sim-demo.sh). Prints where every output went.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release > /dev/null
cmake --build --preset release --target gads gadsd gads-sim
GADS=./build/client/gads
OUT=${GADS_DEMO_OUT:-out/demo}
mkdir -p "$OUT"

echo "== synthetic scene"
$GADS synth --out "$OUT/scene" --num-objects 10 --seed 3 --tilt 0.25
IN=(--depth "$OUT/scene/depth.npy" --intrinsics "$OUT/scene/intrinsics.json"
    --camera-pose "$OUT/scene/camera_pose.json")

echo "== gads view (virtual camera at theta=0.8, phi=pi/7)"
$GADS view "${IN[@]}" --theta 0.8 --phi 0.4488 --size 256x256 --out "$OUT/view.png"

echo "== gads seeds (Algorithm 2)"
$GADS seeds "${IN[@]}" --seed 1 --json "$OUT/seeds.json" --vis "$OUT/seeds.png"

echo "== gads plan (GADS: smoothed-normal seeds + CEM)"
$GADS plan "${IN[@]}" --method gads --seed 1 --json "$OUT/plan.json" --vis "$OUT/plan.png"

bash deploy/run-sim-demo.sh "$OUT"

echo
echo "outputs in $OUT/: scene/ (depth.npy, depth.png, intrinsics.json, camera_pose.json),"
echo "  view.png (16-bit mm virtual depth), view.color.png (its colour picture), seeds.json, seeds.png,"
echo "  plan.json, plan.png,"
echo "  sim/ (attempts.json and a picture of every attempt)"
