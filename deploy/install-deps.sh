#!/usr/bin/env bash
# Installs every Debian 12 package GADS needs to build, test and run.
# Idempotent: packages already present are skipped; `apt-get update` runs only
# when something is missing. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libpcl-dev libopencv-dev
  liblcm-dev liblcm-bin liblcm-java liblcm-lua lua5.2
  libmujoco-dev libegl-dev libegl-mesa0 libopengl-dev libosmesa6-dev libgl-dev
  libglib2.0-dev zlib1g-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  default-jdk-headless iproute2 util-linux python3
  slurm-wlm munge   # deploy/slurm/ + tests/sim/slurm_array_test.sh (Slurm job arrays)
  clang libclang-rt-14-dev   # tests/fuzz/: libFuzzer + ASan/UBSan runtimes (cmake --preset fuzz)
)

# shellcheck source=lib/apt-install.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/apt-install.sh"
gads_apt_install install-deps "${PACKAGES[@]}"
