// ns per Loop::update of the README's ADRC loop (LinearEso<2> exact ZOH, omega_o = 40,
// b0 = 0.5, PD law omega_c = 10, saturation +-50, Ts = 1 ms; docs/snippets/loop_quickstart.cpp)
// in double and in float (make_adrc_loop<2> / make_adrc_loop<2, float>), in one binary, each
// beside a hand-written discrete ADRC of the same math in the same scalar (HandAdrc below: the
// ESO's 3 x 3 update on the loop's own matrices, the PD law, the compensation -f_hat/b0, one
// clamp; it checks y, r and its new state and command for finiteness and holds its input
// otherwise). The ratios dobc / hand-written and float / double are the figures to report
// (docs/benchmarks.md, docs/precision.md). On the host float and double both run in hardware;
// on a Cortex-M4F only float does. Each pair is timed inlined into the loop over the samples
// and one update per call through a function that is not inlined (on both sides). The
// measurements come from the plant of the quickstart (m x'' + c x' + k x = u + d, m = 2,
// c = 0.5, k = 3; d = 2 from 2 s, the set-point 1 + 0.5 sin(0.05 t)) in closed loop with the
// double loop (explicit Euler, 10 sub-steps per sample), recorded before the timed regions and
// replayed to both (a measurement that ignores u would drive the loop into its limit). Before
// timing, both sides run over all samples and every command is compared: they must agree to
// the bit (the same operations in the same order); the binary exits with status 1 otherwise.
// Usage: bench_float_adrc [--repeats N] [--scale S]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/controllers/adrc.hpp"

namespace {

double ref(double t) { return 1.0 + 0.5 * std::sin(0.05 * t); }

dobc::AdrcSettings settings() {
  dobc::AdrcSettings s;
  s.b0 = 0.5;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = 1e-3;
  s.u_min = -50.0;
  s.u_max = 50.0;
  return s;
}

// The hand-written discrete ADRC in the scalar S, on the matrices of the library's ESO (taken
// once from a constructed loop): double, the direct form z+ = p + L_c (y - p_1),
// p = A_d z + B_d u; float, the increment form of docs/precision.md (A holds A_d - I, the
// first estimate kept as y_ref - eps). Then u = (kp (r - z_1) - kd z_2) / b0 + kdc z_3,
// kdc = -1/b0, clamped to [lo, hi]. A non-finite y or r, new state or command holds the input.
template <class S>
struct HandAdrc {
  static constexpr bool increment = !std::is_same<S, double>::value;
  S A[9], B[3], L[3];  // A column-major
  S kp, kd, b0, kdc, lo, hi;
  S z[3];
  S yref = 0, eps = 0;  // increment form
  S u = 0;
  bool first = true;
  DOBC_ALWAYS_INLINE S update(S y, S r) {
    if (!std::isfinite(y) || !std::isfinite(r)) return u;
    if (!first) {
      S p[3];
      for (int i = 0; i < 3; ++i) p[i] = A[i] * z[0] + A[3 + i] * z[1] + A[6 + i] * z[2] + B[i] * u;
      if constexpr (increment) {
        const S in = ((y - yref) + eps) - p[0];
        for (int i = 0; i < 3; ++i) p[i] = z[i] + (p[i] + L[i] * in);
        const S e = in - L[0] * in;
        p[0] = y - e;
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) return u;
        yref = y;
        eps = e;
      } else {
        const S in = y - p[0];
        for (int i = 0; i < 3; ++i) p[i] += L[i] * in;
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) return u;
      }
      z[0] = p[0];
      z[1] = p[1];
      z[2] = p[2];
    }
    first = false;
    const S c = (kp * (r - z[0]) - kd * z[1]) / b0 + kdc * z[2];
    if (!std::isfinite(c)) return u;
    u = c < lo ? lo : (c > hi ? hi : c);
    return u;
  }
};

