# Dependency-direction lint: fails when any source file under ${ROOT}
# includes a header matching ${FORBIDDEN} (a regex of include paths), naming
# each offending line; ${RULE} says what the folder may include.
#   cmake -DROOT=dir -DFORBIDDEN="lcm/|mujoco/" -DRULE="core/ must not ..." -P check_includes.cmake
file(GLOB_RECURSE files "${ROOT}/*.h" "${ROOT}/*.hpp" "${ROOT}/*.cc" "${ROOT}/*.cpp")
list(LENGTH files n)
if(n EQUAL 0)
  message(FATAL_ERROR "no source files found under ${ROOT}")
endif()
set(bad "")
foreach(f ${files})
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](${FORBIDDEN})")
  foreach(l ${lines})
    string(APPEND bad "\n  ${f}: ${l}")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "${RULE}:${bad}")
endif()
message(STATUS "checked ${n} files under ${ROOT}: ${RULE}")
