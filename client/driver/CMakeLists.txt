# gads-driver: the robot-side template process (folder or LCM log -> gadsd
# -> pluggable grasp executor), on gads::lcm_client's PlannerClient. Built
# whenever LCM is, with or without the daemon.
if(NOT TARGET gads::lcm_client)
  return()
endif()
add_executable(gads-driver gads_driver.cc executor.cc)
gads_target_defaults(gads-driver)
target_link_libraries(gads-driver PRIVATE gads::core gads::lcm_client gads::proto_lcm CLI11::CLI11)
install(TARGETS gads-driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
