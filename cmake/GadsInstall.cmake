# SPDX-License-Identifier: BSD-3-Clause
# The installed CMake package of GADS (find_package(gads) -> gads::core, ...).
#
# gads_install_library(<target>): installs a library target into the export
# set gadsTargets under the name its build-tree ALIAS has. A target
# gads_<name> must have the alias gads::<name>; it is exported as
# gads::<name> too (EXPORT_NAME <name>), so that a project written against
# the build tree (add_subdirectory) and one written against the install tree
# (find_package) use the same target names. A missing or different alias is
# a configure error.
function(gads_install_library target)
  if(NOT target MATCHES "^gads_(.+)$")
    message(FATAL_ERROR "gads_install_library(${target}): the name must be gads_<name>")
  endif()
  set(name ${CMAKE_MATCH_1})
  if(NOT TARGET gads::${name})
    message(FATAL_ERROR "gads_install_library(${target}): no ALIAS gads::${name}; "
                        "add add_library(gads::${name} ALIAS ${target})")
  endif()
  get_target_property(aliased gads::${name} ALIASED_TARGET)
  if(NOT aliased STREQUAL target)
    message(FATAL_ERROR "gads_install_library(${target}): gads::${name} is not an ALIAS of ${target}")
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT gadsTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY GADS_EXPORTED_TARGETS gads::${name})
endfunction()

# gads_install_package(): the export set, gadsConfig.cmake,
# gadsConfigVersion.cmake and gads.pc. Called once from the top-level
# CMakeLists.txt after every library target exists.
function(gads_install_package)
  include(CMakePackageConfigHelpers)
  set(GADS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/gads CACHE STRING
      "Where gadsConfig.cmake is installed (relative to the prefix)")
  get_property(exported GLOBAL PROPERTY GADS_EXPORTED_TARGETS)

  # What gadsConfig.cmake has to find before it loads the targets: every
  # public dependency, and the private ones of the static libraries (their
  # users link them).
  set(GADS_PACKAGE_WITH_LCM OFF)
  set(GADS_PACKAGE_WITH_DAEMON OFF)
  if(TARGET gads_lcm_client)
    set(GADS_PACKAGE_WITH_LCM ON)
  endif()
  if(TARGET gads_daemon)
    set(GADS_PACKAGE_WITH_DAEMON ON)
  endif()
  string(REPLACE ";" " " GADS_PACKAGE_TARGETS "${exported}")

  install(EXPORT gadsTargets NAMESPACE gads:: FILE gadsTargets.cmake
          DESTINATION ${GADS_INSTALL_CMAKEDIR})
  configure_package_config_file(
    ${PROJECT_SOURCE_DIR}/cmake/gadsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/package/gadsConfig.cmake
    INSTALL_DESTINATION ${GADS_INSTALL_CMAKEDIR})
  # 0.x: a minor release may break the API, so only the same minor matches.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/gadsConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/package/gadsConfig.cmake
                ${PROJECT_BINARY_DIR}/package/gadsConfigVersion.cmake
          DESTINATION ${GADS_INSTALL_CMAKEDIR})

  # gads.pc: gads::core, gads::yaml and gads::json (the libraries without
  # LCM). The libraries are static, so their dependencies are in Requires
  # and Libs (not .private): `pkg-config --libs gads` links.
  # prefix is relative to the .pc file, so `cmake --install --prefix P`
  # and DESTDIR staging give a working file.
  file(RELATIVE_PATH GADS_PC_PREFIX_FROM_PCFILEDIR
       /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  string(REGEX REPLACE "/$" "" GADS_PC_PREFIX_FROM_PCFILEDIR "${GADS_PC_PREFIX_FROM_PCFILEDIR}")
  set(GADS_PC_DL "")
  foreach(lib IN LISTS CMAKE_DL_LIBS)
    string(APPEND GADS_PC_DL " -l${lib}")
  endforeach()
  set(GADS_PC_OPENCV_CFLAGS "")
  foreach(dir IN LISTS OpenCV_INCLUDE_DIRS)
    string(APPEND GADS_PC_OPENCV_CFLAGS " -I${dir}")
  endforeach()
  # @VARIABLES@ now, then generator expressions (OpenCV's library folder).
  configure_file(${PROJECT_SOURCE_DIR}/cmake/gads.pc.in ${PROJECT_BINARY_DIR}/package/gads.pc.gen @ONLY)
  file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/package/gads.pc
       INPUT ${PROJECT_BINARY_DIR}/package/gads.pc.gen)
  install(FILES ${PROJECT_BINARY_DIR}/package/gads.pc
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endfunction()

# gads_install_systemd_unit(<unit file>): installs the unit into
# GADS_INSTALL_SYSTEMDUNITDIR (lib/systemd/system: /usr/local/lib/systemd/system
# and /usr/lib/systemd/system are both on systemd's unit path) with its
# ExecStart path /usr/local/bin/gadsd replaced by the gadsd of the prefix the
# install really goes to (cmake --install --prefix, CPack's /usr).
function(gads_install_systemd_unit unit)
  set(GADS_INSTALL_SYSTEMDUNITDIR lib/systemd/system CACHE STRING
      "Where the systemd unit gadsd.service is installed (relative to the prefix)")
  get_filename_component(name ${unit} NAME)
  set(out ${PROJECT_BINARY_DIR}/package/${name})
  install(CODE "
    file(READ \"${unit}\" _gads_unit)
    string(REPLACE \"/usr/local/bin/gadsd\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/gadsd\"
           _gads_unit \"\${_gads_unit}\")
    file(WRITE \"${out}\" \"\${_gads_unit}\")")
  install(FILES ${out} DESTINATION ${GADS_INSTALL_SYSTEMDUNITDIR})
endfunction()
