// Chapter 4 end to end: the numbers behind Figures 4.1-4.7, from the same scenario code as
// examples/ch04_advanced_do.cpp.
//  - gains of the book's legends: (s+10)^2 = (20, 100), (s+20)^2 = (40, 400),
//    (s+10)^3 = (30, 300, 1000), (s+20)^3 = (60, 1200, 8000);
//  - Figs. 4.4/4.5, d = 0.6t - 0.35t^2 (PROPOSED): the estimation errors of the constant,
//    ramp and high-order DOs equal the analytic inverse Laplace transforms of
//    E = -s^{q+1} D/P (scenarios/ch04.hpp), e.g. the constant DO drifts like 0.07 t - 0.067,
//    the ramp DO settles at 0.7/100 = 0.007, the high-order DO at 0;
//  - Figs. 4.1-4.3: on the square wave and sawtooth the faster set and the ramp DO have the
//    smaller RMS error; on each sawtooth ramp the ramp DO's error decays to ~0 while the
//    constant DO lags by slope/γ0 = 4/10;
//  - Fig. 4.6 (PROPOSED scenario): σ̂ tracks d = 2 sin t to ~6ε, |u| <= M = 10 while ψ peaks;
//  - Fig. 4.7: the FTDO error is below 1e-8 within 2 s after each jump of d (finite time).
#include <cmath>
#include <cstdio>
#include <utility>

#include "../examples/scenarios/ch04.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

