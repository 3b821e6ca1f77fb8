#!/usr/bin/env bash
# Compile time of dobc's headers: for every public header (and the umbrella dobc/dobc.hpp),
# the wall time of `$CXX -std=c++17 -O2 -fsyntax-only` on a translation unit that includes only
# that header, beside Eigen/Core and Eigen/Dense alone (the floor every header pays). Prints a
# table sorted by time and the issue-8 goals: every observer header under 3 s, the umbrella
# under 8 s. A timing, not a test: it never fails on a slow machine (run it on an idle one).
#   benchmarks/compile_times.sh [header-glob]      e.g. benchmarks/compile_times.sh 'observers/*'
# Environment: CXX (default g++), EIGEN_INCLUDE (default: pkg-config eigen3, else
# /usr/include/eigen3), REPEATS (default 1; the minimum is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
cxx=${CXX:-g++}
eigen=${EIGEN_INCLUDE:-$(pkg-config --cflags-only-I eigen3 2>/dev/null | sed 's/^-I//;s/ *$//')}
eigen=${eigen:-/usr/include/eigen3}
repeats=${REPEATS:-1}
glob=${1:-*}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

time_one() {  # $1: the #include line; prints the minimum wall time in seconds over $repeats
  printf '%s\n' "$1" > "$tmp/tu.cpp"
  local best=""
  for ((r = 0; r < repeats; ++r)); do
    local s e
    s=$(date +%s.%N)
    if ! "$cxx" -std=c++17 -O2 -Iinclude -I"$eigen" -fsyntax-only "$tmp/tu.cpp" 2> "$tmp/err"; then
      echo "compile_times: '$1' does not compile:" >&2
      cat "$tmp/err" >&2
      exit 1
    fi
    e=$(date +%s.%N)
    local t
    t=$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.2f", e - s }')
    if [ -z "$best" ] || awk -v a="$t" -v b="$best" 'BEGIN { exit !(a < b) }'; then best=$t; fi
  done
  echo "$best"
}

echo "compile_times: $("$cxx" --version | head -1), -std=c++17 -O2 -fsyntax-only, min of $repeats"
{
  echo "$(time_one '#include <Eigen/Core>') (Eigen/Core)"
  echo "$(time_one '#include <Eigen/Dense>') (Eigen/Dense)"
  for h in $(cd include && find dobc -path "dobc/$glob" -name '*.hpp' ! -path '*/detail/*' \
               ! -path 'dobc/sundials/*' | sort); do
    echo "$(time_one "#include <$h>") $h"
  done
} | sort -rn > "$tmp/table"
printf '%8s  %s\n' "seconds" "header"
while read -r t h; do printf '%8s  %s\n' "$t" "$h"; done < "$tmp/table"

# the goals of issue 8 (reported, never enforced)
umbrella=$(awk '$2 == "dobc/dobc.hpp" { print $1 }' "$tmp/table")
worst_observer=$(awk '$2 ~ /^dobc\/observers\// { if ($1 > m) { m = $1; h = $2 } } END { if (h != "") print m, h }' "$tmp/table")
if [ -n "$worst_observer" ]; then
  set -- $worst_observer
  awk -v t="$1" 'BEGIN { exit !(t < 3.0) }' && v=met || v="NOT met"
  echo "goal: every observer header < 3 s: slowest $2 $1 s ($v)"
fi
if [ -n "$umbrella" ]; then
  awk -v t="$umbrella" 'BEGIN { exit !(t < 8.0) }' && v=met || v="NOT met"
  echo "goal: dobc/dobc.hpp < 8 s: $umbrella s ($v)"
fi
