#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer (gcc, -O1; preset
# "sanitize" in CMakePresets.json: no examples, benchmarks, header or compile-fail checks) in
# build-sanitize/ and runs it. Any ASan/UBSan report fails the run. The allocation counter of
# tests/support/alloc_counter.hpp counts through the sanitizer allocator's hook there, so the
# heap and leak checks stay on in the tests that include it.
# Usage: scripts/run-sanitizers.sh [ctest -R regex]
#   DOBC_SANITIZE_TARGETS="test_a test_b" builds only those test executables (CI uses this to
#   keep within its time budget: the real-time components, see .ci/run); default: all tests.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${DOBC_JOBS:-$(nproc 2>/dev/null || echo 2)}"
start=$(date +%s)
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# the selected test executables are built as one target (dobc_selected), so that they compile
# side by side (several --target values would build one after another)
selected=$(echo ${DOBC_SANITIZE_TARGETS:-} | tr ' ' ';')
cmake --preset sanitize "${launcher[@]}" -DDOBC_SELECTED_TARGETS="$selected" >/dev/null
targets=()
if [ -n "$selected" ]; then targets=(--target dobc_selected); fi
cmake --build build-sanitize -j"$jobs" "${targets[@]}"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
args=(--test-dir build-sanitize --output-on-failure -j"$jobs")
if [ $# -ge 1 ]; then
  args+=(-R "$1")
elif [ -n "${DOBC_SANITIZE_TARGETS:-}" ]; then
  args+=(-R "^($(echo ${DOBC_SANITIZE_TARGETS} | tr ' ' '|'))\$")
fi
ctest "${args[@]}"
end=$(date +%s)
echo "run-sanitizers: build $((built - start)) s, tests $((end - built)) s"
