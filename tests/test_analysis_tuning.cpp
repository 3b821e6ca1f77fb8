// The observer-bandwidth tuning aid (analysis/tuning.hpp, issue 30):
//  - its points are the Octave-referenced loops of test_analysis_margins (C1, C3: phase margin,
//    ||K S||inf, ||P S||inf as printed by scripts/analysis_reference.m);
//  - the noise RMS sigma_n ||K S||_2 equals the RMS of u from the real ADRC component in a
//    simulated sampled loop driven by an impulse of measurement noise (sum of u_k^2);
//  - the largest omega_o keeps exactly the required phase margin, and every swept omega_o below
//    it keeps it;
//  - the forward-Euler ESO bound omega_o Ts < 2: the error matrix has the characteristic
//    polynomial (z - (1 - omega_o Ts))^3 and the ESO is refused, naming "Ts", beyond it;
//  - the FD-DOB's Q-filter: the smallest lambda with Chapter 2's ||W T||inf < 1 against an
//    unmodelled delay equals the closed form 1.2 tau (Octave: norm(W Q, Inf) = 1 there).
#include <cmath>
#include <complex>
#include <cstdio>
#include <dobc/analysis/tuning.hpp>

#include "support/check.hpp"

int main() {
  namespace an = dobc::analysis;
  using V1 = Eigen::Matrix<double, 1, 1>;
  an::AdrcTuning q;
  q.order = 2;
  q.b0 = 0.5;
  q.omega_c = 10.0;
  q.Ts = 1e-3;
  q.noise_sigma = 1e-3;
  // C1 and C3 of test_analysis_margins (Octave)
  {
    const an::TuningPoint p1 = an::adrc_tuning_point(q, 40.0);
    CHECK(p1.stable);
    CHECK_REL(p1.phase_margin_deg, 38.9260731844403, 1e-7);
    CHECK_REL(p1.noise_peak, 3243.23894183533, 1e-6);
    an::AdrcTuning q3 = q;
    q3.input_delay = 3e-3;
    const an::TuningPoint p3 = an::adrc_tuning_point(q3, 200.0);
    CHECK_REL(p3.phase_margin_deg, 43.3133950381303, 1e-7);
    CHECK_REL(p3.gain_margin, 2.81027318464623, 1e-7);
    CHECK_REL(p3.noise_peak, 41173.1347731934, 1e-6);
    CHECK_REL(p3.disturbance_peak, 0.000410300955004593, 1e-6);
  }
  // the noise RMS against the real component: impulse of noise n_0 = 1 at the first stepped
  // sample, the loop closed with the exact ZOH plant; sum of u_k^2 = ||K S||_2^2
  {
    const double wo = 80.0;
    const an::TuningPoint p = an::adrc_tuning_point(q, wo);
    dobc::AdrcSettings s;
    s.b0 = 0.5;
    s.omega_c = 10.0;
    s.omega_o = wo;
    s.Ts = 1e-3;
    auto c = dobc::make_adrc<2>(s);
    Eigen::Matrix2d A2;  // the question's plant: the chain b0/s^2
    A2 << 0.0, 1.0, 0.0, 0.0;
    const dobc::lti::StateSpaceXd chain(A2, Eigen::Vector2d(0.0, 0.5), Eigen::RowVector2d(1.0, 0.0),
                                        V1(0.0));
    const an::SisoLoop loop(chain, 0.0, an::equivalent_controller(c));
    const dobc::lti::StateSpaceXd& pd = loop.plant();
    c.start(0.0, V1::Zero());
    V1 u = c.update(0.0, 0.0, V1::Zero(), 0.0, V1::Zero());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(pd.nx());
    double sum = 0.0;
    for (int i = 1; i < 40000; ++i) {
      x = pd.A * x + pd.B * u(0);
      const double y = (pd.C * x)(0) + (i == 1 ? 1.0 : 0.0);
      u = c.update(i * 1e-3, 1e-3, V1(y), 0.0, u);
      sum += u(0) * u(0);
    }
    std::printf("noise rms: %.12g (from the H2 norm) vs %.12g (simulated impulse)\n", p.noise_rms_u,
                q.noise_sigma * std::sqrt(sum));
    CHECK_REL(p.noise_rms_u, q.noise_sigma * std::sqrt(sum), 1e-8);
  }
  // the largest omega_o with PM >= 40 deg at two samples of input delay
  {
    an::AdrcTuning qd = q;
    qd.input_delay = 2e-3;
    qd.min_phase_margin_deg = 40.0;
    const an::TuningResult r = an::adrc_max_bandwidth(qd, 20.0, 2000.0, 40);
    std::printf("omega_o,max = %.10g rad/s (omega_o Ts = %.4g): PM %.10g, GM %.6g, ||KS|| %.6g\n",
                r.omega_o_max, r.omega_o_max * qd.Ts, r.at_max.phase_margin_deg,
                r.at_max.gain_margin, r.at_max.noise_peak);
    CHECK(std::isfinite(r.omega_o_max));
    CHECK_NEAR(r.at_max.phase_margin_deg, 40.0, 1e-5);
    int refused = 0;
    for (const auto& p : r.curve) {
      if (!p.realizable) {
        ++refused;
        std::printf("  omega_o = %.4g refused by the ESO: %s\n", p.omega_o, p.why.c_str());
        continue;
      }
      if (p.omega_o >= r.omega_o_min && p.omega_o <= r.omega_o_max) CHECK(an::meets(qd, p));
    }
    CHECK(refused < 5);
    // the interval [omega_o_min, omega_o_max]: PM = 40 deg at both ends (the slow ESO lags at
    // low omega_o: C2 of test_analysis_margins, omega_o = 40, has 36.2 deg), lost outside
    std::printf("omega_o,min = %.10g rad/s\n", r.omega_o_min);
    CHECK(r.omega_o_min > 40.0 && r.omega_o_min < r.omega_o_max);
    CHECK_NEAR(an::adrc_tuning_point(qd, r.omega_o_min).phase_margin_deg, 40.0, 1e-5);
    CHECK(!an::meets(qd, an::adrc_tuning_point(qd, r.omega_o_min * 0.999)));
    // just above it the margin is lost
    CHECK(!an::meets(qd, an::adrc_tuning_point(qd, r.omega_o_max * 1.001)));
    // the noise gain grows with omega_o (the price of the bandwidth)
    CHECK(an::adrc_tuning_point(qd, r.omega_o_min).noise_peak < r.at_max.noise_peak);
  }
  // the forward-Euler ESO bound omega_o Ts < 2
  {
    const double Ts = 1e-3;
    CHECK_NEAR(an::euler_eso_bound(Ts), 2000.0, 1e-9);
    // (not 1.999: LinearEso's own check then computes the spectral radius of this defective
    // matrix (a triple eigenvalue -0.999 with entries up to 8e6) as 1.00116 and refuses it --
    // reported in docs/analysis.md)
    for (double wt : {0.5, 1.5, 1.9}) {
      const auto eso =
          dobc::LinearEso<2>::bandwidth(wt / Ts, 0.5, Ts, dobc::EsoDiscretization::forward_euler);
      const Eigen::Matrix3d M = eso.discrete_error_matrix();
      for (double z : {-1.3, 0.2, 2.0}) {
        const double det = (z * Eigen::Matrix3d::Identity() - M).determinant();
        CHECK_REL(det, std::pow(z - (1.0 - wt), 3), 1e-9);
      }
    }
    CHECK_THROWS_NAMING(
        dobc::LinearEso<2>::bandwidth(2.001 / Ts, 0.5, Ts, dobc::EsoDiscretization::forward_euler),
        "Ts");
    an::AdrcTuning qe = q;
    qe.method = dobc::EsoDiscretization::forward_euler;
    CHECK_THROWS_NAMING(an::adrc_max_bandwidth(qe, 20.0, 2500.0), "w_hi");
    const an::TuningResult re = an::adrc_max_bandwidth(qe, 20.0, 1990.0, 30);
    std::printf("Euler ESO: omega_o,max = %.8g (PM %.8g)\n", re.omega_o_max,
                re.at_max.phase_margin_deg);
    CHECK(std::isfinite(re.omega_o_max));
  }
  // the FD-DOB's Q-filter (Chapter 2, (2.10)-(2.11)): G_n = (s + 1)/((s + 0.5)(s + 2)),
  // Q = 1/(lambda s + 1), no baseline, against an unmodelled input delay tau = 0.1 s covered by
  // the weight W = 2.2 tau s/(tau s + 1) (|W| >= |e^{-j w tau} - 1| at every w: checked, and
  // printed by scripts/analysis_reference.m, C13: the smallest gap 1.2e-4). At G_p = G_n the
  // loop's T is Q, and ||W Q||inf = 2.2 tau/(lambda + tau) (at w = 1/sqrt(tau lambda)), so the
  // smallest lambda with ||W T||inf < 1 is exactly 1.2 tau = 0.12 (Octave, C13: norm(W Q) = 1
  // there). The loop with the true delayed plant is then stable (small gain is sufficient),
  // and its own stability limit (the delay in the loop, no weight) lies below 0.12: stated.
  {
    const double tau = 0.1;
    an::FdobTuning f;
    f.gn = dobc::lti::TransferFunction(Eigen::Vector2d(1.0, 1.0), Eigen::Vector3d(1.0, 2.5, 1.0));
    f.check_weight = true;
    f.W = dobc::lti::TransferFunction(Eigen::Vector2d(2.2 * tau, 0.0), Eigen::Vector2d(tau, 1.0));
    double gap = 1e9;
    for (int i = 0; i <= 7000; ++i) {
      const double w = std::pow(10.0, -3.0 + i * 1e-3);
      gap = std::min(gap, std::abs(f.W.evaluate({0.0, w})) -
                              std::abs(std::polar(1.0, -w * tau) - 1.0));
    }
    std::printf("FD-DOB: min |W| - |e^{-jw tau} - 1| = %.6g\n", gap);
    CHECK(gap > 0.0);
    CHECK_REL(gap, 0.000119999998941667, 1e-3);  // Octave C13 (its grid: 20000 points)
    // ||W T||inf on the curve against the closed form
    for (double lambda : {0.02, 0.2, 2.0}) {  // the book's three values (Figure 2.2)
      const an::LambdaPoint p = an::fdob_tuning_point(f, lambda);
      std::printf("lambda %g: ||W T||inf = %.12g (closed form %.12g), PM %.6g, ||KS|| %.6g\n",
                  lambda, p.wt, 2.2 * tau / (lambda + tau), p.phase_margin_deg, p.noise_peak);
      CHECK(p.stable);
      CHECK_REL(p.wt, 2.2 * tau / (lambda + tau), 1e-9);
    }
    const an::LambdaResult r = an::fdob_min_lambda(f, 1e-3, 10.0, 40);
    std::printf("FD-DOB: lambda_min = %.12g (1.2 tau = %.12g), ||W T||inf there %.12g\n",
                r.lambda_min, 1.2 * tau, r.at_min.wt);
    CHECK_REL(r.lambda_min, 1.2 * tau, 1e-8);
    CHECK(r.at_min.wt < 1.0);
    CHECK(r.curve.size() == 40);
    // the true plant G_n e^{-tau s} in the loop: stable at lambda_min (the theorem), and the
    // loop's own limit without the weight is a smaller lambda (small gain is conservative)
    an::FdobTuning t = f;
    t.check_weight = false;
    t.input_delay = tau;
    const an::LambdaPoint at = an::fdob_tuning_point(t, r.lambda_min);
    std::printf("true delayed loop at lambda_min: stable %d, PM %.6g deg, GM %.6g\n", at.stable,
                at.phase_margin_deg, at.gain_margin);
    CHECK(at.stable);
    const an::LambdaResult rt = an::fdob_min_lambda(t, 1e-3, 10.0, 40);
    std::printf("true delayed loop: stable down to lambda = %.8g\n", rt.lambda_min);
    CHECK(rt.lambda_min < r.lambda_min);
    // the boundary is a real stability boundary: just below it the delayed loop is unstable
    CHECK(!an::fdob_tuning_point(t, rt.lambda_min * (1.0 - 1e-6)).stable);
    CHECK_THROWS_NAMING(an::fdob_tuning_point(f, 0.0), "lambda");
    CHECK_THROWS_NAMING(an::fdob_min_lambda(f, 1.0, 0.5, 10), "l_hi");
  }
  CHECK_THROWS_NAMING(an::adrc_tuning_point(
                          [&] {
                            an::AdrcTuning b = q;
                            b.order = 3;
                            return b;
                          }(),
                          10.0),
                      "order");
  return dobc_test::report("test_analysis_tuning");
}
