gads_add_test(gads_cli_test gads_cli_test.cc LIBS gads::plan_json)
target_compile_definitions(gads_cli_test PRIVATE GADS_CLI="$<TARGET_FILE:gads>")
add_dependencies(gads_cli_test gads)

# Plans stay bit-identical across refactors: 3 synthetic scenes x 6 methods
# (+ the shared real frames when present) against tests/data/golden_plans/.
add_test(NAME client.golden_plans
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden_plans.sh $<TARGET_FILE:gads>)
set_tests_properties(client.golden_plans PROPERTIES TIMEOUT 300)

# gads-driver's grasp choice: reach check and fallback to alternatives.
if(TARGET gads_driver_choice)
  gads_add_test(driver_grasp_choice_test driver/grasp_choice_test.cc LIBS gads_driver_choice)
endif()

# The plan JSON's key order and float printing.
gads_add_test(plan_json_test plan_json_test.cc LIBS gads::plan_json)

# The figures' legends and the depth preview's type and size.
gads_add_test(visualize_test visualize_test.cc LIBS gads_cli_vis)
