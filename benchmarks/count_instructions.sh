#!/usr/bin/env bash
# Instructions, loads and stores per update of bench_loop's "one call per sample" form, dobc
# beside the hand-written update: valgrind's callgrind counts of each noinline update_call
# function (inclusive) over its number of calls. Counts, not seconds: the same for the same binary whatever
# else the machine does, so they compare builds where wall times do not (docs/benchmarks.md:
# the host's two speed modes). A measurement, not a test: nothing is asserted.
#   benchmarks/count_instructions.sh [path/to/bench_loop]     (default build-bench/benchmarks/bench_loop)
# Built with -g (e.g. CMAKE_BUILD_TYPE=RelWithDebInfo plus -O3, or by hand), the binary lets
# callgrind attribute inlined code to its source file: the script then also prints, for each
# dobc update, its instructions per source file (which header the extra instructions are in).
# Needs valgrind (Debian: valgrind). bench_loop runs with --repeats 1 --scale 0.05 (a few
# seconds under callgrind); the number of calls of each update_call is callgrind's own count.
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
# The four update_call functions: key, and the calls of each (from its callers' "(Nx)").
key() {  # awk function text shared by both passes
  cat << 'AWK'
  function key(s) {
    if (s ~ /update_call<dobc::Loop<.*LinearDo<1, 1, 1>/) return "Ch.1 dobc"
    if (s ~ /update_call<\(anonymous namespace\)::HandCh1/) return "Ch.1 hand"
    if (s ~ /update_call<dobc::Loop<.*LinearDo<3, 1, 3>/) return "MAGLEV dobc"
    if (s ~ /update_call<\(anonymous namespace\)::HandMaglev/) return "MAGLEV hand"
    return ""
  }
  function num(s) { gsub(",", "", s); return s + 0 }
  # the first three counts of a line, percentages removed: Ir (instructions), Dr (loads), Dw (stores)
  function counts(s, f) { gsub(/\( *[0-9.]+%\)/, "", s); split(s, f, " ") }
AWK
}
# Pass 1 (call tree): a block is its callers ("<" lines, "(Nx)" calls each) and then the
# function ("*" line, inclusive counts). With -g a function has a block per source file of its
# inlined code; the one holding its entry (the largest) counts everything below it.
callgrind_annotate --inclusive=yes --auto=no --tree=caller "$out" 2> /dev/null | awk "$(key)"'
  /^ *$/ { calls = 0; next }
  / < / { if (match($0, /\([0-9,]+x\)/)) calls += num(substr($0, RSTART + 1, RLENGTH - 3)); next }
  / \* / {
    k = key($0)
    if (k == "" || calls == 0) next
    counts($0, f)
    if (num(f[1]) > ir[k]) { ir[k] = num(f[1]); dr[k] = num(f[2]); dw[k] = num(f[3]); n[k] = calls }
  }
  END {
    printf "%-12s %13s %8s %8s %8s\n", "per update", "instructions", "loads", "stores", "calls"
    split("Ch.1 dobc,Ch.1 hand,MAGLEV dobc,MAGLEV hand", ks, ",")
    for (i = 1; i <= 4; ++i) {
      k = ks[i]
      if (!n[k]) { print "count_instructions: no calls of update_call for " k > "/dev/stderr"; exit 1 }
      printf "%-12s %13.1f %8.1f %8.1f %8d\n", k, ir[k] / n[k], dr[k] / n[k], dw[k] / n[k], n[k]
    }
    printf "ratio dobc / hand-written: Ch.1 %.2f (instructions), MAGLEV %.2f\n",
           (ir["Ch.1 dobc"] / n["Ch.1 dobc"]) / (ir["Ch.1 hand"] / n["Ch.1 hand"]),
           (ir["MAGLEV dobc"] / n["MAGLEV dobc"]) / (ir["MAGLEV hand"] / n["MAGLEV hand"])
    for (i = 1; i <= 4; ++i) printf "%s\t%d\n", ks[i], n[ks[i]] > "'"$log"'"  # for pass 2
  }'
# Pass 2 (exclusive counts per function and source file; without debug information every
# line's file is ???: nothing more to print): the dobc updates by source file.
callgrind_annotate --inclusive=no --auto=no "$out" 2> /dev/null | awk -v calls_file="$log" "$(key)"'
  BEGIN { while ((getline l < calls_file) > 0) { split(l, w, "\t"); c[w[1]] = w[2] } }
  {
    k = key($0)
    if (k !~ / dobc$/) next
    counts($0, f)
    if (f[1] == ".") next
    file = $0
    sub(/:double \(anonymous namespace\)::update_call<.*/, "", file)
    sub(/.* /, "", file)
    sub(/^(.*\/)?include\/dobc\//, "dobc/", file); sub(/.*\/Eigen\/src\//, "Eigen/", file)
    sub(/.*\/include\/c\+\+\/[0-9]+\//, "std/", file); sub(/.*\/include\//, "", file)
    sub(/ dobc$/, "", k)
    by[k "|" file] += num(f[1]) / c[k " dobc"]
    if (file != "???") files = 1
  }
  END {
    if (!files) exit
    print "dobc instructions per update by source file (inlined code included):"
    for (b in by) { split(b, p, "|"); if (by[b] >= 0.5) printf "  %-7s %7.1f  %s\n", p[1], by[b], p[2] | "sort -k1,1 -k2,2nr" }
  }'
