// ns per sampled step() of the nonlinear observers of Chapters 3-4 (issue 8: "the nonlinear
// observers are 1.5-3.2x hand-written code"), each beside a hand-written equivalent in the same
// binary: the same sampled update (one classic RK4 step with the input held and the measured
// state interpolated linearly from the previous sample, the candidate committed only if it is
// finite) written in plain doubles for this plant. Printed: dobc / hand and |dobc - hand| of the
// final estimate (must agree to rounding).
//   plant (a pendulum-like 2-state model, the shape of (3.8)):
//     x1' = x2,  x2' = -sin(x1) - 0.5 x2 + u + d
//   - NonlinearDo (3.5), p(x) = lambda x2, l = [0, lambda], lambda = 10 (supplied l)
//   - the same with l(x) derived by AutoDiff (DeriveGain)
//   - HarmonicNdo (3.13), exosystem A = [0 1; -w^2 0], C = [1 0], w = 2,
//     p(x) = [l1 x2, l2 x2], l1 = 10, l2 = 24
//   - HighOrderDo<2,1,1,1> (4.9) (ramp DO), F = [0; 1], gains (20, 100)
// Input u = sin(1e-3 k), measurement x = [sin(2e-3 k), cos(2e-3 k)] (tabulated before the
// timed region), Ts = 1 ms.
// Usage: bench_nonlinear_observers [--repeats N] [--scale S]
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/observers/ndo.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
constexpr double Ts = 1e-3;
constexpr double lambda = 10.0;

// the signals, tabulated outside the timed region so that the timing is the observer's
std::vector<double> u_tab, x1_tab, x2_tab;
void tabulate(long n) {
  u_tab.resize(n), x1_tab.resize(n), x2_tab.resize(n);
  for (long k = 0; k < n; ++k) {
    u_tab[k] = std::sin(1e-3 * k);
    x1_tab[k] = std::sin(2e-3 * k);
    x2_tab[k] = std::cos(2e-3 * k);
  }
}
V2 meas(long k) { return V2(x1_tab[k], x2_tab[k]); }
double input(long k) { return u_tab[k]; }

void line(const char* name, double dobc_ns, double hand_ns, double diff) {
  std::printf("%-40s dobc %7.2f  hand %7.2f ns/step   dobc/hand %.2f   |dobc - hand| %.1e\n", name,
              dobc_ns, hand_ns, dobc_ns / hand_ns, diff);
}

// the known part of the model, written once for both sides
inline double f2(double x1, double x2) { return -std::sin(x1) - 0.5 * x2; }

// hand-written sampled RK4 step of a (up to) two-state observer dz/dt = rhs(z, x1, x2, dz) over
// [x0, x] (the measured state interpolated linearly); the candidate is committed only if finite
template <class Rhs>
bool hand_rk4(const Rhs& rhs, double z[2], const double x0[2], const double x[2]) {
  const double h = Ts, h2 = 0.5 * Ts;
  const double m1 = 0.5 * (x0[0] + x[0]), m2 = 0.5 * (x0[1] + x[1]);
  double k1[2], k2[2], k3[2], k4[2];
  rhs(z[0], z[1], x0[0], x0[1], k1);
  rhs(z[0] + h2 * k1[0], z[1] + h2 * k1[1], m1, m2, k2);
  rhs(z[0] + h2 * k2[0], z[1] + h2 * k2[1], m1, m2, k3);
  rhs(z[0] + h * k3[0], z[1] + h * k3[1], x[0], x[1], k4);
  const double n0 = z[0] + (h / 6.0) * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
  const double n1 = z[1] + (h / 6.0) * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
  if (!std::isfinite(n0) || !std::isfinite(n1)) return false;
  z[0] = n0, z[1] = n1;
  return true;
}
// the hand-written sampled loop: finite u and x only, x held at the first sample, the previous
// sample kept; `step(u, x_prev, x)` returns whether it committed
template <class Step>
void hand_run(long n, const Step& step) {
  double xp[2] = {0.0, 0.0};
  bool have = false;
  for (long k = 0; k < n; ++k) {
    const double u = u_tab[k], x[2] = {x1_tab[k], x2_tab[k]};
    if (!have) xp[0] = x[0], xp[1] = x[1];
    if (std::isfinite(u) && std::isfinite(x[0]) && std::isfinite(x[1]) && step(u, xp, x)) {
      xp[0] = x[0], xp[1] = x[1];
      have = true;
    }
  }
}
// the known part of the model as the observers take it: f(x) and g1 = g2 = [0; 1]
V2 model_f(const V2& x) { return V2(x(1), f2(x(0), x(1))); }
V2 model_g(const V2&) { return V2(0.0, 1.0); }
const auto f = [](const V2& x) { return model_f(x); };
const auto g = [](const V2& x) { return model_g(x); };

// the timed dobc side, the same for every observer
template <class Obs>
dobc_bench::Result run(Obs& obs, long n, int repeats) {
  return dobc_bench::measure([&] {
    obs.reset();
    for (long k = 0; k < n; ++k) {
      obs.step(Ts, V1(input(k)), meas(k));
      dobc_bench::do_not_optimize(obs.disturbance_estimate());
    }
  }, n, repeats);
}

// Each observer's pair (dobc and hand-written) is timed in a function of its own, as a user's
// loop would be: with all of them inlined into main, GCC's bound on how much one function may
// grow by inlining stopped inlining the HarmonicNdo step (54.8 ns there, 39.1 ns in a
// function of its own; the hand-written side unchanged).

