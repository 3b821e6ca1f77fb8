// Finite-time disturbance observer (4.35)-(4.38) on the book's example (4.40)
// x1' = x2, x2' = -4x1 - 4x2 + d with the book's gains l = 3, λ = (8, 3, 1.5, 1.1), L = 5.
//
// What could be wrong and is checked:
//  - finite-time convergence: with d = 1 + 0.2 sin 2t (|d'''| = 1.6 <= L) and the continuous
//    form integrated by RK4 at h = 1e-4, |d̂ - d| falls below 1e-8 before t = 2 s and stays
//    there (measured first: 1.27 s; a linear observer's error would still be decaying
//    exponentially); the derivative estimates z2 ≈ d' = 0.4 cos 2t and z3 ≈ d'' follow with
//    the accuracies of Levant's differentiator (~L h^2, ~L h).
//  - the PROPOSED Fig. 4.7 disturbance (jumps at 5 and 10 s violate the L bound): the error
//    returns below 1e-8 within 2 s after each jump.
//  - sampled form (Livne-Levant discretisation with Taylor terms, f by the trapezoidal rule):
//    the accuracy of ŵ scales like τ^l = τ^3 (measured 5.3e-6, 6.9e-7, 9.5e-8, 1.4e-8 for
//    τ = 2e-3 ... 2.5e-4; order 2.95, 2.86, 2.74), accepted order 2.5-3.5. (Plain Euler gave
//    order 1, error ≈ τ ẇ/2: measured 2e-4 at τ = 1e-3.)
//  - zero-safety of the signed powers at exactly zero error; the super-twisting case l = 1
//    by hand; F^+ with F = [0; 1]; non-finite data; allocation; parameter validation.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/finite_time.hpp"
#include "dobc/plants/example_4_40.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V4 = Eigen::Vector4d;
using Plant = dobc::plants::Example4_40;
const Plant plant{};
auto f440 = [](double, const V2& x, const V1& u) { return plant.f(x, u); };
const Eigen::Matrix<double, 2, 1> F(0.0, 1.0);
const V4 kLambda(8.0, 3.0, 1.5, 1.1);  // FOUND, book l.1463

struct ContinuousRun {
  double t_last_big = 0.0;        // last t with |d̂ - d| > 1e-8
  double t_last_big_before = 0.0; // same, restricted to t < t_split
  double floor = 0.0;             // max |d̂ - d| over t in [12, 15]
  double d1_err = 0.0, d2_err = 0.0;  // max derivative-estimate errors over [12, 15]
};
template <class D, class D1, class D2>
ContinuousRun run_continuous(D d, D1 d1, D2 d2, double h, double t_split) {
  auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
  using S = Eigen::Matrix<double, 10, 1>;
  S s = S::Zero();
  s(0) = 0.5;
  s.tail<8>() = dobc_test::initial_state(obs, V2(0.5, 0.0));
  double tk = 0.0;
  auto rhs = [&](double t, const S& st) {
    const V2 x = st.head<2>();
    const V1 u(0.0);
    S ds;
    ds.head<2>() = plant.derivative(t, x, u, V1(d(t, tk)));
    ds.tail<8>() = obs.derivative(t, st.tail<8>(), u, x);
    return ds;
  };
  dobc::StepScratch<S> sc(s);
  ContinuousRun r;
  const long n = std::lround(15.0 / h);
  for (long k = 0; k < n; ++k) {
    tk = k * h;
    dobc::Rk4::step(rhs, tk, s, h, sc);
    const double t = (k + 1) * h;
    const double e = std::abs(obs.disturbance_output(s.tail<8>(), s.head<2>())(0) - d(t, t));
    if (e > 1e-8) {
      r.t_last_big = t;
      if (t < t_split) r.t_last_big_before = t;
    }
    if (t >= 12.0) {
      r.floor = std::max(r.floor, e);
      r.d1_err = std::max(r.d1_err, std::abs(s(2 + 4 + 1) - d1(t)));
      r.d2_err = std::max(r.d2_err, std::abs(s(2 + 6 + 1) - d2(t)));
    }
  }
  return r;
}

