# Fails when any file under ${ROOT} (lcm_client/) includes a header of the
# layers above it (daemon, client programs, simulator) or MuJoCo:
# dependencies point down, core <- lcm_client <- daemon, client, sim.
file(GLOB_RECURSE files "${ROOT}/*.h" "${ROOT}/*.hpp" "${ROOT}/*.cc" "${ROOT}/*.cpp")
set(bad "")
foreach(f ${files})
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](gads/daemon/|gads/sim/|gads/json/|gads/yaml/|mujoco/|mujoco\\.h|CLI/|spdlog/)")
  foreach(l ${lines})
    string(APPEND bad "\n  ${f}: ${l}")
  endforeach()
endforeach()
list(LENGTH files n)
if(n EQUAL 0)
  message(FATAL_ERROR "no source files found under ${ROOT}")
endif()
if(bad)
  message(FATAL_ERROR "lcm_client/ may include only core, the LCM messages and LCM:${bad}")
endif()
message(STATUS "checked ${n} files under ${ROOT}: core, messages and LCM only")
