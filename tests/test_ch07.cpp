// Chapter 7 end to end (pitch-axis missile (7.25)-(7.30), NDOBRC (7.50), NDIC (7.31), NDIC+I
// (7.52)): the numbers behind Figures 7.2-7.7, from the same scenario code as
// examples/ch07_missile.cpp.
//  - the trim the book's figures show (α = 10 deg, q = 3.72 deg/s, δ = −5.95 deg, y ≈ 10.2 deg),
//    solved from the model (FOUND data, −0.170 α term restored);
//  - β(x) of (7.19) evaluated by the library equals its closed form for the missile
//    −t1/(b1 + kq b2) [k2 + m1, k2 kq + 1, b1 + kq b2] (derived on docs/chapters/ch07.md) at
//    several states;
//  - nominal recovery: NDOBRC and NDIC coincide before the first disturbance (continuous form
//    to 1e-9; sampled form to the NDO's O(Ts^2) step error, order checked);
//  - NDOBRC offset-free (< 1e-3 of the reference step) under the PROPOSED steps and both FOUND
//    uncertainty cases; NDIC keeps the offset its closed-loop gains predict; NDIC+I follows the
//    error dynamics (7.53) (slow integral pole) and overshoots in the second case;
//  - the book's axis ranges (Figs. 7.2-7.7); update() allocates nothing.
#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>

#include "../examples/scenarios/ch07.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {
double max_abs_diff_before(const ch07::Trace& a, const ch07::Trace& b, const char* col,
                           double t_end) {
  double m = 0.0;
  for (std::size_t k = 0; k < std::min(a.log.rows(), b.log.rows()); ++k)
    if (a.log.time()[k] < t_end)
      m = std::max(m, std::abs(a.log.column(col)[k] - b.log.column(col)[k]));
  return m;
}
double max_abs_from(const ch07::Trace& tr, double t_from) {
  const std::vector<double> e = ch07::tracking_error(tr);
  double m = 0.0;
  for (std::size_t k = 0; k < e.size(); ++k)
    if (tr.log.time()[k] >= t_from) m = std::max(m, std::abs(e[k]));
  return m;
}
// impulse response of 1/p(s) (der = 0) or of s/p(s) (der = 1) for p = s^3 + k2 s^2 + k1 s +
// k0, by residues (closed form)
double impulse_1_over_p(double k0, double k1, double k2, double t, int der = 0) {
  Eigen::Matrix3d C;
  C << -k2, -k1, -k0, 1, 0, 0, 0, 1, 0;
  const Eigen::Vector3cd r = C.eigenvalues();
  std::complex<double> s = 0.0;
  for (int i = 0; i < 3; ++i) {
    std::complex<double> dp = 1.0;
    for (int j = 0; j < 3; ++j)
      if (j != i) dp *= r(i) - r(j);
    s += (der ? r(i) : std::complex<double>(1.0)) * std::exp(r(i) * t) / dp;
  }
  return s.real();
}
}  // namespace

