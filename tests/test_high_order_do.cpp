// High-order disturbance observer (4.15)-(4.16) (constant q = 0, ramp q = 1, q-th order) on
// the PROPOSED first-order plant (4.6) x' = -x + u + d, F = 1, and on a 2-state plant with
// F = [1; 2] (reduced form (4.2), F^+ = [0.2 0.4]).
//
// Reference numbers are analytic. With z(0) = F^+ x(0) and zero integrals, d̂ = T(s) d with
// T = N(s)/P(s), P(s) = s^{q+1} + γ0 s^q + ... + γq, so the error e = d̂ - d has the Laplace
// transform E(s) = -s^{q+1} D(s) / P(s). For a polynomial d of degree <= q, s^{q+1} D(s) is a
// polynomial M(s) and, with distinct roots r_i of P,
//     e(t) = -Σ_i M(r_i)/P'(r_i) e^{r_i t}          (residues; evaluated in the test)
// and with the repeated root -10:
//   q = 1, d = 0.5 + 2t, P = (s+10)^2:   e = -[0.5(1 - 10t) + 2t] e^{-10t}
//   q = 2, d = 0.6t - 0.35t^2 (Fig. 4.4), P = (s+10)^3:
//                                        e = [-0.6(t - 5t^2) + 0.35 t^2] e^{-10t}
//   q = 0 on d = 2t, P = s + 10:        e = -0.2(1 - e^{-10t})   (offset -d1/γ0)
//   q = 1 on d = t^2, P = (s+10)^2:     e = -2[1/100 - e^{-10t}/100 - t e^{-10t}/10]
#include <climits>
#include <cfloat>
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/plants/example_4_6.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using Plant = dobc::plants::Example4_6;
const Plant plant{};
auto f46 = [](double, const V1& x, const V1& u) { return plant.f(x, u); };

// Runs plant (4.6) with input u(t) = sin(3t) (so that f matters) and disturbance d(t),
// stacked with the observer, RK4 at h; returns max |e(t) - eref(t)| over [0, T].
template <class Obs, class D, class E>
double max_dev(const Obs& obs, D d, E eref, double T, double h, double* e_end = nullptr) {
  constexpr int nz = Obs::nz;
  using S = Eigen::Matrix<double, 1 + nz, 1>;
  const V1 x0(0.3);
  S s;
  s(0) = x0(0);
  s.template tail<nz>() = dobc_test::initial_state(obs, x0);
  auto rhs = [&](double t, const S& st) {
    const V1 x(st(0));
    const typename Obs::State z = st.template tail<nz>();
    const V1 u(std::sin(3.0 * t));
    S ds;
    ds(0) = plant.derivative(t, x, u, V1(d(t)))(0);
    ds.template tail<nz>() = obs.derivative(t, z, u, x);
    return ds;
  };
  dobc::StepScratch<S> sc(s);
  double worst = 0.0;
  const long n = std::lround(T / h);
  for (long k = 0; k <= n; ++k) {
    const double t = k * h;
    const double e = obs.disturbance_output(typename Obs::State(s.template tail<nz>()), V1(s(0)))(0) - d(t);
    worst = std::max(worst, std::abs(e - eref(t)));
    if (e_end) *e_end = e;
    if (k < n) dobc::Rk4::step(rhs, t, s, h, sc);
  }
  return worst;
}
}  // namespace

