#!/usr/bin/env python3
"""Compares two gads-bench runs on the same scenes (A/B), e.g. new versus old
physics (`gads-bench --scenes-from A ... --out B`):

    sim/tools/compare_runs.py out/new out/old [--label-a new --label-b old]

For each method x variant x condition in both runs: A's and B's success rate
with 95 % Wilson intervals, and A - B with a 95 % paired percentile bootstrap
interval over scenes (2000 resamples, seed 0), as a Markdown table. Also the
failure kinds of both. Needs only the Python standard library.

With `--in-bin HX,HY` (runs with `sim.world.bin`: the bin's outer half-sizes
[m], 0.18,0.18 for the simulator's default bin) a success counts only when the
grasp's position lies over the bin (|x_W| <= HX, |y_W| <= HY): objects lying on
the table around the bin (bounced out by the drop, or pushed out) are then not
counted as picked from it.

With `--methods A,B` the cells compared are method A of the first run and
method B of the second, per variant and condition: e.g. gads against top-down
in one run (`compare_runs.py RUN RUN --methods gads,top-down`)."""
import argparse
import collections
import json
import math
import random
import sys


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def over_bin(attempt, half):
    """True when the attempt's grasp position lies within half = (HX, HY) of W's origin."""
    g = attempt.get("grasp")
    return g is not None and abs(g["position"][0]) <= half[0] and abs(g["position"][1]) <= half[1]


def per_scene(run, in_bin=None):
    """{(method, variant, condition): {scene: (successes, attempts)}}; with
    in_bin = (HX, HY) only the successes over the bin count."""
    out = collections.defaultdict(lambda: collections.defaultdict(lambda: [0, 0]))
    for a in run["attempts"]:
        key = (a["method"], a["variant"], a["condition"])
        cell = out[key][a["scene"]]
        cell[0] += a["outcome"] == "success" and (in_bin is None or over_bin(a, in_bin))
        cell[1] += 1
    return out


def bootstrap_diff(sa, sb, resamples=2000, seed=0):
    scenes = sorted(set(sa) & set(sb))
    rng = random.Random(seed)
    diffs = []
    for _ in range(resamples):
        pick = [rng.choice(scenes) for _ in scenes]
        ka = sum(sa[s][0] for s in pick); na = sum(sa[s][1] for s in pick)
        kb = sum(sb[s][0] for s in pick); nb = sum(sb[s][1] for s in pick)
        diffs.append((ka / na if na else 0) - (kb / nb if nb else 0))
    diffs.sort()
    return diffs[int(0.025 * resamples)], diffs[int(0.975 * resamples) - 1], len(scenes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a")
    ap.add_argument("run_b")
    ap.add_argument("--label-a", default="A")
    ap.add_argument("--label-b", default="B")
    ap.add_argument("--in-bin", metavar="HX,HY", help="count only successes over the bin "
                    "(|x_W| <= HX, |y_W| <= HY [m]; the default bin: 0.18,0.18)")
    ap.add_argument("--methods", metavar="A,B", help="compare method A of run_a with method B of run_b")
    args = ap.parse_args()
    pair = None
    if args.methods is not None:
        pair = args.methods.split(",")
        if len(pair) != 2 or not all(pair):
            sys.exit(f"--methods {args.methods}: must be two method names A,B")
    in_bin = None
    if args.in_bin is not None:
        try:
            in_bin = tuple(float(v) for v in args.in_bin.split(","))
        except ValueError:
            in_bin = ()
        if len(in_bin) != 2 or min(in_bin) <= 0:
            sys.exit(f"--in-bin {args.in_bin}: must be two positive half-sizes HX,HY in metres")
    runs = [json.load(open(f"{d}/results.json")) for d in (args.run_a, args.run_b)]
    for r, d in zip(runs, (args.run_a, args.run_b)):
        if r["attempts"] and "scene" not in r["attempts"][0]:
            sys.exit(f"{d}: results.json has no per-attempt scenes")
    if (runs[0]["protocol"], runs[0]["seed"], runs[0]["scenes"]) != (
            runs[1]["protocol"], runs[1]["seed"], runs[1]["scenes"]):
        sys.exit("the runs differ in protocol, seed or scene count: not the same scenes")
    pa, pb = per_scene(runs[0], in_bin), per_scene(runs[1], in_bin)
    if pair is not None:  # key both by (A/B, variant, condition)
        pa = {(f"{pair[0]} / {pair[1]}",) + k[1:]: v for k, v in pa.items() if k[0] == pair[0]}
        pb = {(f"{pair[0]} / {pair[1]}",) + k[1:]: v for k, v in pb.items() if k[0] == pair[1]}
        if not pa or not pb:
            sys.exit(f"--methods {args.methods}: run_a has no {pair[0]} or run_b no {pair[1]} attempts")
    la, lb = args.label_a, args.label_b
    if in_bin is not None:
        print(f"Successes over the bin only (|x_W| <= {in_bin[0]}, |y_W| <= {in_bin[1]} m).\n")
    print(f"| method | variant | condition | {la} | {lb} | {la} − {lb} [95 % paired bootstrap] |")
    print("|---|---|---|---|---|---|")
    for key in sorted(set(pa) & set(pb), key=lambda k: (k[2] != "light", k[0], k[1])):
        cells = []
        for p in (pa, pb):
            k = sum(v[0] for v in p[key].values()); n = sum(v[1] for v in p[key].values())
            lo, hi = wilson(k, n)
            cells.append((k, n, f"{100*k/n:.1f} % ({k}/{n}; {100*lo:.1f}–{100*hi:.1f} %)"))
        lo, hi, ns = bootstrap_diff(pa[key], pb[key])
        d = cells[0][0] / cells[0][1] - cells[1][0] / cells[1][1]
        sig = "significant" if lo > 0 or hi < 0 else "not significant"
        print(f"| {key[0]} | {key[1]} | {key[2]} | {cells[0][2]} | {cells[1][2]} | "
              f"{100*d:+.1f} [{100*lo:+.1f}, {100*hi:+.1f}] {sig} ({ns} scenes) |")
    print()
    kinds = sorted({a["failure"] for r in runs for a in r["attempts"]})
    print("| run | method | condition | " + " | ".join(kinds) + " |")
    print("|---|---|---|" + "---|" * len(kinds))
    for label, r in ((la, runs[0]), (lb, runs[1])):
        count = collections.Counter((a["method"], a["condition"], a["failure"]) for a in r["attempts"])
        for m in sorted({a["method"] for a in r["attempts"]}):
            for c in ("light", "dense", "pile"):
                if not any(count[(m, c, k)] for k in kinds):
                    continue
                print(f"| {label} | {m} | {c} | " + " | ".join(str(count[(m, c, k)]) for k in kinds) + " |")


if __name__ == "__main__":
    main()
