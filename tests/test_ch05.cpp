// Chapter 5 end to end (two-link manipulator, CTC (5.23) with kp = 30, kv = 7.5, harmonic NDO on
// the link-2 torque with A = [0 2; -2 0]): the numbers behind Figures 5.2-5.4, from the same
// scenario code as examples/ch05_manipulator.cpp (PROPOSED arm, reference, disturbance and K,
// docs/parameters.md, Chapter 5):
//  - the plant against energy conservation of the unforced arm (an independent check of J and G);
//  - the gain K = [10; 10] is the Theorem 3.2 design (3.27)-(3.28) with alpha0 = 1,
//    Q = diag(160, 240) (closed-form X checked against the Riccati equation);
//    A - l(x) g2(x) C = [-10 2; -12 0] at every state (eigenvalues -4, -6);
//  - nominal performance recovery: without disturbance the NDOBC and CTC runs coincide to 1e-9
//    (continuous form), and up to the NDO's O(Ts^2) sampled-step error in the sampled form;
//  - with d = 10 sin 2t: d̂ - d = 10(e^{-6t} - e^{-4t}); the NDOBC tracking error stays below the
//    bound computed from the exact error equation ë + Kv ė + Kp e = J⁻¹ c2 (d - d̂); CTC's
//    tracking error has the amplitude |(J⁻¹)_{i2}| 10 / |kp - 4 + 2 j kv| of its closed loop;
//  - the curves stay inside the book's axes (Figs. 5.2-5.4);
//  - update() of the NDO and the controllers allocates nothing, a NaN measurement is rejected,
//    bad parameters are rejected with named errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../examples/scenarios/ch05.hpp"
#include "dobc/core/integrators.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {
using ch05::V2;
using ch05::V4;

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}
double max_state_diff(const ch05::Trace& a, const ch05::Trace& b) {
  double m = 0.0;
  for (const char* c : {"th1", "th2", "w1", "w2", "u1", "u2"})
    m = std::max(m, max_abs_diff(a.col(c), b.col(c)));
  return m;
}
}  // namespace

