#!/usr/bin/env bash
# The whole test suite: installs missing dependencies, configures and builds everything
# (library header checks, tests, examples, benchmarks) in build/, then runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"
