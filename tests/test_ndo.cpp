// Nonlinear disturbance observers of Chapter 3: the constant NDO (3.5)-(3.7) and the harmonic
// NDO (3.13)-(3.15) on the book's example (3.8), AutoDiff-derived gains, vector disturbances,
// the sampled step(), allocation-freedom and parameter validation.
//
// Reference numbers are analytic:
//  - constant NDO, p = λ x2: l g2 = λ, so d̂' = -λ(d̂ - d) and for d = 5·1(t-6), d̂(0) = 0,
//    d̂(t) = 5(1 - e^{-λ(t-6)}) for t >= 6 (book Fig. 3.2, λ = 1 and 10).
//  - harmonic NDO, A = [0 2; -2 0], C = [1 0], p = [λ1 x2, λ2 x2]^T, λ1 = λ2 = 10:
//    A_ξ = [-10 2; -12 0], det(sI - A_ξ) = s^2 + 10 s + 24 = (s+4)(s+6) (book l.1112).
//    Eigenvectors [1,3] (for -4) and [1,2] (for -6); with ξ(0) = [0, 3] (d = 3 sin 2t,
//    PROPOSED) and ξ̂(0) = 0, e_ξ(0) = [0,-3] = -3[1,3] + 3[1,2], so
//    d̂ - d = e_ξ1(t) = 3(e^{-6t} - e^{-4t})  (worked by hand).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "dobc/core/integrators.hpp"
#include "dobc/design/harmonic_gain.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_3_8.hpp"
#include "../examples/scenarios/ch03.hpp"  // the book's composite law of (3.8)
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V2 = Eigen::Vector2d;
using V1 = Eigen::Matrix<double, 1, 1>;
using M12 = Eigen::Matrix<double, 1, 2>;
using Plant = dobc::plants::Example3_8;

auto f38 = [](const V2& x) { return Plant::f(x); };
auto g138 = [](const V2& x) { return Plant::g1(x); };
auto g238 = [](const V2& x) { return Plant::g2(x); };

// p(x) = λ x2 as a generic callable (for AutoDiff)
struct PConst {
  double lambda;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 1, 1> r;
    r(0) = lambda * x(1);
    return r;
  }
};
// p(x) = [λ1 x2, λ2 x2]^T
struct PHarm {
  double l1, l2;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 2, 1> r;
    r(0) = l1 * x(1);
    r(1) = l2 * x(1);
    return r;
  }
};

// Closed loop (3.8) + observer, stacked [x; z], RK4 at step h, from x0; calls rec(t, x, z).
// dist(t, tk) gets the stage time t and the start tk of the current step (so that a step
// disturbance can switch exactly on a step boundary).
template <class Obs, class Dist, class Rec>
void run_stacked(const Obs& obs, const Plant& plant, Dist dist, V2 x0, double T, double h,
                 Rec rec) {
  using Z = typename Obs::State;
  constexpr int nz = Obs::nz;
  using S = Eigen::Matrix<double, 2 + nz, 1>;
  S s;
  s.template head<2>() = x0;
  s.template tail<nz>() = dobc_test::initial_state(obs, x0);
  double tk = 0.0;
  auto rhs = [&](double t, const S& st) {
    const V2 x = st.template head<2>();
    const Z z = st.template tail<nz>();
    const double dh = obs.disturbance_output(z, x)(0);
    const Plant::Input u = ch03::book_law(x, dh);
    S ds;
    ds.template head<2>() = plant.derivative(t, x, u, Plant::Disturbance::Constant(dist(t, tk)));
    ds.template tail<nz>() = obs.derivative(t, z, u, x);
    return ds;
  };
  dobc::StepScratch<S> sc(s);
  const long n = static_cast<long>(std::lround(T / h));
  rec(0.0, V2(s.template head<2>()), Z(s.template tail<nz>()));
  for (long k = 0; k < n; ++k) {
    tk = k * h;
    dobc::Rk4::step(rhs, tk, s, h, sc);
    rec((k + 1) * h, V2(s.template head<2>()), Z(s.template tail<nz>()));
  }
}
}  // namespace

