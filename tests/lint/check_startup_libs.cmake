# Start-up cost lint: the programs a robot runs (gadsd, gads) must not need
# the shared libraries whose loading alone cost ~40-70 ms per process before
# main() (docs/benchmarks.md, "One-shot CLI"): OpenCV's imgcodecs (opened
# lazily by gads::core's image_codecs.cc), libpcl_features and
# libpcl_segmentation (their templates are instantiated in scene.cc).
# Usage: cmake -DBINARIES="a;b" -DREADELF=readelf -P check_startup_libs.cmake
set(forbidden "libopencv_imgcodecs|libpcl_features|libpcl_segmentation|libpcl_sample_consensus")
foreach(binary IN LISTS BINARIES)
  execute_process(COMMAND ${READELF} -d ${binary} OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readelf -d ${binary} failed (${rc})")
  endif()
  string(REGEX MATCHALL "\\[[^]]*\\]" needed "${dynamic}")
  foreach(lib IN LISTS needed)
    if(lib MATCHES "${forbidden}")
      message(FATAL_ERROR "${binary} needs ${lib} at start-up (see this script's header)")
    endif()
  endforeach()
  message(STATUS "${binary}: no start-up-heavy libraries")
endforeach()