template <class S>
HandAdrc<S> make_hand(const dobc::AdrcSettings& s) {
  const auto loop = dobc::make_adrc_loop<2, S>(s);
  const auto& eso = loop.controller().observer();
  HandAdrc<S> h{};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) h.A[3 * j + i] = eso.sampled_matrix()(i, j);
  for (int i = 0; i < 3; ++i) {
    h.B[i] = eso.Bd()(i);
    h.L[i] = eso.discrete_gain()(i);
    h.z[i] = eso.state()(i);
  }
  h.yref = h.z[0];
  h.kp = static_cast<S>(s.omega_c * s.omega_c);
  h.kd = static_cast<S>(2.0 * s.omega_c);
  h.b0 = static_cast<S>(s.b0);
  h.kdc = static_cast<S>(-1.0 / s.b0);
  h.lo = static_cast<S>(s.u_min);
  h.hi = static_cast<S>(s.u_max);
  return h;
}

template <class L, class Y, class R>
__attribute__((noinline)) double update_call(L& loop, double t, const Y& y, R r) {
  return static_cast<double>(loop.update(t, y, r)(0));
}
template <class L, class Y, class R>
__attribute__((noinline)) double update_sample_call(L& loop, long k, const Y& y, R r) {
  return static_cast<double>(loop.update_sample(k, y, r)(0));
}
template <class S>
__attribute__((noinline)) double hand_call(HandAdrc<S>& h, S y, S r) {
  return static_cast<double>(h.update(y, r));
}

// The loop over the samples with Loop::update() inlined into it (GCC's flatten: every call in
// the body is inlined, as the hand-written update, DOBC_ALWAYS_INLINE, is into its loop below;
// left to itself, GCC keeps Loop::update out of line here). The loop runs on a local copy (the
// compiler may keep its state on its own stack frame or in registers, as the hand-written
// side's local), copied back for the last-u check.
template <class L, class Y, class S>
__attribute__((noinline, flatten)) double run_inlined(L& loop, double Ts, const std::vector<Y>& yv,
                                                       const std::vector<S>& rs) {
  L local = loop;
  double acc = 0.0;
  const long n = static_cast<long>(yv.size());
  for (long i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    acc += static_cast<double>(local.update(Ts * static_cast<double>(i), yv[k], rs[k])(0));
  }
  loop = local;
  return acc;
}

struct Pair {
  dobc_bench::Result dobc, hand;
};

// per_call: one noinline call per sample; indexed (with per_call): the loop driven by its
// sample number, Loop::update_sample(k, y, r) (t = k Ts formed only where used: the float
// loop's clock, docs/embedded.md), started with start(0, u, Ts)
template <class S>
Pair time_adrc(const std::string& name, const std::vector<double>& ys, bool per_call,
               int repeats, bool indexed = false) {
  const dobc::AdrcSettings s = settings();
  using Y = Eigen::Matrix<S, 1, 1>;
  const long n = static_cast<long>(ys.size());
  std::vector<Y> yv;
  std::vector<S> ysv, rs;
  for (long i = 0; i < n; ++i) {
    yv.push_back(Y(static_cast<S>(ys[static_cast<std::size_t>(i)])));
    ysv.push_back(static_cast<S>(ys[static_cast<std::size_t>(i)]));
    rs.push_back(static_cast<S>(ref(s.Ts * static_cast<double>(i))));
  }
  const HandAdrc<S> hand0 = make_hand<S>(s);
  // the check: every command of both sides, to the bit
  {
    auto loop = dobc::make_adrc_loop<2, S>(s);
    loop.start(0.0, Y::Zero(), s.Ts);
    HandAdrc<S> h = hand0;
    long bad = 0;
    double worst = 0.0;
    for (long i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const S a = indexed ? loop.update_sample(i, yv[k], rs[k])(0)
                          : loop.update(s.Ts * static_cast<double>(i), yv[k], rs[k])(0);
      const S b = h.update(ysv[k], rs[k]);
      if (a != b) ++bad;
      worst = std::max(worst, std::abs(static_cast<double>(a) - static_cast<double>(b)));
    }
    if (bad != 0 || loop.status() != dobc::StepStatus::ok || loop.rejected_samples() != 0) {
      std::printf("%s: dobc and hand-written commands differ at %ld of %ld samples (largest "
                  "difference %.3g)\n", name.c_str(), bad, n, worst);
      std::exit(1);
    }
    std::printf("%s: dobc and hand-written commands agree to the bit at all %ld samples\n",
                name.c_str(), n);
  }
  auto loop = dobc::make_adrc_loop<2, S>(s);
  const auto rd = dobc_bench::measure(
      [&] {
        double acc = 0.0;
        if (per_call) {
          loop = dobc::make_adrc_loop<2, S>(s);  // the caller's object, as hand-written below
          loop.start(0.0, Y::Zero(), s.Ts);
          for (long i = 0; i < n; ++i) {
            const std::size_t k = static_cast<std::size_t>(i);
            const double t = s.Ts * static_cast<double>(i);
            if (indexed)
              acc += update_sample_call(loop, i, yv[k], rs[k]);
            else
              acc += update_call(loop, t, yv[k], rs[k]);
          }
        } else {
          loop = dobc::make_adrc_loop<2, S>(s);
          loop.start(0.0, Y::Zero(), s.Ts);
          acc = run_inlined(loop, s.Ts, yv, rs);
        }
        dobc_bench::do_not_optimize(acc);
      },
      n, repeats);
  HandAdrc<S> hand = hand0;
  const auto rh = dobc_bench::measure(
      [&] {
        double acc = 0.0;
        if (per_call) {
          hand = hand0;  // the caller's object: its state stays in memory between calls
          for (long i = 0; i < n; ++i) {
            const std::size_t k = static_cast<std::size_t>(i);
            acc += hand_call(hand, ysv[k], rs[k]);
          }
        } else {
          HandAdrc<S> local = hand0;  // a local: the compiler may keep its state in registers
          for (long i = 0; i < n; ++i) {
            const std::size_t k = static_cast<std::size_t>(i);
            acc += static_cast<double>(local.update(ysv[k], rs[k]));
          }
          hand = local;
        }
        dobc_bench::do_not_optimize(acc);
      },
      n, repeats);
  const std::string form =
      name + (indexed ? ", by sample number" : per_call ? ", one call per sample" : ", inlined");
  dobc_bench::print(form + ", dobc", rd, "update");
  dobc_bench::print(form + ", hand", rh, "update");
  std::printf("  ratio dobc / hand-written: %.2f (medians), %.2f (minima); last u = %.9g / %.9g\n",
              rd.median_ns / rh.median_ns, rd.min_ns / rh.min_ns,
              static_cast<double>(loop.applied()(0)), static_cast<double>(hand.u));
  return Pair{rd, rh};
}

}  // namespace

