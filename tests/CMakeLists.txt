find_package(GTest REQUIRED)
include(GoogleTest)

# The shared test utilities: synthetic depth scenes with known truth and the
# location of ../shared/data (tests skip with a message when it is absent).
add_library(gads_test_util util/test_util.cc)
add_library(gads::test_util ALIAS gads_test_util)
gads_target_defaults(gads_test_util)
target_include_directories(gads_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/util)
target_link_libraries(gads_test_util PUBLIC gads::core GTest::gtest)
target_compile_definitions(gads_test_util PUBLIC
  GADS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# gads_add_test(<name> <source>... [LIBS <lib>...]): one gtest executable,
# its cases discovered into ctest.
function(gads_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  gads_target_defaults(${name})
  target_link_libraries(${name} PRIVATE gads::test_util GTest::gtest_main ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# Dependency-direction lint: nothing under core/ includes LCM or MuJoCo.
set(GADS_INCLUDE_LINT ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_includes.cmake)
add_test(NAME lint.core_has_no_lcm_or_mujoco
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/core
          "-DFORBIDDEN=lcm/|mujoco/|mujoco\\.h|gads_lcm/|gads/[a-z_]+_t\\.hpp"
          "-DRULE=core/ must not include LCM or MuJoCo headers"
          -P ${GADS_INCLUDE_LINT})
# ... nor the programs' layers above it (dependencies point down).
add_test(NAME lint.core_has_no_daemon_sim_config
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/core
          "-DFORBIDDEN=gads/daemon/|gads/sim/|gads/config/|gads/lcm_client/"
          "-DRULE=core/ must not include daemon, sim, config or lcm_client headers"
          -P ${GADS_INCLUDE_LINT})
# config/ (the one config file of every program) stays free of LCM and MuJoCo.
add_test(NAME lint.config_has_no_lcm_or_mujoco
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/config
          "-DFORBIDDEN=lcm/|mujoco/|mujoco\\.h|gads/lcm_client/|gads/daemon/|gads/[a-z_]+_t\\.hpp"
          "-DRULE=config/ must not include LCM, MuJoCo, lcm_client or daemon headers"
          -P ${GADS_INCLUDE_LINT})

# Start-up lint: gads and gadsd load no heavy library before main().
find_program(GADS_READELF readelf)
if(GADS_READELF AND TARGET gads)
  set(startup_binaries $<TARGET_FILE:gads>)
  if(TARGET gadsd)
    list(APPEND startup_binaries $<TARGET_FILE:gadsd>)
  endif()
  add_test(NAME lint.startup_libraries
    COMMAND ${CMAKE_COMMAND} "-DBINARIES=${startup_binaries}" -DREADELF=${GADS_READELF}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_startup_libs.cmake)
endif()

# The figures of docs/frames.md are those their script draws from the code's
# defaults (docs/figures/make_figures.py --check).
find_program(GADS_PYTHON3 python3)
if(GADS_PYTHON3)
  add_test(NAME docs.figures_up_to_date
    COMMAND ${GADS_PYTHON3} ${PROJECT_SOURCE_DIR}/docs/figures/make_figures.py --check)
endif()

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(bench)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/client/CMakeLists.txt)
  add_subdirectory(client)
endif()
if(TARGET gads::lcm_client)
  add_subdirectory(lcm_client)
endif()
if(GADS_BUILD_DAEMON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
if(GADS_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
# The installed package: cmake --install into a temporary prefix, then
# find_package(gads), pkg-config and Python against it (label `package`).
add_subdirectory(package)
# Fuzz targets: corpus-replay ctests here, libFuzzer binaries with
# GADS_BUILD_FUZZERS (tests/fuzz/README.md).
add_subdirectory(fuzz)
