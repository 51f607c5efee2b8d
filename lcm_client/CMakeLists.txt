# lcm_client/: gads::lcm_client, the LCM layer between core and the programs.
#  * lcm_convert.h: conversions between the gads messages (proto_lcm/) and the
#    core types, with the validation of untrusted frames;
#  * planner_client.h: the client side of gadsd's two-phase protocol
#    (PlannerClient), used by `gads send`, gads-driver and gads-sim --lcm-url.
# Dependencies point down: gads::core <- gads::lcm_client <- daemon/,
# client/, sim/. Built whenever LCM is (top-level CMakeLists.txt), with or
# without the daemon.
find_package(ZLIB REQUIRED)

add_library(gads_lcm_client src/lcm_convert.cc src/planner_client.cc)
add_library(gads::lcm_client ALIAS gads_lcm_client)
gads_target_defaults(gads_lcm_client)
target_include_directories(gads_lcm_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_lcm_client PUBLIC gads::core gads::proto_lcm PRIVATE ZLIB::ZLIB)

gads_install_library(gads_lcm_client)
install(DIRECTORY include/gads DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
