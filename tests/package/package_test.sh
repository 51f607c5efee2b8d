#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The installed package, checked as a user meets it (ctest label `package`,
# tests/package/CMakeLists.txt):
#   package_test.sh install      BUILD PREFIX   cmake --install BUILD into a fresh PREFIX and
#                                                check the files a user relies on
#   package_test.sh find_package PREFIX WORK    configure, build and run the outside project
#                                                tests/package/consumer against PREFIX
#   package_test.sh pkg_config   PREFIX WORK    compile and run pkg_config_check.cc with
#                                                `pkg-config --cflags --libs gads` only
#   package_test.sh python       PREFIX         run the installed Python example (import gads)
# Settings come from the environment (set by ctest): GADS_CMAKE, GADS_CXX,
# GADS_LIBDIR, GADS_PYTHONDIR, GADS_PYTHON3, GADS_VERSION, GADS_WITH_LCM,
# GADS_WITH_DAEMON, GADS_CONFIGURED_PREFIX.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
step=$1; shift

fail() { echo "package_test $step: FAIL: $*" >&2; exit 1; }
need_file() { [ -f "$1" ] || fail "not installed: ${1#"$prefix"/}"; }

case "$step" in
install)
  build=$1 prefix=$2
  rm -rf "$prefix" && mkdir -p "$(dirname "$prefix")"
  "$GADS_CMAKE" --install "$build" --prefix "$prefix" > "$prefix.log" 2>&1 \
    || { cat "$prefix.log" >&2; fail "cmake --install failed"; }
  lib=$prefix/$GADS_LIBDIR
  need_file "$lib/cmake/gads/gadsConfig.cmake"
  need_file "$lib/cmake/gads/gadsConfigVersion.cmake"
  need_file "$lib/cmake/gads/gadsTargets.cmake"
  need_file "$lib/pkgconfig/gads.pc"
  need_file "$lib/libgads_core.a"
  need_file "$prefix/include/gads/core/planner.h"
  need_file "$prefix/include/gads/plan_json/plan_json.h"
  need_file "$lib/libgads_config.a"
  need_file "$prefix/include/gads/config/file_config.h"
  need_file "$prefix/include/gads/sim/sim_yaml.h"
  [ ! -e "$prefix/include/gads/config/cli_flags.h" ] || fail "cli_flags.h (programs only) installed"
  need_file "$prefix/share/gads/gadsd.example.yaml"
  need_file "$prefix/share/gads/primesense.yaml"
  need_file "$prefix/share/doc/gads/LICENSE"
  need_file "$prefix/share/doc/gads/README.md"
  need_file "$prefix/share/doc/gads/plan-json.md"
  if [ "$GADS_WITH_LCM" = ON ]; then
    need_file "$prefix/include/gads/depth_frame_t.hpp"
    need_file "$prefix/include/gads/lcm_client/planner_client.h"
    need_file "$prefix/$GADS_PYTHONDIR/gads/__init__.py"
    need_file "$prefix/$GADS_PYTHONDIR/gads/depth_frame_t.py"
    need_file "$prefix/share/gads/examples/gads_message_example.py"
  fi
  if [ "$GADS_WITH_DAEMON" = ON ]; then
    unit=$prefix/lib/systemd/system/gadsd.service
    need_file "$unit"
    need_file "$prefix/bin/gadsd"
    grep -qx "ExecStart=$prefix/bin/gadsd --config /etc/gads/gadsd.yaml" "$unit" \
      || fail "gadsd.service: ExecStart does not start $prefix/bin/gadsd: $(grep ExecStart "$unit")"
  fi
  # Every exported target has the name of its build-tree alias.
  for t in core yaml json config plan_json; do
    grep -q "add_library(gads::$t STATIC IMPORTED)" "$lib/cmake/gads/gadsTargets.cmake" \
      || fail "gadsTargets.cmake has no gads::$t"
  done
  echo "installed $(find "$prefix" -type f | wc -l) files into $prefix"
  ;;

