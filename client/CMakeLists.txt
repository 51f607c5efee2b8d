find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# gads::plan_json — the JSON form of a plan (docs/plan-json.md), shared by
# `gads plan` and `gads send`; its poses are gads::json's (core/json/), the
# simulator's reports use the same convention.
add_library(gads_plan_json src/plan_json.cc)
add_library(gads::plan_json ALIAS gads_plan_json)
gads_target_defaults(gads_plan_json)
target_include_directories(gads_plan_json PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_plan_json PUBLIC gads::core gads::json nlohmann_json::nlohmann_json)
gads_install_library(gads_plan_json)
install(DIRECTORY include/gads DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The `gads` command-line program: offline tools (view, seeds, plan, config)
# and LCM clients (send, watch, status; gads::lcm_client's PlannerClient).
# Without LCM, send/watch/status only say so (lcm_commands_disabled.cc).
# The figures of `gads` (visualize.cc), a library of their own so that
# tests/client/visualize_test.cc can check their legends and sizes.
add_library(gads_cli_vis STATIC src/visualize.cc)
gads_target_defaults(gads_cli_vis)
target_include_directories(gads_cli_vis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gads_cli_vis PUBLIC gads::core opencv_imgproc)
add_executable(gads src/main.cc src/offline_commands.cc src/target_mask.cc)
gads_target_defaults(gads)
target_link_libraries(gads PRIVATE gads_cli_vis gads::core gads::yaml gads::config gads::cli_common gads::plan_json CLI11::CLI11
                      opencv_imgproc)  # PNGs through gads::core's lazily loaded imgcodecs
if(TARGET gads::lcm_client)
  target_sources(gads PRIVATE src/lcm_commands.cc)
  target_link_libraries(gads PRIVATE gads::lcm_client gads::proto_lcm)
else()
  target_sources(gads PRIVATE src/lcm_commands_disabled.cc)
endif()
install(TARGETS gads RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(sub driver examples)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
