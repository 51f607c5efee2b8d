# Tests of the daemon and of its clients end to end (issue 4); the LCM
# conversions and PlannerClient are tested in tests/lcm_client/. In-process
# tests use memq://; multi-process tests run over udpm:// inside a private
# network namespace each (unshare -n) and skip when that is not possible.
gads_add_test(mailbox_test mailbox_test.cc LIBS gads::daemon Threads::Threads)
gads_add_test(daemon_config_test daemon_config_test.cc LIBS gads::daemon)
gads_add_test(daemon_memq_test daemon_memq_test.cc LIBS gads::daemon Threads::Threads)
# systemd readiness (sd_notify datagrams) from the helper and the in-process daemon.
gads_add_test(sd_notify_test sd_notify_test.cc LIBS gads::daemon)
target_include_directories(sd_notify_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)

find_package(nlohmann_json 3 REQUIRED)
gads_add_test(daemon_process_test daemon_process_test.cc
  LIBS gads::daemon gads::lcm_client nlohmann_json::nlohmann_json)
add_dependencies(daemon_process_test gadsd gads gads-driver gads_proto_lcm_bindings)
if(GADS_HAVE_JAVA)
  add_dependencies(daemon_process_test gads_examples_java)
  set(have_java 1)
else()
  set(have_java 0)
endif()
target_compile_definitions(daemon_process_test PRIVATE
  GADS_GADSD_BIN="$<TARGET_FILE:gadsd>"
  GADS_CLI_BIN="$<TARGET_FILE:gads>"
  GADS_DRIVER_BIN="$<TARGET_FILE:gads-driver>"
  GADS_HAVE_JAVA=${have_java}
  GADS_LCM_JAVA_JAR="${GADS_LCM_JAVA_JAR}"
  GADS_LCM_JAR="${GADS_LCM_JAR}"
  GADS_EXAMPLES_JAR="${GADS_EXAMPLES_JAR}"
  GADS_LUA_DIR="${GADS_LCM_LUA_DIR}"
  GADS_LUA_EXAMPLE="${GADS_LUA_EXAMPLE}")

# Process faults (kill -9 of a client, of gads-sim, of gadsd mid-plan) and
# gadsd's bad-config exits; the same namespace harness (daemon_process_util.h).
gads_add_test(daemon_fault_test daemon_fault_test.cc
  LIBS gads::daemon gads::lcm_client nlohmann_json::nlohmann_json)
add_dependencies(daemon_fault_test gadsd gads gads-driver)
set(fault_sim_bin "")
if(TARGET gads-sim)
  add_dependencies(daemon_fault_test gads-sim)
  set(fault_sim_bin "$<TARGET_FILE:gads-sim>")
endif()
target_compile_definitions(daemon_fault_test PRIVATE
  GADS_GADSD_BIN="$<TARGET_FILE:gadsd>"
  GADS_CLI_BIN="$<TARGET_FILE:gads>"
  GADS_DRIVER_BIN="$<TARGET_FILE:gads-driver>"
  GADS_SIM_BIN="${fault_sim_bin}")

gads_add_test(python_bindings_test python_bindings_test.cc LIBS gads::lcm_client)
add_dependencies(python_bindings_test gads_proto_lcm_bindings)
target_compile_definitions(python_bindings_test PRIVATE
  GADS_LCM_PYTHON_DIR="${GADS_LCM_PYTHON_DIR}"
  GADS_PYTHON_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/python_bindings_check.py")

# The daemon benchmark (prints figures; not a ctest test):
#   sudo build/tests/daemon/gads_bench_daemon [--frames N] [--seconds S]
add_executable(gads_bench_daemon daemon_bench.cc)
gads_target_defaults(gads_bench_daemon)
target_link_libraries(gads_bench_daemon PRIVATE gads::daemon gads::lcm_client Threads::Threads)

# The soak benchmark (issue 14): gadsd as a process in a private network
# namespace, two robots at 10 Hz, RSS sampled every second (not a unit test;
# needs root or CAP_SYS_ADMIN for unshare(2), exits 77 = skipped without):
#   build/tests/daemon/gads_bench_soak [--seconds 600] [--rate 10] [--robots 2] [--json F]
#   cmake --build --preset release --target soak   # the 10-minute run, soak.json in build/
add_executable(gads_bench_soak daemon_soak_bench.cc)
gads_target_defaults(gads_bench_soak)
target_link_libraries(gads_bench_soak PRIVATE gads::daemon gads::lcm_client
  nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(gads_bench_soak PRIVATE GADS_GADSD_BIN="$<TARGET_FILE:gadsd>")
add_dependencies(gads_bench_soak gadsd)
add_custom_target(soak
  COMMAND gads_bench_soak --seconds 600 --json ${CMAKE_BINARY_DIR}/soak.json
          --dir ${CMAKE_BINARY_DIR}/soak
  DEPENDS gads_bench_soak gadsd USES_TERMINAL
  COMMENT "gads_bench_soak: gadsd for 10 minutes, two robots at 10 Hz")
# Its 60 s variant runs in CI (label soak): one planner worker so that it
# leaves a core to the tests beside it; warm-up 15 s, growth fitted over the
# 45 samples after it; sessions expire after 5 s so that the session store is
# full before the warm-up ends (with the default 60 s it fills for the whole
# run: measured +1.4 MB/min Theil-Sen on a loaded machine).
add_test(NAME daemon.soak_60s
  COMMAND gads_bench_soak --seconds 60 --warmup 15 --workers 1 --session-timeout 5
          --json ${CMAKE_CURRENT_BINARY_DIR}/soak_60s.json --dir ${CMAKE_CURRENT_BINARY_DIR}/soak_60s)
set_tests_properties(daemon.soak_60s PROPERTIES LABELS soak SKIP_RETURN_CODE 77 TIMEOUT 300)
