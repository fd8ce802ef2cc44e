#!/usr/bin/env bash
# Installs the dependencies, builds strata and runs the quickstart job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/strata run configs/quickstart.toml
