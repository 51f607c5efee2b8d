#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# The shared flags of every program (docs/cli.md): --version, --print-config
# (round trip of the whole file, a file with another program's section
# accepted, a typo'd key rejected with exit 2 naming the full path), and the
# deprecated aliases (one warning line on stderr); an unknown flag is exit 2;
# a value out of range names the file and key (gadsd; gads config checks
# every section).
#   programs_cli.sh WORKDIR NAME=BINARY ...   (NAME: gads gadsd gads-sim gads-bench gads-datagen gads-driver)
set -u
work=$1; shift
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
fail=0
bad() { echo "FAIL: $*"; fail=1; }

cat > all.yaml <<'YAML'
planner:
  k: 3
daemon:
  heartbeat_period: 2
  lcm_url: memq://
sim:
  attempt: {lift_height: 0.25}
YAML
printf 'daemon:\n  heartbeat_perod: 2\n' > typo.yaml
printf 'daemon:\n  max_robots: 0\n' > range.yaml

for arg in "$@"; do
  name=${arg%%=*}; bin=${arg#*=}
  out=$("$bin" --version 2>&1); rc=$?
  [ $rc -eq 0 ] || bad "$name --version: exit $rc"
  case $out in "$name 0."*"(git "*")") ;; *) bad "$name --version printed '$out'";; esac
  "$bin" --no-such-flag > /dev/null 2>&1; rc=$?
  [ $rc -eq 2 ] || bad "$name --no-such-flag: exit $rc (expected 2)"
  case $name in gads) pc="$bin config --print-config";; gadsd|gads-sim|gads-bench|gads-datagen) pc="$bin --print-config";; *) continue;; esac
  $pc --config all.yaml > "$name.yaml" 2> "$name.err" || bad "$name --print-config --config all.yaml: exit $?: $(cat "$name.err")"
  for key in 'planner:' 'daemon:' 'sim:' 'k: 3' 'heartbeat_period: 2' 'lift_height: 0.25'; do
    grep -q "$key" "$name.yaml" || bad "$name --print-config lacks '$key'"
  done
  $pc --config "$name.yaml" > "$name.again.yaml" 2>&1 || bad "$name: its own --print-config does not read back"
  cmp -s "$name.yaml" "$name.again.yaml" || bad "$name: --print-config does not round-trip"
  err=$($pc --config typo.yaml 2>&1); rc=$?
  [ $rc -eq 2 ] || bad "$name typo.yaml: exit $rc (expected 2)"
  case $err in *"unknown key 'daemon.heartbeat_perod'"*) ;; *) bad "$name typo.yaml said '$err'";; esac
  case $name in gads|gadsd)
    err=$($pc --config range.yaml 2>&1); rc=$?
    [ $rc -eq 2 ] || bad "$name range.yaml: exit $rc (expected 2)"
    case $err in *"range.yaml: invalid config: daemon.max_robots = 0: must be in [1, 1024]"*) ;;
      *) bad "$name range.yaml said '$err'";; esac;;
  esac
  case $name in gads-sim)
    # Overriding flags are applied before printing (docs/configuration.md).
    $pc --no-second-sight | grep -q 'second_sight: false' || bad "gads-sim --print-config --no-second-sight";;
  esac
  case $name in gadsd|gads-sim)
    "$bin" --dump-config --config all.yaml > old.yaml 2> old.err || bad "$name --dump-config: exit $?"
    [ "$(cat old.err)" = "warning: --dump-config is deprecated; use --print-config" ] \
      || bad "$name --dump-config warned '$(cat old.err)'"
    cmp -s old.yaml "$name.yaml" || bad "$name --dump-config differs from --print-config";;
  esac
done
for arg in "$@"; do
  name=${arg%%=*}; bin=${arg#*=}
  [ "$name" = gads-driver ] || continue
  # The alias is taken (one warning line), then the missing folder is the error.
  "$bin" --lcm-url memq:// --prefix ARM1_ --folder "$work/missing" > drv.out 2> drv.err; rc=$?
  [ $rc -eq 2 ] || bad "gads-driver --folder missing: exit $rc"
  [ "$(head -n 1 drv.err)" = "warning: --prefix is deprecated; use --channel-prefix" ] \
    || bad "gads-driver --prefix warned '$(cat drv.err)'"
done
[ $fail -eq 0 ] && echo "programs_cli: ok"
exit $fail
