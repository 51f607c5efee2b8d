gads_add_test(gads_cli_test gads_cli_test.cc LIBS gads::plan_json)
target_compile_definitions(gads_cli_test PRIVATE GADS_CLI="$<TARGET_FILE:gads>")
add_dependencies(gads_cli_test gads)
