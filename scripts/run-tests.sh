#!/usr/bin/env bash
# The whole test suite: installs missing dependencies, builds everything (scripts/build.sh),
# then runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)"
