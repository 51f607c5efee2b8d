#!/bin/sh
# gads-bench sharding through the CLI: a tiny run (1 scene per condition, 1
# attempt each, top-down) unsharded and as --shard 0/2 + 1/2, then
# `gads-bench merge`; the merged reports must equal the unsharded ones apart
# from the wall times (JSON keys and CSV columns ending in _s / _ms, the
# results.md section "## Wall time"). Also: the merge names a missing unit,
# --shard out of range is refused, and no progress bar (no '\r') reaches a
# stderr that is not a terminal (plain progress lines do).
# usage: sim_bench_merge.sh GADS_BENCH OUT_DIR
set -u
BENCH=$1 OUT=$2
rm -rf "$OUT" && mkdir -p "$OUT"
ARGS="--scenes 1 --methods top-down --light-attempts 1 --dense-attempts 1 --jobs 1 --pictures 0 --seed 3"
fail() {
  echo "FAIL: $*"
  exit 1
}

# shellcheck disable=SC2086
"$BENCH" $ARGS --out "$OUT/whole" > "$OUT/whole.log" 2> "$OUT/whole.err" || fail "unsharded run"
for i in 0 1; do
  # shellcheck disable=SC2086
  "$BENCH" $ARGS --shard "$i/2" --out "$OUT/shard_$i" > "$OUT/shard_$i.log" 2> "$OUT/shard_$i.err" \
    || fail "shard $i/2: $(cat "$OUT/shard_$i.err")"
done
if grep -q "$(printf '\r')" "$OUT/whole.err" "$OUT/shard_0.err"; then
  fail "a progress bar was drawn into a file"
fi
# Instead, plain progress lines (every tenth of the runs), the last one complete.
grep -Eq '^gads-bench: ([0-9]+)/\1 runs' "$OUT/whole.err" || fail "no final progress line in $(cat "$OUT/whole.err")"
"$BENCH" merge --out "$OUT/merged" "$OUT/shard_0" "$OUT/shard_1" > "$OUT/merge.log" 2>&1 \
  || fail "merge: $(cat "$OUT/merge.log")"
cat "$OUT/merge.log"
for f in results.md results.csv results.json scenes/light_0.yaml scenes/dense_0.yaml; do
  [ -f "$OUT/merged/$f" ] || fail "merged/$f is missing"
done
cmp -s "$OUT/whole/scenes/dense_0.yaml" "$OUT/merged/scenes/dense_0.yaml" || fail "scene files differ"

python3 - "$OUT/whole" "$OUT/merged" <<'PY' || fail "merged reports differ from the unsharded ones"
import json, sys

def timed(key):
    return key.endswith("_s") or key.endswith("_ms")

def mask(x):
    if isinstance(x, dict):
        return {k: mask(v) for k, v in x.items() if not timed(k)}
    if isinstance(x, list):
        return [mask(v) for v in x]
    return x

def csv(path):
    rows = [line.split(",") for line in open(path).read().splitlines()]
    keep = [not timed(h) for h in rows[0]]
    return [[f for f, k in zip(r, keep) if k] for r in rows]

def md(path):
    text = open(path, encoding="utf-8").read()
    return text[: text.index("\n## Wall time\n")]

a, b = sys.argv[1], sys.argv[2]
same = True
for name, read in (("results.json", lambda p: mask(json.load(open(p)))), ("results.csv", csv),
                   ("results.md", md)):
    if read(a + "/" + name) != read(b + "/" + name):
        print("differs:", name)
        same = False
sys.exit(0 if same else 1)
PY

# Errors: a missing shard names the unit; --shard out of range names the flag.
if "$BENCH" merge --out "$OUT/bad" "$OUT/shard_0" > "$OUT/bad.log" 2>&1; then
  fail "merge of one of two shards succeeded"
fi
grep -q "dense_0" "$OUT/bad.log" || fail "missing unit not named: $(cat "$OUT/bad.log")"
# shellcheck disable=SC2086
if "$BENCH" $ARGS --shard 2/2 --out "$OUT/bad2" > "$OUT/bad2.log" 2>&1; then
  fail "--shard 2/2 was accepted"
fi
grep -q -- "--shard" "$OUT/bad2.log" || fail "--shard not named: $(cat "$OUT/bad2.log")"
echo "PASS: 2 shards merged into the unsharded reports"
