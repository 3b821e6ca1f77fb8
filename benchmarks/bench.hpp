#pragma once
// Tiny timing harness for dobc's benchmarks (no framework): run a piece of work several times,
// report the median (and the spread) of the wall time per unit of work, e.g. ns per step.
//
//   dobc_bench::Args args(argc, argv);                  // --repeats N, --scale S
//   auto r = dobc_bench::measure([&] { ...n steps... }, n, args.repeats);
//   dobc_bench::print("rk4 Vector2d", r, "step");
//
// Speed is never asserted: the numbers depend on the machine and its load.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace dobc_bench {

/// Keeps the compiler from discarding a computed value (GCC/Clang).
template <class T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

/// Command line: `--repeats N` (default 11), `--scale S` multiplies the work (default 1).
struct Args {
  int repeats = 11;
  double scale = 1.0;
  Args(int argc, char** argv) {
    for (int i = 1; i + 1 < argc; ++i) {
      if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::max(1, std::atoi(argv[++i]));
      else if (std::strcmp(argv[i], "--scale") == 0) scale = std::max(1e-3, std::atof(argv[++i]));
    }
  }
};

/// Time per unit of work over the repeats, in nanoseconds.
struct Result {
  double median_ns = 0.0;
  double min_ns = 0.0;
  double max_ns = 0.0;
  long units = 0;
  int repeats = 0;
};

/// Runs `run()` `warmup` times untimed, then `repeats` times timed; `run()` performs `units`
/// units of work (steps, samples). Returns median/min/max ns per unit.
template <class F>
Result measure(F&& run, long units, int repeats = 11, int warmup = 2) {
  using clock = std::chrono::steady_clock;
  for (int i = 0; i < warmup; ++i) run();
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(repeats));
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = clock::now();
    run();
    const auto t1 = clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                 static_cast<double>(units));
  }
  std::sort(ns.begin(), ns.end());
  Result r;
  const std::size_t n = ns.size();
  r.median_ns = n % 2 ? ns[n / 2] : 0.5 * (ns[n / 2 - 1] + ns[n / 2]);
  r.min_ns = ns.front();
  r.max_ns = ns.back();
  r.units = units;
  r.repeats = repeats;
  return r;
}

/// One line: name, median ns per unit, [min, max], units x repeats.
inline void print(const std::string& name, const Result& r, const char* unit = "step") {
  std::printf("%-44s %10.2f ns/%s  [min %.2f, max %.2f]  (%ld %ss x %d)\n", name.c_str(),
              r.median_ns, unit, r.min_ns, r.max_ns, r.units, unit, r.repeats);
}

}  // namespace dobc_bench