int main() {
  // ---- gains from the roots of the error polynomial (4.21): the book's legends -----------
  {
    const Eigen::VectorXd g1 = dobc::high_order_do_gains(1, 10.0), g1b = dobc::high_order_do_gains(1, 20.0);
    const Eigen::VectorXd g2 = dobc::high_order_do_gains(2, 10.0), g2b = dobc::high_order_do_gains(2, 20.0);
    CHECK(g1.size() == 2 && g2.size() == 3);
    CHECK_NEAR(g1(0), 20.0, 1e-12);   // Fig. 4.2 (γ0, γ1) = (20, 100)
    CHECK_NEAR(g1(1), 100.0, 1e-12);
    CHECK_NEAR(g1b(0), 40.0, 1e-12);  // (40, 400)
    CHECK_NEAR(g1b(1), 400.0, 1e-12);
    CHECK_NEAR(g2(0), 30.0, 1e-12);   // Fig. 4.4 (30, 300, 1000)
    CHECK_NEAR(g2(1), 300.0, 1e-12);
    CHECK_NEAR(g2(2), 1000.0, 1e-12);
    CHECK_NEAR(g2b(0), 60.0, 1e-12);  // (60, 1200, 8000)
    CHECK_NEAR(g2b(1), 1200.0, 1e-12);
    CHECK_NEAR(g2b(2), 8000.0, 1e-9);
    Eigen::VectorXcd r(2);
    r << std::complex<double>(-2, 3), std::complex<double>(-2, -3);  // s^2 + 4s + 13
    const Eigen::VectorXd gc = dobc::high_order_do_gains(r);
    CHECK_NEAR(gc(0), 4.0, 1e-12);
    CHECK_NEAR(gc(1), 13.0, 1e-12);
  }

  const Eigen::Matrix<double, 1, 1> F1 = Eigen::Matrix<double, 1, 1>::Ones();
  // ---- q = 0 (constant DO (4.3)) on a constant (zero error) and on a ramp (offset) --------
  {
    auto obs = dobc::make_high_order_do<1, 1, 1, 0>(F1, dobc::high_order_do_gains(0, 10.0), f46);
    double e_end = 0.0;
    CHECK(max_dev(obs, [](double) { return 1.5; },
                  [](double t) { return -1.5 * std::exp(-10.0 * t); }, 2.0, 1e-3) < 1e-9);
    CHECK(max_dev(obs, [](double t) { return 2.0 * t; },
                  [](double t) { return -0.2 * (1.0 - std::exp(-10.0 * t)); }, 2.0, 1e-3,
                  &e_end) < 1e-9);
    CHECK_NEAR(e_end, -0.2, 1e-8);  // steady-state lag -d1/γ0 of the constant DO on a ramp
  }
  // ---- q = 1 (ramp DO (4.9)): zero steady-state error on ramps, (s+10)^2 decay --------------
  {
    auto obs = dobc::make_high_order_do<1, 1, 1, 1>(F1, dobc::high_order_do_gains(1, 10.0), f46);
    double e_end = 1.0;
    CHECK(max_dev(obs, [](double t) { return 0.5 + 2.0 * t; },
                  [](double t) { return -(0.5 * (1.0 - 10.0 * t) + 2.0 * t) * std::exp(-10.0 * t); },
                  2.0, 1e-3, &e_end) < 1e-9);
    CHECK(std::abs(e_end) < 1e-7);  // 2.55 e^-20 ≈ 5e-9
    // a quadratic leaves the offset -2 d2/γ1 = -0.02
    CHECK(max_dev(obs, [](double t) { return t * t; },
                  [](double t) {
                    return -2.0 * (0.01 - 0.01 * std::exp(-10.0 * t) - 0.1 * t * std::exp(-10.0 * t));
                  },
                  2.0, 1e-3, &e_end) < 1e-9);
    CHECK_NEAR(e_end, -0.02, 1e-8);
  }
  // ---- q = 2 on the PROPOSED Fig. 4.4 disturbance 0.6t - 0.35t^2 -------------------------
  {
    auto obs = dobc::make_high_order_do<1, 1, 1, 2>(F1, dobc::high_order_do_gains(2, 10.0), f46);
    double e_end = 1.0;
    CHECK(max_dev(obs, [](double t) { return 0.6 * t - 0.35 * t * t; },
                  [](double t) {
                    return (-0.6 * (t - 5.0 * t * t) + 0.35 * t * t) * std::exp(-10.0 * t);
                  },
                  2.0, 1e-3, &e_end) < 1e-9);
    CHECK_NEAR(e_end, 12.2 * std::exp(-20.0), 1e-10);  // (10.8 + 1.4) e^-20 = 2.5e-8
  }
  // ---- q = 3 with distinct roots (-4, -5, -6, -7) on a cubic: residue formula -------------
  {
    Eigen::VectorXd roots(4);
    roots << -4, -5, -6, -7;
    const Eigen::VectorXd g = dobc::high_order_do_gains(Eigen::VectorXcd(roots.cast<std::complex<double>>()));
    CHECK_NEAR(g(0), 22.0, 1e-12);   // 4+5+6+7
    CHECK_NEAR(g(3), 840.0, 1e-9);   // 4·5·6·7
    auto obs = dobc::make_high_order_do<1, 1, 1, 3>(F1, g, f46);
    // d = 1 + t - t^2 + 0.2 t^3: s^4 D(s) = s^3 + s^2 - 2 s + 1.2
    auto d = [](double t) { return 1.0 + t - t * t + 0.2 * t * t * t; };
    auto eref = [&](double t) {
      double e = 0.0;
      for (int i = 0; i < 4; ++i) {
        const double r = roots(i);
        const double M = r * r * r + r * r - 2.0 * r + 1.2;
        double dP = 1.0;
        for (int j = 0; j < 4; ++j)
          if (j != i) dP *= (r - roots(j));
        e -= M / dP * std::exp(r * t);
      }
      return e;
    };
    CHECK_NEAR(eref(0.0), -1.0, 1e-12);  // e(0) = -d(0)
    double e_end = 1.0;
    CHECK(max_dev(obs, d, eref, 4.0, 1e-3, &e_end) < 1e-9);
    CHECK(std::abs(e_end) < 1e-6);
  }
  // ---- reduced form (4.2) with F = [1; 2] and two channels --------------------------------
  {
    using V2 = Eigen::Vector2d;
    Eigen::Matrix<double, 2, 1> F;
    F << 1.0, 2.0;
    auto f = [](double, const V2& x, const V1& u) { return V2(-x(0) + u(0), -2.0 * x(1)); };
    auto obs = dobc::make_high_order_do<2, 1, 1, 1>(F, dobc::high_order_do_gains(1, 10.0), f);
    CHECK_NEAR(obs.pseudo_inverse()(0, 0), 0.2, 1e-15);
    CHECK_NEAR(obs.pseudo_inverse()(0, 1), 0.4, 1e-15);
    // sampled form, with the plant integrated finely between samples
    V2 x(0.1, -0.2);
    obs.initialize(x);
    const double dt = 1e-3;
    auto d = [](double t) { return 0.5 + 2.0 * t; };
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double tk = k * dt;
      const V1 u(std::cos(tk));
      auto rhs = [&](double t, const V2& xx) { return V2(f(t, xx, u) + F * d(t)); };
      for (int j = 0; j < 10; ++j) x = dobc::Rk4::step(rhs, tk + j * dt / 10, x, dt / 10);
      obs.step(dt, u, x);
      const double t = tk + dt;
      const double eref = -(0.5 * (1.0 - 10.0 * t) + 2.0 * t) * std::exp(-10.0 * t);
      worst = std::max(worst, std::abs(obs.disturbance_estimate()(0) - d(t) - eref));
    }
    // u is ZOH, so only the interpolation of x errs: O(dt^2)
    CHECK(worst < 1e-5);
    CHECK(std::abs(obs.disturbance_estimate()(0) - d(2.0)) < 1e-5);
    // two channels with different gains: F = I2, constant d, each decays at its own rate
    using M2 = Eigen::Matrix<double, 2, 2>;
    auto f2 = [](double, const V2& xx, const V2& u) { return V2(-xx + u); };
    Eigen::Matrix<double, 2, 1> gam;
    gam << 5.0, 50.0;
    auto obs2 = dobc::make_high_order_do<2, 2, 2, 0>(M2(M2::Identity()), gam, f2);
    V2 xx(0.0, 0.0);
    obs2.initialize(xx);
    const V2 dd(1.0, -2.0);
    for (int k = 0; k < 100; ++k) {
      auto rhs = [&](double, const V2& y) { return V2(-y + dd); };
      for (int j = 0; j < 10; ++j) xx = dobc::Rk4::step(rhs, 0.0, xx, 1e-4);
      obs2.step(1e-3, V2::Zero(), xx);
    }
    CHECK_NEAR(obs2.disturbance_estimate()(0), 1.0 * (1.0 - std::exp(-5.0 * 0.1)), 1e-6);
    CHECK_NEAR(obs2.disturbance_estimate()(1), -2.0 * (1.0 - std::exp(-50.0 * 0.1)), 1e-5);
  }
  // ---- the known part frozen at a point; the sampled step's 3 model evaluations ------------
  {
    using V2 = Eigen::Vector2d;
    Eigen::Matrix<double, 2, 1> F;
    F << 1.0, 2.0;  // F^+ = [0.2 0.4]
    int f_calls = 0;
    auto f = [&f_calls](double t, const V2& x, const V1& u) {
      ++f_calls;
      return V2(-x(0) + u(0) + t, -2.0 * x(1));
    };
    auto obs = dobc::make_high_order_do<2, 1, 1, 1>(F, dobc::high_order_do_gains(1, 10.0), f);
    const V2 x(0.5, -0.25);
    const V1 u(0.3);
    // F^+ x = 0.2 0.5 + 0.4 (-0.25) = 0; F^+ f(1, x, u) = 0.2 (0.8) + 0.4 (0.5) = 0.36
    const auto pt = obs.at(1.0, u, x);
    CHECK_NEAR(pt.Fpx(0), 0.0, 1e-15);
    CHECK_NEAR(pt.Fpf(0), 0.36, 1e-15);
    // s = [z, g1] = [0.1, 0.05]: g0 = F^+ x - z = -0.1, d̂ = 20 g0 + 100 g1 = 3,
    // z' = F^+ f + d̂ = 3.36, g1' = g0 = -0.1 ((4.9); gains (20, 100) of (s + 10)^2)
    const V2 s(0.1, 0.05);
    CHECK_NEAR(obs.derivative_at(pt, s)(0), 3.36, 1e-14);
    CHECK_NEAR(obs.derivative_at(pt, s)(1), -0.1, 1e-15);
    CHECK((obs.derivative_at(pt, s) - obs.derivative(1.0, s, u, x)).norm() == 0.0);
    CHECK_NEAR(obs.output_at(pt, s)(0), 3.0, 1e-14);
    // the sampled step = RK4 of derivative() with x interpolated linearly, f evaluated 3 times
    const V2 x0(0.1, 0.2), x1(0.12, 0.17);
    obs.initialize(x0, 0.5);
    V2 sr = obs.state();
    dobc::detail::rk4_interpolated(
        [&](double t, const V2& ss, const V2& xx) { return obs.derivative(t, ss, u, xx); }, 0.5,
        0.01, x0, x1, sr);
    f_calls = 0;
    CHECK(obs.step(0.01, u, x1) == dobc::StepStatus::ok);
    CHECK(f_calls == 3);
    CHECK_NEAR((obs.state() - sr).norm(), 0.0, 1e-15);
    CHECK_NEAR(obs.disturbance_estimate()(0), obs.disturbance_output(sr, x1)(0), 1e-14);
  }
  // ---- step(): non-finite data held, no allocation ----------------------------------------
  {
    auto obs = dobc::make_high_order_do<1, 1, 1, 2>(F1, dobc::high_order_do_gains(2, 10.0), f46);
    obs.initialize(V1(0.0));
    obs.step(1e-3, V1(0.0), V1(0.01));
    const auto s = obs.state();
    CHECK(obs.step(1e-3, V1(0.0), V1(NAN)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(0.0, V1(0.0), V1(0.02)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.state() == s);
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) obs.step(1e-3, V1(0.1), V1(0.01 * k));
    const auto ds = obs.derivative(0.0, obs.state(), V1(0.1), V1(0.5));
    CHECK(g.count() == 0);
    CHECK(std::isfinite(ds(0)));
  }
  // ---- item 5 of issue 27: a stall is sub-stepped (h ρ <= 1, ρ = the largest root modulus) ---
  {
    // plant (4.6) at rest: x* = u + d = 1.5 (u = 0.5, d = 1), x held. q = 0, γ0 = 10
    // (ρ = 10): d̂' = -γ0 (d̂ - d), so after m RK4 sub-steps d̂ - 1 = -R(-10 dt/m)^m exactly
    // (one RK4 step over 1 s, the old step: d̂ = 1 - R(-10) = -290.7, "ok").
    auto R = [](double z) { return 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0; };
    const V1 xs(1.5), u(0.5);
    auto c = dobc::make_high_order_do<1, 1, 1, 0>(F1, dobc::high_order_do_gains(0, 10.0), f46);
    c.initialize(xs);
    CHECK_NEAR(c.error_rate(), 10.0, 1e-12);
    auto r = dobc::make_high_order_do<1, 1, 1, 1>(F1, dobc::high_order_do_gains(1, 10.0), f46);
    r.initialize(xs);
    CHECK_NEAR(r.error_rate(), 10.0, 1e-6);  // the double root of (s + 10)^2
    for (double dt : {1.0, 10.0, 1000.0}) {
      auto a = c;
      auto b = r;
      long allocs = 0;
      dobc::StepStatus sa, sb;
      {
        dobc_test::AllocGuard g;
        sa = a.step(dt, u, xs);
        sb = b.step(dt, u, xs);
        allocs = g.count();
      }
      CHECK(sa == dobc::StepStatus::ok && sb == dobc::StepStatus::ok);
      CHECK(allocs == 0);
      const double m = std::ceil(10.0 * dt - 1e-9);
      CHECK_NEAR(a.disturbance_estimate()(0), 1.0 - std::pow(R(-10.0 * dt / m), m), 1e-12);
      CHECK(std::abs(a.disturbance_estimate()(0) - 1.0) < 6e-5);  // 0.375^10 at 1 s
      CHECK(std::abs(b.disturbance_estimate()(0) - 1.0) < 1e-3);  // the ramp DO: a double mode
    }
    // beyond dobc::max_substeps: rejected_sample_time, nothing touched
    auto a = c;
    a.step(1e-3, u, xs);
    const auto before = a;
    CHECK(a.step(1e5, u, xs) == dobc::StepStatus::rejected_sample_time);
    CHECK(a.state() == before.state() && a.disturbance_estimate() == before.disturbance_estimate() &&
          a.time() == before.time());
    // snapshot (contract item 3): save, step, restore, bit for bit, allocation-free
    dobc_test::check_snapshot("HighOrderDo<Q=1>", r, 1e-3, [](int k) { return V1(0.5 + 0.1 * k); },
                              [](int k) { return V1(1.5 + 0.01 * k); }, 5);
  }
  // ---- validation ------------------------------------------------------------------------
  {
    Eigen::Matrix<double, 2, 1> F0 = Eigen::Matrix<double, 2, 1>::Zero();
    auto f = [](double, const Eigen::Vector2d& x, const V1&) { return x; };
    CHECK_THROWS_NAMING((dobc::make_high_order_do<2, 1, 1, 1>(F0, dobc::high_order_do_gains(1, 1.0), f)), "F");
    F0(0) = NAN;
    CHECK_THROWS_NAMING((dobc::make_high_order_do<2, 1, 1, 1>(F0, dobc::high_order_do_gains(1, 1.0), f)), "F");
    Eigen::VectorXd bad(2);
    bad << 1.0, -1.0;  // s^2 + s - 1: not Hurwitz
    CHECK_THROWS_NAMING((dobc::make_high_order_do<1, 1, 1, 1>(F1, bad, f46)), "gammas");
    bad << 1.0, NAN;
    CHECK_THROWS_NAMING((dobc::make_high_order_do<1, 1, 1, 1>(F1, bad, f46)), "gammas");
    Eigen::VectorXd wrong(3);
    wrong << 1, 2, 3;
    CHECK_THROWS_NAMING((dobc::make_high_order_do<1, 1, 1, 1>(F1, wrong, f46)), "gammas");
    CHECK_THROWS_NAMING(dobc::high_order_do_gains(1, -2.0), "omega");
    CHECK_THROWS_NAMING(dobc::high_order_do_gains(-1, 2.0), "q");
    Eigen::VectorXcd r(1);
    r << std::complex<double>(1.0, 0.0);
    CHECK_THROWS_NAMING(dobc::high_order_do_gains(r), "roots");
    auto obs = dobc::make_high_order_do<1, 1, 1, 1>(F1, dobc::high_order_do_gains(1, 1.0), f46);
    CHECK_THROWS_NAMING(obs.initialize(V1(INFINITY)), "x0");
  }
  // ---- the conformance suite; integer edge of the gain helper -----------------------------
  {
    auto f = [](double, const V1& x, const V1& u) { return V1(-x(0) + u(0)); };
    const auto obs = dobc::make_high_order_do<1, 1, 1, 2>(Eigen::Matrix<double, 1, 1>(1.0),
                                                          dobc::high_order_do_gains(2, 10.0), f);
    dobc_test::check_observer_conformance("HighOrderDo<Q=2>", obs, 1e-3, V1(0.5), V1(0.2));
    CHECK_THROWS_NAMING(dobc::high_order_do_gains(INT_MAX, 10.0), "q");
    CHECK_THROWS_NAMING(dobc::high_order_do_gains(40, 1e300), "omega");
  }
  return dobc_test::report("test_high_order_do");
}
