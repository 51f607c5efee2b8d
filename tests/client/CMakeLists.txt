gads_add_test(gads_cli_test gads_cli_test.cc LIBS gads::plan_json)
target_compile_definitions(gads_cli_test PRIVATE GADS_CLI="$<TARGET_FILE:gads>")
add_dependencies(gads_cli_test gads)

# Plans stay bit-identical across refactors: 3 synthetic scenes x 6 methods
# (+ the shared real frames when present) against tests/data/golden_plans/.
add_test(NAME client.golden_plans
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden_plans.sh $<TARGET_FILE:gads>)
set_tests_properties(client.golden_plans PROPERTIES TIMEOUT 300)

# gads-driver's grasp choice: reach check and fallback to alternatives; its
if(TARGET gads_driver_choice)
  gads_add_test(driver_grasp_choice_test driver/grasp_choice_test.cc LIBS gads_driver_choice)
  # --folder listing, on the output of `gads synth`.
  gads_add_test(driver_frame_folder_test driver/frame_folder_test.cc LIBS gads_driver_choice)
  target_compile_definitions(driver_frame_folder_test PRIVATE GADS_CLI="$<TARGET_FILE:gads>")
  add_dependencies(driver_frame_folder_test gads)
endif()

# The plan JSON's key order and float printing.
gads_add_test(plan_json_test plan_json_test.cc LIBS gads::plan_json)

# The figures' legends and the depth preview's type and size.
gads_add_test(visualize_test visualize_test.cc LIBS gads_cli_vis)

# The example clients answer --help (exit 0), the Lua one without LCM or the
# gads package on its path, and a bad option exits 2 (Lua when lua5.2 is
# installed; Java when built).
find_program(GADS_LUA52 lua5.2)
find_program(GADS_JAVA java)
if(GADS_LUA52)
  set(examples_java_args)
  if(GADS_HAVE_JAVA AND GADS_JAVA AND GADS_EXAMPLES_JAR)
    # The class needs LCM's classes to load at all: its jars go on the class path.
    set(examples_java_args ${GADS_JAVA} "${GADS_EXAMPLES_JAR}:${GADS_LCM_JAVA_JAR}:${GADS_LCM_JAR}")
  endif()
  add_test(NAME client.examples_help
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/examples_help.sh ${GADS_LUA52}
            ${PROJECT_SOURCE_DIR}/client/examples/lua/gads_send_example.lua ${examples_java_args})
endif()
