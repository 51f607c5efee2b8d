# tests/fuzz/: coverage-guided fuzz targets (libFuzzer) over every decoder of
# untrusted bytes: the LCM depth frame, the YAML configs, the depth and
# calibration readers (README.md). Each <name>_fuzz.cc defines
# LLVMFuzzerTestOneInput and is built twice:
#  * <name>_fuzz: the libFuzzer binary (GADS_BUILD_FUZZERS: clang, preset
#    fuzz), run by run_fuzzers.sh;
#  * <name>_fuzz_replay: the same target with replay_main.cc instead of
#    libFuzzer (GADS_BUILD_TESTS, any compiler), and the ctest
#    fuzz.<name>.replay that runs it over corpus/<name>/ and regressions/<name>/.

# gads_add_fuzzer(<name> [LIBS <lib>...] [SOURCES <file>...] [DEFINITIONS <def>...])
function(gads_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;SOURCES;DEFINITIONS" ${ARGN})
  set(variants "")
  if(GADS_BUILD_FUZZERS)
    add_executable(${name}_fuzz ${name}_fuzz.cc ${ARG_SOURCES})
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    set_property(GLOBAL APPEND PROPERTY GADS_FUZZERS ${name}_fuzz)
    list(APPEND variants ${name}_fuzz)
  endif()
  if(GADS_BUILD_TESTS)
    add_executable(${name}_fuzz_replay ${name}_fuzz.cc replay_main.cc ${ARG_SOURCES})
    add_test(NAME fuzz.${name}.replay
      COMMAND ${name}_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
              ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz.${name}.replay PROPERTIES TIMEOUT 120 LABELS fuzz)
    list(APPEND variants ${name}_fuzz_replay)
  endif()
  foreach(t ${variants})
    gads_target_defaults(${t})
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${t} PRIVATE gads::core ${ARG_LIBS})
    target_compile_definitions(${t} PRIVATE ${ARG_DEFINITIONS})
  endforeach()
endfunction()

gads_add_fuzzer(depth_npy)
find_package(ZLIB REQUIRED)
gads_add_fuzzer(depth_png LIBS ZLIB::ZLIB)  # the harness recomputes PNG chunk CRCs
gads_add_fuzzer(depth_tiff)
gads_add_fuzzer(depth_exr)
gads_add_fuzzer(intrinsics)
gads_add_fuzzer(pose_json)
gads_add_fuzzer(pose_tf)

if(TARGET gads::lcm_client)
  gads_add_fuzzer(lcm_frame LIBS gads::lcm_client)
endif()

# The YAML loaders. The daemon's config part is compiled in from its source
# (no spdlog or LCM bus needed); the simulator's is in gads::config.
set(yaml_sources "")
set(yaml_libs gads::yaml gads::config)
set(yaml_defs "")
if(TARGET gads::lcm_client)
  list(APPEND yaml_sources ${PROJECT_SOURCE_DIR}/daemon/src/daemon_config.cc)
  list(APPEND yaml_libs gads::lcm_client)
  list(APPEND yaml_defs GADS_FUZZ_HAVE_DAEMON_CONFIG)
endif()
list(APPEND yaml_defs GADS_FUZZ_HAVE_SIM_CONFIG)
set(GADS_FUZZ_HAVE_SIM ON)
gads_add_fuzzer(yaml_config LIBS ${yaml_libs} SOURCES ${yaml_sources} DEFINITIONS ${yaml_defs})
foreach(t yaml_config_fuzz yaml_config_fuzz_replay)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/daemon/include
                                            ${PROJECT_SOURCE_DIR}/sim/include)
  endif()
endforeach()

# The seed generator (README.md, "Seed corpora"); not a test.
if(GADS_BUILD_TESTS AND TARGET gads::lcm_client AND GADS_FUZZ_HAVE_SIM)
  add_executable(fuzz_make_corpus make_corpus.cc ${yaml_sources})
  gads_target_defaults(fuzz_make_corpus)
  target_include_directories(fuzz_make_corpus PRIVATE ${PROJECT_SOURCE_DIR}/daemon/include
                                                      ${PROJECT_SOURCE_DIR}/sim/include)
  target_link_libraries(fuzz_make_corpus PRIVATE gads::core ${yaml_libs})
endif()

# `cmake --build build-fuzz --target gads_fuzzers`: every libFuzzer binary.
if(GADS_BUILD_FUZZERS)
  get_property(fuzzers GLOBAL PROPERTY GADS_FUZZERS)
  add_custom_target(gads_fuzzers DEPENDS ${fuzzers})
endif()
