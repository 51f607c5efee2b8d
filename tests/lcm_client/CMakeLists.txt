# Tests of gads::lcm_client (lcm_client/): the LCM <-> core conversions and
# PlannerClient's two-phase exchange, in process over memq:// (no network).
gads_add_test(lcm_convert_test lcm_convert_test.cc LIBS gads::lcm_client)
gads_add_test(planner_client_test planner_client_test.cc LIBS gads::lcm_client Threads::Threads)

# Dependency-direction lint: lcm_client/ sits on core and the messages only.
add_test(NAME lint.lcm_client_depends_on_core_only
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/lcm_client
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_lcm_client_includes.cmake)
