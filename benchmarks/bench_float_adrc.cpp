// ns per Loop::update of the README's ADRC loop (LinearEso<2> exact ZOH, omega_o = 40,
// b0 = 0.5, PD law omega_c = 10, saturation +-50, Ts = 1 ms; docs/snippets/loop_quickstart.cpp)
// in double and in float (make_adrc_loop<2> / make_adrc_loop<2, float>), in one binary: the
// float / double ratio is the figure to report (docs/benchmarks.md, docs/precision.md). On the
// host both run in hardware; on a Cortex-M4F only float does. Each is timed inlined into the
// loop over the samples and one update per call through a function that is not inlined. The
// measurements come from the plant of the quickstart (m x'' + c x' + k x = u + d, m = 2,
// c = 0.5, k = 3; d = 2 from 2 s, the set-point 1 + 0.5 sin(0.05 t)) in closed loop with the
// double loop (explicit Euler, 10 sub-steps per sample), recorded before the timed regions and
// replayed to both (a measurement that ignores u would drive the loop into its limit).
// Usage: bench_float_adrc [--repeats N] [--scale S]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/controllers/adrc.hpp"

namespace {

double ref(double t) { return 1.0 + 0.5 * std::sin(0.05 * t); }

template <class L, class Y, class R>
__attribute__((noinline)) double update_call(L& loop, double t, const Y& y, R r) {
  return static_cast<double>(loop.update(t, y, r)(0));
}

template <class S>
dobc_bench::Result time_adrc(const std::string& name, const std::vector<double>& ys, bool per_call,
                             int repeats) {
  dobc::AdrcSettings s;
  s.b0 = 0.5;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = 1e-3;
  s.u_min = -50.0;
  s.u_max = 50.0;
  using Y = Eigen::Matrix<S, 1, 1>;
  std::vector<Y> yv;
  for (double y : ys) yv.push_back(Y(static_cast<S>(y)));
  const long n = static_cast<long>(ys.size());
  auto loop = dobc::make_adrc_loop<2, S>(s);
  const auto r = dobc_bench::measure(
      [&] {
        loop = dobc::make_adrc_loop<2, S>(s);
        loop.start(0.0);
        double acc = 0.0;
        for (long i = 0; i < n; ++i) {
          const double t = s.Ts * static_cast<double>(i);
          if (per_call)
            acc += update_call(loop, t, yv[static_cast<std::size_t>(i)], static_cast<S>(ref(t)));
          else
            acc += static_cast<double>(
                loop.update(t, yv[static_cast<std::size_t>(i)], static_cast<S>(ref(t)))(0));
        }
        dobc_bench::do_not_optimize(acc);
      },
      n, repeats);
  dobc_bench::print(name + (per_call ? ", one call per sample" : ", inlined"), r, "update");
  std::printf("  last u = %.9g\n", static_cast<double>(loop.applied()(0)));
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(200000 * args.scale);
  std::vector<double> ys(static_cast<std::size_t>(n));
  {
    dobc::AdrcSettings s;
    s.b0 = 0.5;
    s.omega_c = 10.0;
    s.omega_o = 40.0;
    s.Ts = 1e-3;
    s.u_min = -50.0;
    s.u_max = 50.0;
    auto loop = dobc::make_adrc_loop<2>(s);
    loop.start(0.0);
    double x = 0.0, v = 0.0, umax = 0.0;
    for (long k = 0; k < n; ++k) {
      const double t = 1e-3 * static_cast<double>(k);
      ys[static_cast<std::size_t>(k)] = x;
      const double u = loop.update(t, Eigen::Matrix<double, 1, 1>(x), ref(t))(0);
      umax = std::max(umax, std::abs(u));
      const double d = t >= 2.0 ? 2.0 : 0.0;
      for (int j = 0; j < 10; ++j) {
        const double a = (-3.0 * x - 0.5 * v + u + d) / 2.0;
        x += 1e-4 * v;
        v += 1e-4 * a;
      }
    }
    std::printf("recorded closed loop: max |u| = %.3g (limit 50)\n", umax);
  }
  for (bool per_call : {false, true}) {
    const auto d = time_adrc<double>("README ADRC loop, double", ys, per_call, args.repeats);
    const auto f = time_adrc<float>("README ADRC loop, float", ys, per_call, args.repeats);
    std::printf("ratio float / double (%s): %.2f (medians), %.2f (minima)\n\n",
                per_call ? "one call per sample" : "inlined", f.median_ns / d.median_ns,
                f.min_ns / d.min_ns);
  }
  return 0;
}
