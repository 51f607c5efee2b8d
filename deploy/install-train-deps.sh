#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs the Debian 12 packages that training the learned quality model
# needs (sim/learn/train.py, docs/learned-model.md): PyTorch, ONNX and NumPy
# for /usr/bin/python3. Planning with a trained model needs none of them
# (OpenCV DNN runs the ONNX file): run this only to train, or to run the
# whole test suite (tests/sim/learned_pipeline.sh trains a tiny model).
# Idempotent, like deploy/install-deps.sh. Run as root (or with sudo).
set -euo pipefail

PACKAGES=(python3 python3-numpy python3-torch python3-onnx)

# shellcheck source=lib/apt-install.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/apt-install.sh"
gads_apt_install install-train-deps "${PACKAGES[@]}"
