// Chapter 12 end to end (MAGLEV suspension, nonlinear plant (12.1)-(12.5)): the numbers behind
// Figures 12.3-12.8, from the same scenario code as examples/ch12_maglev.cpp.
//  - the printed gains Kx, Kd (12.26), ki (VERIFIED, parameters.md item a);
//  - DOBC (DO (12.19), L = 40 I3, law (12.20)): the air gap returns to zero after the FOUND
//    track input (|gap| < 1e-5 m from 5 s after its end) and d_hat converges to the lumped
//    disturbance [Bd(0) v, 0, v] of the final steady state (exact for the nonlinear plant);
//  - LQR keeps the offset -C (A + Bu Kx)^-1 Bd v it predicts (the nonlinear steady state at
//    B = Bo is exactly the linear one), and loses the suspension under the load variation;
//  - DOBC peak gap, peak voltage and settling time below LQR+I's (book, Figs. 12.4 and 12.7);
//  - nonlinear and linear models agree to first order for small track inputs;
//  - the book's axis ranges; update() allocates nothing; named rejections.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../examples/scenarios/ch12.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {
double max_abs_diff(const dobc::sim::Log& a, const dobc::sim::Log& b, const char* col,
                    double fb = 1.0) {
  const auto& x = a.column(col);
  const auto& y = b.column(col);
  double m = 0.0;
  for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k)
    m = std::max(m, std::abs(x[k] - fb * y[k]));
  return m;
}
double max_abs(const dobc::sim::Log& a, const char* col, double t_from = -1e300) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.rows(); ++k)
    if (a.time()[k] >= t_from) m = std::max(m, std::abs(a.column(col)[k]));
  return m;
}
}  // namespace

