# gads-driver: the robot-side template process (folder or LCM log -> gadsd
# -> pluggable grasp executor), on gads::lcm_client's PlannerClient. Built
# whenever LCM is, with or without the daemon.
if(NOT TARGET gads::lcm_client)
  return()
endif()
# The driver's grasp choice (reach check + fallback to alternatives) and its
# --folder listing, a library of its own so that tests/client can test them.
add_library(gads_driver_choice STATIC grasp_choice.cc frame_folder.cc)
gads_target_defaults(gads_driver_choice)
target_include_directories(gads_driver_choice PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gads_driver_choice PUBLIC gads::core gads::lcm_client gads::proto_lcm)
add_executable(gads-driver gads_driver.cc executor.cc)
gads_target_defaults(gads-driver)
target_link_libraries(gads-driver PRIVATE gads_driver_choice gads::core gads::lcm_client gads::proto_lcm
                      gads::cli_common CLI11::CLI11)
install(TARGETS gads-driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
