// Extended high-gain observer (4.29) and the saturated output-feedback law (4.30)-(4.31).
//
// Reference numbers:
//  - With exact nominal functions the error dynamics are linear and σ̂ = G(εs) σ with
//    G(s) = α3/(s^3 + α1 s^2 + α2 s + α3); α = (3, 3, 1) gives G(s) = 1/(s+1)^3, so for
//    σ = sin(ωt) the steady state is σ̂ = |G(jεω)| sin(ωt + arg G(jεω)) with
//    |G(jx)| = (1 + x^2)^{-3/2}, arg G(jx) = -3 atan(x)  (analytic).
//    For ε = 0.1, ω = 2: |G| = 1.04^{-1.5} = 0.942866, arg = -0.592187.
//  - Injection gains α_i/ε^i for ε = 0.01: (300, 3e4, 1e6).
//  - Example (4.32) (PROPOSED scenario): the disturbance-estimation error and the deviation
//    from the state-feedback target system shrink as ε decreases (Theorem 4.1); the
//    unsaturated ψ peaks far beyond M = 10 while u stays within ±M.
#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/high_gain.hpp"
#include "dobc/plants/example_4_32.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using V5 = Eigen::Matrix<double, 5, 1>;
const V3 kAlpha(3.0, 3.0, 1.0);

// Linear check: plant x1' = x2, x2' = u + σ, u = -x1 - 2x2 (true state), σ = sin(ωt);
// observer with b̂ = 0, â = 1. Returns max over t in [T-π, T] of |σ̂ - σ̂_ref|.
double linear_dev(double eps, double omega, double* err_amp) {
  auto b0 = [](const V2&) { return 0.0; };
  auto a1 = [](const V2&) { return 1.0; };
  auto obs = dobc::make_extended_high_gain_observer<2>(eps, kAlpha, b0, a1);
  const std::complex<double> G = 1.0 / std::pow(std::complex<double>(1.0, eps * omega), 3);
  V5 s = V5::Zero();
  s(0) = 0.2;  // x(0) = [0.2, 0], x̂(0) = 0
  auto rhs = [&](double t, const V5& st) {
    const V2 x = st.head<2>();
    const V1 u(-x(0) - 2.0 * x(1));
    V5 ds;
    ds(0) = x(1);
    ds(1) = u(0) + std::sin(omega * t);
    ds.tail<3>() = obs.derivative(t, V3(st.tail<3>()), u, V1(x(0)));
    return ds;
  };
  const double h = eps / 20.0, T = 12.0;
  const long n = std::lround(T / h);
  dobc::StepScratch<V5> sc(s);
  double worst = 0.0, amp = 0.0;
  for (long k = 0; k < n; ++k) {
    dobc::Rk4::step(rhs, k * h, s, h, sc);
    const double t = (k + 1) * h;
    if (t >= T - M_PI) {
      const double ref = std::abs(G) * std::sin(omega * t + std::arg(G));
      worst = std::max(worst, std::abs(s(4) - ref));
      amp = std::max(amp, std::abs(s(4) - std::sin(omega * t)));
    }
  }
  *err_amp = amp;
  return worst;
}