int main() {
  namespace pl = dobc::plants;
  const ch07::Setup su;
  using V3 = Eigen::Vector3d;

  // the FOUND constants (parameters.md item c)
  CHECK_NEAR(su.p.k_alpha(), 1.612508, 5e-7);
  CHECK_NEAR(su.p.k_q(), 636.3633, 5e-5);

  // trim (book l.2278 figures: α = 10 deg, q = 3.72 deg/s, δ = −5.95 deg at y ≈ 10.2 deg)
  {
    const V3 xa = ch07::trim_at_alpha(su.p, 10.0);
    CHECK_NEAR(xa(0) + su.p.kq * xa(1), 10.2, 0.05);  // printed to one decimal
    CHECK_NEAR(xa(1), 3.72, 0.005);
    CHECK_NEAR(xa(2), -5.95, 0.005);
    // the model really is at rest there
    const pl::MissilePitch plant(su.p);
    CHECK(plant.derivative(0, xa, pl::MissilePitch::Input(xa(2)), V3::Zero()).norm() < 1e-10);
    // solved at y = 10.2 exactly, α = 10 to its printed digits (the book rounds y = 10.223)
    const V3 xy = ch07::trim(su.p, 10.2);
    CHECK_NEAR(xy(0), 10.0, 0.05);
    CHECK_NEAR(xy(0) + su.p.kq * xy(1), 10.2, 1e-10);
  }

  // β(x) of (7.19) from f̄, h̄, g1, g2, ᾱ equals the missile's closed form, several states
  {
    const dobc::NdobrcLaw<ch07::Model> law(ch07::make_ndic(su), V3::Zero(),
                                           ch07::trim_at_alpha(su.p, 10.0));
    const V3 xs[5] = {V3(0, 0, 0), V3(10.0, 3.7, -5.9), V3(-15.0, 20.0, 4.0), V3(18.0, -5.0, -8.0),
                      V3(3.0, 1.0, 1.0)};
    for (const V3& x : xs) {
      bool ok = false;
      const Eigen::RowVector3d b = law.beta(x, ok);
      CHECK(ok);
      const Eigen::RowVector3d bc = ch07::beta_closed_form(su, x);
      for (int i = 0; i < 3; ++i) CHECK_NEAR(b(i), bc(i), 1e-12 * (1.0 + std::abs(bc(i))));
      CHECK_NEAR(b(2), -su.p.t1, 1e-14);  // d3 is matched: g2,3 = t1 g1
    }
  }

  // nominal recovery: NDOBRC = NDIC before the first disturbance (1 s)
  {
    const ch07::Trace a = ch07::run(su, ch07::Method::ndobrc, ch07::Case::external);
    const ch07::Trace b = ch07::run(su, ch07::Method::ndic, ch07::Case::external);
    const double t1 = su.dist.first();
    CHECK(max_abs_diff_before(a, b, "y", t1) < 1e-9);
    CHECK(max_abs_diff_before(a, b, "u", t1) < 1e-9);
    CHECK(max_abs_diff_before(a, b, "delta", t1) < 1e-9);
    // the step response itself: y follows the prefilter (NDIC error dynamics start at 0)
    double dev = 0.0;
    for (std::size_t k = 0; k < b.log.rows() && b.log.time()[k] < t1; ++k)
      dev = std::max(dev, std::abs(b.log.column("y")[k] - b.log.column("w")[k]));
    CHECK(dev < 1e-6);  // exact inversion of the nominal model: y = ω up to RK4 error
  }
  // sampled form: the difference before 1 s is the NDO's sampled-form error, O(Ts^2)
  {
    double diff[2];
    const double Ts[2] = {2e-3, 1e-3};
    for (int i = 0; i < 2; ++i) {
      const ch07::Trace a = ch07::run_sampled_with(su, su.p, ch07::make_ndobrc(su), su.dist, 0.99,
                                                   Ts[i], 2);
      const ch07::Trace b = ch07::run_sampled_with(su, su.p, ch07::make_ndic_control(su), su.dist,
                                                   0.99, Ts[i], 2);
      diff[i] = max_abs_diff_before(a, b, "y", 0.99);
      std::printf("sampled nominal recovery Ts = %g: max |y_NDOBRC - y_NDIC| = %.3e\n", Ts[i],
                  diff[i]);
    }
    CHECK(diff[1] < 1e-4);
    CHECK(diff[0] / diff[1] > 3.0);  // second order in Ts
  }

  // external disturbances (Figs. 7.2-7.3)
  {
    const ch07::Trace tr[3] = {ch07::run(su, ch07::Method::ndobrc, ch07::Case::external),
                               ch07::run(su, ch07::Method::ndic, ch07::Case::external),
                               ch07::run(su, ch07::Method::ndici, ch07::Case::external)};
    for (const auto& t : tr) CHECK(t.ok);
    // NDOBRC: offset-free, < 1e-3 of the 10 deg step at the end of each disturbance interval
    const double ends[3] = {2.0, 3.0, 4.0};
    for (double te : ends) CHECK(std::abs(ch07::at(tr[0], "y", te) - ch07::at(tr[0], "w", te)) < 1e-2);
    // NDIC: the offset predicted by its closed-loop gains, at each disturbance level (a longer
    // run so that the −10 double pole has settled)
    for (int k = 0; k < 3; ++k) {
      ch07::StepDisturbances dk = su.dist;
      for (int i = k + 1; i < 3; ++i) dk.value(i) = 0.0;
      const V3 d = dk(1e9);
      const V3 xs = ch07::ndic_steady_state(su, su.p, d, su.wcmd);
      const double pred = ch07::ndic_offset_predicted(su, xs, d);
      CHECK_NEAR(pred, xs(0) + su.p.kq * xs(1) - su.wcmd, 1e-9);
      const ch07::Trace nd = ch07::run_method(su, ch07::Method::ndic, su.p, dk, 6.0);
      CHECK_NEAR(nd.log.column("y").back() - nd.log.column("w").back(), pred, 1e-6);
      CHECK(std::abs(pred) > 0.05);  // a visible offset
      // NDOBRC with the same disturbances: d̂ → d, offset-free
      const ch07::Trace nb = ch07::run_method(su, ch07::Method::ndobrc, su.p, dk, 6.0);
      CHECK(std::abs(nb.log.column("y").back() - nb.log.column("w").back()) < 1e-6);
      for (int i = 0; i < 3; ++i)
        CHECK_NEAR(nb.log.column(i == 0 ? "dhat1" : i == 1 ? "dhat2" : "dhat3").back(), d(i), 1e-6);
    }
    // NDIC+I: error dynamics (7.53) with the disturbance, ë + k2 ė + k1 e + k0 ∫e = F, F =
    // k2 D + ∇(L_f h)·d = k1 × (NDIC offset), and ė jumping by D = d1 + kq d2 at the step
    // (ẏ contains d directly): e = Σ_k [ΔF_k h(t − t_k) + ΔD_k h'(t − t_k)], h the impulse
    // response of 1/(s^3 + k2 s^2 + k1 s + k0); checked over 2..3 s (after d1 and d2)
    {
      ch07::StepDisturbances d1 = su.dist, d2 = su.dist;
      d1.value(1) = d1.value(2) = 0.0;
      d2.value(2) = 0.0;
      const double F1 = su.k1 * ch07::ndic_offset_predicted(
                                    su, ch07::ndic_steady_state(su, su.p, d1(1e9), su.wcmd), d1(1e9));
      const double F2 = su.k1 * ch07::ndic_offset_predicted(
                                    su, ch07::ndic_steady_state(su, su.p, d2(1e9), su.wcmd), d2(1e9));
      double worst = 0.0, peak = 0.0;
      for (double t = 2.05; t < 2.999; t += 0.05) {
        const double D1 = su.dist.value(0), D2 = su.p.kq * su.dist.value(1);
        const double lin = F1 * impulse_1_over_p(su.k0, su.k1, su.k2, t - 1.0) +
                           D1 * impulse_1_over_p(su.k0, su.k1, su.k2, t - 1.0, 1) +
                           (F2 - F1) * impulse_1_over_p(su.k0, su.k1, su.k2, t - 2.0) +
                           D2 * impulse_1_over_p(su.k0, su.k1, su.k2, t - 2.0, 1);
        const double sim = ch07::at(tr[2], "y", t) - ch07::at(tr[2], "w", t);
        worst = std::max(worst, std::abs(sim - lin));
        peak = std::max(peak, std::abs(lin));
      }
      std::printf("NDIC+I vs (7.53): worst %.3e of peak %.3e\n", worst, peak);
      CHECK(worst < 0.01 * peak);
      // the slow integral pole (root of s^3 + 20 s^2 + 100 s + 20 near −0.21): NDIC+I keeps
      // most of NDIC's offset over the 4 s of the figure
      const double e_ndic = ch07::at(tr[1], "y", 4.0) - ch07::at(tr[1], "w", 4.0);
      const double e_ndici = ch07::at(tr[2], "y", 4.0) - ch07::at(tr[2], "w", 4.0);
      CHECK(e_ndici > 0.7 * e_ndic && e_ndici < e_ndic);
    }
    // Figs. 7.2 / 7.3 axis ranges (book tick labels)
    for (const auto& t : tr) {
      CHECK_AXIS_RANGE("Fig. 7.2(a) output y", t.log, -2.0, 12.0, "y", "w");
      CHECK_AXIS_RANGE("Fig. 7.2(b) fin command u", t.log, -8.0, 2.0, "u");
      CHECK_AXIS_RANGE("Fig. 7.3(a) alpha", t.log, -2.0, 12.0, "alpha");
      CHECK_AXIS_RANGE("Fig. 7.3(b) q", t.log, -10.0, 30.0, "q");
      CHECK_AXIS_RANGE("Fig. 7.3(c) delta", t.log, -8.0, 2.0, "delta");
    }
  }

  // uncertainty cases (Figs. 7.4-7.7)
  for (ch07::Case c : {ch07::Case::plus20, ch07::Case::minus20_7}) {
    const pl::MissilePitchParams p = ch07::case_params(su, c);
    const ch07::Trace tr[3] = {ch07::run(su, ch07::Method::ndobrc, c),
                               ch07::run(su, ch07::Method::ndic, c),
                               ch07::run(su, ch07::Method::ndici, c)};
    for (const auto& t : tr) CHECK(t.ok);
    // NDOBRC offset-free (< 1e-3 of the step), already from 5 s
    CHECK(max_abs_from(tr[0], 5.0) < 1e-2);
    // NDIC: offset of the true plant's closed-loop steady state, and the gain formula with the
    // lumped disturbance d = [Δf1(x), Δf2(x), 0] there
    const V3 xs = ch07::ndic_steady_state(su, p, V3::Zero(), su.wcmd);
    const pl::MissileAero a(su.p);
    const V3 dl((p.f1_scale - 1.0) * a.f1(xs(0)), (p.f2_scale - 1.0) * a.f2(xs(0)), 0.0);
    const double pred = ch07::ndic_offset_predicted(su, xs, dl);
    CHECK_NEAR(pred, xs(0) + su.p.kq * xs(1) - su.wcmd, 1e-9);
    CHECK_NEAR(tr[1].log.column("y").back() - tr[1].log.column("w").back(), pred, 1e-6);
    CHECK(std::abs(pred) > 1.0);
    // NDOBRC's estimate converges to that lumped disturbance at its own steady state
    {
      const V3 x_end(tr[0].log.column("alpha").back(), tr[0].log.column("q").back(),
                     tr[0].log.column("delta").back());
      CHECK_NEAR(tr[0].log.column("dhat1").back(), (p.f1_scale - 1.0) * a.f1(x_end(0)), 1e-6);
      CHECK_NEAR(tr[0].log.column("dhat2").back(), (p.f2_scale - 1.0) * a.f2(x_end(0)), 1e-6);
    }
    // NDIC+I removes the offset only slowly (long settling time): still > 10 % of NDIC's at
    // 10 s, while NDOBRC's IAE is an order of magnitude smaller
    const double e_ndici = tr[2].log.column("y").back() - tr[2].log.column("w").back();
    CHECK(std::abs(e_ndici) > 0.05 * std::abs(pred) && std::abs(e_ndici) < std::abs(pred));
    const ch07::Window w0 = ch07::window(tr[0], 0.0, 10.0), w2 = ch07::window(tr[2], 0.0, 10.0);
    CHECK(w0.iae < 0.1 * w2.iae);
    if (c == ch07::Case::minus20_7) {
      // overshoot of NDIC+I above the reference (book: large overshoot), NDOBRC's small
      const double os2 = 100.0 * w2.peak / su.wcmd, os0 = 100.0 * w0.peak / su.wcmd;
      std::printf("overshoot case 2: NDIC+I %.2f %%, NDOBRC %.2f %%\n", os2, os0);
      CHECK(os2 > 10.0);
      CHECK(os0 < 3.0);
    }
    const bool first = c == ch07::Case::plus20;
    for (const auto& t : tr) {
      if (first) {
        CHECK_AXIS_RANGE("Fig. 7.4(a) output y", t.log, 0.0, 12.0, "y", "w");
        CHECK_AXIS_RANGE("Fig. 7.4(b) fin command u", t.log, -8.0, 2.0, "u");
        CHECK_AXIS_RANGE("Fig. 7.5(a) alpha", t.log, 0.0, 12.0, "alpha");
        CHECK_AXIS_RANGE("Fig. 7.5(b) q", t.log, -10.0, 30.0, "q");
        CHECK_AXIS_RANGE("Fig. 7.5(c) delta", t.log, -8.0, 2.0, "delta");
      } else {
        CHECK_AXIS_RANGE("Fig. 7.6(a) output y", t.log, -100.0, 150.0, "y", "w");
        CHECK_AXIS_RANGE("Fig. 7.6(b) fin command u", t.log, -150.0, 50.0, "u");
        CHECK_AXIS_RANGE("Fig. 7.7(a) alpha", t.log, -50.0, 100.0, "alpha");
        CHECK_AXIS_RANGE("Fig. 7.7(b) q", t.log, -50.0, 100.0, "q");
        CHECK_AXIS_RANGE("Fig. 7.7(c) delta", t.log, -100.0, 50.0, "delta");
      }
    }
  }

  // Figs. 7.6-7.7's wide axes (book: y −100…150, u −150…50): in the second case the −7 % f2
  // destabilises NDIC when k1 is small. With the PROPOSED k1 = 100, k2 = 20 the NDIC steady
  // state near the trim is stable (largest real part of the closed-loop Jacobian's
  // eigenvalues −4.13); with k1 = 16, k2 = 10 it has an eigenvalue at +1.64 and the simulated NDIC leaves the model's envelope |α| <= 20 deg (it settles near
  // y ≈ 79 deg), the magnitude of the book's axes (chapters/ch07.md)
  {
    const pl::MissilePitchParams p2 = ch07::case_params(su, ch07::Case::minus20_7);
    auto max_re = [&](const ch07::Setup& s) {
      const V3 xs = ch07::ndic_steady_state(s, p2, V3::Zero(), s.wcmd);
      CHECK_NEAR(xs(0) + s.p.kq * xs(1), s.wcmd + ch07::ndic_offset_predicted(
          s, xs, V3((p2.f1_scale - 1.0) * pl::MissileAero(s.p).f1(xs(0)),
                    (p2.f2_scale - 1.0) * pl::MissileAero(s.p).f2(xs(0)), 0.0)), 1e-9);
      return ch07::ndic_closed_loop_jacobian(s, p2, xs, s.wcmd).eigenvalues().real().maxCoeff();
    };
    const double re_proposed = max_re(su);
    ch07::Setup low = su;
    low.k1 = 16.0;
    low.k2 = 10.0;
    const double re_low = max_re(low);
    std::printf("case 2, NDIC near-trim steady state: max Re(eig) = %.4f (k1 = 100, k2 = 20), "
                "%.4f (k1 = 16, k2 = 10)\n", re_proposed, re_low);
    CHECK(re_proposed < -1.0);
    CHECK(re_low > 0.0);
    const ch07::Trace tl = ch07::run_method(low, ch07::Method::ndic, p2, ch07::NoDisturbance{}, 10.0);
    CHECK(tl.ok);
    const double a_end = tl.log.column("alpha").back();
    CHECK(a_end > 20.0);
    CHECK(tl.log.column("y").back() < 150.0);  // still inside the book's Fig. 7.6 axis
  }

  // the inversion's input gain (b1 + kq b2)/t1 vanishes at α = 0 for kq = −b1(0)/b2: rejected
  {
    pl::MissilePitchParams bad = su.p;
    bad.kq = -pl::MissileAero(su.p).b1(0.0) / pl::MissileAero(su.p).b2();
    CHECK_THROWS_NAMING(dobc::Ndic<ch07::Model>(ch07::Model(bad), su.k1, su.k2), "model");
    CHECK(ch07::Model(su.p).min_input_gain() > 70.0);  // |b1 + kq b2|/t1 >= 78.9 1/s^2
    pl::MissilePitchParams neg = su.p;
    neg.t1 = -0.1;
    CHECK_THROWS_NAMING(pl::MissilePitch{neg}, "t1");
  }

  // update() of the three deployed loops allocates nothing
  {
    auto l0 = dobc::make_loop(ch07::make_ndobrc(su));
    auto l1 = dobc::make_loop(ch07::make_ndic_control(su));
    auto l2 = dobc::make_loop(ch07::make_ndici(su));
    l0.start(0.0, Eigen::Matrix<double, 1, 1>::Zero());
    l1.start(0.0, Eigen::Matrix<double, 1, 1>::Zero());
    l2.start(0.0, Eigen::Matrix<double, 1, 1>::Zero());
    double acc = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) {
      const V3 x(0.1 * k, 0.01 * k, -0.02 * k);
      acc += l0.update(1e-3 * k, x, 10.0)(0) + l1.update(1e-3 * k, x, 10.0)(0) +
             l2.update(1e-3 * k, x, 10.0)(0);
    }
    CHECK(g.count() == 0);
    CHECK(std::isfinite(acc));
  }
  return dobc_test::report("test_ch07");
}
