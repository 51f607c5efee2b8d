# SPDX-License-Identifier: BSD-3-Clause
# The installed package (label `package`): `cmake --install` of this build
# tree into a temporary prefix (package.install, the fixture), then what a
# user does with it: find_package(gads) from the outside project consumer/
# (package.find_package), pkg-config (package.pkg_config) and the Python
# bindings (package.python). package_test.sh has the steps.
#
# Release builds only: a sanitizer build's static libraries need
# -fsanitize=... in every program that links them, which an outside project
# does not have (and the install adds nothing a sanitizer checks).
if(NOT GADS_SANITIZE STREQUAL "" OR GADS_BUILD_FUZZERS)
  return()
endif()

set(prefix ${CMAKE_BINARY_DIR}/package-test/prefix)
set(work ${CMAKE_BINARY_DIR}/package-test)
set(script ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh)
set(with_lcm OFF)
if(TARGET gads_lcm_client)
  set(with_lcm ON)
endif()
set(env
  GADS_CMAKE=${CMAKE_COMMAND}
  GADS_CXX=${CMAKE_CXX_COMPILER}
  GADS_LIBDIR=${CMAKE_INSTALL_LIBDIR}
  GADS_PYTHONDIR=${GADS_INSTALL_PYTHONDIR}
  GADS_PYTHON3=${GADS_PYTHON3}
  GADS_VERSION=${PROJECT_VERSION}
  GADS_WITH_LCM=${with_lcm}
  GADS_WITH_DAEMON=${GADS_BUILD_DAEMON}
  GADS_CONFIGURED_PREFIX=${CMAKE_INSTALL_PREFIX})

add_test(NAME package.install COMMAND bash ${script} install ${CMAKE_BINARY_DIR} ${prefix})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP gads_installed)
add_test(NAME package.find_package COMMAND bash ${script} find_package ${prefix} ${work}/consumer)
find_program(GADS_PKG_CONFIG pkg-config)
if(GADS_PKG_CONFIG)
  add_test(NAME package.pkg_config COMMAND bash ${script} pkg_config ${prefix} ${work}/pkg-config)
endif()
set(tests package.install package.find_package)
if(GADS_PKG_CONFIG)
  list(APPEND tests package.pkg_config)
endif()
if(with_lcm AND GADS_PYTHON3)
  add_test(NAME package.python COMMAND bash ${script} python ${prefix})
  list(APPEND tests package.python)
endif()
set_tests_properties(${tests} PROPERTIES LABELS package ENVIRONMENT "${env}" TIMEOUT 300)
list(REMOVE_ITEM tests package.install)
set_tests_properties(${tests} PROPERTIES FIXTURES_REQUIRED gads_installed)
