#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Writes a tiny synthetic dataset in the gads-datagen format (the learned-model
data contract) so that sim/learn/train.py can be run end to end without the
C++ datagen: DIR/datagen.json and DIR/units/<unit>.{views.npy,analytic.npy,
labels.csv}. As gads-datagen, a unit is one scene of one condition, named
<condition>-<scene>: 5 complete units of 3 views (boxes on a plane; scenes
0, 1, 2 train, 4 and 9 validation; dense-002 aims at the held-out "mug"; one
view of light-001 has no labels), one unit without views (header-only
labels.csv) and one incomplete unit (no labels.csv) that training ignores.

The analytic tensor is a made-up rule (boxes are graspable across their short
side, better at shallow depth bins); outcomes are drawn with that quality as
the success probability. Only the format is real."""

import argparse
import csv
import json
import math
import os

import numpy as np

OBJECTS = ["cracker_box", "brick", "book", "tuna_can", "small_cube"]  # "mug": held out
FAILURES = ["closed_on_nothing", "slipped_in_lift", "not_lifted", "pregrasp_collision"]


def make_view(rng, size):
    """A tilted plane at ~0.7 m with 2-3 rotated boxes; returns depth and the
    box list (name, centre, orientation, half sizes, top depth)."""
    v, u = np.mgrid[0:size, 0:size].astype(np.float32)
    depth = (0.70 + 0.0004 * (u - size / 2) + 0.0002 * (v - size / 2)).astype(np.float32)
    owner = np.full((size, size), -1, dtype=np.int64)
    boxes = []
    for i in range(int(rng.integers(2, 4))):
        name = OBJECTS[int(rng.integers(0, len(OBJECTS)))]
        cu, cv = rng.uniform(0.2 * size, 0.8 * size, 2)
        theta = rng.uniform(0, math.pi)
        hl, hw = rng.uniform(0.10 * size, 0.18 * size), rng.uniform(0.04 * size, 0.08 * size)
        top = float(rng.uniform(0.60, 0.66))
        du, dv = u - cu, v - cv
        a = du * math.cos(theta) + dv * math.sin(theta)
        b = -du * math.sin(theta) + dv * math.cos(theta)
        inside = (np.abs(a) <= hl) & (np.abs(b) <= hw) & (top < depth)
        depth[inside] = top
        owner[inside] = len(boxes)
        boxes.append((name, theta, hw, top))
    depth[rng.random((size, size)) < 0.01] = 0.0  # unknown pixels
    return depth, owner, boxes


def analytic_rule(owner, boxes, size, stride, L, K):
    """float quality [h, w, L, K] in [0, 1]."""
    h = w = size // stride
    centre = owner[stride // 2::stride, stride // 2::stride][:h, :w]
    theta = np.array([b[1] for b in boxes] + [0.0])[centre]  # owner -1 -> last entry
    psi = np.arange(L) * math.pi / L
    # closing across the short side: closing axis perpendicular to the long axis
    align = np.abs(np.sin(psi[None, None, :] - theta[:, :, None])) ** 2
    kfac = 1.0 - 0.5 * np.arange(K) / max(K - 1, 1)
    q = align[:, :, :, None] * kfac[None, None, None, :]
    q[q <= 0.15] = 0.0
    q[centre < 0] = 0.0
    return q


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--size", type=int, default=64, help="view side [px], multiple of 4")
    p.add_argument("--angles", type=int, default=4)
    p.add_argument("--depths", type=int, default=3)
    p.add_argument("--views", type=int, default=3, help="views per unit")
    p.add_argument("--labels-per-view", type=int, default=4)
    p.add_argument("--seed", type=int, default=7)
    args = p.parse_args()
    S, L, K = 4, args.angles, args.depths
    if args.size % S:
        raise SystemExit("--size must be a multiple of 4")
    rng = np.random.Generator(np.random.PCG64(args.seed))
    udir = os.path.join(args.out, "units")
    os.makedirs(udir, exist_ok=True)
    meta = {"layout": {"num_angles": L, "num_depths": K, "stride": S},
            "view": {"width": args.size, "height": args.size},
            "depth_offsets": [0.005 * k for k in range(K)], "seed": args.seed,
            "objects": "built-in", "generator": "sim/learn/make_fake_data.py"}
    with open(os.path.join(args.out, "datagen.json"), "w") as f:
        json.dump(meta, f, indent=1)
    # (condition, scene, aims at the held-out "mug", views)
    units = [("light", 0, False, args.views), ("light", 1, False, args.views),
             ("dense", 2, True, args.views), ("light", 4, False, args.views),
             ("dense", 9, False, args.views), ("dense", 5, False, 0),
             ("light", 7, False, args.views)]
    incomplete = ("light", 7)
    header = ["unit", "condition", "scene", "view", "source", "row", "col", "angle_bin",
              "depth_bin", "analytic_quality", "outcome", "blocked", "target"]
    total = 0
    for cond, scene, mug, nv in units:
        unit = "%s-%03d" % (cond, scene)
        views = np.zeros((nv, args.size, args.size), dtype=np.float32)
        ana = np.zeros((nv, args.size // S, args.size // S, L, K), dtype=np.uint8)
        rows = []
        for v in range(nv):
            depth, owner, boxes = make_view(rng, args.size)
            if mug:
                boxes = [("mug",) + b[1:] for b in boxes]
            views[v] = depth
            q = analytic_rule(owner, boxes, args.size, S, L, K)
            ana[v] = np.rint(q * 255).astype(np.uint8)
            nz = np.argwhere(ana[v] > 0)
            if len(nz) == 0 or (scene == 1 and v == nv - 1):
                continue  # a view without any executed grasp
            best = np.unravel_index(int(np.argmax(q)), q.shape)
            picks = [("best", best)] + [("random", tuple(nz[i])) for i in
                                        rng.integers(0, len(nz), args.labels_per_view - 1)]
            for source, (r, c, a, k) in picks:
                qq = float(q[r, c, a, k])
                ok = rng.random() < 0.9 * qq
                o = owner[r * S + S // 2, c * S + S // 2]
                rows.append([unit, cond, scene, v, source, int(r), int(c), int(a), int(k),
                             "%.6g" % qq,
                             "success" if ok else FAILURES[int(rng.integers(0, 4))],
                             int(rng.random() < 0.1), boxes[o][0] if o >= 0 else ""])
        base = os.path.join(udir, unit)
        if nv:
            np.save(base + ".views.npy", views)
            np.save(base + ".analytic.npy", ana)
        if (cond, scene) == incomplete:
            continue  # incomplete unit: no labels.csv yet
        tmp = base + ".labels.csv.tmp"
        with open(tmp, "w", newline="") as f:
            wr = csv.writer(f, lineterminator="\n")
            wr.writerow(header)
            wr.writerows(rows)
        os.replace(tmp, base + ".labels.csv")
        total += len(rows)
    print("wrote %s: 5 complete units of %d views (%dx%d), 1 without views, 1 incomplete; "
          "%d labels; layout L=%d K=%d" % (args.out, args.views, args.size, args.size, total, L, K))


if __name__ == "__main__":
    main()
