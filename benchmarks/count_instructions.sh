#!/usr/bin/env bash
# Instructions, loads and stores per unit of work (an update, a DMC step, an RK4 step) of the
# benchmarks' one-call-per-sample forms, dobc beside the hand-written code: valgrind's
# callgrind counts of each noinline function that runs one unit (inclusive) over its number of
# calls (times the units one call performs). Counts, not seconds: the same for the same binary
# whatever else the machine does, so they compare builds where wall times do not
# (docs/benchmarks.md: the host's two speed modes). A measurement, not a test: nothing is
# asserted.
#   benchmarks/count_instructions.sh [path/to/bench]   (default build-bench/benchmarks/bench_loop)
# The benchmark is told by its file name:
#   bench_loop        Ch.1 and MAGLEV DOBC Loop::update / hand-written update (update_call)
#   bench_float_adrc  the README ADRC Loop::update / HandAdrc, double and float
#   bench_mpc         Dmc<2,2>::update unconstrained / the folded hand-written DMC step
#   bench_runner      run_continuous with a per-step callback / the hand-written RK4 loop
#                     (Ch.1; per RK4 step: one call runs 20000 x 0.05 = 1000 steps)
# Built with -g (e.g. CMAKE_BUILD_TYPE=RelWithDebInfo plus -O3, or by hand), the binary lets
# callgrind attribute inlined code to its source file: the script then also prints, for each
# dobc function, its instructions per source file (which header the extra instructions are in).
# Needs valgrind (Debian: valgrind). The benchmark runs with --repeats 1 --scale 0.05 (a few
# seconds under callgrind); the number of calls of each function is callgrind's own count.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build-bench/benchmarks/bench_loop}
command -v valgrind > /dev/null || { echo "count_instructions: valgrind not found (apt-get install valgrind)" >&2; exit 1; }
[ -x "$bin" ] || { echo "count_instructions: $bin not found (build the target bench_loop)" >&2; exit 1; }
out=$(mktemp)
log=$(mktemp)
trap 'rm -f "$out" "$log"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$out" --cache-sim=yes \
  "$bin" --repeats 1 --scale 0.05 > /dev/null 2> "$log" || { cat "$log" >&2; exit 1; }
# The functions per benchmark: "label|regex of the function|units per call[|hand label]": each
# dobc one ("<what> dobc") is compared with "<what> hand", or with the hand label given.
case "$(basename "$bin")" in
  bench_loop) table='Ch.1 dobc|update_call<dobc::Loop<.*LinearDo<1, 1, 1[,>]|1
Ch.1 hand|update_call<\(anonymous namespace\)::HandCh1|1
MAGLEV dobc|update_call<dobc::Loop<.*LinearDo<3, 1, 3[,>]|1
MAGLEV hand|update_call<\(anonymous namespace\)::HandMaglev|1' ;;
  bench_float_adrc) table='double dobc|update_call<dobc::Loop<dobc::Dobc<dobc::LinearEso<2, double>|1
double hand|hand_call<double>|1
float dobc|update_call<dobc::Loop<dobc::Dobc<dobc::LinearEso<2, float>|1
float hand|hand_call<float>|1' ;;
  bench_mpc) table='DMC folded dobc|dmc_step_folded|1|DMC hand
DMC hand|hand_dmc_step|1
DMC default dobc|dmc_step_default|1|DMC hand' ;;
  bench_runner) table='Ch.1 dobc|run_ch1_callback_dobc|1000
Ch.1 hand|run_ch1_callback_hand|1000' ;;
  *) echo "count_instructions: $(basename "$bin"): not one of bench_loop, bench_float_adrc, bench_mpc, bench_runner" >&2; exit 1 ;;
