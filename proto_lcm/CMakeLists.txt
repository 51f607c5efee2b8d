# gads LCM messages (package `gads`, one struct per .lcm file under gads/).
# C++ headers are generated at build time with lcm-gen; Java classes are
# compiled into gads_lcm.jar against Debian's lcm.jar; Python and Lua
# bindings are generated too. Everything is installed (docs/protocol.md).
# Always built: the `gads` CLI's send/watch/status need the C++ headers.

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET GLOBAL lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

set(GADS_LCM_TYPES
  pose_t depth_frame_t grasp_t evaluated_direction_t timing_t alternative_t plan_t
  status_t grasp_command_t)
set(GADS_LCM_SOURCES "")
foreach(t ${GADS_LCM_TYPES})
  list(APPEND GADS_LCM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gads/${t}.lcm)
endforeach()

set(gen ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)

# --- C++ -----------------------------------------------------------------
set(cpp_out "")
foreach(t ${GADS_LCM_TYPES})
  list(APPEND cpp_out ${gen}/cpp/gads/${t}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${cpp_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cpp
  COMMAND ${LCM_GEN} --cpp --cpp-std=c++11 --cpp-hpath ${gen}/cpp ${GADS_LCM_SOURCES}
  DEPENDS ${GADS_LCM_SOURCES}
  COMMENT "lcm-gen: C++ headers of the gads messages"
  VERBATIM)
add_custom_target(gads_proto_lcm_cpp DEPENDS ${cpp_out})

# gads::proto_lcm — the generated C++ message headers ("gads/plan_t.hpp"...)
# and LCM itself.
add_library(gads_proto_lcm INTERFACE)
add_library(gads::proto_lcm ALIAS gads_proto_lcm)
add_dependencies(gads_proto_lcm gads_proto_lcm_cpp)
target_include_directories(gads_proto_lcm INTERFACE
  $<BUILD_INTERFACE:${gen}/cpp>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_proto_lcm INTERFACE PkgConfig::LCM)
# Installed beside the other gads headers: `#include "gads/plan_t.hpp"` works
# against the build tree and the install tree alike.
install(FILES ${cpp_out} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gads)
gads_install_library(gads_proto_lcm)

# --- Python (encode/decode only: Debian ships no Python LCM runtime) -------
set(py_out ${gen}/python/gads/__init__.py)
foreach(t ${GADS_LCM_TYPES})
  list(APPEND py_out ${gen}/python/gads/${t}.py)
endforeach()
add_custom_command(
  OUTPUT ${py_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/python
  COMMAND ${LCM_GEN} --python --ppath ${gen}/python ${GADS_LCM_SOURCES}
  DEPENDS ${GADS_LCM_SOURCES}
  COMMENT "lcm-gen: Python bindings of the gads messages"
  VERBATIM)

# --- Lua (for Debian's liblcm-lua, Lua 5.2) ---------------------------------
set(lua_out ${gen}/lua/gads/init.lua)
foreach(t ${GADS_LCM_TYPES})
  list(APPEND lua_out ${gen}/lua/gads/${t}.lua)
endforeach()
add_custom_command(
  OUTPUT ${lua_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/lua
  COMMAND ${LCM_GEN} --lua --lpath ${gen}/lua ${GADS_LCM_SOURCES}
  DEPENDS ${GADS_LCM_SOURCES}
  COMMENT "lcm-gen: Lua bindings of the gads messages"
  VERBATIM)
add_custom_target(gads_proto_lcm_bindings ALL DEPENDS ${py_out} ${lua_out})
set(GADS_LCM_PYTHON_DIR ${gen}/python CACHE INTERNAL "generated Python gads package")
set(GADS_LCM_LUA_DIR ${gen}/lua CACHE INTERNAL "generated Lua gads package")
# Installed where Debian's /usr/bin/python3 looks (`import gads` works after
# `cmake --install` without PYTHONPATH): prefix /usr -> lib/python3/dist-packages,
# any other prefix (/usr/local) -> lib/python3.X/dist-packages, X of that
# interpreter. GADS_INSTALL_PYTHONDIR overrides it (e.g. for a venv).
find_program(GADS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(GADS_PYTHON3 NAMES python3)
set(python_dir_default "")
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(python_dir_default lib/python3/dist-packages)
elseif(GADS_PYTHON3)
  execute_process(COMMAND ${GADS_PYTHON3} -c "import sys; print('%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE python_version OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE python_rc)
  if(python_rc EQUAL 0 AND python_version MATCHES "^3\\.[0-9]+$")
    set(python_dir_default lib/python${python_version}/dist-packages)
  endif()
endif()
if(python_dir_default STREQUAL "")
  set(python_dir_default lib/python3/dist-packages)
endif()
set(GADS_INSTALL_PYTHONDIR ${python_dir_default} CACHE STRING
    "Where the Python package gads is installed (relative to the prefix, or absolute)")
install(FILES ${py_out} DESTINATION ${GADS_INSTALL_PYTHONDIR}/gads)
install(FILES ${lua_out} DESTINATION ${CMAKE_INSTALL_DATADIR}/lua/5.2/gads)

# --- Java: gads_lcm.jar -----------------------------------------------------
find_program(GADS_JAVAC javac)
find_program(GADS_JAR jar)
find_file(GADS_LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
if(GADS_JAVAC AND GADS_JAR AND GADS_LCM_JAR)
  set(java_src "")
  foreach(t ${GADS_LCM_TYPES})
    list(APPEND java_src ${gen}/java/gads/${t}.java)
  endforeach()
  set(jar ${CMAKE_CURRENT_BINARY_DIR}/gads_lcm.jar)
  add_custom_command(
    OUTPUT ${jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${gen}/java ${gen}/java_classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/java ${gen}/java_classes
    COMMAND ${LCM_GEN} --java --jpath ${gen}/java ${GADS_LCM_SOURCES}
    COMMAND ${GADS_JAVAC} -nowarn -encoding UTF-8 -cp ${GADS_LCM_JAR}
            -d ${gen}/java_classes ${java_src}
    COMMAND ${GADS_JAR} cf ${jar} -C ${gen}/java_classes .
    DEPENDS ${GADS_LCM_SOURCES}
    COMMENT "lcm-gen + javac: gads_lcm.jar"
    VERBATIM)
  add_custom_target(gads_proto_lcm_java ALL DEPENDS ${jar})
  set(GADS_HAVE_JAVA ON CACHE INTERNAL "javac, jar and lcm.jar found")
  set(GADS_LCM_JAVA_JAR ${jar} CACHE INTERNAL "gads_lcm.jar in the build tree")
  install(FILES ${jar} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
else()
  message(STATUS "gads: javac, jar or lcm.jar not found: gads_lcm.jar is not built")
  set(GADS_HAVE_JAVA OFF CACHE INTERNAL "javac, jar and lcm.jar found")
endif()
install(FILES ${GADS_LCM_SOURCES} DESTINATION ${CMAKE_INSTALL_DATADIR}/gads/lcm)
