#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The learned quality model's whole pipeline on a tiny run (issue 10,
# docs/learned-model.md): gads-datagen labels a few grasps in the simulator,
# sim/learn/train.py --quick trains, validates and exports, and `gads plan`
# plans with the exported model. Also: a rerun of datagen resumes (writes
# nothing new), and a second datagen run with other options into the same
# folder is refused. Needs the training dependencies
# (deploy/install-train-deps.sh): exits 1 naming them when they are missing.
set -euo pipefail
datagen=$1 gads=$2 src=$3 work=$4
py=/usr/bin/python3
rm -rf "$work" && mkdir -p "$work"
if ! "$py" -c "import torch, onnx, numpy" 2>/dev/null; then
  echo "FAIL: training needs python3-torch, python3-onnx and python3-numpy: bash deploy/install-train-deps.sh" >&2
  exit 1
fi
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. Data: one light scene, one state, two views, 1 + 4 grasps each.
"$datagen" --out "$work/data" --conditions light --scenes 1 --states-per-scene 1 \
  --views-per-scene 2 --random-grasps 4 --seed 7 --no-progress > "$work/datagen.out"
cat "$work/datagen.out"
labels="$work/data/units/light-000.labels.csv"
[ -f "$labels" ] || fail "no $labels"
rows=$(($(wc -l < "$labels") - 1))
[ "$rows" -ge 4 ] || fail "only $rows labels"
head -1 "$labels" | grep -qx "unit,condition,scene,view,source,row,col,angle_bin,depth_bin,analytic_quality,outcome,blocked,target" \
  || fail "labels header: $(head -1 "$labels")"
grep -q "^light-000,light,0,0,best," "$labels" || fail "no best grasp of view 0"
"$py" - "$work/data/units" <<'PY' || fail "arrays"
import sys, numpy as np
d = sys.argv[1]
v = np.load(d + "/light-000.views.npy"); a = np.load(d + "/light-000.analytic.npy")
assert v.dtype == np.float32 and v.ndim == 3 and v.shape[1:] == (256, 256), v.shape
assert a.dtype == np.uint8 and a.shape == (v.shape[0], 64, 64, 16, 16), a.shape
assert (v > 0).mean() > 0.5 and a.max() > 0
PY
# A rerun resumes: the unit is complete, nothing is redone.
"$datagen" --out "$work/data" --conditions light --scenes 1 --states-per-scene 1 \
  --views-per-scene 2 --random-grasps 4 --seed 7 --no-progress | grep -q "(1 already complete), 0 views" \
  || fail "the rerun did not resume"
# Other options into the same folder: refused (exit 2, names datagen.json).
set +e
"$datagen" --out "$work/data" --conditions light --scenes 1 --seed 8 --no-progress > /dev/null 2> "$work/err"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "datagen.json" "$work/err" || fail "other options: rc $rc, $(cat "$work/err")"

# 2. Train, validate, export (quick).
"$py" "$src/sim/learn/train.py" --data "$work/data" --out "$work/train" --quick > "$work/train.out"
tail -3 "$work/train.out"
for f in gads-fcq.onnx gads-fcq.yaml gads-fcq.reference_input.npy gads-fcq.reference_output.npy \
         stats.json validation.json; do
  [ -s "$work/train/$f" ] || fail "train wrote no $f"
done
grep -q "^format: \"\{0,1\}gads-learned-quality-model/1" "$work/train/gads-fcq.yaml" || fail "sidecar format"

# 3. Load and plan with it.
"$gads" synth --out "$work/scene" --seed 3 > /dev/null
printf 'planner:\n  quality_model: learned\n  model_file: %s\n' "$work/train/gads-fcq.onnx" > "$work/learned.yaml"
"$gads" plan --depth "$work/scene/depth.npy" --intrinsics "$work/scene/intrinsics.json" \
  --camera-pose "$work/scene/camera_pose.json" --config "$work/learned.yaml" --json "$work/plan.json" > /dev/null
"$py" - "$work/plan.json" <<'PY' || fail "plan JSON"
import json, sys
p = json.load(open(sys.argv[1]))
assert p["status"] in ("ok", "no_grasp"), p["status"]
if p["status"] == "ok":
    assert 0.0 <= p["grasp"]["quality"] <= 1.0
print("plan:", p["status"])
PY
# A model file that does not exist: exit 2 naming it.
printf 'planner:\n  quality_model: learned\n  model_file: %s\n' "$work/none.onnx" > "$work/missing.yaml"
set +e
"$gads" plan --depth "$work/scene/depth.npy" --intrinsics "$work/scene/intrinsics.json" \
  --config "$work/missing.yaml" --json - > /dev/null 2> "$work/err"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "none.onnx" "$work/err" || fail "missing model: rc $rc, $(cat "$work/err")"
echo "learned pipeline: $rows labels, trained, exported, planned"
