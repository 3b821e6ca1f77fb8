#!/usr/bin/env bash
# The main job: installs missing dependencies, builds only dobc's example binaries (target
# dobc_examples: no tests, header checks or benchmarks) and reproduces every figure of the book
# that dobc covers into figures/ (one sub-folder per example binary: CSV files, summary.txt and
# a PNG per figure rendered by scripts/plot_figures.py). Usage: reproduce-figures.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh dobc_examples
build=${DOBC_BUILD_DIR:-build}
out=${1:-figures}
mkdir -p "$out"
found=0
for exe in "$build"/examples/ch*; do
  [ -x "$exe" ] && [ -f "$exe" ] || continue
  name=$(basename "$exe")
  echo "== $name"
  "$exe" --out "$out/$name"
  found=$((found + 1))
done
[ "$found" -gt 0 ] || { echo "no example binaries found" >&2; exit 1; }
# Debian's interpreter, where python3-matplotlib is installed (a pyenv python3 on PATH has none)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
"$PY" scripts/plot_figures.py "$out"
echo "figures written to $out/"
