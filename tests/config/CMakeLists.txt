# SPDX-License-Identifier: BSD-3-Clause
# gads::config: the one config file of every program.
gads_add_test(file_config_test file_config_test.cc LIBS gads::config)
# The shared flag helpers (gads/config/cli_flags.h, header-only).
gads_add_test(cli_flags_test cli_flags_test.cc LIBS gads::cli_common)

# --version, --print-config and the deprecated aliases of every program
# that is built (docs/cli.md).
set(gads_programs gads=$<TARGET_FILE:gads>)
foreach(program gadsd gads-sim gads-bench gads-datagen gads-driver)
  if(TARGET ${program})
    list(APPEND gads_programs ${program}=$<TARGET_FILE:${program}>)
  endif()
endforeach()
add_test(NAME config.programs_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/programs_cli.sh ${CMAKE_CURRENT_BINARY_DIR}/programs_cli
          ${gads_programs})
set_tests_properties(config.programs_cli PROPERTIES TIMEOUT 120)
