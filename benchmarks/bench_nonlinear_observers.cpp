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

// hand-written sampled RK4 step of a scalar-state observer dz/dt = rhs(z, x1, x2): x held at the
// previous sample x0 on the first step, interpolated linearly afterwards
template <class Rhs>
bool hand_rk4(const Rhs& rhs, double& z, const double x0[2], const double x[2]) {
  const double h = Ts, h2 = 0.5 * Ts;
  const double m1 = 0.5 * (x0[0] + x[0]), m2 = 0.5 * (x0[1] + x[1]);
  const double k1 = rhs(z, x0[0], x0[1]);
  const double k2 = rhs(z + h2 * k1, m1, m2);
  const double k3 = rhs(z + h2 * k2, m1, m2);
  const double k4 = rhs(z + h * k3, x[0], x[1]);
  const double zn = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (!std::isfinite(zn)) return false;
  z = zn;
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(100000 * args.scale);
  tabulate(n);
  auto f = [](const V2& x) { return V2(x(1), f2(x(0), x(1))); };
  auto g = [](const V2&) { return V2(0.0, 1.0); };

  // ---- constant NDO (3.5), supplied l and AutoDiff l ----------------------------------------
  {
    auto p = [](const auto& x) {
      using S = typename std::decay_t<decltype(x)>::Scalar;
      return Eigen::Matrix<S, 1, 1>(S(lambda) * x(1));
    };
    auto l = [](const V2&) { return Eigen::RowVector2d(0.0, lambda); };
    auto ndo = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p, l);
    auto ndo_ad = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p);
    auto run = [&](auto& obs) {
      return dobc_bench::measure([&] {
        obs.reset();
        for (long k = 0; k < n; ++k) {
          obs.step(Ts, V1(input(k)), meas(k));
          dobc_bench::do_not_optimize(obs.disturbance_estimate());
        }
      }, n, args.repeats);
    };
    // z' = -l [f + g1 u + g2 (z + p)] = -lambda (f2 + u + z + lambda x2); d_hat = z + lambda x2
    double z = 0.0, dh = 0.0;
    auto hand = dobc_bench::measure([&] {
      z = 0.0;
      double xp[2] = {0.0, 0.0};
      bool have = false;
      for (long k = 0; k < n; ++k) {
        const double u = input(k);
        const V2 xm = meas(k);
        const double x[2] = {xm(0), xm(1)};
        if (!have) xp[0] = x[0], xp[1] = x[1];
        auto rhs = [u](double zz, double x1, double x2) {
          return -lambda * (f2(x1, x2) + u + zz + lambda * x2);
        };
        if (std::isfinite(u) && std::isfinite(x[0]) && std::isfinite(x[1]) && hand_rk4(rhs, z, xp, x)) {
          dh = z + lambda * x[1];
          xp[0] = x[0], xp[1] = x[1];
          have = true;
        }
        dobc_bench::do_not_optimize(dh);
      }
    }, n, args.repeats);
    const auto rd = run(ndo);
    line("NonlinearDo (3.5), supplied l", rd.median_ns, hand.median_ns,
         std::abs(ndo.disturbance_estimate()(0) - dh));
    const auto ra = run(ndo_ad);
    line("NonlinearDo (3.5), AutoDiff l", ra.median_ns, hand.median_ns,
         std::abs(ndo_ad.disturbance_estimate()(0) - dh));
  }

  // ---- harmonic NDO (3.13) -----------------------------------------------------------------
  {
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
    auto rd = dobc_bench::measure([&] {
      h.reset();
      for (long k = 0; k < n; ++k) {
        h.step(Ts, V1(input(k)), meas(k));
        dobc_bench::do_not_optimize(h.disturbance_estimate());
      }
    }, n, args.repeats);
    // xi = z + p; r2 = f2 + u + xi1; z' = A xi - [l1; l2] r2; d_hat = xi1
    double z1 = 0.0, z2 = 0.0, dh = 0.0;
    auto hand = dobc_bench::measure([&] {
      z1 = z2 = 0.0;
      double xp[2] = {0.0, 0.0};
      bool have = false;
      for (long k = 0; k < n; ++k) {
        const double u = input(k);
        const V2 xm = meas(k);
        const double x[2] = {xm(0), xm(1)};
        if (!have) xp[0] = x[0], xp[1] = x[1];
        auto rhs = [&](double a, double b, double x1, double x2, double& da, double& db) {
          const double xi1 = a + l1 * x2, xi2 = b + l2 * x2;
          const double r2 = f2(x1, x2) + u + xi1;
          da = xi2 - l1 * r2;
          db = -w * w * xi1 - l2 * r2;
        };
        const double hh = Ts, h2 = 0.5 * Ts;
        const double m1 = 0.5 * (xp[0] + x[0]), m2 = 0.5 * (xp[1] + x[1]);
        double a1, b1, a2, b2, a3, b3, a4, b4;
        rhs(z1, z2, xp[0], xp[1], a1, b1);
        rhs(z1 + h2 * a1, z2 + h2 * b1, m1, m2, a2, b2);
        rhs(z1 + h2 * a2, z2 + h2 * b2, m1, m2, a3, b3);
        rhs(z1 + hh * a3, z2 + hh * b3, x[0], x[1], a4, b4);
        const double n1 = z1 + (hh / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        const double n2 = z2 + (hh / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        if (std::isfinite(u) && std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(n1) &&
            std::isfinite(n2)) {
          z1 = n1, z2 = n2;
          dh = z1 + l1 * x[1];
          xp[0] = x[0], xp[1] = x[1];
          have = true;
        }
        dobc_bench::do_not_optimize(dh);
      }
    }, n, args.repeats);
    line("HarmonicNdo (3.13), Ns = 2", rd.median_ns, hand.median_ns,
         std::abs(h.disturbance_estimate()(0) - dh));
  }

  // ---- ramp DO (4.9): HighOrderDo<2, 1, 1, 1> ------------------------------------------------
  {
    const double g0 = 20.0, g1 = 100.0;
    auto fk = [](double, const V2& x, const V1& u) { return V2(x(1), f2(x(0), x(1)) + u(0)); };
    dobc::HighOrderDo<2, 1, 1, 1, decltype(fk)> hod(V2(0.0, 1.0), Eigen::VectorXd(Eigen::Vector2d(g0, g1)), fk);
    auto rd = dobc_bench::measure([&] {
      hod.reset();
      for (long k = 0; k < n; ++k) {
        hod.step(Ts, V1(input(k)), meas(k));
        dobc_bench::do_not_optimize(hod.disturbance_estimate());
      }
    }, n, args.repeats);
    // F+ = [0 1]: g0 = x2 - z; d_hat = g0 g0 + g1 s1; z' = f2 + u + d_hat; s1' = g0
    double z = 0.0, s1 = 0.0, dh = 0.0;
    auto hand = dobc_bench::measure([&] {
      z = s1 = 0.0;
      double xp[2] = {0.0, 0.0};
      bool have = false;
      for (long k = 0; k < n; ++k) {
        const double u = input(k);
        const V2 xm = meas(k);
        const double x[2] = {xm(0), xm(1)};
        if (!have) xp[0] = x[0], xp[1] = x[1];
        auto rhs = [&](double a, double b, double x1, double x2, double& da, double& db) {
          const double e = x2 - a;
          da = f2(x1, x2) + u + g0 * e + g1 * b;
          db = e;
        };
        const double hh = Ts, h2 = 0.5 * Ts;
        const double m1 = 0.5 * (xp[0] + x[0]), m2 = 0.5 * (xp[1] + x[1]);
        double a1, b1, a2, b2, a3, b3, a4, b4;
        rhs(z, s1, xp[0], xp[1], a1, b1);
        rhs(z + h2 * a1, s1 + h2 * b1, m1, m2, a2, b2);
        rhs(z + h2 * a2, s1 + h2 * b2, m1, m2, a3, b3);
        rhs(z + hh * a3, s1 + hh * b3, x[0], x[1], a4, b4);
        const double nz = z + (hh / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        const double ns = s1 + (hh / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        if (std::isfinite(u) && std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(nz) &&
            std::isfinite(ns)) {
          z = nz, s1 = ns;
          dh = g0 * (x[1] - z) + g1 * s1;
          xp[0] = x[0], xp[1] = x[1];
          have = true;
        }
        dobc_bench::do_not_optimize(dh);
      }
    }, n, args.repeats);
    line("HighOrderDo<2,1,1,1> (4.9), ramp", rd.median_ns, hand.median_ns,
         std::abs(hod.disturbance_estimate()(0) - dh));
  }
  return 0;
}
