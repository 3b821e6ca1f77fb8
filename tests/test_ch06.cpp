// Chapter 6 end to end (example (6.30), GESOBC (6.14) with the compensation gain (6.15)), from
// the same scenario code as examples/ch06_geso.cpp:
//   - (6.15) for (6.30): with A_f = A + b_u K_x = [0 1; k1-2 k2-1],
//     c_o A_f^{-1} = [k2-1, -1]/(2-k1), so c_o A_f^{-1} b_u = -1/(2-k1),
//     c_o A_f^{-1} b_d = (k2-1)/(2-k1) and K_d = k2 - 1 for every stabilising K_x (by hand);
//     Remark 6.5: b_u = lambda b_d gives K_d = -1/lambda;
//   - the reference is 0: the GESOBC output returns to 0 after the step of w, with a residual
//     below 1e-3 of the disturbance-induced peak deviation of y; the baseline (K_d = 0) and
//     the matched-compensation DOBC (K_d = -1) settle at the equilibrium y = G (e^y + w) of their
//     static gain G = -c_o A_f^{-1}(b_d + b_u K_d) (G = (1-k2)/(2-k1) and -k2/(2-k1));
//   - nominal performance recovery on the linear plant (f = w, zero before 6 s): GESOBC,
//     matched DOBC and baseline coincide to 1e-9 until the disturbance acts;
//   - the book's axis ranges; sampled-data form; dynamic sizes; allocation-free update();
//     named errors.
#include <cmath>

#include "../examples/scenarios/ch06.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {
using P = ch06::Plant;
}

