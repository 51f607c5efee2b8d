#!/usr/bin/env python3
"""Checks that a merged gads-bench results folder is what one unsharded run writes.

usage: compare-results.py MERGED_DIR UNSHARDED_DIR

MERGED_DIR is the output of `gads-bench merge` (submit.sh: OUT/merged),
UNSHARDED_DIR that of one `gads-bench` run with the same arguments (the
shard logs print them). The two must agree in everything but the wall times,
as docs/simulation.md ("Statistics, sharding and merging") promises:
results.json apart from keys ending in _s or _ms, results.csv apart from the
columns ending in _s or _ms, results.md up to its "## Wall time" section, and
scenes/*.yaml byte for byte. Prints the differences (at most 20) and exits 1
when there are any, 0 when none, 2 on bad usage or a missing file.
"""
import json
import os
import sys


def timed(key):
    return key.endswith("_s") or key.endswith("_ms")


def json_diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if timed(k):
                continue
            if k not in a or k not in b:
                out.append(f"results.json{path}/{k}: only in {'unsharded' if k in b else 'merged'}")
            else:
                json_diff(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"results.json{path}: {len(a)} entries merged, {len(b)} unsharded")
        for i, (x, y) in enumerate(zip(a, b)):
            json_diff(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append(f"results.json{path}: merged {str(a)[:60]!r} != unsharded {str(b)[:60]!r}")


def csv_rows(path):
    rows = [line.split(",") for line in open(path, encoding="utf-8").read().splitlines()]
    keep = [not timed(h) for h in rows[0]] if rows else []
    return [[f for f, k in zip(r, keep) if k] for r in rows]


def md_text(path):
    text = open(path, encoding="utf-8").read()
    cut = text.find("\n## Wall time\n")
    return text if cut < 0 else text[:cut]


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    merged, ref = argv[1], argv[2]
    for d in (merged, ref):
        for f in ("results.json", "results.csv", "results.md"):
            if not os.path.isfile(os.path.join(d, f)):
                print(f"compare-results: {os.path.join(d, f)} is missing", file=sys.stderr)
                return 2
    diffs = []
    load = lambda d: json.load(open(os.path.join(d, "results.json"), encoding="utf-8"))
    json_diff(load(merged), load(ref), "", diffs)
    a, b = csv_rows(os.path.join(merged, "results.csv")), csv_rows(os.path.join(ref, "results.csv"))
    if len(a) != len(b):
        diffs.append(f"results.csv: {len(a)} rows merged, {len(b)} unsharded")
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            diffs.append(f"results.csv line {i + 1}: {','.join(x)[:80]!r} != {','.join(y)[:80]!r}")
    a, b = md_text(os.path.join(merged, "results.md")), md_text(os.path.join(ref, "results.md"))
    if a != b:
        la, lb = a.splitlines(), b.splitlines()
        first = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
        diffs.append(f"results.md differs from line {first + 1} (before '## Wall time')")
    scenes = lambda d: sorted(os.listdir(os.path.join(d, "scenes"))) \
        if os.path.isdir(os.path.join(d, "scenes")) else []
    if scenes(merged) != scenes(ref):
        diffs.append(f"scenes/: {scenes(merged)} merged, {scenes(ref)} unsharded")
    for f in set(scenes(merged)) & set(scenes(ref)):
        read = lambda d: open(os.path.join(d, "scenes", f), "rb").read()
        if read(merged) != read(ref):
            diffs.append(f"scenes/{f} differs")
    for d in diffs[:20]:
        print("  differs:", d)
    if len(diffs) > 20:
        print(f"  ... and {len(diffs) - 20} more")
    print(f"compare-results: {merged} {'==' if not diffs else '!='} {ref} (wall times aside)")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
