find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# gads::plan_json — the JSON form of a plan (docs/plan-json.md), shared by
# `gads plan`, `gads send` and the simulator's reports.
add_library(gads_plan_json src/plan_json.cc)
add_library(gads::plan_json ALIAS gads_plan_json)
gads_target_defaults(gads_plan_json)
target_include_directories(gads_plan_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gads_plan_json PUBLIC gads::core nlohmann_json::nlohmann_json
                      PRIVATE opencv_imgproc opencv_imgcodecs)

# The `gads` command-line program: offline tools (view, seeds, plan, config)
# and LCM clients (send, watch, status).
add_executable(gads src/main.cc src/offline_commands.cc src/visualize.cc src/lcm_commands.cc)
gads_target_defaults(gads)
target_link_libraries(gads PRIVATE gads::core gads::yaml gads::plan_json gads::lcm_convert gads::proto_lcm CLI11::CLI11
                      opencv_imgproc opencv_imgcodecs)
install(TARGETS gads RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(sub driver examples)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
