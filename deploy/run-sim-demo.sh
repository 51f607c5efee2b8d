#!/usr/bin/env bash
# The simulation part of the main job: gadsd and gads-sim as separate
# processes over udpm:// inside a private network namespace (multicast routed
# over loopback only; nothing leaves the machine), a few grasp attempts in a
# light-clutter MuJoCo scene. Needs root (unshare -n). Usage: run-sim-demo.sh OUT_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/demo}/sim
rm -rf "$OUT" && mkdir -p "$OUT"
GADSD=./build/daemon/gadsd SIM=./build/sim/gads-sim
if ! unshare -n true 2>/dev/null; then
  echo "run-sim-demo: unshare -n is not permitted (run as root); running gads-sim in-process instead"
  "$SIM" --clutter light --scenes 1 --attempts 4 --seed 3 --out "$OUT"
else
  echo "== gadsd + gads-sim over LCM (private network namespace)"
  unshare -n sh -s "$GADSD" "$SIM" "$OUT" <<'INNER'
set -eu
GADSD=$1 SIM=$2 OUT=$3
ip link set lo up
ip route add 224.0.0.0/4 dev lo
URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
"$GADSD" --lcm-url "$URL" --log-level warn > "$OUT/gadsd.log" 2>&1 &
DAEMON=$!
sleep 1
"$SIM" --lcm-url "$URL" --clutter light --scenes 1 --attempts 4 --seed 3 --timeout 60 --out "$OUT"
kill "$DAEMON" 2>/dev/null || true
wait "$DAEMON" 2>/dev/null || true
INNER
fi
echo "simulation outputs in $OUT/: attempts.json, pictures *_attempt*.png, gadsd.log"