struct Run4_32 {
  double max_dist_err;    // max |σ̂ - d| over t in [2, 10]
  double max_dev_target;  // max |x - x_target| over [0, 10]
  double max_psi;         // max |ψ| (unsaturated)
  double max_u;           // max |u|
};
// Example (4.32) closed loop with the EHGO and u = M sat(ψ/M), against the target system
// x' = Ax + Bφ(x) (state feedback with d known) from the same x(0).
Run4_32 run_4_32(double eps) {
  using Plant = dobc::plants::Example4_32;
  const Plant plant{};
  auto bh = [](const V2& x) { return std::sin(x(0)) + std::exp(x(0)); };
  auto ah = [](const V2&) { return 1.0; };
  auto phi = [](const V2& x) { return -x(0) - 2.0 * x(1); };
  auto obs = dobc::make_extended_high_gain_observer<2>(eps, kAlpha, bh, ah);
  const double M = 10.0;  // saturation level of (4.31), as examples/scenarios/ch04.hpp (PROPOSED)
  auto law = dobc::make_saturated_high_gain_law<2>(M, bh, ah, phi);
  using S = Eigen::Matrix<double, 7, 1>;  // [x; x̂, σ̂; x_target]
  S s = S::Zero();
  s(0) = 0.3;
  s(5) = 0.3;
  double psi_max = 0.0, u_max = 0.0;
  auto rhs = [&](double t, const S& st) {
    const V2 x = st.head<2>();
    const V3 est = st.segment<3>(2);
    const V1 u(law(est));
    const double d = 2.0 * std::sin(t);
    S ds;
    ds.head<2>() = plant.derivative(t, x, u, V1(d));
    ds.segment<3>(2) = obs.derivative(t, est, u, V1(x(0)));
    const V2 xt = st.tail<2>();
    ds(5) = xt(1);
    ds(6) = phi(xt);  // target system (4.27): x' = Ax + Bφ(x)
    return ds;
  };
  const double h = eps / 20.0, T = 10.0;
  const long n = std::lround(T / h);
  dobc::StepScratch<S> sc(s);
  Run4_32 r{0, 0, 0, 0};
  for (long k = 0; k < n; ++k) {
    dobc::Rk4::step(rhs, k * h, s, h, sc);
    const double t = (k + 1) * h;
    const V3 est = s.segment<3>(2);
    psi_max = std::max(psi_max, std::abs(law.psi(est)));
    u_max = std::max(u_max, std::abs(law(est)));
    if (t >= 2.0) r.max_dist_err = std::max(r.max_dist_err, std::abs(s(4) - 2.0 * std::sin(t)));
    r.max_dev_target = std::max(r.max_dev_target, (s.head<2>() - s.tail<2>()).norm());
  }
  r.max_psi = psi_max;
  r.max_u = u_max;
  return r;
}
}  // namespace

