# Tests of gads::lcm_client (lcm_client/): the LCM <-> core conversions and
# PlannerClient's two-phase exchange, in process over memq:// (no network).
gads_add_test(lcm_convert_test lcm_convert_test.cc LIBS gads::lcm_client)
gads_add_test(planner_client_test planner_client_test.cc LIBS gads::lcm_client Threads::Threads)

# Dependency-direction lint: lcm_client/ sits on core and the messages only.
add_test(NAME lint.lcm_client_depends_on_core_only
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/lcm_client
          "-DFORBIDDEN=gads/daemon/|gads/sim/|gads/json/|gads/yaml/|mujoco/|mujoco\\.h|CLI/|spdlog/"
          "-DRULE=lcm_client/ may include only core, the LCM messages and LCM"
          -P ${GADS_INCLUDE_LINT})
