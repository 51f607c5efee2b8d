#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Failure features of the executed attempts of a gads-bench results folder.

Usage: failure_features.py RESULTS_DIR [--method gads]

Per outcome (success, closed_on_nothing, slipped_in_lift): medians of the
target's centre of mass in the planned grasp frame G (the record's p_GCm:
|x_G| along the closing axis, |y_G| along the pads, z_G along the approach,
> 0 below the grasp point), the commanded width, the model quality and the
inclination phi; then success rates binned by each feature. Results written
before p_GCm existed have no such attempts (docs/results.md, issue 9 item 3).
"""
import argparse
import json
import sys

OUTCOMES = ["none", "closed_on_nothing", "slipped_in_lift"]


def median(values):
    values = sorted(values)
    return values[len(values) // 2] if values else float("nan")


def com_mm(attempt, axis):
    return attempt["p_GCm"][axis] * 1e3


def outcome_table(attempts):
    lines = ["| outcome | attempts | abs x_G of CoM [mm] | abs y_G of CoM [mm] | z_G of CoM [mm] "
             "| width [mm] | quality | phi [rad] |",
             "|---|---|---|---|---|---|---|---|"]
    for failure in OUTCOMES:
        xs = [a for a in attempts if a["failure"] == failure]
        if not xs:
            continue
        lines.append(
            f"| {'success' if failure == 'none' else failure} | {len(xs)} "
            f"| {median([abs(com_mm(a, 0)) for a in xs]):.0f} "
            f"| {median([abs(com_mm(a, 1)) for a in xs]):.0f} "
            f"| {median([com_mm(a, 2) for a in xs]):.0f} "
            f"| {median([a['grasp']['width'] * 1e3 for a in xs]):.0f} "
            f"| {median([a['grasp']['quality'] for a in xs]):.2f} "
            f"| {median([a['direction']['phi'] for a in xs]):.2f} |")
    return lines


def binned_rates(attempts, key, edges, name):
    parts = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        xs = [a for a in attempts if lo <= key(a) < hi]
        ok = sum(1 for a in xs if a["outcome"] == "success")
        parts.append(f"[{lo:g}, {hi:g}): {ok}/{len(xs)}")
    return f"{name}: " + ", ".join(parts)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir")
    parser.add_argument("--method", default="gads")
    args = parser.parse_args()
    with open(args.results_dir + "/results.json") as f:
        records = json.load(f)["attempts"]
    attempts = [a for a in records
                if a["method"] == args.method and a["grasp"] and a.get("p_GCm")]
    if not attempts:
        sys.exit(f"{args.results_dir}: no executed {args.method} attempt with p_GCm "
                 "(results written before p_GCm existed?)")
    print("\n".join(outcome_table(attempts)))
    inf = float("inf")
    print()
    print(binned_rates(attempts, lambda a: abs(com_mm(a, 0)), [0, 5, 10, 20, inf],
                       "success by abs x_G of CoM [mm]"))
    print(binned_rates(attempts, lambda a: abs(com_mm(a, 1)), [0, 10, 20, 40, inf],
                       "success by abs y_G of CoM [mm]"))
    print(binned_rates(attempts, lambda a: com_mm(a, 2), [-inf, 0, 10, 20, 40, inf],
                       "success by z_G of CoM [mm]"))
    print(binned_rates(attempts, lambda a: a["direction"]["phi"], [0, 0.1, 0.2, 0.3, 0.5],
                       "success by phi [rad]"))
    print(binned_rates(attempts, lambda a: a["grasp"]["quality"],
                       [0, 0.2, 0.3, 0.4, 0.5, 0.7, 1.01], "success by quality"))


if __name__ == "__main__":
    main()