esac
key() {  # awk function text shared by both passes
  printf '  function key(s) {\n'
  printf '%s\n' "$table" | while IFS='|' read -r label re units hand; do
    printf '    if (s ~ /%s/) return "%s"\n' "$(printf '%s' "$re" | sed 's,/,\\/,g')" "$label"
  done
  printf '    return ""\n  }\n'
  printf '  function units(k) {\n'
  printf '%s\n' "$table" | while IFS='|' read -r label re units hand; do
    printf '    if (k == "%s") return %s\n' "$label" "$units"
  done
  printf '    return 1\n  }\n'
  printf '  function labels(ks) { return split("%s", ks, ",") }\n' "$(printf '%s\n' "$table" | cut -d'|' -f1 | paste -sd,)"
  printf '  function hand_of(k) {\n'
  printf '%s\n' "$table" | while IFS='|' read -r label re units hand; do
    [ -n "$hand" ] && printf '    if (k == "%s") return "%s"\n' "$label" "$hand"
  done
  printf '    h = k; sub(/ dobc$/, " hand", h); return h\n  }\n'
  cat << 'AWK'
  function num(s) { gsub(",", "", s); return s + 0 }
  # the first three counts of a line, percentages removed: Ir (instructions), Dr (loads), Dw (stores)
  function counts(s, f) { gsub(/\( *[0-9.]+%\)/, "", s); split(s, f, " ") }
AWK
}
# Pass 1 (call tree): a block is its callers ("<" lines, "(Nx)" calls each) and then the
# function ("*" line, inclusive counts). With -g a function has a block per source file of its
# inlined code; the one holding its entry (the largest) counts everything below it.
callgrind_annotate --threshold=100 --inclusive=yes --auto=no --tree=caller "$out" 2> /dev/null | awk "$(key)"'
  /^ *$/ { calls = 0; next }
  / < / { if (match($0, /\([0-9,]+x\)/)) calls += num(substr($0, RSTART + 1, RLENGTH - 3)); next }
  / \* / {
    k = key($0)
    if (k == "" || calls == 0) next
    counts($0, f)
    if (num(f[1]) > ir[k]) { ir[k] = num(f[1]); dr[k] = num(f[2]); dw[k] = num(f[3]); n[k] = calls }
  }
  END {
    printf "%-14s %13s %8s %8s %10s\n", "per unit", "instructions", "loads", "stores", "units"
    nk = labels(ks)
    for (i = 1; i <= nk; ++i) {
      k = ks[i]
      if (!n[k]) { print "count_instructions: no calls of the function of " k > "/dev/stderr"; exit 1 }
      u = n[k] * units(k)
      printf "%-14s %13.1f %8.1f %8.1f %10d\n", k, ir[k] / u, dr[k] / u, dw[k] / u, u
    }
    for (i = 1; i <= nk; ++i) {
      a = ks[i]; if (a !~ / dobc$/) continue
      b = hand_of(a); w = a; sub(/ dobc$/, "", w)
      if (n[b]) printf "ratio dobc / hand-written, %s: %.2f (instructions)\n", w,
                       (ir[a] / (n[a] * units(a))) / (ir[b] / (n[b] * units(b)))
    }
    for (i = 1; i <= nk; ++i) printf "%s\t%d\n", ks[i], n[ks[i]] * units(ks[i]) > "'"$log"'"  # for pass 2
  }'
# Pass 2 (exclusive counts per function and source file; without debug information every
# line's file is ???: nothing more to print): the dobc updates by source file.
callgrind_annotate --threshold=100 --inclusive=no --auto=no "$out" 2> /dev/null | awk -v calls_file="$log" "$(key)"'
  BEGIN { while ((getline l < calls_file) > 0) { split(l, w, "\t"); c[w[1]] = w[2] } }
  {
    k = key($0)
    if (k !~ / dobc$/) next
    counts($0, f)
    if (f[1] == ".") next
    file = $0
    sub(/:[^\/]*\(anonymous namespace\)::.*/, "", file)
    sub(/.* /, "", file)
    sub(/^(.*\/)?include\/dobc\//, "dobc/", file); sub(/.*\/Eigen\/src\//, "Eigen/", file)
    sub(/.*\/include\/c\+\+\/[0-9]+\//, "std/", file); sub(/.*\/include\//, "", file)
    kk = k; sub(/ dobc$/, "", k)
    by[k "|" file] += num(f[1]) / c[kk]
    if (file != "???") files = 1
  }
  END {
    if (!files) exit
    print "dobc instructions per unit by source file (inlined code included):"
    for (b in by) { split(b, p, "|"); if (by[b] >= 0.5) printf "  %-8s %7.1f  %s\n", p[1], by[b], p[2] | "sort -k1,1 -k2,2nr" }
  }'