int main() {
  const Plant plant{};
  // ---- constant NDO (3.5) on (3.8): d̂ = 5(1 - e^{-λ(t-6)}) exactly (Fig. 3.2) -------------
  for (double lambda : {1.0, 10.0}) {
    auto obs = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{lambda});
    // AutoDiff gain l(x) = [0, λ] and l g2 = λ at arbitrary states
    for (const V2& x : {V2(0.3, -1.2), V2(2.0, 5.0)}) {
      const M12 l = obs.gain(x);
      CHECK_NEAR(l(0), 0.0, 1e-15);
      CHECK_NEAR(l(1), lambda, 1e-15);
      CHECK_NEAR(obs.error_matrix(x)(0, 0), -lambda, 1e-14);
    }
    obs.require_hurwitz_at(V2(0.1, 0.2));
    double max_err = 0.0, d_at_7 = 0.0;
    auto dist = [](double, double tk) { return tk >= 6.0 - 1e-9 ? 5.0 : 0.0; };
    run_stacked(obs, plant, dist, V2(1.0, 0.0), 20.0, 1e-3,
                [&](double t, const V2& x, const V1& z) {
                  const double dh = obs.disturbance_output(z, x)(0);
                  const double ref = t < 6.0 - 1e-9 ? 0.0 : 5.0 * (1.0 - std::exp(-lambda * (t - 6.0)));
                  max_err = std::max(max_err, std::abs(dh - ref));
                  if (std::abs(t - 7.0) < 1e-9) d_at_7 = dh;
                });
    CHECK(max_err < 1e-8);
    CHECK_NEAR(d_at_7, 5.0 * (1.0 - std::exp(-lambda)), 1e-8);
  }

  // ---- supplied gain == derived gain -------------------------------------------------------
  {
    auto lsup = [](const V2&) { return M12(0.0, 10.0); };
    auto a = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0}, lsup);
    auto b = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
    const V2 x(0.7, -0.4);
    const V1 z(0.3), u(1.5);
    CHECK_NEAR((a.derivative(0.0, z, u, x) - b.derivative(0.0, z, u, x)).norm(), 0.0, 1e-14);
    // (3.5) by hand: ż = -λ[λ x2 z-term...] = -l[g2(z + p) + f + g1 u]
    const double sx = std::sin(0.7);
    const double by_hand = -10.0 * ((0.3 + 10.0 * -0.4) + 0.7 * -0.4 + (1.0 + sx * sx) * 1.5);
    CHECK_NEAR(a.derivative(0.0, z, u, x)(0), by_hand, 1e-12);
    CHECK_NEAR(a.disturbance_output(z, x)(0), 0.3 + 10.0 * -0.4, 1e-15);
  }

  // ---- AutoDiff on a nonlinear p, vector disturbance (Nd = 2) ------------------------------
  {
    // x' = [x2; -x1] + u + d, g1 = g2 = I, p(x) = [2 x1 + x1^3, 3 x2 + sin x2]:
    // l(x) = diag(2 + 3 x1^2, 3 + cos x2), error dynamics -l(x), each channel decays.
    auto f = [](const V2& x) { return V2(x(1), -x(0)); };
    auto gI = [](const V2&) { return Eigen::Matrix2d::Identity().eval(); };
    auto p = [](const auto& x) {
      using S = typename std::decay_t<decltype(x)>::Scalar;
      using std::sin;
      Eigen::Matrix<S, 2, 1> r;
      r(0) = 2.0 * x(0) + x(0) * x(0) * x(0);
      r(1) = 3.0 * x(1) + sin(x(1));
      return r;
    };
    auto obs = dobc::make_nonlinear_do<2, 2, 2>(f, gI, gI, p);
    const V2 x(0.5, -1.1);
    const Eigen::Matrix2d l = obs.gain(x);
    CHECK_NEAR(l(0, 0), 2.0 + 3.0 * 0.25, 1e-14);
    CHECK_NEAR(l(1, 1), 3.0 + std::cos(-1.1), 1e-14);
    CHECK_NEAR(l(0, 1), 0.0, 1e-15);
    CHECK_NEAR(l(1, 0), 0.0, 1e-15);
    // open-loop plant with u = 0 held at a fixed state x (x' = 0 needs d = -f): take the
    // sampled step() with x constant; then d̂ obeys d̂' = -l(x)(d̂ - d) with d = -f(x) and
    // l constant: d̂_i(t) = d_i (1 - e^{-l_ii t}).
    obs.initialize(x);
    const V2 d = -f(x);
    const double dt = 1e-3;
    for (int k = 0; k < 500; ++k) obs.step(dt, V2::Zero(), x);
    // RK4 with constant data: exact to O((l dt)^5)
    CHECK_NEAR(obs.disturbance_estimate()(0), d(0) * (1.0 - std::exp(-l(0, 0) * 0.5)), 1e-9);
    CHECK_NEAR(obs.disturbance_estimate()(1), d(1) * (1.0 - std::exp(-l(1, 1) * 0.5)), 1e-9);
    CHECK_NEAR(obs.time(), 0.5, 1e-12);
  }

  // ---- harmonic NDO (3.13): eigenvalues -4, -6 and the analytic error (Fig. 3.4) -----------
  {
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    const M12 C(1.0, 0.0);
    auto obs = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, C, f38, g138, g238, PHarm{10.0, 10.0});
    for (const V2& x : {V2(0.0, 0.0), V2(1.3, -2.0)}) {
      const Eigen::Matrix2d Axi = obs.error_matrix(x);
      CHECK_NEAR(Axi(0, 0), -10.0, 1e-14);
      CHECK_NEAR(Axi(0, 1), 2.0, 1e-14);
      CHECK_NEAR(Axi(1, 0), -12.0, 1e-14);
      CHECK_NEAR(Axi(1, 1), 0.0, 1e-14);
      Eigen::Vector2d ev = Axi.eigenvalues().real();
      std::sort(ev.data(), ev.data() + 2);
      CHECK_NEAR(ev(0), -6.0, 1e-12);
      CHECK_NEAR(ev(1), -4.0, 1e-12);
    }
    obs.require_hurwitz_at(V2(0.2, 0.1));
    // d = C ξ with ξ(0) = [0, 3]: d = 3 sin 2t
    auto dist = [](double t, double) { return 3.0 * std::sin(2.0 * t); };
    double max_err = 0.0, err_at_1 = 0.0, err_at_6 = 1.0;
    run_stacked(obs, plant, dist, V2(0.5, 0.0), 6.0, 1e-3,
                [&](double t, const V2& x, const V2& z) {
                  const double e = obs.disturbance_output(z, x)(0) - dist(t, t);
                  const double ref = 3.0 * (std::exp(-6.0 * t) - std::exp(-4.0 * t));
                  max_err = std::max(max_err, std::abs(e - ref));
                  if (std::abs(t - 1.0) < 1e-9) err_at_1 = e;
                  if (std::abs(t - 6.0) < 1e-9) err_at_6 = e;
                });
    CHECK(max_err < 1e-8);
    CHECK_NEAR(err_at_1, 3.0 * (std::exp(-6.0) - std::exp(-4.0)), 1e-8);  // -0.04753
    CHECK(std::abs(err_at_6) < 1.2e-10);  // 3(e^-36 - e^-24) = -1.1e-10: exponential decay
    // the unstable choice λ1 = -10 is rejected, naming p
    auto bad = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, C, f38, g138, g238, PHarm{-10.0, 10.0});
    CHECK_THROWS_NAMING(bad.require_hurwitz_at(V2(0.0, 0.0)), "p");
    auto bad_const = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{-1.0});
    CHECK_THROWS_NAMING(bad_const.require_hurwitz_at(V2(0.0, 0.0)), "p");
  }

  // ---- Theorem 3.2 gain design (3.27)-(3.28), references from SciPy ------------------------
  // scipy.linalg.solve_continuous_are(A.T, C.T, Q, [[1/(2 alpha0)]]) = X, K = X C^T, P = X^-1:
  //   alpha0 = 1,   Q = I:            K = [0.974417642894041, 0.22474487139159]
  //                                   P = [1.072853814452416 -0.202041028867288; . 0.875981471335665]
  //   alpha0 = 0.5, Q = diag(2, 0.5): K = [1.576477521006425, 0.121320343559641]
  {
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    const M12 C(1.0, 0.0);
    const dobc::design::HarmonicGainDesign g = dobc::design::design_harmonic_gain(A, C, 1.0, Eigen::Matrix2d::Identity());
    CHECK_NEAR(g.K(0, 0), 0.974417642894041, 1e-10);
    CHECK_NEAR(g.K(1, 0), 0.22474487139159, 1e-10);
    CHECK_NEAR(g.P(0, 0), 1.072853814452416, 1e-10);
    CHECK_NEAR(g.P(0, 1), -0.202041028867288, 1e-10);
    CHECK_NEAR(g.P(1, 1), 0.875981471335665, 1e-10);
    // (3.23) P K = C^T, (3.27) A^T P + P A - 2 alpha0 C^T C < 0, (3.21) A_bar Hurwitz
    CHECK_NEAR((g.P * g.K - C.transpose()).norm(), 0.0, 1e-10);
    const Eigen::Matrix2d lmi = A.transpose() * g.P + g.P * A - 2.0 * C.transpose() * C;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(lmi);
    CHECK_NEAR(es.eigenvalues()(0), -1.437990735667835, 1e-9);
    CHECK_NEAR(es.eigenvalues()(1), -0.562009264332165, 1e-9);
    CHECK_NEAR((lmi + g.P * Eigen::Matrix2d::Identity() * g.P).norm(), 0.0, 1e-10);  // = -P Q P
    CHECK(dobc::validate::spectral_abscissa(g.A_bar) < -0.48);  // -0.48720882144702 ± 2.0523j
    // strictly positive real C (jw I - A_bar)^-1 K on a frequency grid (3.20)
    double min_re = 1e9;
    for (double w = 0.0; w < 200.0; w += 0.01) {
      const Eigen::Matrix2cd M = std::complex<double>(0.0, w) * Eigen::Matrix2cd::Identity() -
                                 g.A_bar.cast<std::complex<double>>();
      const std::complex<double> G =
          (C.cast<std::complex<double>>() * M.inverse() * g.K.cast<std::complex<double>>())(0, 0);
      min_re = std::min(min_re, G.real() * (1.0 + w * w));  // Re G ~ 1/w^2 at high frequency
    }
    CHECK(min_re > 0.0);
    const dobc::design::HarmonicGainDesign g2 =
        dobc::design::design_harmonic_gain(A, C, 0.5, Eigen::Vector2d(2.0, 0.5).asDiagonal().toDenseMatrix());
    CHECK_NEAR(g2.K(0, 0), 1.576477521006425, 1e-10);
    CHECK_NEAR(g2.K(1, 0), 0.121320343559641, 1e-10);
    // the designed K in the NDO of (3.8): p(x) = K x2 (p0 = L_f h = x2 for h = x1, alpha = 1)
    const Eigen::Vector2d K = g.K.col(0);
    auto pK = [K](const auto& x) {
      using S = typename std::decay_t<decltype(x)>::Scalar;
      Eigen::Matrix<S, 2, 1> r;
      r(0) = K(0) * x(1);
      r(1) = K(1) * x(1);
      return r;
    };
    auto obs = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, C, f38, g138, g238, pK);
    CHECK_NEAR((obs.error_matrix(V2(0.4, -0.3)) - g.A_bar).norm(), 0.0, 1e-12);
    obs.require_hurwitz_at(V2(0.0, 0.0));
    CHECK_THROWS_NAMING(dobc::design::design_harmonic_gain(A, C, 0.0, Eigen::Matrix2d::Identity()), "alpha0");
    CHECK_THROWS_NAMING(dobc::design::design_harmonic_gain(A, C, 1.0, Eigen::Matrix2d::Zero()), "Q");
    Eigen::Matrix2d Au;
    Au << 1, 0, 0, 0;  // unstable mode unobservable from C = [0 1]
    CHECK_THROWS_NAMING(dobc::design::design_harmonic_gain(Au, M12(0.0, 1.0), 1.0, Eigen::Matrix2d::Identity()),
                        "(A, C)");
  }

  // ---- sampled step(): second-order convergence to the exact estimate ----------------------
  {
    // plant (3.8) with the book law integrated finely; observer stepped at dt with the
    // samples; error of d̂ at t = 8 against 5(1 - e^{-10·2}) with λ = 10.
    auto err_at = [&](double dt) {
      auto obs = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
      V2 x(1.0, 0.0);
      obs.initialize(x);
      const int n = static_cast<int>(std::lround(8.0 / dt));
      const int sub = 10;
      for (int k = 0; k < n; ++k) {
        const double tk = k * dt;
        const Plant::Input u = ch03::book_law(x, obs.disturbance_estimate()(0));
        auto rhs = [&](double t, const V2& xx) {
          return plant.derivative(t, xx, u, Plant::Disturbance::Constant(tk >= 6.0 - 1e-9 ? 5.0 : 0.0));
        };
        for (int j = 0; j < sub; ++j) x = dobc::Rk4::step(rhs, tk + j * dt / sub, x, dt / sub);
        obs.step(dt, u, x);
      }
      return std::abs(obs.disturbance_estimate()(0) - 5.0 * (1.0 - std::exp(-20.0)));
    };
    const double e1 = err_at(0.01), e2 = err_at(0.005);
    CHECK(e1 < 1e-3);
    CHECK_NEAR(std::log2(e1 / e2), 2.0, 0.3);
  }

  // ---- the model frozen at a point: (3.13) as dz/dt = E z + b; the sampled step's 3 points ---
  {
    // at x = (0.7, -0.4), u = 1.5, for (3.8): p = [10 x2, 10 x2] = [-4, -4], l = [0 10; 0 10],
    // A p = [2(-4), -2(-4)] = [-8, 8]; g2 C p + f + g1 u has second entry
    // r2 = -4 + 0.7(-0.4) + (1 + sin^2 0.7) 1.5, so b = A p - l r = [-8 - 10 r2, 8 - 10 r2]
    // and E = A - l g2 C = [-10 2; -12 0] (the error matrix, (3.14)).
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    int f_calls = 0;
    auto fc = [&f_calls](const V2& x) { ++f_calls; return Plant::f(x); };
    auto obs = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(1.0, 0.0), fc, g138, g238, PHarm{10.0, 10.0});
    const V2 x(0.7, -0.4);
    const V1 u(1.5);
    const auto pt = obs.at(0.0, u, x);
    const double sx = std::sin(0.7);
    const double r2 = -4.0 + 0.7 * -0.4 + (1.0 + sx * sx) * 1.5;
    CHECK_NEAR(pt.b(0), -8.0 - 10.0 * r2, 1e-13);
    CHECK_NEAR(pt.b(1), 8.0 - 10.0 * r2, 1e-13);
    CHECK_NEAR(pt.p(0), -4.0, 1e-15);
    CHECK_NEAR(pt.p(1), -4.0, 1e-15);
    CHECK_NEAR((pt.E - obs.error_matrix(x)).norm(), 0.0, 1e-15);
    CHECK_NEAR(pt.E(1, 0), -12.0, 1e-14);
    const V2 z(0.3, -0.2);
    CHECK((obs.derivative_at(pt, z) - obs.derivative(0.0, z, u, x)).norm() == 0.0);
    CHECK_NEAR(obs.derivative(0.0, z, u, x)(0), -10.0 * 0.3 + 2.0 * -0.2 + pt.b(0), 1e-13);
    CHECK_NEAR(obs.output_at(pt, z)(0), 0.3 - 4.0, 1e-15);
    // the sampled step is the RK4 step of derivative() with x interpolated linearly (the
    // shared rk4_interpolated), the model evaluated at the 3 distinct points, not 4 times
    const V2 x0(0.1, 0.2), x1(0.12, 0.17);
    obs.initialize(x0);
    V2 zr = obs.state();
    dobc::detail::rk4_interpolated(
        [&](double t, const V2& zz, const V2& xx) { return obs.derivative(t, zz, u, xx); }, 0.0,
        0.01, x0, x1, zr);
    f_calls = 0;
    CHECK(obs.step(0.01, u, x1) == dobc::StepStatus::ok);
    CHECK(f_calls == 3);
    CHECK_NEAR((obs.state() - zr).norm(), 0.0, 1e-15);
    CHECK_NEAR(obs.disturbance_estimate()(0), obs.disturbance_output(zr, x1)(0), 1e-15);
  }

  // ---- non-finite data held; allocation-free step() and derivative() ------------------------
  {
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    auto obs = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(1.0, 0.0), f38, g138, g238,
                                                    PHarm{10.0, 10.0});
    obs.initialize(V2(0.1, 0.2));
    obs.step(0.01, V1(0.5), V2(0.11, 0.19));
    const V2 z_before = obs.state();
    const double e_before = obs.disturbance_estimate()(0);
    CHECK(obs.step(0.01, V1(0.5), V2(NAN, 0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(0.01, V1(INFINITY), V2(0.1, 0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(-0.01, V1(0.5), V2(0.1, 0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.state() == z_before);
    CHECK(obs.disturbance_estimate()(0) == e_before);
    CHECK(obs.step(0.01, V1(0.5), V2(0.12, 0.18)) == dobc::StepStatus::ok);
    CHECK(obs.state() != z_before);

    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) obs.step(0.01, V1(0.5), V2(0.1 + 0.001 * k, 0.2));
    const V2 dz = obs.derivative(0.0, obs.state(), V1(0.5), V2(0.1, 0.2));
    const V1 e = obs.disturbance_output(obs.state(), V2(0.1, 0.2));
    CHECK(g.count() == 0);
    CHECK(std::isfinite(dz(0)) && std::isfinite(e(0)));
  }

  // ---- validation at construction / configuration -------------------------------------------
  {
    Eigen::Matrix2d A;
    A << 0, NAN, -2, 0;
    CHECK_THROWS_NAMING((dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(1.0, 0.0), f38, g138, g238,
                                                            PHarm{1, 1})),
                        "A");
    A(0, 1) = 2.0;
    CHECK_THROWS_NAMING((dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(INFINITY, 0.0), f38, g138,
                                                            g238, PHarm{1, 1})),
                        "C");
    auto obs = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{1.0});
    CHECK_THROWS_NAMING(obs.reset(V1(NAN)), "z0");
    CHECK_THROWS_NAMING(obs.initialize(V2(NAN, 0.0)), "x0");
  }
  // ---- item 5 of issue 27: a stall (dt of 1 s, 10 s, 1000 s) is sub-stepped, not one RK4 step --
  {
    // x' = -x + u + d, g1 = g2 = 1, p = λ x (l = λ, E = -λ, ‖E‖∞ = λ = 10), x held at its
    // equilibrium x* = u + d = 1.5 (u = 0.5, d = 1): d̂ - 1 = R(-λh)^m (d̂(0) - 1) for m RK4
    // sub-steps h = dt/m (R(z) = 1 + z + z²/2 + z³/6 + z⁴/24), m = ceil(λ dt) when λ dt > 1.
    // One RK4 step over dt (the old step) gives d̂ = 1 - R(-10 dt): -290.7 for dt = 1 s,
    // -4.2e6 for 10 s, -4.2e14 for 1000 s, all "ok".
    auto f1 = [](const V1& x) { return V1(-x(0)); };
    auto g1 = [](const V1&) { return V1(1.0); };
    auto p1 = [](const auto& x) { Eigen::Matrix<typename std::decay_t<decltype(x)>::Scalar, 1, 1> r; r(0) = 10.0 * x(0); return r; };
    auto obs0 = dobc::make_nonlinear_do<1, 1, 1>(f1, g1, g1, p1);
    const V1 xs(1.5), u(0.5);
    obs0.initialize(xs);
    CHECK(obs0.error_rate_at(obs0.at(0.0, u, xs)) == 10.0);
    auto R = [](double z) { return 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0; };
    for (double dt : {1.0, 10.0, 1000.0}) {
      auto obs = obs0;
      long allocs = 0;
      dobc::StepStatus st;
      {
        dobc_test::AllocGuard g;
        st = obs.step(dt, u, xs);
        allocs = g.count();
      }
      CHECK(st == dobc::StepStatus::ok);
      CHECK(allocs == 0);
      const double m = std::ceil(10.0 * dt);
      CHECK_NEAR(obs.disturbance_estimate()(0), 1.0 - std::pow(R(-10.0 * dt / m), m), 1e-12);
      CHECK(std::abs(obs.disturbance_estimate()(0) - 1.0) < 6e-5);  // 0.375^10 = 5.5e-5 at 1 s
      CHECK(obs.time() == dt);
    }
    // the sub-step count: dt = 0.25 s, λ dt = 2.5 -> m = 3 sub-steps of 1/12 s, exactly
    {
      auto obs = obs0;
      CHECK(obs.step(0.25, u, xs) == dobc::StepStatus::ok);
      CHECK_NEAR(obs.disturbance_estimate()(0), 1.0 - std::pow(R(-10.0 / 12.0), 3), 1e-14);
      // λ dt = 1: one RK4 step over dt (the common case, unchanged)
      auto one = obs0;
      CHECK(one.step(0.1, u, xs) == dobc::StepStatus::ok);
      CHECK_NEAR(one.disturbance_estimate()(0), 1.0 - R(-1.0), 1e-15);
    }
    // beyond dobc::max_substeps (1e6 s needs 1e7): rejected_sample_time, nothing touched
    {
      auto obs = obs0;
      obs.step(0.01, u, xs);
      const auto before = obs;
      long allocs = 0;
      dobc::StepStatus st;
      {
        dobc_test::AllocGuard g;
        st = obs.step(1e6, u, xs);
        allocs = g.count();
      }
      CHECK(st == dobc::StepStatus::rejected_sample_time);
      CHECK(allocs == 0);
      CHECK(obs.state() == before.state() && obs.disturbance_estimate() == before.disturbance_estimate());
      CHECK(obs.time() == before.time());
      CHECK(obs.step(1e300, u, xs) == dobc::StepStatus::rejected_sample_time);  // dt rho overflows
      CHECK(obs.step(0.01, u, xs) == dobc::StepStatus::ok);  // the next sample continues
    }
    // the same stall of the (3.8) observer of Fig. 3.2 (λ = 10): the plant at rest at
    // x = (0.5, 0) (f = 0) with d = 1 balanced by u = -1/(1 + sin² 0.5), x held
    {
      auto obs = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
      const V2 xr(0.5, 0.0);
      const V1 ur(-1.0 / Plant::g1(xr)(1));
      CHECK_NEAR(Plant::f(xr).norm() + (Plant::g1(xr) * ur(0) + Plant::g2(xr)).norm(), 0.0, 1e-15);
      obs.initialize(xr);
      for (double dt : {1.0, 10.0, 1000.0}) {
        auto o = obs;
        CHECK(o.step(dt, ur, xr) == dobc::StepStatus::ok);
        CHECK(std::abs(o.disturbance_estimate()(0) - 1.0) < 6e-5);
      }
    }
  }

  // ---- sub-stepping of a moving measurement: the state-dependent E is checked at every point --
  {
    // HarmonicNdo of (3.8) (‖E‖∞ = 12): a 2 s interval with x moving linearly is m = 24
    // sub-steps; it equals 24 RK4 steps of derivative() with x interpolated over the interval
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    auto obs = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(1.0, 0.0), f38, g138, g238, PHarm{10.0, 10.0});
    const V2 x0(0.1, 0.2), x1(0.3, -0.1);
    const V1 u(0.4);
    obs.initialize(x0);
    CHECK(obs.error_rate_at(obs.at(0.0, u, x0)) == 12.0);
    V2 zr = obs.state();
    const int m = 24;
    for (int j = 0; j < m; ++j) {
      const V2 xa = x0 + (static_cast<double>(j) / m) * (x1 - x0);
      const V2 xb = j + 1 == m ? x1 : V2(x0 + (static_cast<double>(j + 1) / m) * (x1 - x0));
      dobc::detail::rk4_interpolated(
          [&](double t, const V2& zz, const V2& xx) { return obs.derivative(t, zz, u, xx); },
          j * (2.0 / m), 2.0 / m, xa, xb, zr);
    }
    CHECK(obs.step(2.0, u, x1) == dobc::StepStatus::ok);
    CHECK_NEAR((obs.state() - zr).norm(), 0.0, 1e-13);
    // a nonlinear l(x): l g2 = 2 + 3 x1^2 grows along the interval; the rate is re-checked at
    // every sub-step point (the ends alone would under-count): stable and exact to 1e-6
    auto fz = [](const V1&) { return V1(0.0); };
    auto gz = [](const V1&) { return V1(1.0); };
    auto pn = [](const auto& x) { Eigen::Matrix<typename std::decay_t<decltype(x)>::Scalar, 1, 1> r; r(0) = 2.0 * x(0) + x(0) * x(0) * x(0); return r; };
    auto nl = dobc::make_nonlinear_do<1, 1, 1>(fz, gz, gz, pn);
    nl.initialize(V1(0.0));
    // u = 0, d = 0 but x moves from 0 to 4 (x' = d): d̂ has no true value to track here, the
    // check is that a 10 s interval stays bounded (l g2 from 2 to 50 along the interval)
    CHECK(nl.step(10.0, V1(0.0), V1(4.0)) == dobc::StepStatus::ok);
    CHECK(std::abs(nl.disturbance_estimate()(0)) < 1.0);
  }

  // ---- snapshot (contract item 3) and glitch recovery (issue 27 item 2) ----------------------
  {
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    auto h = dobc::make_harmonic_ndo<2, 1, 1, 2>(A, M12(1.0, 0.0), f38, g138, g238, PHarm{10.0, 10.0});
    h.initialize(V2(0.1, 0.2));
    dobc_test::check_snapshot("HarmonicNdo", h, 0.01, [](int k) { return V1(0.5 + 0.1 * k); },
                              [](int k) { return V2(0.1 + 0.01 * k, 0.2 - 0.02 * k); }, 5);
    auto c = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
    c.initialize(V2(0.1, 0.2));
    dobc_test::check_snapshot("NonlinearDo", c, 0.01, [](int k) { return V1(0.5 + 0.1 * k); },
                              [](int k) { return V2(0.1 + 0.01 * k, 0.2 - 0.02 * k); }, 5);
    // glitch recovery: the constant NDO of Fig. 3.2 (λ = 10) on (3.8) under the book law with
    // d = 5 from t = 1 s, sampled at Ts = 2^-8 s; the measured trajectory of the undisturbed loop
    // is fed to both observers (the inputs of that loop, held over the burst); a burst of n NaN
    // samples at t = 1.5 s, then the good sample with dt = (n + 1) Ts: one RK4 step over the gap
    // (λ dt <= 1 up to n = 24), x interpolated linearly from the last good sample.
    const double Ts = 1.0 / 256.0;
    const int N = 1000;
    std::vector<V2> xs(N + 1);
    std::vector<V1> us(N + 1);
    {
      auto o = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
      V2 x(1.0, 0.0);
      o.initialize(x);
      xs[0] = x;
      for (int k = 0; k < N; ++k) {
        const Plant::Input uk = ch03::book_law(x, o.disturbance_estimate()(0));
        const double dk = k * Ts >= 1.0 ? 5.0 : 0.0;
        auto rhs = [&](double t, const V2& xx) { return plant.derivative(t, xx, uk, Plant::Disturbance::Constant(dk)); };
        for (int j = 0; j < 8; ++j) x = dobc::Rk4::step(rhs, k * Ts + j * Ts / 8, x, Ts / 8);
        o.step(Ts, uk, x);
        xs[k + 1] = x;
        us[k + 1] = uk;
      }
    }
    auto obs = dobc::make_nonlinear_do<2, 1, 1>(f38, g138, g238, PConst{10.0});
    obs.initialize(xs[0]);
    auto uf = [&](int k) { return us[static_cast<std::size_t>(k)]; };
    auto yf = [&](int k) { return xs[static_cast<std::size_t>(k)]; };
    const int k1 = dobc_test::check_glitch_recovery("NonlinearDo burst 1", obs, Ts, uf, yf, 384, 1, N, 1e-6, 1);
    const int k5 = dobc_test::check_glitch_recovery("NonlinearDo burst 5", obs, Ts, uf, yf, 384, 5, N, 1e-6, 80);
    const int k20 = dobc_test::check_glitch_recovery("NonlinearDo burst 20", obs, Ts, uf, yf, 384, 20, N, 1e-6, 170);
    std::printf("NonlinearDo glitch recovery to 1e-6: burst 1 -> %d, burst 5 -> %d, burst 20 -> %d samples\n",
                k1, k5, k20);
  }

  // ---- the conformance suite ------------------------------------------------------------
  {
    const auto c = dobc::make_nonlinear_do<2, 1, 1>(
        [](const V2& x) { return V2(x(1), -x(0)); }, [](const V2&) { return V2(0.0, 1.0); },
        [](const V2&) { return V2(0.0, 1.0); },
        [](const auto& x) { Eigen::Matrix<typename std::decay_t<decltype(x)>::Scalar, 1, 1> r; r(0) = 10.0 * x(1); return r; });
    dobc_test::check_observer_conformance("NonlinearDo", c, 0.01, V1(0.5), V2(0.1, -0.2));
    Eigen::Matrix2d A;
    A << 0, 2, -2, 0;
    const auto h = dobc::make_harmonic_ndo<2, 1, 1, 2>(
        A, Eigen::Matrix<double, 1, 2>(1.0, 0.0), [](const V2& x) { return V2(x(1), -x(0)); },
        [](const V2&) { return V2(0.0, 1.0); }, [](const V2&) { return V2(0.0, 1.0); },
        [](const auto& x) { Eigen::Matrix<typename std::decay_t<decltype(x)>::Scalar, 2, 1> r; r(0) = 10.0 * x(1); r(1) = 10.0 * x(1); return r; });
    dobc_test::check_observer_conformance("HarmonicNdo", h, 0.01, V1(0.5), V2(0.1, -0.2));
  }
  return dobc_test::report("test_ndo");
}
