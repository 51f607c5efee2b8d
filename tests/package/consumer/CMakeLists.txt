# SPDX-License-Identifier: BSD-3-Clause
# A project outside the GADS tree, built against an installed GADS:
#   cmake -S tests/package/consumer -B B -DCMAKE_PREFIX_PATH=<prefix> && cmake --build B
# tests/package/package_test.sh does this after `cmake --install` into a
# temporary prefix. It uses only what a user has: find_package(gads) and the
# gads:: targets (no include paths, no PCL or OpenCV of its own).
cmake_minimum_required(VERSION 3.22)
project(gads_consumer LANGUAGES CXX)

find_package(gads 0.1 REQUIRED COMPONENTS core yaml json config)

# Plans on a rendered synthetic scene (gads::core), round-trips the planner
# config through YAML (gads::yaml) and prints the grasp as JSON (gads::json).
add_executable(plan_synthetic plan_synthetic.cc)
target_link_libraries(plan_synthetic PRIVATE gads::core gads::yaml gads::json)

# Reads, validates and prints the one config file (gads::config, with the
# simulator's config functions of gads/sim/sim_yaml.h).
add_executable(config_file config_file.cc)
target_link_libraries(config_file PRIVATE gads::config)

# Encodes a depth frame into the LCM message and decodes it back
# (gads::lcm_client, the generated headers from the install tree).
if(TARGET gads::lcm_client)
  add_executable(lcm_roundtrip lcm_roundtrip.cc)
  target_link_libraries(lcm_roundtrip PRIVATE gads::lcm_client)
endif()
