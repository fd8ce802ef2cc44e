#!/usr/bin/env bash
# Installs the dependencies, builds the strata executable (only it: not the
# tests or benchmarks, which scripts/test.sh builds) and runs the quickstart job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build --target strata -j"$(nproc)"
build/strata run configs/quickstart.toml
