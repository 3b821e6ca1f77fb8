#!/usr/bin/env bash
# Compile time a user pays (issue 28): the user CPU seconds and the peak RSS of
# `$CXX -std=c++17 -O2 -DNDEBUG -c` (Release flags) on real translation units, beside a 3x3
# Eigen/Dense program (an inverse; the reference "1x"), in both modes of dobc:
#   header-only   the default (dobc::dobc): the design-time kernels are compiled where called
#   compiled      -DDOBC_COMPILED_LIB (what linking dobc::compiled defines): the kernels are
#                 declared only, compiled once into the library (its parts src/dobc_compiled*.cpp
#                 on their own lines; SKIP_LIB=1 skips them)
# Translation units: every docs/snippets/*.cpp (but the SUNDIALS one), the program of the issue
# (LinearDo + place + compensation_gain + StateFeedback + Loop, benchmarks/compile_time_lineardo.cpp),
# and with ALL=1 (or the argument `all`) the example binaries examples/ch*.cpp. Prints one row
# per TU (CPU s, peak RSS in MB, the ratio to the reference) and the issue-28 goals. A timing, not
# a test: it never fails on a slow machine. User CPU time is fairly robust to a loaded machine,
# wall time is not (so wall time is not printed).
#   benchmarks/compile_times.sh [all] [glob]     e.g. benchmarks/compile_times.sh '' 'loop_*'
# Environment: CXX (default g++), EIGEN_INCLUDE (default: pkg-config eigen3, else
# /usr/include/eigen3), MODES (default "header-only compiled"), REPEATS (default 1; the minimum).
set -euo pipefail
cd "$(dirname "$0")/.."
cxx=${CXX:-g++}
eigen=${EIGEN_INCLUDE:-$(pkg-config --cflags-only-I eigen3 2>/dev/null | sed 's/^-I//;s/ *$//')}
eigen=${eigen:-/usr/include/eigen3}
modes=${MODES:-header-only compiled}
repeats=${REPEATS:-1}
all=${ALL:-0}
[ "${1:-}" = all ] && all=1
glob=${2:-*}
timer=/usr/bin/time
[ -x "$timer" ] || { echo "compile_times: needs GNU time (/usr/bin/time: apt-get install -y time)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/eigen_dense_3x3.cpp" <<'CPP'
#include <Eigen/Dense>
#include <cstdio>
int main() {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Matrix3d b = a.inverse();
  std::printf("%g\n", b(0, 0));
  return 0;
}
CPP

measure() {  # $1 source, $2.. extra flags; prints "cpu_s rss_mb" (minimum over $repeats)
  local src=$1; shift
  local best_t="" best_m=""
  for ((r = 0; r < repeats; ++r)); do
    if ! "$timer" -f '%U %M' -o "$tmp/time" "$cxx" -std=c++17 -O2 -DNDEBUG -Iinclude -Iexamples \
         -I"$eigen" "$@" -c "$src" -o "$tmp/tu.o" 2> "$tmp/err"; then
      echo "compile_times: $src does not compile ($*):" >&2
      cat "$tmp/err" >&2
      exit 1
    fi
    local t m
    read -r t m < <(tail -1 "$tmp/time")
    if [ -z "$best_t" ] || awk -v a="$t" -v b="$best_t" 'BEGIN { exit !(a < b) }'; then best_t=$t; fi
    if [ -z "$best_m" ] || [ "$m" -lt "$best_m" ]; then best_m=$m; fi
  done
  awk -v t="$best_t" -v m="$best_m" 'BEGIN { printf "%.2f %.0f\n", t, m / 1024 }'
}

tus=()
for f in docs/snippets/$glob.cpp; do
  [ -e "$f" ] || continue
  grep -q 'dobc/sundials/' "$f" && continue
  tus+=("$f")
done
[ -e benchmarks/compile_time_lineardo.cpp ] && tus+=(benchmarks/compile_time_lineardo.cpp)
if [ "$all" = 1 ]; then
  for f in examples/ch*.cpp; do tus+=("$f"); done
fi

echo "compile_times: $("$cxx" --version | head -1), -std=c++17 -O2 -DNDEBUG -c, user CPU s, min of $repeats"
read -r ref_t ref_m < <(measure "$tmp/eigen_dense_3x3.cpp")
printf '%-14s %8s %8s %7s  %s\n' mode "CPU s" "RSS MB" ratio "translation unit"
printf '%-14s %8s %8s %7s  %s\n' reference "$ref_t" "$ref_m" 1.0x "3x3 Eigen/Dense program (inverse)"
for mode in $modes; do
  flags=()
  if [ "$mode" = compiled ]; then
    flags=(-DDOBC_COMPILED_LIB)
    if [ "${SKIP_LIB:-0}" != 1 ]; then  # the library's parts (src/dobc_compiled*.cpp), once
      for lib in src/dobc_compiled*.cpp; do
        read -r t m < <(measure "$lib" -DDOBC_BUILDING_COMPILED_LIB)
        printf '%-14s %8s %8s %6sx  %s\n' "$mode" "$t" "$m" \
          "$(awk -v a="$t" -v b="$ref_t" 'BEGIN { printf "%.1f", a / b }')" \
          "$lib (the library, once)"
      done
    fi
  fi
  for f in "${tus[@]}"; do
    read -r t m < <(measure "$f" "${flags[@]}")
    printf '%-14s %8s %8s %6sx  %s\n' "$mode" "$t" "$m" \
      "$(awk -v a="$t" -v b="$ref_t" 'BEGIN { printf "%.1f", a / b }')" "$f"
  done
done | tee "$tmp/table"

# the goals of issue 28 (reported, never enforced)
goal() {  # $1 mode, $2 TU, $3 max ratio, $4 max RSS MB (0: none)
  local row
  row=$(awk -v m="$1" -v f="$2" '$1 == m && $5 == f' "$tmp/table")
  [ -n "$row" ] || return 0
  set -- $row "$3" "$4"
  local ratio=${4%x} v=met
  awk -v r="$ratio" -v g="${6}" 'BEGIN { exit !(r <= g) }' || v="NOT met"
  if [ "$7" != 0 ]; then awk -v m="$3" -v g="$7" 'BEGIN { exit !(m <= g) }' || v="NOT met"; fi
  echo "goal ($1): $5 <= ${6}x$([ "$7" != 0 ] && echo " and <= $7 MB"): ${4} $3 MB ($v)"
}
for mode in $modes; do
  goal "$mode" docs/snippets/loop_quickstart.cpp 4 512
  goal "$mode" benchmarks/compile_time_lineardo.cpp 6 0
  worst=$(awk -v m="$mode" '$1 == m && $5 ~ /^docs\/snippets\// { r = $4; sub("x", "", r); if (r + 0 > w) { w = r + 0; f = $5 } } END { if (f != "") print w, f }' "$tmp/table")
  if [ -n "$worst" ]; then
    set -- $worst
    awk -v r="$1" 'BEGIN { exit !(r <= 6) }' && v=met || v="NOT met"
    echo "goal ($mode): every docs snippet <= 6x: worst $2 ${1}x ($v)"
  fi
done
