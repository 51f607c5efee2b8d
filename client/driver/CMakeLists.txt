# gads-driver: the robot-side template process (folder or LCM log -> gadsd
# -> pluggable grasp executor).
if(NOT GADS_BUILD_DAEMON)
  return()
endif()
add_executable(gads-driver gads_driver.cc executor.cc)
gads_target_defaults(gads-driver)
target_link_libraries(gads-driver PRIVATE gads::core gads::lcm_convert gads::proto_lcm CLI11::CLI11)
install(TARGETS gads-driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