// ---- constant NDO (3.5), supplied l and AutoDiff l ----------------------------------------
__attribute__((noinline)) void bench_ndo(long n, int repeats) {
  auto p = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    return Eigen::Matrix<S, 1, 1>(S(lambda) * x(1));
  };
  auto l = [](const V2&) { return Eigen::RowVector2d(0.0, lambda); };
  auto ndo = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p, l);
  auto ndo_ad = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p);
  // z' = -l [f + g1 u + g2 (z + p)] = -lambda (f2 + u + z + lambda x2); d_hat = z + lambda x2
  double z[2] = {0.0, 0.0}, dh = 0.0;  // z[1] unused (scalar state)
  auto hand = dobc_bench::measure([&] {
    z[0] = 0.0;
    hand_run(n, [&](double u, const double* xp, const double* x) {
      auto rhs = [u](double zz, double, double x1, double x2, double* dz) {
        dz[0] = -lambda * (f2(x1, x2) + u + zz + lambda * x2);
        dz[1] = 0.0;
      };
      if (!hand_rk4(rhs, z, xp, x)) return false;
      dh = z[0] + lambda * x[1];
      dobc_bench::do_not_optimize(dh);
      return true;
    });
  }, n, repeats);
  const auto rd = run(ndo, n, repeats);
  line("NonlinearDo (3.5), supplied l", rd.median_ns, hand.median_ns,
       std::abs(ndo.disturbance_estimate()(0) - dh));
  const auto ra = run(ndo_ad, n, repeats);
  line("NonlinearDo (3.5), AutoDiff l", ra.median_ns, hand.median_ns,
       std::abs(ndo_ad.disturbance_estimate()(0) - dh));
}

// ---- harmonic NDO (3.13) -----------------------------------------------------------------
__attribute__((noinline)) void bench_harmonic_ndo(long n, int repeats) {
  const double w = 2.0, l1 = 10.0, l2 = 24.0;
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -w * w, 0.0;
  const Eigen::RowVector2d C(1.0, 0.0);
  auto p = [=](const V2& x) { return V2(l1 * x(1), l2 * x(1)); };
  auto l = [=](const V2&) {
    Eigen::Matrix2d L;
    L << 0.0, l1, 0.0, l2;
    return L;
  };
  auto h = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, C, f, g, g, p, l);
  const auto rd = run(h, n, repeats);
  // xi = z + p; r2 = f2 + u + xi1; z' = A xi - [l1; l2] r2; d_hat = xi1
  double z[2] = {0.0, 0.0}, dh = 0.0;
  auto hand = dobc_bench::measure([&] {
    z[0] = z[1] = 0.0;
    hand_run(n, [&](double u, const double* xp, const double* x) {
      auto rhs = [&](double a, double b, double x1, double x2, double* dz) {
        const double xi1 = a + l1 * x2, xi2 = b + l2 * x2;
        const double r2 = f2(x1, x2) + u + xi1;
        dz[0] = xi2 - l1 * r2;
        dz[1] = -w * w * xi1 - l2 * r2;
      };
      if (!hand_rk4(rhs, z, xp, x)) return false;
      dh = z[0] + l1 * x[1];
      dobc_bench::do_not_optimize(dh);
      return true;
    });
  }, n, repeats);
  line("HarmonicNdo (3.13), Ns = 2", rd.median_ns, hand.median_ns,
       std::abs(h.disturbance_estimate()(0) - dh));
}

// ---- ramp DO (4.9): HighOrderDo<2, 1, 1, 1> ------------------------------------------------
__attribute__((noinline)) void bench_high_order_do(long n, int repeats) {
  const double g0 = 20.0, g1 = 100.0;
  auto fk = [](double, const V2& x, const V1& u) { return V2(x(1), f2(x(0), x(1)) + u(0)); };
  dobc::HighOrderDo<2, 1, 1, 1, decltype(fk)> hod(V2(0.0, 1.0), Eigen::VectorXd(Eigen::Vector2d(g0, g1)), fk);
  const auto rd = run(hod, n, repeats);
  // F+ = [0 1]: g0 = x2 - z; d_hat = g0 g0 + g1 s1; z' = f2 + u + d_hat; s1' = g0
  double z[2] = {0.0, 0.0}, dh = 0.0;  // [z, s1]
  auto hand = dobc_bench::measure([&] {
    z[0] = z[1] = 0.0;
    hand_run(n, [&](double u, const double* xp, const double* x) {
      auto rhs = [&](double a, double b, double x1, double x2, double* dz) {
        const double e = x2 - a;
        dz[0] = f2(x1, x2) + u + g0 * e + g1 * b;
        dz[1] = e;
      };
      if (!hand_rk4(rhs, z, xp, x)) return false;
      dh = g0 * (x[1] - z[0]) + g1 * z[1];
      dobc_bench::do_not_optimize(dh);
      return true;
    });
  }, n, repeats);
  line("HighOrderDo<2,1,1,1> (4.9), ramp", rd.median_ns, hand.median_ns,
       std::abs(hod.disturbance_estimate()(0) - dh));
}

}  // namespace

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(100000 * args.scale);
  tabulate(n);
  bench_ndo(n, args.repeats);
  bench_harmonic_ndo(n, args.repeats);
  bench_high_order_do(n, args.repeats);
  return 0;
}
