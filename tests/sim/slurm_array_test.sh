#!/usr/bin/env bash
# deploy/slurm/ end to end on a private single-node Slurm cluster: munged,
# slurmctld and slurmd on 127.0.0.1 with their own key, socket, config, ports
# and state, all inside a temporary folder (a system-wide Slurm or munge, if
# any, is not touched). submit.sh runs a tiny gads-bench as a 2-task job array
# plus the afterok merge job; the merged results.json must hold both shards'
# attempts and match an unsharded run of the same arguments.
# Exit 77 (ctest: skipped) without root or without the slurm-wlm/munge binaries.
#
# usage: slurm_array_test.sh GADS_BENCH [ARTIFACT_DIR]
#   ARTIFACT_DIR (optional) receives the results and the daemon/job logs.
# env: GADS_SLURM_TEST_TIMEOUT (seconds to wait for the jobs, default 240),
#      GADS_SLURM_TEST_KEEP=1 keeps the temporary folder.
set -euo pipefail

[ $# -ge 1 ] || { echo "usage: $0 GADS_BENCH [ARTIFACT_DIR]" >&2; exit 2; }
BENCH=$(realpath -m "$1")
ARTIFACTS=${2:+$(realpath -m "$2")}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SUBMIT="$REPO/deploy/slurm/submit.sh"
WAIT_S=${GADS_SLURM_TEST_TIMEOUT:-240}
# The daemons end by themselves after this long even if this script is killed
# before its trap runs (e.g. by ctest's TIMEOUT).
LIFETIME_S=$((WAIT_S + 120))

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }

# Nothing from a surrounding Slurm (a system-wide SLURM_CONF, a job's
# SLURM_JOB_ID, SBATCH_* defaults) may leak into, or be reached by, this test.
for v in $(compgen -e | grep -E '^(SLURM|SBATCH|SALLOC|SRUN|SQUEUE|SINFO|SCANCEL|SCONTROL)_' || true); do
  unset "$v"
done

PATH="$PATH:/usr/sbin:/sbin" # munged, slurmctld and slurmd live there
[ "$(id -u)" -eq 0 ] || skip "needs root (the private slurmd runs as SlurmUser=root)"
for b in munged munge slurmctld slurmd sbatch squeue sinfo scontrol scancel timeout python3; do
  command -v "$b" >/dev/null 2>&1 || skip "'$b' not found (apt-get install slurm-wlm munge)"
done
[ -x "$BENCH" ] || fail "gads-bench '$BENCH' is not executable"
HELP=$("$BENCH" --help 2>&1 || true)
grep -q -- '--shard' <<<"$HELP" || fail "$BENCH has no --shard option (gads-bench too old?)"

T=$(mktemp -d /tmp/gads-slurm-test.XXXXXX)
chmod 755 "$T" # munged wants its socket's folders executable by all
MUNGE="$T/munge" KEYDIR="$T/munge-key" S="$T/slurm"
mkdir -p "$MUNGE" "$S/state" "$S/spool" "$S/log"
mkdir -m 700 "$KEYDIR"
chmod 755 "$MUNGE"
SLURM_PIDS=() MUNGED_PID=""

