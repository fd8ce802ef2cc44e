#!/usr/bin/env bash
# Installs the dependencies, checks the includes against the layers of src/,
# builds everything (library, executable, tests, benchmarks) and runs the
# whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
python3 scripts/check_includes.py
scripts/check_includes_test.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
