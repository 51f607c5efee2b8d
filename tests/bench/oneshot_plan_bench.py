#!/usr/bin/env python3
"""One-shot `gads plan` against the warm planner, on the shared real frames.

Runs `gads plan --json` (a fresh process per plan: start-up, reading the
frame, a cold planner, writing the JSON) --repeats times on every frame of
../shared/data/real-depth/clutter-primesense with deploy/primesense.yaml,
and reports the p50/p95 process wall time and the plan's own total. With
--bench it also runs the warm benchmark (BM_RealPlan/0/0/1 of
gads_bench_real_frames) and prints one-shot p50 / warm p50 (the
target: <= 1.5).

  python3 tests/bench/oneshot_plan_bench.py --gads build/client/gads \
      --bench build/tests/bench/gads_bench_real_frames --repeats 5
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(p * (len(values) - 1) + 0.5))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gads", default="build/client/gads")
    ap.add_argument("--bench", default=None, help="gads_bench_real_frames, for the warm p50")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--shared", default=os.path.join("..", "shared"))
    args = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    d = os.path.join(args.shared, "data", "real-depth", "clutter-primesense")
    if not os.path.isdir(d):
        print("oneshot_plan_bench: %s absent: nothing to measure" % d)
        return 0
    frames = sorted(f for f in os.listdir(d) if f.startswith("depth_") and f.endswith(".npy"))
    wall, total = [], []
    with tempfile.TemporaryDirectory() as work:
        out = os.path.join(work, "plan.json")
        for _ in range(args.repeats):
            for f in frames:
                cmd = [args.gads, "plan", "--depth", os.path.join(d, f),
                       "--intrinsics", os.path.join(d, "primesense.intr"),
                       "--camera-pose", os.path.join(d, "primesense.tf"),
                       "--config", os.path.join(root, "deploy", "primesense.yaml"), "--json", out]
                start = time.perf_counter()
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                wall.append(1000.0 * (time.perf_counter() - start))
                with open(out) as fp:
                    total.append(json.load(fp)["timing_ms"]["total"])
    print("one-shot gads plan, %d runs: process wall p50 %.1f ms, p95 %.1f ms; "
          "plan total p50 %.1f ms, p95 %.1f ms" % (len(wall), percentile(wall, 0.5),
                                                  percentile(wall, 0.95), percentile(total, 0.5),
                                                  percentile(total, 0.95)))
    if args.bench:
        r = subprocess.run([args.bench, "--benchmark_filter=BM_RealPlan/0/0/1/real_time",
                            "--benchmark_format=json"], check=True, capture_output=True, text=True)
        warm = json.loads(r.stdout)["benchmarks"][0]["p50_ms"]
        print("warm plan p50 %.1f ms (BM_RealPlan/0/0/1); one-shot wall p50 / warm p50 = %.2f" %
              (warm, percentile(wall, 0.5) / warm))
    return 0


if __name__ == "__main__":
    sys.exit(main())