int main() {
  {
    const Eigen::VectorXd a = dobc::high_order_do_gains(1, 20.0), b = dobc::high_order_do_gains(2, 20.0);
    CHECK_NEAR(a(0), 40.0, 1e-12);
    CHECK_NEAR(a(1), 400.0, 1e-12);
    CHECK_NEAR(b(0), 60.0, 1e-12);
    CHECK_NEAR(b(1), 1200.0, 1e-12);
    CHECK_NEAR(b(2), 8000.0, 1e-9);
  }
  // Figs. 4.4 / 4.5: analytic error curves
  {
    const ch04::Trace c = ch04::run_46<0>(10.0, ch04::high_order);
    const ch04::Trace r = ch04::run_46<1>(10.0, ch04::high_order);
    const ch04::Trace h10 = ch04::run_46<2>(10.0, ch04::high_order);
    const ch04::Trace h20 = ch04::run_46<2>(20.0, ch04::high_order);
    CHECK(ch04::max_dev(c, ch04::e_constant10) < 1e-9);
    CHECK(ch04::max_dev(r, ch04::e_ramp10) < 1e-9);
    CHECK(ch04::max_dev(h10, [](double t) { return ch04::e_high_order(10.0, t); }) < 1e-9);
    CHECK(ch04::max_dev(h20, [](double t) { return ch04::e_high_order(20.0, t); }) < 1e-8);
    const double ec = c.log.column("dhat").back() - c.log.column("d").back();
    const double er = r.log.column("dhat").back() - r.log.column("d").back();
    const double eh = h10.log.column("dhat").back() - h10.log.column("d").back();
    CHECK_NEAR(ec, 0.14 - 0.067 * (1.0 - std::exp(-20.0)), 1e-9);  // 0.073 at t = 2
    CHECK_NEAR(er, 0.007, 1e-7);
    CHECK(std::abs(eh) < 1e-7);
    CHECK(ch04::rms_error(h20) < ch04::rms_error(h10));
  }
  // Figs. 4.1-4.3: square wave and sawtooth
  {
    const ch04::Trace s10 = ch04::run_46<0>(10.0, ch04::square_wave);
    const ch04::Trace s20 = ch04::run_46<0>(20.0, ch04::square_wave);
    CHECK(ch04::rms_error(s20) < ch04::rms_error(s10));
    const ch04::Trace r10 = ch04::run_46<1>(10.0, ch04::sawtooth);
    const ch04::Trace r20 = ch04::run_46<1>(20.0, ch04::sawtooth);
    const ch04::Trace c10 = ch04::run_46<0>(10.0, ch04::sawtooth);
    CHECK(ch04::rms_error(r20) < ch04::rms_error(r10));
    CHECK(ch04::rms_error(r10) < ch04::rms_error(c10));
    // just before the drop at t = 2 (index 1999, t = 1.999): ramp DO error small, constant DO
    // lags by the slope over γ0 (4/10) up to the decaying jump transient 2 e^{-10·0.499}
    const double er = r20.log.column("dhat")[1999] - r20.log.column("d")[1999];
    const double ec = c10.log.column("dhat")[1999] - c10.log.column("d")[1999];
    CHECK(std::abs(er) < 0.01);
    CHECK_NEAR(ec, -0.4 + 2.0 * std::exp(-10.0 * 0.499) * 1.0, 0.01);
  }
  // Fig. 4.6
  {
    const ch04::EhgoTrace tr = ch04::run_ehgo();
    const auto& t = tr.log.time();
    double m = 0.0, umax = 0.0, psimax = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= 2.0) m = std::max(m, std::abs(tr.log.column("dhat")[i] - tr.log.column("d")[i]));
      umax = std::max(umax, std::abs(tr.log.column("u")[i]));
      psimax = std::max(psimax, std::abs(tr.log.column("psi")[i]));
    }
    CHECK_REL(m, 6.0 * 0.01, 0.03);  // 2|1 - G(jε)| ≈ 6ε
    CHECK(umax <= 10.0 + 1e-12);
    // started from the first measurement there is no peaking: ψ of (4.30) stays below M, the
    // saturation never acts (the loop is smooth, so the fixed step has its full order below)
    CHECK(psimax < 10.0);
    // residual output ripple ≈ |3ε jω/(jω+1)^2| · 2 = 0.03 at ω = 1 (from σ - σ̂ ≈ 3ε ṡ)
    CHECK(std::abs(tr.log.column("x1").back()) < 0.035);
    // issue 9: the curves stay inside the book's axes of Fig. 4.6
    const dobc::sim::Log fig = ch04::fig_4_6_log(tr);
    CHECK_AXIS_RANGE("Fig. 4.6(a)", fig, -0.1, 0.3,
                     "x1_state", "x1_estimate", "x1_error");
    CHECK_AXIS_RANGE("Fig. 4.6(b)", fig, -0.5, 1.0,
                     "x2_state", "x2_estimate", "x2_error");
    CHECK_AXIS_RANGE("Fig. 4.6(c)", fig, -4.0, 2.0,
                     "x3_disturbance", "x3_estimate", "x3_error");
    // convergence at RK4's order: the error of x1, x2, σ̂ at 10 s against a run at h = ε/80
    // (coarse steps: at the figure's ε/20 the error is already at round-off, ~1e-13)
    const ch04::EhgoTrace ref = ch04::run_ehgo(0.01, 10.0, 0.01 / 80.0);
    auto err = [&](double h) {
      const ch04::EhgoTrace r = ch04::run_ehgo(0.01, 10.0, h);
      double e = 0.0;
      for (const char* c : {"x1", "x2", "dhat"})
        e = std::max(e, std::abs(r.log.column(c).back() - ref.log.column(c).back()));
      return e;
    };
    const double e2 = err(0.01 / 2.0), e4 = err(0.01 / 4.0), e8 = err(0.01 / 8.0);
    const double e20 = err(0.01 / 20.0);
    std::printf("Fig. 4.6 fixed-step error at 10 s: h = eps/2 %.3g, eps/4 %.3g, eps/8 %.3g "
                "(orders %.3f, %.3f), eps/20 %.3g\n", e2, e4, e8, std::log2(e2 / e4),
                std::log2(e4 / e8), e20);
    CHECK(std::log2(e2 / e4) > 3.5);
    CHECK(std::log2(e4 / e8) > 3.5);
    CHECK(e20 < 1e-11);  // the figure's step h = ε/20
  }
  // Fig. 4.7
  {
    const ch04::FtdoTrace tr = ch04::run_ftdo();
    const double t1 = ch04::last_time_above(tr, 1e-8, 5.0, 10.0);
    const double t2 = ch04::last_time_above(tr, 1e-8, 10.0, 15.0);
    CHECK(t1 > 5.0 && t1 < 7.0);
    CHECK(t2 > 10.0 && t2 < 12.0);
    CHECK(ch04::max_abs_error(tr, 0.0, 5.0) < 1e-8);  // d = 0 and x(0) = 0: nothing to estimate
    CHECK(ch04::max_abs_error(tr, 7.0, 10.0) < 1e-8);
    CHECK(ch04::max_abs_error(tr, 12.0, 15.0) < 1e-8);
    // issue 9: d, d̂ and d̂ - d stay inside the book's -0.5..1.5 axis of Fig. 4.7
    CHECK_AXIS_RANGE("Fig. 4.7", ch04::fig_4_7_log(tr), -0.5, 1.5,
                     "d_disturbance", "d_estimate", "d_error");
  }
  // the same observers in the sampled-data runner (their own step(), ZOH input)
  {
    // FTDO at Ts = 1e-3 on (4.40) with d = 1 + 0.2 sin 2t from t = 0: accuracy ~ 700 Ts^3
    ch04::Ftdo obs = ch04::make_ftdo();
    obs.initialize(ch04::V2(0.0, 0.0));
    auto sim = dobc::sim::simulate(ch04::Plant440{}, ch04::estimation_only(std::move(obs)),
                                   dobc::signals::sine(0.2, 2.0, 0.0, 1.0), dobc::signals::constant(0.0));
    double worst = 0.0;
    sim.run_sampled(0.0, 8.0, 1e-3, 10, ch04::V2(0.0, 0.0), [&](const auto& smp) {
      if (smp.t >= 4.0)
        worst = std::max(worst, std::abs(smp.loop->controller().disturbance_estimate()(0) - smp.d(0)));
    });
    CHECK(worst < 2e-6);  // measured 6.9e-7
    // EHGO at Ts = 1e-3 (ε = 0.01, Ts ρ/ε = 0.1) started at x̂(0) = 0 (peaking) with the
    // saturated law: |u| <= M while ψ peaks, and σ̂ tracks 2 sin t
    const ch04::Plant432 plant{};
    auto sim2 = dobc::sim::simulate(plant, ch04::make_ehgo_loop(ch04::make_ehgo_zero_start(0.01), ch04::kSaturation432),
                                    ch04::ehgo_disturbance(), dobc::signals::constant(0.0));
    double worst2 = 0.0, umax = 0.0, cmdmax = 0.0;
    sim2.run_sampled(0.0, 10.0, 1e-3, 10, ch04::ehgo_x0(), [&](const auto& smp) {
      umax = std::max(umax, std::abs(smp.u(0)));
      cmdmax = std::max(cmdmax, std::abs(smp.u_cmd(0)));
      if (smp.t >= 2.0)
        worst2 = std::max(worst2, std::abs(smp.loop->controller().disturbance_estimate()(0) - smp.d(0)));
    });
    CHECK(umax <= 10.0);
    CHECK(cmdmax > 100.0);  // ψ peaks: the saturation acts
    CHECK(worst2 < 0.065);  // measured 0.05999, as the continuous form (2|1 - G(jε)| = 0.05999)
  }
  return dobc_test::report("test_ch04");
}