int main(int argc, char** argv) {
  dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(200000 * args.scale);
  std::vector<double> ys(static_cast<std::size_t>(n));
  {
    auto loop = dobc::make_adrc_loop<2>(settings());
    loop.start(0.0);
    double x = 0.0, v = 0.0, umax = 0.0;
    long saturated = 0;
    for (long k = 0; k < n; ++k) {
      const double t = 1e-3 * static_cast<double>(k);
      ys[static_cast<std::size_t>(k)] = x;
      const double u = loop.update(t, Eigen::Matrix<double, 1, 1>(x), ref(t))(0);
      umax = std::max(umax, std::abs(u));
      if (std::abs(u) >= 50.0) ++saturated;
      const double d = t >= 2.0 ? 2.0 : 0.0;
      for (int j = 0; j < 10; ++j) {
        const double a = (-3.0 * x - 0.5 * v + u + d) / 2.0;
        x += 1e-4 * v;
        v += 1e-4 * a;
      }
    }
    std::printf("recorded closed loop: max |u| = %.3g (limit 50), saturated at %ld of %ld samples\n\n",
                umax, saturated, n);
  }
  {  // the loop driven by its sample number (Loop::update_sample), one call per sample
    const Pair d = time_adrc<double>("README ADRC loop, double", ys, true, args.repeats, true);
    const Pair f = time_adrc<float>("README ADRC loop, float", ys, true, args.repeats, true);
    std::printf("ratio float / double (by sample number): dobc %.2f, hand-written %.2f "
                "(medians)\n\n", f.dobc.median_ns / d.dobc.median_ns,
                f.hand.median_ns / d.hand.median_ns);
  }
  for (bool per_call : {false, true}) {
    const Pair d = time_adrc<double>("README ADRC loop, double", ys, per_call, args.repeats);
    const Pair f = time_adrc<float>("README ADRC loop, float", ys, per_call, args.repeats);
    std::printf("ratio float / double (%s): dobc %.2f, hand-written %.2f (medians)\n\n",
                per_call ? "one call per sample" : "inlined", f.dobc.median_ns / d.dobc.median_ns,
                f.hand.median_ns / d.hand.median_ns);
  }
  return 0;
}
