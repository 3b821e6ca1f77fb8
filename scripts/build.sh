#!/usr/bin/env bash
# Installs missing dependencies, then configures and builds everything (library header checks,
# tests, examples, benchmarks) in build/ (Release). Used by run-tests.sh and reproduce-figures.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc 2>/dev/null || echo 2)"
