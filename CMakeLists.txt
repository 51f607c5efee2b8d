cmake_minimum_required(VERSION 3.22)
project(gads VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Hierarchical 6-DoF grasping with approaching direction selection")

# Project-wide options. Only target-based settings below: no global include
# directories and no edits of CMAKE_CXX_FLAGS.
option(GADS_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(GADS_BUILD_DAEMON "Build the planner daemon gadsd (needs LCM)" ON)
option(GADS_BUILD_SIM "Build the MuJoCo simulator" ON)
set(GADS_SANITIZE "" CACHE STRING
    "Sanitizers for every GADS target: empty, 'address,undefined' (preset asan) or 'thread' (preset tsan)")
set_property(CACHE GADS_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")
option(GADS_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; preset fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GadsCompileOptions)
gads_enable_sanitizers("${GADS_SANITIZE}")
include(GNUInstallDirs)
include(GadsInstall)

# Fuzzing (tests/fuzz/README.md): the one exception to target-based
# settings. Every GADS target is instrumented for libFuzzer's coverage
# feedback, AddressSanitizer and UndefinedBehaviorSanitizer (UB aborts, so
# the fuzzer sees it as a crash); the fuzz binaries add the libFuzzer runtime.
if(GADS_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "gads: GADS_BUILD_FUZZERS needs clang (libFuzzer): "
                        "cmake --preset fuzz, or -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(PCL 1.12 REQUIRED COMPONENTS common features sample_consensus segmentation)
find_package(Threads REQUIRED)

# Dependencies point down: core <- lcm_client <- daemon, client, sim.
add_subdirectory(core)
# The version every program prints (--version, gadsd's status): project()'s
# VERSION and `git describe` of the source tree at configure time, "unknown"
# outside a git checkout or without git.
find_package(Git QUIET)
set(GADS_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE gads_git_out OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE gads_git_rc ERROR_QUIET)
  if(gads_git_rc EQUAL 0 AND gads_git_out)
    set(GADS_GIT_DESCRIBE "${gads_git_out}")
  endif()
endif()
# One config file for every program (planner:, daemon:, sim:): gads::config.
add_subdirectory(config)

# LCM: the messages (proto_lcm/) and the LCM client library (lcm_client/:
# conversions + PlannerClient) are built whenever LCM is installed, with or
# without the daemon; the `gads` LCM commands, gads-driver and gads-sim
# --lcm-url use them. Without LCM only the offline programs are built.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(GADS_LCM_PROBE QUIET lcm)
endif()
find_program(LCM_GEN lcm-gen)
if(GADS_LCM_PROBE_FOUND AND LCM_GEN)
  add_subdirectory(proto_lcm)
  add_subdirectory(lcm_client)
elseif(GADS_BUILD_DAEMON)
  message(FATAL_ERROR "gads: GADS_BUILD_DAEMON needs LCM (pkg-config 'lcm' and lcm-gen; "
                      "deploy/install-deps.sh installs them), or configure with -DGADS_BUILD_DAEMON=OFF")
else()
  message(STATUS "gads: LCM not found: no LCM messages, `gads send/watch/status`, gads-driver "
                 "or gads-sim --lcm-url")
endif()
if(GADS_BUILD_DAEMON)
  add_subdirectory(daemon)
endif()
add_subdirectory(client)
if(GADS_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()

# The installed package (cmake/GadsInstall.cmake): lib/cmake/gads
# (find_package(gads) -> gads::core, ...), lib/pkgconfig/gads.pc.
gads_install_package()
# Config examples, docs, the license and the systemd unit.
install(FILES deploy/gadsd.example.yaml deploy/primesense.yaml deploy/sim-legacy-physics.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/gads)
# The shipped learned quality model (network, sidecar, reference pair).
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gads/models
        FILES_MATCHING PATTERN "gads-fcq*")
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
if(GADS_BUILD_DAEMON)
  gads_install_systemd_unit(${CMAKE_CURRENT_SOURCE_DIR}/deploy/gadsd.service)
endif()
# `cpack -G DEB` in the build folder: a .deb of what `cmake --install`
# installs, under the configured prefix (configure with
# -DCMAKE_INSTALL_PREFIX=/usr for a package in /usr), with the run-time
# library dependencies of the programs computed by dpkg-shlibdeps.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_VENDOR "The GADS authors")
set(CPACK_PACKAGE_CONTACT "The GADS authors")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_CURRENT_SOURCE_DIR}/LICENSE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)

if(GADS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The fuzz binaries without the unit tests (preset fuzz); with the tests,
# tests/ adds tests/fuzz itself (its corpus-replay ctests).
if(GADS_BUILD_FUZZERS AND NOT GADS_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