int main() {
  namespace pl = dobc::plants;
  const ch12::Setup su;
  const ch12::Gains g = ch12::design_gains(su.p);
  const pl::MaglevLinearModel m = pl::linear_model(su.p);

  // printed gains (book l.4385, l.4388, l.4420), to their printed digits
  {
    const double kx_book[3] = {-61.0, 591.0, 40061.0};  // middle sign: docs/plants/maglev.md
    const double kd_book[3] = {-2.1, 36.0, 742.2};
    for (int j = 0; j < 3; ++j) {
      CHECK_NEAR(g.Kx(j), kx_book[j], 0.5);
      CHECK_NEAR(g.Kd(j), kd_book[j], 0.05);
    }
    CHECK_NEAR(g.ki, -1.0e5, 0.05e5);
    CHECK_REL(g.ki, -1.0e5, 1e-4);  // sqrt(q_i / R) = 1e5 (test_design_lqr)
    CHECK(g.L == 40.0 * Eigen::Matrix3d::Identity());
  }

  // the FOUND track input: rail acceleration trapezoid, v = 0.75 m/s and zt = 0.75 m at 2 s
  {
    const pl::MaglevTrackInput tr = pl::maglev_track_input();
    CHECK_NEAR(tr(2.0), 0.75, 1e-15);
    CHECK_NEAR(tr(6.0), 0.75, 1e-15);
    CHECK_NEAR(tr.v_end(), 0.75, 1e-15);
    CHECK_NEAR(tr.position(2.0), 0.75, 1e-14);
    CHECK_NEAR(tr.acceleration(1.0), 0.5, 1e-15);
    CHECK_NEAR(tr.acceleration(0.25), 0.25, 1e-15);  // jerk 1 m/s^3
    CHECK(tr.acceleration(2.5) == 0.0 && tr(-1.0) == 0.0);
    // velocity and position are the integrals of the acceleration (central differences)
    double worst_v = 0.0, worst_p = 0.0;
    for (double t = 0.013; t < 3.0; t += 0.0517) {
      const double h = 1e-5;
      worst_v = std::max(worst_v, std::abs((tr(t + h) - tr(t - h)) / (2 * h) - tr.acceleration(t)));
      worst_p = std::max(worst_p, std::abs((tr.position(t + h) - tr.position(t - h)) / (2 * h) - tr(t)));
    }
    CHECK(worst_v < 1e-8);
    CHECK(worst_p < 1e-8);
    CHECK(tr.next_breakpoint(-1.0) == 0.0 && tr.next_breakpoint(0.0) == 0.5 &&
          tr.next_breakpoint(0.5) == 1.5 && tr.next_breakpoint(1.5) == 2.0 &&
          std::isinf(tr.next_breakpoint(2.0)));
    const pl::MaglevTrackInput late = pl::maglev_track_input(15.0, 0.5);
    CHECK_NEAR(late(17.0), 0.375, 1e-15);
    CHECK(late(14.0) == 0.0 && late.t_end() == 17.0);
    // the load ramp's kinks are plant breakpoints
    const pl::MaglevNonlinear nl(su.p, ch12::load_scenario().load);
    CHECK(nl.next_breakpoint(-1.0) == 0.0 && nl.next_breakpoint(0.0) == 10.0 &&
          std::isinf(nl.next_breakpoint(10.0)));
    CHECK(std::isinf(pl::MaglevNonlinear(su.p).next_breakpoint(0.0)));
  }

  // Figures 12.3-12.5: track input at t = 0 on the nonlinear plant, 0..10 s
  const ch12::Scenario sc_track = ch12::track_scenario(10.0);
  const ch12::Trace dobc = ch12::run(su, ch12::Method::dobc, sc_track, g);
  const ch12::Trace lqri = ch12::run(su, ch12::Method::lqri, sc_track, g);
  const ch12::Trace lqr = ch12::run(su, ch12::Method::lqr, sc_track, g);
  CHECK(dobc.ok && lqri.ok && lqr.ok);
  CHECK(dobc.log.rows() == 10001);
  const ch12::Metrics md = ch12::metrics(dobc, 0.0), mi = ch12::metrics(lqri, 0.0),
                      ml = ch12::metrics(lqr, 0.0);
  {
    // DOBC: the gap returns to zero, below 1e-5 m from 5 s after the end of the input (2 s)
    const double late = max_abs(dobc.log, "gap", 7.0);
    CHECK(late < 1e-5);
    CHECK(md.peak_gap > 1e-3);  // after a real transient (3.8 mm)
    // the DO estimate converges to the lumped disturbance of the final steady state
    // x = [0, v, 0]: d_l = x' - A x - Bu u = -A [0, v, 0] = [Bd(0) v, 0, v]
    const double v = 0.75;
    CHECK_REL(dobc.log.column("dhat1").back(), m.Bd(0) * v, 1e-6);
    CHECK_NEAR(dobc.log.column("dhat2").back(), 0.0, 1e-6);
    CHECK_REL(dobc.log.column("dhat3").back(), v, 1e-6);
    CHECK_NEAR(dobc.log.column("zdot").back(), v, 1e-6);  // the magnet follows the rail
    CHECK_NEAR(dobc.log.column("u").back(), 0.0, 1e-6);  // back at Vo, Io
    // LQR: the offset -C (A + Bu Kx)^-1 Bd v it predicts (63.4 mm), to 1e-6 m
    const ch12::V3 xss = ch12::lqr_steady_state(g, v, su.p);
    CHECK_NEAR(lqr.log.column("gap").back(), xss(2), 1e-6);
    CHECK_NEAR(ml.steady_offset, xss(2), 1e-6);
    CHECK_NEAR(xss(2), 0.0634123, 1e-7);
    CHECK_NEAR(lqr.log.column("i").back(), xss(0), 1e-4);
    CHECK(std::isinf(ml.settling_time));
    // LQR+I also removes the offset, more slowly at the start
    CHECK(std::abs(mi.steady_offset) < 1e-8);
    // book Fig. 12.4: DOBC overshoot, settling time and peak voltage below LQR+I's
    CHECK(md.peak_gap < mi.peak_gap);
    CHECK(md.peak_voltage < mi.peak_voltage);
    CHECK(md.settling_time < mi.settling_time);
    CHECK(ml.peak_gap > mi.peak_gap);
    std::printf("track: peak gap DOBC %.4e LQRI %.4e LQR %.4e m; peak u %.3f %.3f %.3f V; "
                "settling %.3f %.3f s; LQR offset %.7e (predicted %.7e)\n",
                md.peak_gap, mi.peak_gap, ml.peak_gap, md.peak_voltage, mi.peak_voltage,
                ml.peak_voltage, md.settling_time, mi.settling_time, ml.steady_offset, xss(2));
    // PROPOSED constraint table: DOBC and LQR+I meet gap, settling and voltage; LQR none of
    // gap and settling, and its voltage exceeds 300 V
    CHECK(ch12::meets_gap(md) && ch12::meets_settling(md) && ch12::meets_voltage(md));
    CHECK(ch12::meets_gap(mi) && ch12::meets_settling(mi) && ch12::meets_voltage(mi));
    CHECK(!ch12::meets_gap(ml) && !ch12::meets_settling(ml));
  }
  // axis ranges of Figs. 12.3-12.5 (book tick labels; 0..6 s); LQR leaves them (as in the
  // book, where its curves run off the plots)
  {
    const ch12::Trace d6 = ch12::run(su, ch12::Method::dobc, ch12::track_scenario(), g);
    const ch12::Trace i6 = ch12::run(su, ch12::Method::lqri, ch12::track_scenario(), g);
    dobc::sim::Log both{"gap_d", "gap_i", "u_d", "u_i", "i_d", "i_i", "z_d", "z_i", "v", "a"};
    const pl::MaglevTrackInput tr = pl::maglev_track_input();
    for (std::size_t k = 0; k < d6.log.rows(); ++k) {
      const double t = d6.log.time()[k];
      both.record(t, {d6.log.column("gap")[k], i6.log.column("gap")[k], d6.log.column("u")[k],
                      i6.log.column("u")[k], d6.log.column("i")[k], i6.log.column("i")[k],
                      d6.log.column("zdot")[k], i6.log.column("zdot")[k], tr(t),
                      tr.acceleration(t)});
    }
    CHECK_AXIS_RANGE("Fig. 12.3 track input", both, 0.0, 2.5, "v", "a");
    CHECK_AXIS_RANGE("Fig. 12.4(a) air gap", both, -1e-3, 7e-3, "gap_d", "gap_i");
    CHECK_AXIS_RANGE("Fig. 12.4(b) coil voltage", both, -10.0, 50.0, "u_d", "u_i");
    CHECK_AXIS_RANGE("Fig. 12.5(a) current", both, -1.0, 5.0, "i_d", "i_i");
    CHECK_AXIS_RANGE("Fig. 12.5(b) vertical velocity", both, 0.0 - 1e-9, 0.8, "z_d", "z_i");
    CHECK(max_abs(lqr.log, "gap") > 7e-3);
  }

  // Figures 12.6-12.8: Ms 1000 -> 1400 kg over 0..10 s, track input at 15 s, 0..20 s
  {
    const ch12::Scenario sc = ch12::load_scenario();
    const ch12::Trace d = ch12::run(su, ch12::Method::dobc, sc, g);
    const ch12::Trace i = ch12::run(su, ch12::Method::lqri, sc, g);
    const ch12::Trace l = ch12::run(su, ch12::Method::lqr, sc, g);
    CHECK(d.ok && i.ok);
    CHECK(!l.ok);  // book: "the LQR method leads to unstable control" -- the magnet hits the rail
    CHECK(l.t_end > 10.0 && l.t_end < 15.0);
    const ch12::Metrics a = ch12::metrics(d, sc.track_t0), b = ch12::metrics(i, sc.track_t0);
    CHECK(a.peak_gap < b.peak_gap);
    CHECK(a.peak_voltage < b.peak_voltage);
    CHECK(a.settling_time < b.settling_time);
    CHECK(ch12::meets_gap(a) && ch12::meets_settling(a) && ch12::meets_voltage(a));
    CHECK(std::abs(a.steady_offset) < 1e-8 && std::abs(b.steady_offset) < 1e-6);
    // with the heavier carriage at rest the suspension carries 1400 g: I = Io sqrt(1.4),
    // u = Rc (I - Io), reached with zero gap offset
    const double i_ss = 10.0 * (std::sqrt(1.4) - 1.0);
    CHECK_NEAR(d.log.column("i")[14000], i_ss, 1e-5);
    CHECK_NEAR(d.log.column("u")[14000], 10.0 * i_ss, 1e-4);
    CHECK(std::abs(d.log.column("gap")[14000]) < 1e-6);
    CHECK_NEAR(d.log.column("mass")[5000], 1200.0, 1e-9);
    std::printf("load: peak gap DOBC %.4e LQRI %.4e m; peak u %.3f %.3f V; settling %.3f %.3f s; "
                "LQR contact at %.3f s\n",
                a.peak_gap, b.peak_gap, a.peak_voltage, b.peak_voltage, a.settling_time,
                b.settling_time, l.t_end);
    dobc::sim::Log both{"gap_d", "gap_i", "u_d", "u_i", "i_d", "i_i", "z_d", "z_i", "mass"};
    for (std::size_t k = 0; k < d.log.rows(); ++k)
      both.record(d.log.time()[k],
                  {d.log.column("gap")[k], i.log.column("gap")[k], d.log.column("u")[k],
                   i.log.column("u")[k], d.log.column("i")[k], i.log.column("i")[k],
                   d.log.column("zdot")[k], i.log.column("zdot")[k], d.log.column("mass")[k]});
    CHECK_AXIS_RANGE("Fig. 12.6 mass", both, 1000.0, 1500.0, "mass");
    CHECK_AXIS_RANGE("Fig. 12.7(a) air gap", both, -1e-3, 7e-3, "gap_d", "gap_i");
    CHECK_AXIS_RANGE("Fig. 12.7(b) coil voltage", both, -10.0, 70.0, "u_d", "u_i");
    CHECK_AXIS_RANGE("Fig. 12.8(a) current", both, -1.0, 7.0, "i_d", "i_i");
    CHECK_AXIS_RANGE("Fig. 12.8(b) vertical velocity", both, -0.1, 0.8, "z_d", "z_i");
  }

  // the RK4 step h = 1e-4 s (PROPOSED) is converged: halving it changes the curves by less
  // than 1e-9 m (air gap) and 1e-6 V (voltage), far below the figures' resolution
  for (ch12::Method meth : {ch12::Method::dobc, ch12::Method::lqri}) {
    ch12::Setup fine = su;
    fine.h = 0.5e-4;
    fine.record_every = 2 * su.record_every;
    const ch12::Trace a = ch12::run(su, meth, ch12::track_scenario(), g);
    const ch12::Trace b = ch12::run(fine, meth, ch12::track_scenario(), g);
    CHECK(a.log.rows() == b.log.rows());
    const double eg = max_abs_diff(a.log, b.log, "gap"), eu = max_abs_diff(a.log, b.log, "u");
    CHECK(eg < 1e-9);
    CHECK(eu < 1e-6);
    std::printf("%s: h = 1e-4 vs 5e-5: max |gap diff| %.2e m, |u diff| %.2e V\n",
                ch12::name(meth), eg, eu);
  }

  // first-order agreement of the nonlinear and the linear model for small track inputs
  // (DOBC and LQR+I): with the input scaled by a, nonlinear - linear = O(a^2), so halving a
  // quarters the difference and halves the deviation up to O(a^2)
  for (ch12::Method meth : {ch12::Method::dobc, ch12::Method::lqri}) {
    double e[2], half_err = 0.0, peak_a = 0.0;
    ch12::Trace nl_a, nl_h;
    for (int k = 0; k < 2; ++k) {
      ch12::Scenario sc = ch12::track_scenario();
      sc.track_scale = k == 0 ? 0.1 : 0.05;
      ch12::Trace nl = ch12::run(su, meth, sc, g);
      const ch12::Trace li = ch12::run_linear(su, meth, sc, g);
      e[k] = max_abs_diff(nl.log, li.log, "gap");
      if (k == 0) {
        peak_a = max_abs(li.log, "gap");
        // the linear model is exactly linear in the input (same runner, same steps)
        ch12::Scenario s2 = sc;
        s2.track_scale = 0.05;
        const ch12::Trace li_h = ch12::run_linear(su, meth, s2, g);
        CHECK(max_abs_diff(li.log, li_h.log, "gap", 2.0) < 1e-12 * peak_a);
        nl_a = std::move(nl);
      } else {
        nl_h = std::move(nl);
      }
    }
    half_err = max_abs_diff(nl_a.log, nl_h.log, "gap", 2.0);
    CHECK(e[0] < 0.05 * peak_a);             // first order: a few % at a tenth of the input
    CHECK(e[0] / e[1] > 3.5 && e[0] / e[1] < 4.5);  // second-order remainder
    CHECK(half_err > 0.0 && half_err < 0.05 * peak_a);
    std::printf("%s small inputs: |nl - lin| = %.3e (a = 0.1), %.3e (a = 0.05), ratio %.3f; "
                "|y(a) - 2 y(a/2)| = %.3e of peak %.3e\n",
                ch12::name(meth), e[0], e[1], e[0] / e[1], half_err, peak_a);
  }

  // the deployable form: the DO's exact sampled form at Ts = 1 ms in run_sampled gives the
  // same transient as the continuous run (within 1 % of the peak)
  {
    const double Ts = 1e-3;
    auto sim = dobc::sim::simulate(pl::MaglevNonlinear(su.p),
                                   dobc::make_loop(ch12::make_dobc(g, su.p, Ts)),
                                   pl::maglev_track_input(), ch12::detail::ZeroReference{},
                                   ch12::detail::FullState{});
    double worst = 0.0;
    std::size_t k = 0;
    const auto res = sim.run_sampled(0.0, 6.0, Ts, 10, ch12::V3::Zero(), [&](const auto& s) {
      worst = std::max(worst, std::abs(s.x(2) - dobc.log.column("gap")[k++]));
    });
    CHECK(res.ok() && res.rejected_samples == 0);
    CHECK(worst < 0.01 * md.peak_gap);
    std::printf("sampled DOBC (Ts = 1 ms) vs continuous: max |gap difference| %.3e m\n", worst);
  }

  // update() of the three loops allocates nothing (fixed sizes)
  {
    auto l1 = dobc::make_loop(ch12::make_dobc(g, su.p, 1e-3));
    auto l2 = dobc::make_loop(ch12::make_lqri(g));
    auto l3 = dobc::make_loop(ch12::make_lqr(g));
    l1.start(0.0);
    l2.start(0.0);
    l3.start(0.0);
    ch12::V3 x(0.1, 0.01, 1e-4);
    const ch12::V3 r = ch12::V3::Zero();
    double acc = 0.0;
    long counts[3] = {0, 0, 0};
    for (int k = 0; k < 200; ++k) {
      const double t = 1e-3 * k;
      {
        dobc_test::AllocGuard guard;
        acc += l1.update(t, x, r)(0);
        counts[0] += guard.count();
      }
      {
        dobc_test::AllocGuard guard;
        acc += l2.update(t, x, r)(0);
        counts[1] += guard.count();
      }
      {
        dobc_test::AllocGuard guard;
        acc += l3.update(t, x, r)(0);
        counts[2] += guard.count();
      }
      x *= 0.999;
    }
    CHECK(counts[0] == 0);  // DOBC: DO step + state feedback + compensation
    CHECK(counts[1] == 0);  // LQR+I
    CHECK(counts[2] == 0);  // LQR
    CHECK(std::isfinite(acc) && l1.rejected_samples() == 0);
    CHECK(l1.controller().rejected_samples() == 0);
  }

  // StateFeedbackIntegral: the sampled integral is the trapezoidal rule, the continuous form
  // integrates C_i (y - r), u = Kx (y - r) + Ki eta
  {
    ch12::LqrI c = ch12::make_lqri(g);
    c.start(0.0, Eigen::Matrix<double, 1, 1>::Zero());
    const ch12::V3 r = ch12::V3::Zero();
    const Eigen::Matrix<double, 1, 1> u0 = Eigen::Matrix<double, 1, 1>::Zero();
    c.update(0.0, 0.0, ch12::V3(0, 0, 1e-3), r, u0);
    const double u = c.update(0.1, 0.1, ch12::V3(0, 0, 3e-3), r, u0)(0);
    CHECK_NEAR(c.integral()(0), 0.1 * 0.5 * (1e-3 + 3e-3), 1e-18);
    CHECK_NEAR(u, g.Kxi(2) * 3e-3 + g.ki * 2e-4, 1e-9);
    ch12::LqrI::State dc;
    c.derivative(0.0, c.state(), ch12::V3(1, 2, 5e-3), r, u0, dc);
    CHECK(dc(0) == 5e-3);
    CHECK_NEAR(c.output(0.0, ch12::LqrI::State::Constant(1e-3), ch12::V3(1, 0, 0), r)(0),
               g.Kxi(0) + g.ki * 1e-3, 1e-9);
  }

  // rejections, named
  {
    const Eigen::RowVector3d K(1, 2, 3);
    const Eigen::Matrix<double, 1, 1> ki = Eigen::Matrix<double, 1, 1>::Constant(-1.0);
    Eigen::RowVector3d bad = K;
    bad(1) = std::nan("");
    CHECK_THROWS_NAMING((dobc::StateFeedbackIntegral<1, 3, 1>(bad, ki, ch12::R3(0, 0, 1))), "Kx");
    CHECK_THROWS_NAMING((dobc::StateFeedbackIntegral<1, 3, 1>(
                            K, Eigen::Matrix<double, 1, 1>::Constant(INFINITY), ch12::R3(0, 0, 1))),
                        "Ki");
    CHECK_THROWS_NAMING((dobc::StateFeedbackIntegral<>(Eigen::MatrixXd(K), Eigen::MatrixXd::Ones(2, 1),
                                                       Eigen::MatrixXd::Ones(1, 3))),
                        "Ki");
    CHECK_THROWS_NAMING((dobc::StateFeedbackIntegral<>(Eigen::MatrixXd(K), Eigen::MatrixXd::Ones(1, 1),
                                                       Eigen::MatrixXd::Ones(1, 2))),
                        "Ci");
    CHECK_THROWS_NAMING(pl::maglev_track_input(std::nan("")), "track.t0");
    CHECK_THROWS_NAMING(pl::maglev_track_input(0.0, INFINITY), "track.scale");
    pl::MaglevLoad load;
    load.Ms_final = 1400.0;
    load.t_start = 5.0;
    load.t_end = 5.0;
    CHECK_THROWS_NAMING(pl::MaglevNonlinear(su.p, load), "load.t_end");
    ch12::LqrI c = ch12::make_lqri(g);
    CHECK_THROWS_NAMING(c.set_integral(ch12::LqrI::State::Constant(NAN)), "eta");
  }
  return dobc_test::report("test_ch12");
}