dump_logs() {
  for f in "$S"/log/*.log "$T"/out/logs/*.log; do
    [ -f "$f" ] || continue
    echo "---- $f (last 25 lines)"
    tail -n 25 "$f"
  done
}

cleanup() {
  local rc=$?
  set +e
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    # Cancel what is still queued or running, then stop slurmctld + slurmd.
    jobs_left=$(squeue -h -o %A 2>/dev/null | sort -u)
    if [ -n "$jobs_left" ]; then
      # shellcheck disable=SC2086
      scancel $jobs_left 2>/dev/null
      for _ in $(seq 20); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
        sleep 1
      done
    fi
    scontrol shutdown >/dev/null 2>&1
  fi
  # slurmctld and slurmd stop on the shutdown (give them 10 s), munged on TERM.
  for p in "${SLURM_PIDS[@]}"; do
    for _ in $(seq 20); do kill -0 "$p" 2>/dev/null || break; sleep 0.5; done
    kill "$p" 2>/dev/null
  done
  [ -z "$MUNGED_PID" ] || kill "$MUNGED_PID" 2>/dev/null
  for p in "${SLURM_PIDS[@]}" $MUNGED_PID; do wait "$p" 2>/dev/null; done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then dump_logs; fi
  if [ -n "$ARTIFACTS" ]; then
    rm -rf "$ARTIFACTS" && mkdir -p "$ARTIFACTS"
    cp -r "$S/log" "$ARTIFACTS/daemon-logs" 2>/dev/null
    [ -d "$T/out" ] && cp -r "$T/out" "$ARTIFACTS/out"
    [ -d "$T/unsharded" ] && cp -r "$T/unsharded" "$ARTIFACTS/unsharded"
    [ -f "$T/unsharded.log" ] && cp "$T/unsharded.log" "$ARTIFACTS/"
  fi
  if [ "${GADS_SLURM_TEST_KEEP:-0}" = 1 ]; then
    echo "kept $T"
  else
    rm -rf "$T"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 143' INT TERM

# ---- munge: own key, socket, pid, log, seed ----
head -c 1024 /dev/urandom > "$KEYDIR/munge.key"
chmod 400 "$KEYDIR/munge.key"
SOCK="$MUNGE/munge.socket"
timeout -k 5 "$LIFETIME_S" munged -F --socket="$SOCK" --key-file="$KEYDIR/munge.key" \
  --pid-file="$MUNGE/munged.pid" --log-file="$S/log/munged.log" \
  --seed-file="$MUNGE/munged.seed" --num-threads=2 > "$S/log/munged.out" 2>&1 &
MUNGED_PID=$!
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.2; done
echo x | munge --socket="$SOCK" | unmunge --socket="$SOCK" >/dev/null ||
  fail "private munged does not answer on $SOCK"

# ---- slurm.conf: one node (this machine, as 'localhost'), 127.0.0.1 only ----
free_ports() { # two TCP ports that nothing listens on
  python3 - <<'PY'
import random, socket
ports = []
while len(ports) < 2:
    p = random.randint(20000, 29999)
    s = socket.socket()
    try:
        s.bind(("0.0.0.0", p)); ports.append(p)
    except OSError:
        pass
    finally:
        s.close()
print(*ports)
PY
}
read -r CTLD_PORT SLURMD_PORT < <(free_ports)
# CPUs and topology as slurmd detects them (so the node registers cleanly).
HW=$(SLURM_CONF=/nonexistent slurmd -C | sed -n 1p | tr ' ' '\n' |
  grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore)=' | tr '\n' ' ')
export SLURM_CONF="$S/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=gadstest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
CommunicationParameters=NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=localhost NodeAddr=127.0.0.1 $HW State=UNKNOWN
PartitionName=gadstest Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
echo "private Slurm in $T: slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT, node localhost ($HW)"

timeout -k 5 "$LIFETIME_S" slurmctld -D -i -f "$SLURM_CONF" > "$S/log/slurmctld.out" 2>&1 &
SLURM_PIDS+=($!)
timeout -k 5 "$LIFETIME_S" slurmd -D -N localhost -f "$SLURM_CONF" > "$S/log/slurmd.out" 2>&1 &
SLURM_PIDS+=($!)
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "node localhost is '${state:-unreachable}', not idle, after 30 s"
echo "node localhost is idle"

# ---- the run: 2 shards + merge, through deploy/slurm/submit.sh ----
# 2 work units (light_0, dense_0): one per shard; 2 attempts each. --jobs is
# given, so submit.sh adds nothing and the unsharded reference below records
# the same command.
ARGS=(--protocol paper --scenes 1 --light-attempts 2 --dense-attempts 2 --methods top-down
  --jobs 1 --pictures 0)
START=$(date +%s)
SUBMITTED=$("$SUBMIT" --shards 2 --out "$T/out" --bench "$BENCH" -- "${ARGS[@]}") ||
  fail "submit.sh failed"
echo "$SUBMITTED"
ARRAY_JOB=$(sed -n 's/^array_job=//p' <<<"$SUBMITTED")
MERGE_JOB=$(sed -n 's/^merge_job=//p' <<<"$SUBMITTED")
[[ $ARRAY_JOB =~ ^[0-9]+$ && $MERGE_JOB =~ ^[0-9]+$ ]] || fail "submit.sh printed no job ids"

job_state() { # JobState of one job id (first line: an array prints one per task)
  { scontrol -o show job "$1" 2>/dev/null || true; } | sed -n '1s/.*JobState=\([A-Z_]*\).*/\1/p'
}
merge_state=""
while :; do
  merge_state=$(job_state "$MERGE_JOB")
  case $merge_state in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
      { scontrol -o show job "$ARRAY_JOB" || true; } |
        sed -n 's/.*\(ArrayTaskId=[^ ]*\).*\(JobState=[A-Z_]*\).*\(ExitCode=[^ ]*\).*/  \1 \2 \3/p'
      fail "merge job $MERGE_JOB ended $merge_state" ;;
  esac
  [ $(($(date +%s) - START)) -lt "$WAIT_S" ] ||
    fail "merge job $MERGE_JOB still '${merge_state:-unknown}' after $WAIT_S s"
  sleep 2
done
echo "array job $ARRAY_JOB and merge job $MERGE_JOB completed in $(($(date +%s) - START)) s"
for i in 0 1; do
  st=$(job_state "${ARRAY_JOB}_$i")
  [ "$st" = COMPLETED ] || fail "array task ${ARRAY_JOB}_$i is '$st'"
done

M="$T/out/merged"
for f in results.md results.csv results.json; do
  [ -s "$M/$f" ] || fail "merge wrote no $M/$f"
done

# Reference: the same arguments, unsharded, outside Slurm (seconds of CPU).
"$BENCH" "${ARGS[@]}" --out "$T/unsharded" > "$T/unsharded.log" 2>&1 ||
  { cat "$T/unsharded.log"; fail "unsharded reference run failed"; }

python3 - "$T/out" <<'PY' || fail "the merged results do not hold exactly the shards' attempts"
import collections, json, sys
out = sys.argv[1]
load = lambda p: json.load(open(p))
key = lambda a: (a["condition"], a["scene"], a["method"], a["variant"], a["attempt"])
outcomes = lambda js: collections.Counter(key(a) + (a["outcome"],) for a in js["attempts"])
shards = [load(f"{out}/shard_{i}/results.json") for i in (0, 1)]
merged = load(f"{out}/merged/results.json")
n = [len(s["attempts"]) for s in shards]
print(f"attempts: shard_0 {n[0]}, shard_1 {n[1]}, merged {len(merged['attempts'])}")
problems = []
if not all(x > 0 for x in n):
    problems.append("a shard ran no attempt")
if set(map(key, shards[0]["attempts"])) & set(map(key, shards[1]["attempts"])):
    problems.append("the two shards ran the same attempt")
if outcomes(merged) != outcomes(shards[0]) + outcomes(shards[1]):
    problems.append("merged attempts != shard_0 + shard_1 attempts")
for p in problems:
    print("  mismatch:", p)
sys.exit(1 if problems else 0)
PY
# ... and equal what one unsharded run writes, wall times aside.
"$REPO/deploy/slurm/compare-results.py" "$M" "$T/unsharded" ||
  fail "the merged results differ from the unsharded run's"
echo "PASS"
