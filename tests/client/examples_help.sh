#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# The example clients (client/examples/) answer --help with exit 0 and their
# usage on stdout (the Lua one without the LCM runtime or the generated
# package on its path); a bad option exits 2 naming it.
# usage: examples_help.sh LUA5.2 LUA_EXAMPLE [JAVA CLASSPATH]
set -u
lua=$1 example=$2 java=${3:-} classpath=${4:-}
fail() { echo "FAIL: $*"; exit 1; }

out=$(LUA_PATH='/nonexistent/?.lua' "$lua" "$example" --help 2>&1) || fail "lua --help exited $?: $out"
echo "$out" | grep -q '^usage: gads_send_example.lua' || fail "lua --help printed no usage: $out"
"$lua" "$example" --bogus 1 > /dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "lua --bogus 1 exited $rc, expected 2"
"$lua" "$example" --bogus 1 2>&1 | grep -q 'unknown option --bogus' || fail "lua: --bogus not named"
echo "lua example: --help and a bad option behave"

jar=${classpath%%:*}
if [ -n "$java" ] && [ -f "$jar" ]; then
  out=$("$java" -cp "$classpath" GadsSendExample --help 2>&1) || fail "java --help exited $?: $out"
  echo "$out" | grep -q '^usage: GadsSendExample' || fail "java --help printed no usage: $out"
  "$java" -cp "$classpath" GadsSendExample --bogus 1 > /dev/null 2>&1
  rc=$?
  [ "$rc" -eq 2 ] || fail "java --bogus 1 exited $rc, expected 2"
  echo "java example: --help and a bad option behave"
else
  echo "java example: not built, skipped"
fi