int main() {
  const ch05::Setup su;
  const ch05::Plant arm(su.arm);

  // ---- plant: energy conservation of the unforced, undamped arm (PROPOSED parameters) ----
  {
    V4 x(0.3, 0.5, 0.0, 0.0);
    const double E0 = arm.energy(x);
    double worst = 0.0;
    const ch05::Plant::Input u0 = ch05::Plant::Input::Zero();
    const ch05::Plant::Disturbance d0 = ch05::Plant::Disturbance::Zero();
    auto rhs = [&](double t, const V4& s) { return arm.derivative(t, s, u0, d0); };
    for (int k = 0; k < 50; ++k) {  // 5 s in pieces of 0.1 s, RK4 at 1e-4 s
      dobc::integrate<dobc::Rk4>(rhs, 0.1 * k, 0.1 * (k + 1), x, 1e-4);
      worst = std::max(worst, std::abs(arm.energy(x) - E0));
    }
    // the arm swings (gravity acts): a wrong Coriolis or gravity term breaks the conservation
    CHECK(std::abs(x(2)) + std::abs(x(3)) > 0.5);
    CHECK(worst < 1e-9 * (1.0 + std::abs(E0)));
    std::printf("energy drift over 5 s: %.3g (E0 = %.6g J)\n", worst, E0);
    // J symmetric positive definite; derivative = f + g1 u + g2 d
    const Eigen::Matrix2d J = arm.inertia(0.7);
    CHECK(J(0, 1) == J(1, 0) && J.determinant() > 0.0 && J(0, 0) > 0.0);
    const V4 xs(0.2, -0.4, 0.5, -1.1);
    const ch05::Plant::Input us(3.0, -2.0);
    ch05::Plant::Disturbance ds;
    ds << 1.5;
    const V4 dx = arm.derivative(0.0, xs, us, ds);
    CHECK((dx - (arm.f(xs) + arm.g1(xs) * us + arm.g2(xs) * ds(0))).norm() < 1e-12);
  }

  // ---- observer gain: Theorem 3.2 design and the error dynamics ----
  // (3.27)-(3.28) with alpha0 = 1, Q = diag(160, 240): X = P^{-1} = [10 10; 10 110] solves
  // A X + X A^T - 2 alpha0 X C^T C X + Q = 0 and is stabilising (A - 2 alpha0 K C Hurwitz), so
  // A^T P + P A - 2 alpha0 C^T C = -P Q P < 0 and K = X C^T = [10; 10]. (The example computes
  // K with design::design_harmonic_gain and prints it; here the closed form is checked, which
  // keeps the CARE solver out of this test's compile time.)
  {
    const Eigen::Matrix2d A = ch05::exo_A(), Q = Eigen::Vector2d(160.0, 240.0).asDiagonal();
    const Eigen::RowVector2d C = ch05::exo_C();
    Eigen::Matrix2d X;
    X << 10.0, 10.0, 10.0, 110.0;
    CHECK((A * X + X * A.transpose() - 2.0 * X * C.transpose() * C * X + Q).norm() < 1e-12);
    const Eigen::Vector2d K = X * C.transpose();
    CHECK((K - su.K).norm() < 1e-14);
    const Eigen::Matrix2d P = X.inverse();
    const Eigen::Matrix2d lhs = A.transpose() * P + P * A - 2.0 * C.transpose() * C;
    CHECK((lhs + P * Q * P).norm() < 1e-12);
    CHECK(lhs.trace() < 0.0 && lhs.determinant() > 0.0);  // negative definite
    const Eigen::Matrix2d Acl = A - 2.0 * K * C;        // stabilising: trace < 0, det > 0
    CHECK(Acl.trace() < 0.0 && Acl.determinant() > 0.0);
    const auto obs = ch05::make_ndo(su);
    Eigen::Matrix2d Abar;
    Abar << -10.0, 2.0, -12.0, 0.0;
    for (const V4& x : {V4(0, 0, 0, 0), V4(0.3, 1.2, -0.7, 2.0), V4(-1.0, 2.5, 3.0, -1.0)})
      CHECK((obs.error_matrix(x) - Abar).norm() < 1e-12);  // l(x) g2(x) = K exactly
    // eigenvalues of the 2x2 error matrix from its trace and determinant: s^2 + 10 s + 24
    const double tr = Abar.trace(), det = Abar.determinant();
    const double disc = std::sqrt(tr * tr / 4.0 - det);
    CHECK_NEAR(tr / 2.0 - disc, -6.0, 1e-12);
    CHECK_NEAR(tr / 2.0 + disc, -4.0, 1e-12);
    // the supplied l(x) is the Jacobian of p(x) (central differences)
    const V4 x(0.3, 1.2, -0.7, 2.0);
    const Eigen::Matrix<double, 2, 4> L = ch05::LMomentum{arm, su.K}(x);
    for (int j = 0; j < 4; ++j) {
      V4 xp = x, xm = x;
      xp(j) += 1e-6;
      xm(j) -= 1e-6;
      const V2 fd = (obs.p(xp) - obs.p(xm)) / 2e-6;
      CHECK((fd - L.col(j)).norm() < 1e-7);
    }
  }

  // ---- nominal recovery ----
  const auto none = ch05::no_disturbance();
  {
    const ch05::Trace ctc = ch05::run(su, ch05::ctc_loop(su), none, ch05::NoEstimate{});
    const ch05::Trace dob = ch05::run(su, ch05::ndobc_loop(su), none, ch05::Estimate{});
    CHECK(ctc.log.rows() == 10001 && dob.log.rows() == 10001);
    const double diff = max_state_diff(ctc, dob);
    const double dh = max_abs_diff(dob.col("dhat"), ctc.col("dhat"));
    std::printf("continuous nominal: max |NDOBC - CTC| = %.3g, max |d_hat| = %.3g\n", diff, dh);
    CHECK(diff < 1e-9);
    CHECK(dh < 1e-9);
    // the reference starts at rest like the arm (e(0) = ė(0) = 0), so the nominal CTC loop
    // ë + 7.5 ė + 30 e = 0 tracks it exactly (round-off and RK4 error only)
    const double e1 = ch05::stats_after(ctc.log, ch05::tracking_error(ctc, 1), 0.0).peak;
    const double e2 = ch05::stats_after(ctc.log, ch05::tracking_error(ctc, 2), 0.0).peak;
    std::printf("nominal CTC tracking error: %.3g, %.3g rad\n", e1, e2);
    CHECK(e1 < 1e-9 && e2 < 1e-9);
  }
  {
    double du[2];
    int i = 0;
    for (double Ts : {2e-3, 1e-3}) {
      const ch05::Trace ctc =
          ch05::run(su, ch05::ctc_loop(su), none, ch05::NoEstimate{}, true, Ts, 4);
      const ch05::Trace dob = ch05::run(su, ch05::ndobc_loop(su), none, ch05::Estimate{}, true, Ts, 4);
      du[i++] = max_state_diff(ctc, dob);
    }
    std::printf("sampled nominal: max |NDOBC - CTC| = %.3g (Ts = 2 ms), %.3g (Ts = 1 ms), order %.2f\n",
                du[0], du[1], std::log2(du[0] / du[1]));
    CHECK(du[1] < 1e-4);
    CHECK(std::log2(du[0] / du[1]) > 1.7 && std::log2(du[0] / du[1]) < 2.3);
  }

  // ---- with the disturbance d = 10 sin 2t ----
  const ch05::Runs runs = ch05::run_all(su);
  {
    const ch05::Trace& dob = runs.ndobc_disturbed;
    const auto& t = dob.log.time();
    double dev = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i)
      dev = std::max(dev, std::abs(dob.col("dhat")[i] - dob.col("d")[i] -
                                   ch05::estimation_error_analytic(su, t[i])));
    std::printf("max |(d_hat - d) - 10(e^-6t - e^-4t)| = %.3g\n", dev);
    CHECK(dev < 1e-7);
    // decay at the eigenvalues -4, -6: with e(t) = 10(e^{-6t} - e^{-4t}) the ratio over 1 s is
    // e(3)/e(2) = e^{-4}(1 - e^{-6})/(1 - e^{-4}), within 2% of the slow rate e^{-4}
    const double e2 = dob.col("dhat")[2000] - dob.col("d")[2000];
    const double e3 = dob.col("dhat")[3000] - dob.col("d")[3000];
    CHECK_REL(e3 / e2, std::exp(-4.0) * (1.0 - std::exp(-6.0)) / (1.0 - std::exp(-4.0)), 1e-6);
    CHECK_REL(e3 / e2, std::exp(-4.0), 0.02);
  }
  // NDOBC tracking error after t1 = 2 s below the bound of the exact error equation
  //   ë_i + kv ė_i + kp e_i = (J⁻¹)_{i2}(θ) (d - d̂):
  // |e_i(t)| <= e^{-σ(t-t1)} sqrt(e_i(t1)^2 + ((ė_i(t1) + σ e_i(t1))/ω_d)^2)
  //           + β_i ||h||_1 sup_{τ>=t1} |d - d̂|,
  // h(t) = e^{-σt} sin(ω_d t)/ω_d, σ = kv/2, ω_d = sqrt(kp - σ²), β_i = max_θ2 |(J⁻¹)_{i2}|.
  {
    const double sigma = su.kv / 2.0, wd = std::sqrt(su.kp - sigma * sigma);
    double h1 = 0.0;
    for (int k = 0; k < 200000; ++k) {
      const double ta = 1e-4 * k, tb = ta + 1e-4;
      h1 += 0.5e-4 * (std::exp(-sigma * ta) * std::abs(std::sin(wd * ta)) +
                      std::exp(-sigma * tb) * std::abs(std::sin(wd * tb))) / wd;
    }
    CHECK(h1 > 1.0 / su.kp);  // the L1 norm is at least the DC gain
    V2 beta = V2::Zero();
    for (int k = 0; k <= 20000; ++k) {
      const Eigen::Matrix2d Ji = arm.inertia(2.0 * ch05::pi * k / 20000.0).inverse();
      beta = beta.cwiseMax(Ji.col(1).cwiseAbs());
    }
    beta *= 1.0 + 1e-6;
    const double t1 = 2.0;
    const double eps = std::abs(ch05::estimation_error_analytic(su, t1)) + 1e-7;
    const ch05::Trace& dob = runs.ndobc_disturbed;
    const auto& t = dob.log.time();
    const ch05::Trajectory ref;
    const std::size_t i1 = 2000;
    CHECK_NEAR(t[i1], t1, 1e-12);
    bool below = true;
    double worst_ratio = 0.0;
    for (int link = 1; link <= 2; ++link) {
      const auto e = ch05::tracking_error(dob, link);
      const double ed1 = dob.col(link == 1 ? "w1" : "w2")[i1] - ref(t1)(1 + link);
      const double amp0 = std::hypot(e[i1], (ed1 + sigma * e[i1]) / wd);
      for (std::size_t i = i1; i < t.size(); ++i) {
        const double bound = std::exp(-sigma * (t[i] - t1)) * amp0 + beta(link - 1) * h1 * eps;
        below = below && std::abs(e[i]) <= bound;
        worst_ratio = std::max(worst_ratio, std::abs(e[i]) / bound);
      }
    }
    std::printf("NDOBC |e| / bound after 2 s: max %.3g (||h||_1 = %.5g, beta = %.4g, %.4g)\n",
                worst_ratio, h1, beta(0), beta(1));
    CHECK(below);
    // after convergence the NDOBC error is four orders below CTC's
    const double dob_peak = std::max(ch05::stats_after(dob.log, ch05::tracking_error(dob, 1), 5.0).peak,
                                     ch05::stats_after(dob.log, ch05::tracking_error(dob, 2), 5.0).peak);
    CHECK(dob_peak < 1e-5);
  }
  // the summary's amplitude over exactly one period [t_end - π, t_end] (issue 27 item 16: the
  // window was the samples from 6.859 s, 0.59 ms short): a sampled 0.3 sin(2t + 0.4) + 0.05 on
  // the runs' grid (1 ms to 10 s) gives 0.3 to 1e-10 (the short window gave 0.299868, -4.4e-4)
  {
    dobc::sim::Log syn{"v"};
    std::vector<double> v;
    for (int k = 0; k <= 10000; ++k) {
      const double t = 1e-3 * k;
      syn.record(t, {0.3 * std::sin(2.0 * t + 0.4) + 0.05});
      v.push_back(syn.column("v").back());
    }
    const double amp = ch05::fundamental_amplitude(syn, v, 2.0);
    std::printf("fundamental amplitude of 0.3 sin(2t + 0.4) + 0.05 over one period: %.9f\n", amp);
    CHECK_REL(amp, 0.3, 1e-6);
  }
  // CTC under the disturbance: the amplitude its closed loop predicts at ω = 2 rad/s
  {
    const V2 pred = ch05::ctc_amplitude_predicted(su);
    const ch05::Trace& ctc = runs.ctc_disturbed;
    const double a1 = ch05::fundamental_amplitude(ctc.log, ch05::tracking_error(ctc, 1), su.omega);
    const double a2 = ch05::fundamental_amplitude(ctc.log, ch05::tracking_error(ctc, 2), su.omega);
    std::printf("CTC error amplitude: link 1 %.5g (predicted %.5g), link 2 %.5g (predicted %.5g)\n",
                a1, pred(0), a2, pred(1));
    CHECK_NEAR(std::hypot(su.kp - 4.0, 2.0 * su.kv), 30.0167, 1e-4);
    CHECK_REL(a2, pred(1), 0.02);
    CHECK_REL(a1, pred(0), 0.02);
  }
  // ---- the book's axes (tick labels around the captions) ----
  {
    const ch05::Figures f = ch05::figures(runs, 1);
    CHECK_AXIS_RANGE("Fig. 5.2 link 1", f.fig_5_2, -0.5, 2.0, "theta1_reference",
                     "theta1_ctc_disturbance", "theta1_dobc_disturbance", "theta1_ctc_no_disturbance");
    CHECK_AXIS_RANGE("Fig. 5.3 link 2", f.fig_5_3, -0.5, 1.5, "theta2_reference",
                     "theta2_ctc_disturbance", "theta2_dobc_disturbance", "theta2_ctc_no_disturbance");
    CHECK_AXIS_RANGE("Fig. 5.4 disturbance", f.fig_5_4, -10.0, 15.0, "d_disturbance");
    // d̂ = d + 10(e^{-6t} - e^{-4t}) lies below d: at the first trough (t = 3π/4) by 8e-4
    CHECK_AXIS_RANGE("Fig. 5.4 estimate", f.fig_5_4, -10.001, 15.0, "d_estimate");
  }

  // ---- allocation-free update(), NaN rejected ----
  {
    auto ctrl = dobc::make_ndobc<ch05::Ref>(ch05::make_ndo(su), ch05::make_kappa(su));
    auto base = dobc::law<ch05::Plant::Input, V4, ch05::Ref>(
        [k = ch05::make_kappa(su)](double t, const V4& x, const ch05::Ref& r) {
          return k(t, x, r, 0.0);
        });
    auto obs = ch05::make_ndo(su);
    ch05::Plant::Input u = ch05::Plant::Input::Zero();
    ctrl.start(0.0, u);
    base.start(0.0, u);
    const ch05::Trajectory ref;
    V4 x = su.x0;
    u = ctrl.update(0.0, 0.0, x, ref(0.0), u);
    {
      dobc_test::AllocGuard g;
      for (int k = 1; k <= 200; ++k) {
        const double tk = 1e-3 * k;
        x += 1e-3 * V4(x(2), x(3), 0.5, -0.3);  // any measurement sequence
        u = ctrl.update(tk, 1e-3, x, ref(tk), u);
        base.update(tk, 1e-3, x, ref(tk), u);
        obs.step(1e-3, u, x);
      }
      CHECK(g.count() == 0);
    }
    CHECK(ctrl.rejected_samples() == 0);
    const double dh = ctrl.disturbance_estimate()(0);
    CHECK(std::isfinite(dh) && dh != 0.0);
    {
      dobc_test::AllocGuard g;
      V4 bad = x;
      bad(3) = std::numeric_limits<double>::quiet_NaN();
      ctrl.update(0.201, 1e-3, bad, ref(0.201), u);
      CHECK(g.count() == 0);
    }
    CHECK(ctrl.rejected_samples() == 1);
    CHECK(ctrl.disturbance_estimate()(0) == dh);
  }

  // ---- bad parameters, named ----
  {
    dobc::plants::TwoLinkParams p;
    p.m1 = 0.0;
    CHECK_THROWS_NAMING(ch05::Plant{p}, "m1");
    p = {};
    p.l2 = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_NAMING(ch05::Plant{p}, "l2");
    p = {};
    p.g = -1.0;
    CHECK_THROWS_NAMING(ch05::Plant{p}, "g");
    CHECK_THROWS_NAMING(ch05::CtcKappa(arm, 0.0, 7.5), "kp");
    CHECK_THROWS_NAMING(ch05::CtcKappa(arm, 30.0, -1.0), "kv");
    ch05::Setup bad = su;
    bad.K = V2(-1.0, 0.0);  // A - K C = [1 2; -2 0]: unstable
    CHECK_THROWS_NAMING(ch05::make_ndo(bad), "K");
    bad.K = V2(std::numeric_limits<double>::infinity(), 1.0);
    CHECK_THROWS_NAMING(ch05::make_ndo(bad), "K");
    bad = su;
    bad.arm.m2 = -2.0;
    CHECK_THROWS_NAMING(ch05::make_ndo(bad), "m2");
  }
  return dobc_test::report("test_ch05");
}
