#!/bin/sh
# Headless loop of gads-sim's LCM mode: gadsd and gads-sim as separate
# processes talking udpm:// inside a private network namespace (multicast
# routed over loopback only). Asserts that attempts ran, results were written
# and GADS grasped something. Exit 77 (ctest: skipped) without `unshare -n`.
# usage: sim_lcm_loop.sh GADSD GADS_SIM OUT_DIR
set -u
GADSD=$1 SIM=$2 OUT=$3
if ! unshare -n true >/dev/null 2>&1; then
  echo "SKIP: unshare -n is not permitted here"
  exit 77
fi
rm -rf "$OUT" && mkdir -p "$OUT"
unshare -n sh -s "$GADSD" "$SIM" "$OUT" <<'INNER'
set -u
GADSD=$1 SIM=$2 OUT=$3
ip link set lo up && ip route add 224.0.0.0/4 dev lo || exit 1
URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
"$GADSD" --lcm-url "$URL" --log-level warn > "$OUT/gadsd.log" 2>&1 &
DAEMON=$!
sleep 1
"$SIM" --lcm-url "$URL" --clutter light --scenes 2 --attempts 2 --seed 3 --timeout 30 \
  --out "$OUT" > "$OUT/gads-sim.log" 2>&1
RC=$?
kill $DAEMON 2>/dev/null
wait $DAEMON 2>/dev/null
cat "$OUT/gads-sim.log" | tail -5
exit $RC
INNER
RC=$?
[ $RC -eq 0 ] || { echo "FAIL: gads-sim exited with $RC"; cat "$OUT/gadsd.log"; exit 1; }
[ -f "$OUT/attempts.json" ] || { echo "FAIL: no attempts.json"; exit 1; }
ATTEMPTS=$(grep -c '"outcome"' "$OUT/attempts.json")
SUCCESSES=$(grep -c '"outcome": "success"' "$OUT/attempts.json")
PICTURES=$(ls "$OUT"/*_attempt*.png 2>/dev/null | wc -l)
echo "attempts=$ATTEMPTS successes=$SUCCESSES pictures=$PICTURES"
[ "$ATTEMPTS" -eq 4 ] || { echo "FAIL: expected 4 attempts"; exit 1; }
[ "$PICTURES" -eq 4 ] || { echo "FAIL: expected 4 pictures"; exit 1; }
[ "$SUCCESSES" -ge 2 ] || { echo "FAIL: GADS grasped in fewer than 2 of 4 easy attempts"; exit 1; }
grep -q '"plan_status": "ok"' "$OUT/attempts.json" || { echo "FAIL: no plan came back"; exit 1; }
echo "PASS"
