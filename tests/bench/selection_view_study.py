#!/usr/bin/env python3
"""Does a cheaper direction score change what GADS chooses?

For each frame (synthetic clutter from `gads synth`, light and dense, and the
shared real PrimeSense clutter frames when ../shared is present) and each
planner variant (a few YAML keys), runs `gads plan --method gads` and records
the chosen view's full-size top-k quality (direction_quality), the best
grasp's quality and the planner's timing. Prints per-variant medians and the
paired per-frame differences against the first variant.

  python3 tests/bench/selection_view_study.py --gads build/client/gads --scenes 40 \
      --variants 'full=selection_view_scale: 1;half=selection_view_scale: 0.5' \
      [--out out/selection-view-study]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def plan(gads, frame, config, out_json):
    cmd = [gads, "plan", "--depth", frame["depth"], "--intrinsics", frame["intrinsics"],
           "--camera-pose", frame["pose"], "--config", config, "--method", "gads",
           "--json", out_json]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out_json) as f:
        return json.load(f)


def synthetic_frames(gads, n, work):
    frames = []
    for seed in range(1, n + 1):
        d = os.path.join(work, "synth-%d" % seed)
        objects = 8 if seed % 2 else 16  # light and dense clutter alternate
        subprocess.run([gads, "synth", "--out", d, "--seed", str(seed), "--num-objects", str(objects),
                        "--tilt", "0.2"], check=True, stdout=subprocess.DEVNULL)
        frames.append({"name": "synth-%d-%dobj" % (seed, objects),
                       "depth": os.path.join(d, "depth.npy"),
                       "intrinsics": os.path.join(d, "intrinsics.json"),
                       "pose": os.path.join(d, "camera_pose.json"), "workspace": None})
    return frames


def real_frames(root):
    d = os.path.join(root, "data", "real-depth", "clutter-primesense")
    if not os.path.isdir(d):
        print("../shared absent: real frames skipped", file=sys.stderr)
        return []
    return [{"name": "primesense-clutter-%d" % i, "depth": os.path.join(d, "depth_%d.npy" % i),
             "intrinsics": os.path.join(d, "primesense.intr"),
             "pose": os.path.join(d, "primesense.tf"), "workspace": "primesense"}
            for i in range(5) if os.path.exists(os.path.join(d, "depth_%d.npy" % i))]


def config_file(work, name, keys, workspace, source_dir):
    path = os.path.join(work, "%s-%s.yaml" % (name, workspace or "none"))
    lines = [line.strip() + "\n" for line in keys.split("|")]
    if workspace == "primesense":
        with open(os.path.join(source_dir, "deploy", "primesense.yaml")) as f:
            lines += [l for l in f if not l.startswith("#")]
    with open(path, "w") as f:
        f.writelines(lines)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gads", default="build/client/gads")
    ap.add_argument("--scenes", type=int, default=40)
    ap.add_argument("--variants", default="full=selection_view_scale: 1;half=selection_view_scale: 0.5",
                    help="NAME=YAML;NAME=YAML... (several keys of one variant separated by |)")
    ap.add_argument("--shared", default=os.path.join("..", "shared"))
    ap.add_argument("--out", default=None, help="write every plan's figures as JSON lines here")
    args = ap.parse_args()
    source_dir = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    variants = dict(v.split("=", 1) for v in args.variants.split(";"))
    scales = list(variants)
    with tempfile.TemporaryDirectory() as work:
        frames = synthetic_frames(args.gads, args.scenes, work) + real_frames(args.shared)
        rows = []
        for frame in frames:
            for scale in scales:
                p = plan(args.gads, frame, config_file(work, scale, variants[scale], frame["workspace"], source_dir),
                         os.path.join(work, "plan.json"))
                best = p["grasps"][0]["quality"] if p.get("grasps") else 0.0
                rows.append({"frame": frame["name"], "scale": scale, "status": p["status"],
                             "direction_quality": p["approach"]["quality"],
                             "grasp_quality": best, "phi": p["approach"]["phi"],
                             "selection_ms": p["timing_ms"]["selection"],
                             "total_ms": p["timing_ms"]["total"]})
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "plans.jsonl"), "w") as f:
            for r in rows:
                f.write(json.dumps(r) + "\n")
    ref = {r["frame"]: r for r in rows if r["scale"] == scales[0]}
    print("| frames | variant | median direction quality | median best grasp | ok | "
          "median diff vs %s | worse by > 0.05 | median selection ms |" % scales[0])
    print("|---|---|---|---|---|---|---|---|")
    for group in ("synth", "primesense"):
        for scale in scales:
            sel = [r for r in rows if r["scale"] == scale and r["frame"].startswith(group)]
            if not sel:
                continue
            diffs = [r["direction_quality"] - ref[r["frame"]]["direction_quality"] for r in sel]
            print("| %s (%d) | %s | %.3f | %.3f | %d | %+.3f | %d | %.1f |" % (
                group, len(sel), scale, statistics.median(r["direction_quality"] for r in sel),
                statistics.median(r["grasp_quality"] for r in sel),
                sum(r["status"] == "ok" for r in sel), statistics.median(diffs),
                sum(d < -0.05 for d in diffs), statistics.median(r["selection_ms"] for r in sel)))


if __name__ == "__main__":
    main()
