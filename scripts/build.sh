#!/usr/bin/env bash
# Installs missing dependencies, configures dobc in build/ (Release; override the folder with
# DOBC_BUILD_DIR) and builds the given targets, or everything (library header checks, tests,
# docs snippets, examples, benchmarks) when no target is given.
#   scripts/build.sh                    # everything (scripts/run-tests.sh)
#   scripts/build.sh dobc_examples      # only the example binaries (scripts/reproduce-figures.sh)
# ccache is used when it is installed (it only speeds up rebuilds). A new build folder uses the
# Ninja generator when ninja is installed (scripts/install-deps.sh installs it): with Ninja a
# target's objects compile while the libraries it links are still being built (with the Makefile
# generator every test and example waits for all of dobc::compiled first), and several targets
# build side by side. An existing build folder keeps the generator it was configured with.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
build=${DOBC_BUILD_DIR:-build}
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # the programs that reuse the precompiled dobc/dobc.hpp (DOBC_PRECOMPILED_HEADER) are cached
  # only with this sloppiness (ccache's manual, "Precompiled headers")
  export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:+$CCACHE_SLOPPINESS,}pch_defines,time_macros"
fi
generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" "${targets[@]}"