int main() {
  const ch06::Setup su;

  // ---- compensation gain (6.15): K_d = k2 - 1 for (6.30), -1/lambda when matched ------------
  {
    const double gains[][2] = {{-4, -4}, {-23, -5}, {-1, -2}, {-10, -0.5}, {1.5, -7}, {-62, -15}};
    for (const auto& k : gains) {
      const ch06::RowK Kx(k[0], k[1]);
      const Eigen::MatrixXd Kd = dobc::design::compensation_gain(P::A(), P::bu(), P::C(), Kx, P::bd());
      CHECK(Kd.rows() == 1 && Kd.cols() == 1);
      CHECK_NEAR(Kd(0, 0), k[1] - 1.0, 1e-12 * (1.0 + std::abs(k[0])));
      // the closed-loop gains used below: baseline (1-k2)/(2-k1), matched -k2/(2-k1), (6.15) 0
      ch06::Setup s2;
      s2.Kx = Kx;
      CHECK_NEAR(ch06::static_gain(s2, 0.0), (1.0 - k[1]) / (2.0 - k[0]), 1e-12);
      CHECK_NEAR(ch06::static_gain(s2, -1.0), -k[1] / (2.0 - k[0]), 1e-12);
      CHECK_NEAR(ch06::static_gain(s2, Kd(0, 0)), 0.0, 1e-12);
    }
    // Remark 6.5: b_u = lambda b_d (matched), any stabilising K_x
    for (double lambda : {1.0, 2.0, -0.5, 4.0}) {
      const Eigen::Vector2d bd(0.0, 1.0), bu = lambda * bd;
      for (const auto& k : {ch06::RowK(-4, -4), ch06::RowK(-1, -3), ch06::RowK(-20, -6)}) {
        const ch06::RowK Kx = k / lambda;  // A + bu Kx = A + bd k: Hurwitz for these k
        const Eigen::MatrixXd Kd = dobc::design::compensation_gain(P::A(), bu, P::C(), Kx, bd);
        CHECK_NEAR(Kd(0, 0), -1.0 / lambda, 1e-12);
      }
    }
    // singular condition: with C = [0 1], C A_f^{-1} b_u = 0 for every K_x
    CHECK_THROWS_NAMING((void)dobc::design::compensation_gain(P::A(), P::bu(), Eigen::RowVector2d(0, 1),
                                                              su.Kx, P::bd()),
                        "C*(A + Bu*Kx)^-1*Bu");
    // a K_x that does not stabilise (k1 = 3 > 2)
    CHECK_THROWS_NAMING((void)dobc::design::compensation_gain(P::A(), P::bu(), P::C(),
                                                              ch06::RowK(3.0, -4.0), P::bd()),
                        "A + Bu*Kx");
    CHECK_NEAR(ch06::gesobc_gain(su), -6.0, 1e-12);
    const Eigen::Vector3d L = ch06::geso_gain(su);
    CHECK_NEAR(L(0), 14.0, 1e-9);
    CHECK_NEAR(L(1), -66.0, 1e-9);
    CHECK_NEAR(L(2), 125.0, 1e-9);
  }

  // ---- the scenario of the figures (0..12 s) -------------------------------------------------
  const ch06::Trace g = ch06::run(su, ch06::Method::gesobc);
  CHECK(g.ok);
  CHECK(g.log.rows() == 12001);
  {
    const auto w1 = ch06::window(g, su.t_step, su.T);
    CHECK(w1.peak > 0.2);  // the step of w moves y noticeably ...
    CHECK(std::abs(w1.final_error) < 1e-3 * w1.peak);  // ... and GESOBC brings it back to 0
    const auto w0 = ch06::window(g, 0.0, su.t_step);  // the summary's iae_0_6s window
    // exactly [0, 6]: the log has a row at t = 6 (the runner lands on the step of w), and the
    // window's IAE is that of [0, 5.999] plus the trapezoid of its last interval
    CHECK(std::abs(g.log.time()[6000] - su.t_step) < 1e-12);
    {
      const auto w_short = ch06::window(g, 0.0, su.t_step - 1e-3);
      const auto& y = g.log.column("x1");
      CHECK_NEAR(w0.iae - w_short.iae, 0.5e-3 * (std::abs(y[5999]) + std::abs(y[6000])), 1e-15);
    }
    CHECK(w0.peak > 0.2);  // the initial, unknown f(0) = e^0 = 1 ...
    CHECK(std::abs(ch06::at(g, "x1", su.t_step - 1e-3)) < 1e-3 * w0.peak);  // ... removed too
    // the estimate approaches the lumped disturbance f = e^{x1} + w (settled: the 40 s run below)
    CHECK_NEAR(g.log.column("fhat").back(), g.log.column("f").back(), 2e-3);
    // the estimation errors at 12 s docs/chapters/ch06.md states (2.9e-5, 3.1e-4, 7.6e-4)
    CHECK(std::abs(g.log.column("x1hat").back() - g.log.column("x1").back()) < 5e-5);
    CHECK(std::abs(g.log.column("x2hat").back() - g.log.column("x2").back()) < 5e-4);
    CHECK(std::abs(g.log.column("fhat").back() - g.log.column("f").back()) < 1e-3);
    CHECK_NEAR(g.log.time().back(), 12.0, 1e-12);
    CHECK_NEAR(g.log.column("f").back(), std::exp(g.log.column("x1").back()) + su.w_step, 1e-12);
    // axis ranges of the book's four plots (tick labels around them; docs/chapters/ch06.md)
    dobc::sim::Log e{"x1_error", "x2_error", "f_error"};
    for (std::size_t i = 0; i < g.log.rows(); ++i)
      e.record(g.log.time()[i], {g.log.column("x1hat")[i] - g.log.column("x1")[i],
                                 g.log.column("x2hat")[i] - g.log.column("x2")[i],
                                 g.log.column("fhat")[i] - g.log.column("f")[i]});
    CHECK_AXIS_RANGE("State x1 (book -1..1.5)", g.log, -1.0, 1.5, "x1", "x1hat");
    CHECK_AXIS_RANGE("State x1 error", e, -1.0, 1.5, "x1_error");
    // the top tick of the x2 plot is lost in the extracted text (printed: -2 .. -8); x2(0) = 0
    CHECK_AXIS_RANGE("State x2 (book -8..2, top tick lost)", g.log, -8.0, 2.0, "x2", "x2hat");
    CHECK_AXIS_RANGE("State x2 error", e, -8.0, 2.0, "x2_error");
    CHECK_AXIS_RANGE("State x3 (book -2..8)", g.log, -2.0, 8.0, "f", "fhat");
    CHECK_AXIS_RANGE("State x3 error", e, -2.0, 8.0, "f_error");
    // the input: book axis -15..0; the GESOBC input rebounds to +1.9 after each compensation
    // transient (docs/chapters/ch06.md says why) -- asserted to stay below +2
    CHECK_AXIS_RANGE("Control input u (book -15..0, +1.9 rebound)", g.log, -15.0, 2.0, "u");
  }

  // ---- baseline and matched compensation keep the offsets their static gains predict --------
  {
    ch06::Setup lng = su;
    lng.T = 40.0;  // the matched DOBC settles slowly (the e^{x1} loop gain near its equilibrium)
    for (ch06::Method m : {ch06::Method::baseline, ch06::Method::matched, ch06::Method::gesobc}) {
      const ch06::Trace tr = ch06::run(lng, m);
      CHECK(tr.ok);
      const double G = ch06::static_gain(lng, ch06::kd_of(lng, m));
      const double y_before = ch06::predicted_offset(G, 0.0), y_after = ch06::predicted_offset(G, lng.w_step);
      CHECK(std::isfinite(y_before) && std::isfinite(y_after));
      CHECK_NEAR(tr.log.column("x1").back(), y_after, 1e-6);
      if (m == ch06::Method::baseline) {
        CHECK_NEAR(G, 0.24, 1e-12);
        CHECK_NEAR(y_after, 0.7461047599, 1e-9);  // y = 0.24 (e^y + 1), by Newton
        CHECK_NEAR(ch06::at(tr, "x1", lng.t_step - 1e-3), y_before, 1e-6);
      }
      if (m == ch06::Method::matched) {
        CHECK_NEAR(G, 0.2, 1e-12);
        CHECK_NEAR(ch06::at(tr, "x1", lng.t_step - 1e-3), y_before, 2e-3);  // not settled at 6 s
      }
      if (m == ch06::Method::gesobc) {
        CHECK(std::abs(tr.log.column("x1").back()) < 1e-9);
        // d_hat -> f = e^0 + w, x_hat -> x; the equilibrium x2 = -f = -(1 + w), u = x2
        CHECK_NEAR(tr.log.column("fhat").back(), 1.0 + lng.w_step, 1e-8);
        CHECK_NEAR(tr.log.column("x2hat").back(), tr.log.column("x2").back(), 1e-8);
        CHECK_NEAR(tr.log.column("x2").back(), -(1.0 + lng.w_step), 1e-8);
        CHECK_NEAR(tr.log.column("u").back(), -(1.0 + lng.w_step), 1e-8);
      }
    }
    // with the book-like K_x = [-4 -4] the baseline's G = 5/6 exceeds 1/e: y = G e^y has no
    // solution, there is no equilibrium (the loop escapes) -- why the scenario's K_x is larger
    ch06::Setup s4 = su;
    s4.Kx = ch06::RowK(-4.0, -4.0);
    CHECK(std::isnan(ch06::predicted_offset(ch06::static_gain(s4, 0.0), 0.0)));
    CHECK(std::isnan(ch06::predicted_offset(ch06::static_gain(s4, -1.0), 0.0)));
  }

  // ---- nominal performance recovery: f = w (linear plant), w = 0 before 6 s ------------------
  {
    ch06::Setup lin = su;
    lin.nonlinear = false;
    lin.x0 = ch06::V2(0.5, 0.0);  // x_hat(0) = C^+ y(0) = [0.5, 0] = x(0)
    const ch06::Trace a = ch06::run(lin, ch06::Method::gesobc);
    const ch06::Trace b = ch06::run(lin, ch06::Method::baseline);
    const ch06::Trace c = ch06::run(lin, ch06::Method::matched);
    double before = 0.0, after = 0.0, before_c = 0.0, dhat = 0.0;
    for (std::size_t i = 0; i < a.log.rows(); ++i) {
      const double t = a.log.time()[i];
      const double dab = std::abs(a.log.column("x1")[i] - b.log.column("x1")[i]) +
                         std::abs(a.log.column("x2")[i] - b.log.column("x2")[i]) +
                         std::abs(a.log.column("u")[i] - b.log.column("u")[i]);
      if (t < lin.t_step) {
        before = std::max(before, dab);
        before_c = std::max(before_c, std::abs(c.log.column("x1")[i] - b.log.column("x1")[i]));
        dhat = std::max(dhat, std::abs(a.log.column("fhat")[i]));
      } else {
        after = std::max(after, dab);
      }
    }
    CHECK(before < 1e-9);
    CHECK(before_c < 1e-9);
    CHECK(dhat < 1e-9);
    CHECK(after > 0.1);  // positive control: they differ once w acts
    CHECK(std::abs(a.log.column("x1")[100]) > 0.1);  // and the runs are not trivially 0
    // linear plant: the offsets are exactly G w
    CHECK(std::abs(a.log.column("x1").back()) < 1e-3 * ch06::window(a, lin.t_step, lin.T).peak);
  }

  // ---- sampled-data form (Ts = 1 ms, the GESO's own step()) ----------------------------------
  {
    const ch06::Trace s = ch06::run_sampled(su, ch06::Method::gesobc, 1e-3, 4);
    CHECK(s.ok);
    CHECK(s.log.rows() == g.log.rows());
    double dev = 0.0;
    for (std::size_t i = 0; i < s.log.rows(); ++i)
      dev = std::max(dev, std::abs(s.log.column("x1")[i] - g.log.column("x1")[i]));
    CHECK(dev < 5e-3);  // one-sample input delay of the sampled loop
    const auto w1 = ch06::window(s, su.t_step, su.T);
    CHECK(std::abs(w1.final_error) < 1e-3 * w1.peak);
  }

  // ---- dynamic sizes equal fixed sizes; update() allocates nothing ---------------------------
  {
    const double Ts = 1e-3;
    auto cf = ch06::make_composite(su, ch06::gesobc_gain(su), Ts);
    dobc::GeneralizedEso<> gd(Eigen::MatrixXd(P::A()), Eigen::MatrixXd(P::bu()), Eigen::MatrixXd(P::bd()),
                              Eigen::MatrixXd(P::C()), Eigen::MatrixXd(ch06::geso_gain(su)), Ts);
    gd.initialize(Eigen::VectorXd::Zero(1));
    const Eigen::MatrixXd Kd = Eigen::MatrixXd::Constant(1, 1, ch06::gesobc_gain(su));
    auto cd = dobc::make_dobc_estimated(gd, dobc::StateFeedback<>(Eigen::MatrixXd(su.Kx)), Kd);
    // drive both with the measurements and inputs of the fixed-size sampled run
    const ch06::Trace s = ch06::run_sampled(su, ch06::Method::gesobc, Ts, 4);
    const auto& y = s.log.column("x1");
    const auto& uu = s.log.column("u");
    cf.start(0.0, ch06::V1::Zero());
    cd.start(0.0, Eigen::VectorXd::Zero(1));
    ch06::V1 yf, uf = ch06::V1::Zero();
    Eigen::VectorXd yd(1), ud = Eigen::VectorXd::Zero(1);
    const ch06::V2 rf = ch06::V2::Zero();
    const Eigen::VectorXd rd = Eigen::VectorXd::Zero(2);
    double worst = 0.0, worst_run = 0.0;
    long allocs = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      yf(0) = y[k];
      yd(0) = y[k];
      const double dt = k == 0 ? 0.0 : Ts;
      dobc_test::AllocGuard guard;
      const ch06::V1& a = cf.update(k * Ts, dt, yf, rf, uf);
      const Eigen::VectorXd& b = cd.update(k * Ts, dt, yd, rd, ud);
      allocs += guard.count();
      worst = std::max(worst, std::abs(a(0) - b(0)));
      worst_run = std::max(worst_run, std::abs(a(0) - uu[k]));
      uf = a;
      ud = b;
    }
    CHECK(allocs == 0);
    CHECK(worst < 1e-12);
    CHECK(worst_run < 1e-12);  // the same controller as in the runner's loop
    CHECK(cf.rejected_samples() == 0 && cd.rejected_samples() == 0);
    // a compensation gain of the wrong size is named
    CHECK_THROWS_NAMING((void)dobc::make_dobc_estimated(gd, dobc::StateFeedback<>(Eigen::MatrixXd(su.Kx)),
                                                        Eigen::MatrixXd::Zero(1, 2)),
                        "Kd");
  }
  return dobc_test::report("test_ch06");
}