int main() {
  // ---- gains ------------------------------------------------------------------------------
  {
    auto b0 = [](const V2&) { return 0.0; };
    auto a1 = [](const V2&) { return 1.0; };
    auto obs = dobc::make_extended_high_gain_observer<2>(0.01, kAlpha, b0, a1);
    CHECK_REL(obs.injection_gains()(0), 300.0, 1e-14);
    CHECK_REL(obs.injection_gains()(1), 3.0e4, 1e-12);
    CHECK_REL(obs.injection_gains()(2), 1.0e6, 1e-12);
    CHECK_REL(obs.max_stable_step(), 2.785 * 0.01, 1e-4);  // all roots at -1: ρ = 1
    // derivative (4.29) by hand at one point
    const V3 s(0.1, -0.2, 0.5);
    const V3 ds = obs.derivative(0.0, s, V1(2.0), V1(0.15));
    CHECK_NEAR(ds(0), -0.2 + 300.0 * 0.05, 1e-12);
    CHECK_NEAR(ds(1), 0.0 + 1.0 * 2.0 + 0.5 + 3.0e4 * 0.05, 1e-9);
    CHECK_NEAR(ds(2), 1.0e6 * 0.05, 1e-6);
  }
  // ---- (4.30)-(4.31) by hand ---------------------------------------------------------------
  {
    auto bh = [](const V2& x) { return std::sin(x(0)) + std::exp(x(0)); };
    auto ah = [](const V2& x) { return 2.0 + x(1) * x(1); };
    auto phi = [](const V2& x) { return -x(0) - 2.0 * x(1); };
    auto law = dobc::make_saturated_high_gain_law<2>(10.0, bh, ah, phi);
    const V3 est(0.2, -0.5, 1.5);
    const double psi = (-1.5 - (std::sin(0.2) + std::exp(0.2)) + (-0.2 + 1.0)) / (2.0 + 0.25);
    CHECK_NEAR(law.psi(est), psi, 1e-14);
    CHECK_NEAR(law(est), psi, 1e-14);  // |ψ| < M: unsaturated
    const V3 big(0.0, 0.0, -100.0);    // ψ = (100 - 1 + 0)/2 = 49.5 -> M
    CHECK_NEAR(law.psi(big), 49.5, 1e-12);
    CHECK(law(big) == 10.0);
    CHECK(law(V3(0.0, 0.0, 100.0)) == -10.0);
  }
  // ---- σ̂ = G(εs)σ: the steady sinusoidal response, and the error shrinks with ε ------------
  {
    double a1 = 0, a2 = 0, a3 = 0;
    CHECK(linear_dev(0.1, 2.0, &a1) < 1e-6);
    CHECK(linear_dev(0.05, 2.0, &a2) < 1e-6);
    CHECK(linear_dev(0.01, 2.0, &a3) < 1e-6);
    // error amplitude |1 - G(jεω)|: 0.56667 ... analytic values
    auto one_minus_G = [](double x) {
      return std::abs(1.0 - 1.0 / std::pow(std::complex<double>(1.0, x), 3));
    };
    CHECK_NEAR(a1, one_minus_G(0.2), 1e-4);
    CHECK_NEAR(a2, one_minus_G(0.1), 1e-4);
    CHECK_NEAR(a3, one_minus_G(0.02), 1e-4);
    CHECK(a1 > a2 && a2 > a3);
    CHECK_NEAR(a2 / a3, 5.0, 0.1);  // O(ε): |1 - G(jx)| ≈ 3x for small x
    const std::complex<double> G = 1.0 / std::pow(std::complex<double>(1.0, 0.2), 3);
    CHECK_NEAR(std::abs(G), 0.942866, 1e-6);
    CHECK_NEAR(std::arg(G), -0.592187, 1e-6);
  }
  // ---- example (4.32): performance recovery as ε -> 0, saturation against peaking ----------
  {
    // ε in {0.01, 0.005, 0.002, 0.001}: after the transient σ̂ - d follows the linear theory
    // 2|1 - G(jε)| (ω = 1, amplitude 2) ≈ 6ε, and the deviation from the target system
    // (which includes the saturated peaking transient) decreases with ε.
    auto one_minus_G = [](double x) {
      return std::abs(1.0 - 1.0 / std::pow(std::complex<double>(1.0, x), 3));
    };
    const double eps[4] = {0.01, 0.005, 0.002, 0.001};
    Run4_32 r[4];
    for (int i = 0; i < 4; ++i) {
      r[i] = run_4_32(eps[i]);
      CHECK_REL(r[i].max_dist_err, 2.0 * one_minus_G(eps[i]), 0.02);
      if (i > 0) {
        CHECK(r[i].max_dist_err < r[i - 1].max_dist_err);
        CHECK(r[i].max_dev_target < r[i - 1].max_dev_target);
      }
    }
    CHECK(r[3].max_dev_target < 0.2);
    CHECK(r[1].max_dev_target / r[3].max_dev_target > 2.5);
    const Run4_32& r3 = r[0];
    CHECK(r3.max_psi > 100.0);         // peaking of the unsaturated law
    CHECK(r3.max_u <= 10.0 + 1e-12);   // (4.31) keeps |u| <= M
  }
  // ---- sampled step() agrees with the continuous form; non-finite held; no allocation ------
  {
    auto b0 = [](const V2&) { return 0.0; };
    auto a1 = [](const V2&) { return 1.0; };
    auto obs = dobc::make_extended_high_gain_observer<2>(0.05, kAlpha, b0, a1);
    // y(t) = 1 - cos t with u = 0: x2 = sin t, σ = cos t; σ̂ after 10 s vs G(εs)
    const double dt = 1e-3;
    for (int k = 1; k <= 10000; ++k) obs.step(dt, V1(0.0), V1(1.0 - std::cos(k * dt)));
    const std::complex<double> G = 1.0 / std::pow(std::complex<double>(1.0, 0.05), 3);
    CHECK_NEAR(obs.disturbance_estimate()(0), std::abs(G) * std::cos(10.0 + std::arg(G)), 1e-5);
    const V3 s = obs.state();
    CHECK(obs.step(dt, V1(NAN), V1(0.0)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(dt, V1(0.0), V1(INFINITY)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.state() == s);
    auto law = dobc::make_saturated_high_gain_law<2>(10.0, b0, a1, [](const V2& x) { return -x(0); });
    dobc_test::AllocGuard g;
    double acc = 0.0;
    for (int k = 0; k < 100; ++k) {
      obs.step(dt, V1(law(obs.state())), V1(0.01 * k));
      acc += obs.derivative(0.0, obs.state(), V1(0.0), V1(0.0))(0);
    }
    CHECK(g.count() == 0);
    CHECK(std::isfinite(acc));
  }
  // ---- item 5 of issue 27: a stall is sub-stepped (h ρ/ε <= 1) ------------------------------
  {
    // the chain at rest: y = x1 = 0.7, x2 = 0, σ = 1 balanced by u = -1 (b̂ = 0, â = 1);
    // ε = 0.05, α = (3, 3, 1): the observer's eigenvalues all at -1/ε = -20 (ρ/ε = 20).
    // One RK4 step over 1 s (the old step) multiplies the error by a polynomial of -20 of
    // degree 4 in each mode: σ̂ = 1 - 4e4 or so, "ok".
    auto b0 = [](const V2&) { return 0.0; };
    auto a1 = [](const V2&) { return 1.0; };
    auto obs0 = dobc::make_extended_high_gain_observer<2>(0.05, kAlpha, b0, a1);
    CHECK_NEAR(obs0.error_rate(), 20.0, 1e-3);  // the triple root: eigenvalues to ~1e-5
    obs0.initialize(V1(0.7));
    for (double dt : {1.0, 10.0, 1000.0}) {
      auto obs = obs0;
      long allocs = 0;
      dobc::StepStatus st;
      {
        dobc_test::AllocGuard g;
        st = obs.step(dt, V1(-1.0), V1(0.7));
        allocs = g.count();
      }
      CHECK(st == dobc::StepStatus::ok);
      CHECK(allocs == 0);
      CHECK(std::abs(obs.disturbance_estimate()(0) - 1.0) < 1e-4);
      CHECK(std::abs(obs.state_estimate()(0) - 0.7) < 1e-6 && std::abs(obs.state_estimate()(1)) < 1e-5);
    }
    auto obs = obs0;
    obs.step(1e-3, V1(-1.0), V1(0.7));
    const auto before = obs;
    CHECK(obs.step(1e5, V1(-1.0), V1(0.7)) == dobc::StepStatus::rejected_sample_time);  // 2e6 > 1e5
    CHECK(obs.state() == before.state() && obs.time() == before.time() &&
          obs.state_estimate() == before.state_estimate());
    // snapshot (contract item 3): x̂ restored with z (the published() hook), bit for bit
    dobc_test::check_snapshot("ExtendedHighGainObserver", obs0, 1e-3, [](int k) { return V1(-1.0 + 0.1 * k); },
                              [](int k) { return V1(0.7 + 0.01 * k); }, 5);
  }
  // ---- validation ------------------------------------------------------------------------
  {
    auto b0 = [](const V2&) { return 0.0; };
    auto a1 = [](const V2&) { return 1.0; };
    CHECK_THROWS_NAMING((dobc::make_extended_high_gain_observer<2>(0.0, kAlpha, b0, a1)), "epsilon");
    CHECK_THROWS_NAMING((dobc::make_extended_high_gain_observer<2>(-1.0, kAlpha, b0, a1)), "epsilon");
    CHECK_THROWS_NAMING((dobc::make_extended_high_gain_observer<2>(0.1, V3(1.0, 1.0, 5.0), b0, a1)),
                        "alpha");  // s^3 + s^2 + s + 5: Routh 1·1 - 5 < 0
    CHECK_THROWS_NAMING((dobc::make_extended_high_gain_observer<2>(0.1, V3(1.0, NAN, 5.0), b0, a1)),
                        "alpha");
    CHECK_THROWS_NAMING((dobc::make_saturated_high_gain_law<2>(0.0, b0, a1, b0)), "M");
    auto obs = dobc::make_extended_high_gain_observer<2>(0.1, kAlpha, b0, a1);
    CHECK_THROWS_NAMING(obs.reset(V3(NAN, 0, 0)), "z0");
  }
  // ---- the conformance suite ------------------------------------------------------------
  {
    auto b = [](const Eigen::Vector2d& x) { return -x(0); };
    auto a = [](const Eigen::Vector2d&) { return 1.0; };
    const auto obs = dobc::make_extended_high_gain_observer<2>(0.05, Eigen::Vector3d(3, 3, 1), b, a);
    dobc_test::check_observer_conformance("ExtendedHighGainObserver", obs, 1e-3, V1(0.5), V1(0.2));
  }
  return dobc_test::report("test_high_gain_observer");
}
