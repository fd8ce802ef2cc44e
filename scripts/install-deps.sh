#!/usr/bin/env bash
# Installs what strata needs to build, test and run, from Debian's packages.
# Run as root (or through sudo). Safe to run again. clang-15 (with its
# sanitizers and libFuzzer) and llvm-15 (the symbolizer of their reports)
# are for the guards, scripts/sanitize.sh and scripts/fuzz.sh.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config \
  pocl-opencl-icd ocl-icd-opencl-dev opencl-clhpp-headers clinfo \
  libopenimageio-dev openimageio-tools libtinyobjloader-dev libgtest-dev \
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev \
  python3 \
  clang-15 llvm-15
