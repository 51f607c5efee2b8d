# Simulator tests (issue 5). Built only when the simulator is.
if(NOT TARGET gads::sim)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
gads_add_test(sim_world_test sim_world_test.cc LIBS gads::sim)
gads_add_test(sim_bench_test sim_bench_test.cc LIBS gads::sim nlohmann_json::nlohmann_json)

# The LCM mode end to end: gadsd + gads-sim as separate processes over
# udpm:// in a private network namespace (skipped without `unshare -n`).
if(TARGET gadsd AND TARGET gads-sim)
  add_test(NAME sim.lcm_loop
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim_lcm_loop.sh $<TARGET_FILE:gadsd>
            $<TARGET_FILE:gads-sim> ${CMAKE_CURRENT_BINARY_DIR}/lcm_loop)
  set_tests_properties(sim.lcm_loop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
# gads-bench end to end (the CLI): a tiny run must write results.md.
if(TARGET gads-bench)
  add_test(NAME sim.gads_bench_cli
    COMMAND $<TARGET_FILE:gads-bench> --scenes 1 --methods gads --jobs 2 --no-progress
            --pictures 0 --out ${CMAKE_CURRENT_BINARY_DIR}/bench_cli)
  set_tests_properties(sim.gads_bench_cli PROPERTIES TIMEOUT 180
    PASS_REGULAR_EXPRESSION "gads k10 light: [1-9]")
endif()
