# daemon/: the planner daemon gadsd (library gads::daemon + thin main). Its
# LCM conversions are gads::lcm_client's (lcm_client/), shared with the
# clients. Added only with GADS_BUILD_DAEMON (top-level CMakeLists.txt).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(gads_daemon src/daemon_config.cc src/daemon.cc src/heartbeat.cc src/planning.cc
  src/publisher.cc src/receiver.cc src/scheduler.cc src/sd_notify.cc src/session_store.cc src/stats.cc)
add_library(gads::daemon ALIAS gads_daemon)
gads_target_defaults(gads_daemon)
target_include_directories(gads_daemon PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_daemon PUBLIC gads::core gads::yaml gads::config gads::lcm_client gads::proto_lcm
                      PRIVATE spdlog::spdlog Threads::Threads)
target_compile_definitions(gads_daemon PRIVATE "GADS_VERSION=\"${PROJECT_VERSION} (git ${GADS_GIT_DESCRIBE})\"")

add_executable(gadsd src/gadsd_main.cc)
gads_target_defaults(gadsd)
target_link_libraries(gadsd PRIVATE gads::daemon gads::cli_common CLI11::CLI11 spdlog::spdlog Threads::Threads)

install(TARGETS gadsd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
gads_install_library(gads_daemon)
install(DIRECTORY include/gads DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
