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

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-train-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-train-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-train-deps: done"