find_package)
  prefix=$1 work=$2
  rm -rf "$work" && mkdir -p "$(dirname "$work")"
  # A clean environment: only CMAKE_PREFIX_PATH points at the package.
  "$GADS_CMAKE" -S "$here/consumer" -B "$work" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$GADS_CXX" -DCMAKE_PREFIX_PATH="$prefix" > "$work.configure.log" 2>&1 \
    || { cat "$work.configure.log" >&2; fail "configuring the consumer project failed"; }
  grep -q "gads_DIR:PATH=$prefix/$GADS_LIBDIR/cmake/gads" "$work/CMakeCache.txt" \
    || fail "find_package(gads) did not use $prefix: $(grep gads_DIR "$work/CMakeCache.txt")"
  "$GADS_CMAKE" --build "$work" -j2 > "$work.build.log" 2>&1 \
    || { cat "$work.build.log" >&2; fail "building the consumer project failed"; }
  out=$("$work/plan_synthetic") || fail "plan_synthetic exited $?"
  echo "$out"
  grep -q "^plan ok: " <<< "$out" || fail "plan_synthetic printed no 'plan ok'"
  out=$(cd "$work" && ./config_file) || fail "config_file exited $?"
  echo "$out"
  grep -q "^config ok: " <<< "$out" || fail "config_file printed no 'config ok'"
  if [ "$GADS_WITH_LCM" = ON ]; then
    [ -x "$work/lcm_roundtrip" ] || fail "gads::lcm_client was not found: lcm_roundtrip not built"
    out=$("$work/lcm_roundtrip") || fail "lcm_roundtrip exited $?"
    echo "$out"
    grep -q "^lcm round trip ok: " <<< "$out" || fail "lcm_roundtrip printed no 'ok'"
  fi
  ;;

pkg_config)
  prefix=$1 work=$2
  rm -rf "$work" && mkdir -p "$work"
  export PKG_CONFIG_PATH=$prefix/$GADS_LIBDIR/pkgconfig
  pkg-config --validate gads || fail "pkg-config --validate gads"
  version=$(pkg-config --modversion gads)
  [ "$version" = "$GADS_VERSION" ] || fail "pkg-config --modversion gads: $version, expected $GADS_VERSION"
  flags=$(pkg-config --cflags --libs gads)
  includedir=$(pkg-config --variable=includedir gads)
  [ "$(realpath "$includedir")" = "$(realpath "$prefix/include")" ] \
    || fail "includedir $includedir is not $prefix/include"
  ! grep -q -- "-lopencv_highgui" <<< "$flags" || fail "gads.pc links all of OpenCV: $flags"
  # shellcheck disable=SC2086  # the flags are words
  "$GADS_CXX" -std=c++17 -O1 "$here/pkg_config_check.cc" -o "$work/pkg_config_check" $flags \
    > "$work/compile.log" 2>&1 || { cat "$work/compile.log" >&2; fail "compiling with pkg-config's flags failed"; }
  out=$("$work/pkg_config_check") || fail "pkg_config_check exited $?"
  echo "$out"
  grep -q "^pkg-config ok: " <<< "$out" || fail "pkg_config_check printed no 'ok'"
  ;;

python)
  prefix=$1
  dir=$GADS_PYTHONDIR
  case "$dir" in /*) ;; *) dir=$prefix/$dir ;; esac
  out=$(PYTHONPATH=$dir "$GADS_PYTHON3" "$prefix/share/gads/examples/gads_message_example.py" \
        --out "$prefix.frame.bin") || fail "the Python example exited $?"
  echo "$out"
  grep -q "^round trip ok: .* from $dir/gads/__init__.py" <<< "$out" \
    || fail "the example did not import the installed package from $dir"
  # Installed into the real prefix, the package is on the interpreter's own
  # path: no PYTHONPATH needed.
  case "$GADS_CONFIGURED_PREFIX" in
  /usr|/usr/local)
    real=$GADS_PYTHONDIR
    case "$real" in /*) ;; *) real=$GADS_CONFIGURED_PREFIX/$real ;; esac
    env -u PYTHONPATH "$GADS_PYTHON3" -c 'import sys; sys.exit(0 if sys.argv[1] in sys.path else 1)' "$real" \
      || fail "$real is not on $GADS_PYTHON3's sys.path: set GADS_INSTALL_PYTHONDIR"
    echo "$real is on $GADS_PYTHON3's sys.path"
    ;;
  esac
  ;;

*) echo "package_test.sh: unknown step '$step'" >&2; exit 2 ;;
esac
