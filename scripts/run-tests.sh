#!/usr/bin/env bash
# The whole test suite: installs missing dependencies (with the Cortex-M4F cross toolchain and
# QEMU of the embedded check), builds everything (scripts/build.sh: header checks, tests, docs
# snippets, examples, benchmarks), then runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
DOBC_DEPS_EMBEDDED=1 scripts/build.sh
ctest --test-dir "${DOBC_BUILD_DIR:-build}" --output-on-failure -j"$(nproc 2>/dev/null || echo 2)"