// Sampled Euler form at step tau, plant integrated by RK4 with 10 sub-steps per sample;
// returns max |d̂ - d| over t in [10, 15] for d = 1 + 0.2 sin 2t.
double sampled_floor(double tau) {
  auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
  V2 x(0.5, 0.0);
  obs.initialize(x);
  auto d = [](double t) { return 1.0 + 0.2 * std::sin(2.0 * t); };
  const long n = std::lround(15.0 / tau);
  double worst = 0.0;
  for (long k = 0; k < n; ++k) {
    const double tk = k * tau;
    const V1 u(0.0);
    auto rhs = [&](double t, const V2& xx) { return plant.derivative(t, xx, u, V1(d(t))); };
    for (int j = 0; j < 10; ++j) x = dobc::Rk4::step(rhs, tk + j * tau / 10, x, tau / 10);
    obs.step(tau, u, x);
    // the estimate after step k is built from samples up to t_k (Euler with the start-of-
    // interval sample), and estimates w at t_{k+1}
    const double t = tk + tau;
    if (t >= 10.0) worst = std::max(worst, std::abs(obs.disturbance_estimate()(0) - d(t)));
  }
  return worst;
}
}  // namespace

int main() {
  // ---- finite-time convergence of the continuous form (RK4, h = 1e-4) ----------------------
  {
    auto d = [](double t, double) { return 1.0 + 0.2 * std::sin(2.0 * t); };
    auto d1 = [](double t) { return 0.4 * std::cos(2.0 * t); };
    auto d2 = [](double t) { return -0.8 * std::sin(2.0 * t); };
    const ContinuousRun r = run_continuous(d, d1, d2, 1e-4, 15.0);
    CHECK(r.t_last_big > 0.5);   // not instantaneous: it does converge from an error of 1
    CHECK(r.t_last_big < 2.0);   // finite time, bounded (measured 1.27 s)
    CHECK(r.floor < 1e-8);
    CHECK(r.d1_err < 1e-5);      // ŵ' (measured 1.3e-6)
    CHECK(r.d2_err < 1e-2);      // ŵ'' (measured 2.2e-3: the chattering layer ~ L h)
  }
  // ---- the Fig. 4.7 disturbance (PROPOSED): re-convergence after each jump ------------------
  {
    auto d = [](double t, double tk) {
      // the regime switches on step boundaries (tk = start of the current RK4 step); the
      // value is evaluated at the stage time t
      if (tk < 5.0 - 1e-9) return 0.0;
      if (tk < 10.0 - 1e-9) return 1.0;
      return 1.0 + 0.2 * std::sin(2.0 * t);
    };
    auto zero = [](double t) { return 0.4 * std::cos(2.0 * t); };
    auto zero2 = [](double t) { return -0.8 * std::sin(2.0 * t); };
    const ContinuousRun r = run_continuous(d, zero, zero2, 1e-4, 9.999);
    CHECK(r.t_last_big_before > 5.0 && r.t_last_big_before < 7.0);  // after the jump at 5 s
    CHECK(r.t_last_big > 10.0 && r.t_last_big < 12.0);               // after the jump at 10 s
    CHECK(r.floor < 1e-8);
  }
  // ---- sampled Euler form: accuracy ~ τ^l ---------------------------------------------------
  {
    const double e1 = sampled_floor(2e-3), e2 = sampled_floor(1e-3);
    std::printf("sampled floors: tau=2e-3: %.3e, tau=1e-3: %.3e, order %.2f\n", e1, e2,
                std::log2(e1 / e2));
    CHECK(e2 < 1.5e-6);  // measured 6.9e-7
    CHECK(std::log2(e1 / e2) > 2.5 && std::log2(e1 / e2) < 3.5);  // measured 2.95
  }
  // ---- zero-safety, super-twisting (l = 1) by hand, F^+ ------------------------------------
  {
    CHECK(dobc::detail::signed_pow(0.0, 0.75) == 0.0);
    CHECK(dobc::detail::signed_pow(0.0, 0.0) == 0.0);
    CHECK_NEAR(dobc::detail::signed_pow(-8.0, 1.0 / 3.0), -2.0, 1e-14);
    auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
    CHECK_NEAR(obs.pseudo_inverse()(0, 0), 0.0, 1e-15);
    CHECK_NEAR(obs.pseudo_inverse()(0, 1), 1.0, 1e-15);
    // exactly zero error: z0 = x, all higher states 0 -> dz = [f(x); 0; 0; 0]
    const V2 x(0.3, -0.7);
    const auto dz = obs.derivative(0.0, dobc_test::initial_state(obs, x), V1(0.0), x);
    CHECK(dz.allFinite());
    CHECK_NEAR(dz(0), -0.7, 1e-15);
    CHECK_NEAR(dz(1), -4.0 * 0.3 - 4.0 * -0.7, 1e-15);
    CHECK(dz.tail<6>().cwiseAbs().maxCoeff() == 0.0);
    // l = 1 (super-twisting) on one channel: x' = w, by hand
    auto f0 = [](double, const V1&, const V1&) { return V1(0.0); };
    auto st = dobc::make_finite_time_do<1, 1, 1, 1>(Eigen::Matrix<double, 1, 1>::Ones(),
                                                    Eigen::Vector2d(1.5, 1.1), 4.0, f0);
    Eigen::Vector2d z(0.25, 0.5);
    const Eigen::Vector2d dzs = st.derivative(0.0, z, V1(0.0), V1(0.0));
    const double v0 = -1.5 * std::sqrt(4.0) * std::sqrt(0.25) + 0.5;  // = -1
    CHECK_NEAR(dzs(0), v0, 1e-14);
    CHECK_NEAR(dzs(1), -1.1 * 4.0, 1e-14);  // sign(z1 - v0) = sign(1.5) = +1
    // l = 3 exponents and gains: λ_i L^{1/(l+1-i)}, exponents 3/4, 2/3, 1/2
    const V2 xx(0.0, 0.0);
    Eigen::Matrix<double, 8, 1> zz = Eigen::Matrix<double, 8, 1>::Zero();
    zz(1) = 16.0;  // e0 = 16 on channel 2
    const auto d3 = obs.derivative(0.0, zz, V1(0.0), xx);
    const double v0b = -8.0 * std::pow(5.0, 0.25) * 8.0;  // 16^{3/4} = 8
    CHECK_NEAR(d3(1), v0b, 1e-12);
    // v1 = -3·5^{1/3}|0 - v0|^{2/3} sign(0 - v0) with -v0 > 0
    const double v1b = -3.0 * std::cbrt(5.0) * std::pow(-v0b, 2.0 / 3.0);
    CHECK_NEAR(d3(3), v1b, 1e-9);
    const double v2b = -1.5 * std::sqrt(5.0) * std::sqrt(-v1b);  // exponent 1/2, -v1 > 0
    CHECK_NEAR(d3(5), v2b, 1e-9);
    CHECK_NEAR(d3(7), -1.1 * 5.0, 1e-12);  // -λ3 L sign(0 - v2), -v2 > 0
    // channel 1 (x1) has zero error: only f enters
    CHECK_NEAR(d3(0), 0.0, 1e-15);
  }
  // ---- sampled step(): non-finite held, no allocation, substeps -----------------------------
  {
    auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
    obs.initialize(V2(0.1, 0.0));
    obs.step(1e-3, V1(0.0), V2(0.1, 0.001));
    const auto z = obs.state();
    CHECK(obs.step(1e-3, V1(0.0), V2(NAN, 0.0)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(1e-3, V1(NAN), V2(0.1, 0.0)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.state() == z);
    CHECK(obs.step(1e-3, V1(0.0), V2(0.1, 0.002)) == dobc::StepStatus::ok);
    obs.set_substeps(4);
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) obs.step(1e-3, V1(0.0), V2(0.1, 0.001 * k));
    const auto dz = obs.derivative(0.0, obs.state(), V1(0.0), V2(0.1, 0.0));
    CHECK(g.count() == 0);
    CHECK(dz.allFinite());
    CHECK(obs.w_derivative_estimate(1).allFinite());
  }
  // ---- item 5 of issue 27: a stall is sub-stepped (h <= 1/error_rate()) ---------------------
  {
    // (4.40) at rest: x = (0.25, 0) with u = 0 and d = 1 (x2' = -4 x1 + d = 0), x held; the
    // observer converged first (2 s of 1 ms samples), then stalls of 1 s, 10 s, 1000 s.
    // error_rate = max λ_i L^{1/(l+1-i)} = 8 * 5^{1/4} = 11.96: sub-steps of at most 1/11.96 s.
    // (The old step was one explicit-Euler step over the whole stall: dt times rates of order
    // 12 at a unit error.) During a stall the estimate is as accurate as the differentiator at
    // that sub-step (the layer ~ L h^l: 0.19, 0.28 and 0.012 measured for the three stalls),
    // bounded; 1 s of 1 ms samples later it is back to the 1 ms layer (2e-7 measured).
    auto obs0 = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
    CHECK_NEAR(obs0.error_rate(), 8.0 * std::pow(5.0, 0.25), 1e-12);
    const V2 xr(0.25, 0.0);
    obs0.initialize(xr);
    for (int k = 0; k < 2000; ++k) obs0.step(1e-3, V1(0.0), xr);
    CHECK_NEAR(obs0.disturbance_estimate()(0), 1.0, 1e-6);
    for (double dt : {1.0, 10.0, 1000.0}) {
      auto obs = obs0;
      long allocs = 0;
      dobc::StepStatus st;
      {
        dobc_test::AllocGuard g;
        st = obs.step(dt, V1(0.0), xr);
        allocs = g.count();
      }
      CHECK(st == dobc::StepStatus::ok);
      CHECK(allocs == 0);
      const double e_stall = std::abs(obs.disturbance_estimate()(0) - 1.0);
      // and 1 s of 1 ms samples after it: back to the accuracy of the 1 ms differentiator
      for (int k = 0; k < 1000; ++k) obs.step(1e-3, V1(0.0), xr);
      const double e_after = std::abs(obs.disturbance_estimate()(0) - 1.0);
      std::printf("FTDO stall of %g s: |d_hat - 1| = %.3g after the stall, %.3g 1 s later\n", dt, e_stall, e_after);
      CHECK(e_stall < 0.3);
      CHECK(e_after < 5e-7);
    }
    auto obs = obs0;
    const auto before = obs;
    CHECK(obs.step(1e5, V1(0.0), xr) == dobc::StepStatus::rejected_sample_time);  // 1.2e6 sub-steps
    CHECK(obs.state() == before.state() && obs.time() == before.time());
    // snapshot (contract item 3)
    dobc_test::check_snapshot("FiniteTimeDo", obs0, 1e-3, [](int k) { return V1(0.1 * k); },
                              [](int k) { return V2(0.25 + 0.001 * k, 0.01 * k); }, 5);
  }
  // ---- validation ------------------------------------------------------------------------
  {
    CHECK_THROWS_NAMING((dobc::make_finite_time_do<2, 1, 1, 3>(F, V4(8, 3, 0, 1.1), 5.0, f440)),
                        "lambda");
    CHECK_THROWS_NAMING((dobc::make_finite_time_do<2, 1, 1, 3>(F, V4(8, 3, 1.5, NAN), 5.0, f440)),
                        "lambda");
    CHECK_THROWS_NAMING((dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, -5.0, f440)), "L");
    CHECK_THROWS_NAMING((dobc::make_finite_time_do<2, 1, 1, 3>(
                            Eigen::Matrix<double, 2, 1>::Zero(), kLambda, 5.0, f440)),
                        "F");
    auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
    CHECK_THROWS_NAMING(obs.set_substeps(0), "substeps");
    CHECK_THROWS_NAMING(obs.initialize(V2(INFINITY, 0.0)), "x0");
  }
  // ---- the conformance suite ------------------------------------------------------------
  {
    auto obs = dobc::make_finite_time_do<2, 1, 1, 3>(F, kLambda, 5.0, f440);
    dobc_test::check_observer_conformance("FiniteTimeDo", obs, 1e-3, V1(0.5), V2(0.1, -0.2));
  }
  return dobc_test::report("test_finite_time_do");
}
