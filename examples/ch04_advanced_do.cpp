// Chapter 4 end to end: Figures 4.1-4.5 (constant, ramp and high-order DOs on the first-order
// example (4.6)), 4.6 (extended high-gain observer on (4.32)) and 4.7 (finite-time DO on
// (4.40)). Usage: ch04_advanced_do [--out DIR]
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch04.hpp"

namespace {
double err_at(const ch04::Trace& tr, std::size_t i) {
  return tr.log.column("dhat")[i] - tr.log.column("d")[i];
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch04_advanced_do");
  dobc::sim::Summary sum;
  sum.add("labels", "gains (20,100), (40,400), (30,300,1000), (60,1200,8000), models (4.32), "
                    "(4.40), FTDO lambda = (8,3,1.5,1.1), L = 5: book (FOUND). PROPOSED: plant "
                    "(4.6) x' = -x + u + d, u = 0; constant DO gains 10, 20; square wave, "
                    "sawtooth -0.5..1.5 (period 0.5 s), d = 0.6t - 0.35t^2; (4.32) scenario "
                    "alpha = (3,3,1), eps = 0.01, phi = -x1 - 2x2, M = 10, d = 2 sin t, "
                    "x(0) = [0.3, 0], x_hat(0) = [y(0), 0]; (4.40) d = 0 / 0.4 / 0.8 + 0.2 sin 2(t - 10) "
                    "at 5, 10 s");
  for (int q = 0; q <= 2; ++q)
    for (double w : {10.0, 20.0}) {
      const Eigen::VectorXd g = dobc::high_order_do_gains(q, w);
      std::string v = "(";
      for (Eigen::Index i = 0; i < g.size(); ++i) v += (i ? ", " : "") + std::to_string(g(i));
      sum.add("gains.q" + std::to_string(q) + ".omega" + std::to_string(static_cast<int>(w)), v + ")");
    }

  // Figure 4.1: square wave, constant DO γ0 = 10, 20
  {
    const auto a = ch04::run_46<0>(10.0, ch04::square_wave), b = ch04::run_46<0>(20.0, ch04::square_wave);
    dobc::sim::Log fig{"d_disturbance", "d_estimate_g10", "d_estimate_g20"};
    for (std::size_t r = 0; r < a.log.rows(); ++r)
      fig.record(a.log.time()[r], {a.log.column("d")[r], a.log.column("dhat")[r], b.log.column("dhat")[r]});
    dobc::sim::write_csv(dir + "/fig_4_1.csv", fig);
    dobc::sim::write_meta(dir + "/fig_4_1.meta", "Figure 4.1: constant DO, square-wave disturbance",
         "ylabel.d = Disturbance and estimation\n");
    sum.add("fig4_1.rms_error.g10", ch04::rms_error(a));
    sum.add("fig4_1.rms_error.g20", ch04::rms_error(b));
  }
  // Figures 4.2, 4.3: sawtooth, ramp DO (20,100), (40,400); ramp vs constant DO
  {
    const auto r10 = ch04::run_46<1>(10.0, ch04::sawtooth), r20 = ch04::run_46<1>(20.0, ch04::sawtooth);
    const auto c10 = ch04::run_46<0>(10.0, ch04::sawtooth);
    dobc::sim::Log f2{"d_disturbance", "d_estimate_g20_100", "d_estimate_g40_400"};
    dobc::sim::Log f3{"d_disturbance", "d_estimate_rampDO", "d_estimate_constantDO"};
    for (std::size_t r = 0; r < r10.log.rows(); ++r) {
      const double t = r10.log.time()[r];
      f2.record(t, {r10.log.column("d")[r], r10.log.column("dhat")[r], r20.log.column("dhat")[r]});
      f3.record(t, {r10.log.column("d")[r], r10.log.column("dhat")[r], c10.log.column("dhat")[r]});
    }
    dobc::sim::write_csv(dir + "/fig_4_2.csv", f2);
    dobc::sim::write_csv(dir + "/fig_4_3.csv", f3);
    dobc::sim::write_meta(dir + "/fig_4_2.meta", "Figure 4.2: ramp DO, sawtooth disturbance", "ylabel.d = Disturbance and estimation\n");
    dobc::sim::write_meta(dir + "/fig_4_3.meta", "Figure 4.3: ramp DO vs constant DO, sawtooth", "ylabel.d = Disturbance and estimation\n");
    sum.add("fig4_2.rms_error.g20_100", ch04::rms_error(r10));
    sum.add("fig4_2.rms_error.g40_400", ch04::rms_error(r20));
    sum.add("fig4_3.rms_error.rampDO", ch04::rms_error(r10));
    sum.add("fig4_3.rms_error.constantDO", ch04::rms_error(c10));
    sum.add("fig4_3.error_at_1.999s.rampDO", err_at(r10, 1999));
    sum.add("fig4_3.error_at_1.999s.constantDO", err_at(c10, 1999));
  }
  // Figures 4.4, 4.5: d = 0.6t - 0.35t^2
  {
    const auto h10 = ch04::run_46<2>(10.0, ch04::high_order), h20 = ch04::run_46<2>(20.0, ch04::high_order);
    const auto r10 = ch04::run_46<1>(10.0, ch04::high_order), c10 = ch04::run_46<0>(10.0, ch04::high_order);
    dobc::sim::Log f4{"d_disturbance", "d_estimate_g30_300_1000", "d_estimate_g60_1200_8000",
                      "e_g30_300_1000", "e_g60_1200_8000"};
    dobc::sim::Log f5{"d_disturbance", "d_estimate_highorderDO", "d_estimate_rampDO",
                      "d_estimate_constantDO", "e_highorderDO", "e_rampDO", "e_constantDO"};
    for (std::size_t r = 0; r < h10.log.rows(); ++r) {
      const double t = h10.log.time()[r];
      const double d = h10.log.column("d")[r];
      f4.record(t, {d, h10.log.column("dhat")[r], h20.log.column("dhat")[r], err_at(h10, r), err_at(h20, r)});
      f5.record(t, {d, h10.log.column("dhat")[r], r10.log.column("dhat")[r], c10.log.column("dhat")[r],
                    err_at(h10, r), err_at(r10, r), err_at(c10, r)});
    }
    dobc::sim::write_csv(dir + "/fig_4_4.csv", f4);
    dobc::sim::write_csv(dir + "/fig_4_5.csv", f5);
    dobc::sim::write_meta(dir + "/fig_4_4.meta", "Figure 4.4: high-order DO, d = 0.6t - 0.35t^2",
         "ylabel.d = Disturbance and estimation\nylabel.e = Estimation error\n");
    dobc::sim::write_meta(dir + "/fig_4_5.meta", "Figure 4.5: high-order vs ramp vs constant DO",
         "ylabel.d = Disturbance and estimation\nylabel.e = Estimation error\n");
    sum.add("fig4_4.max_dev_from_analytic.g30_300_1000",
            ch04::max_dev(h10, [](double t) { return ch04::e_high_order(10.0, t); }));
    sum.add("fig4_4.max_dev_from_analytic.g60_1200_8000",
            ch04::max_dev(h20, [](double t) { return ch04::e_high_order(20.0, t); }));
    sum.add("fig4_5.error_at_2s.highorderDO", err_at(h10, h10.log.rows() - 1));
    sum.add("fig4_5.error_at_2s.rampDO", err_at(r10, r10.log.rows() - 1));
    sum.add("fig4_5.error_at_2s.rampDO_analytic", ch04::e_ramp10(2.0));
    sum.add("fig4_5.error_at_2s.constantDO", err_at(c10, c10.log.rows() - 1));
    sum.add("fig4_5.error_at_2s.constantDO_analytic", ch04::e_constant10(2.0));
  }
  // Figure 4.6: extended high-gain observer on (4.32)
  {
    const auto tr = ch04::run_ehgo();
    const dobc::sim::Log fig = ch04::fig_4_6_log(tr);
    const auto& L = tr.log;
    double m = 0.0, umax = 0.0, psimax = 0.0;
    for (std::size_t r = 0; r < L.rows(); ++r) {
      if (L.time()[r] >= 2.0) m = std::max(m, std::abs(L.column("dhat")[r] - L.column("d")[r]));
      umax = std::max(umax, std::abs(L.column("u")[r]));
      psimax = std::max(psimax, std::abs(L.column("psi")[r]));
    }
    dobc::sim::write_csv(dir + "/fig_4_6.csv", fig);
    dobc::sim::write_meta(dir + "/fig_4_6.meta", "Figure 4.6: extended high-gain observer on (4.32), eps = 0.01",
         "ylabel.x1 = State x1\nylabel.x2 = State x2\nylabel.x3 = State x3 = d\n");
    sum.add("fig4_6.max_abs_dhat_minus_d_after_2s", m);
    sum.add("fig4_6.linear_theory_2|1-G(j eps)|", 2.0 * std::abs(1.0 - 1.0 / std::pow(std::complex<double>(1.0, 0.01), 3)));
    sum.add("fig4_6.max_abs_u", umax);
    sum.add("fig4_6.max_abs_psi_unsaturated", psimax);
  }
  // Figure 4.7: finite-time DO on (4.40)
  {
    const auto tr = ch04::run_ftdo();
    const dobc::sim::Log fig = ch04::fig_4_7_log(tr);
    dobc::sim::write_csv(dir + "/fig_4_7.csv", fig);
    dobc::sim::write_meta(dir + "/fig_4_7.meta", "Figure 4.7: finite-time DO on (4.40), l = 3, L = 5",
         "ylabel.d = Disturbance and estimation\n");
    sum.add("fig4_7.last_time_error_above_1e-8_after_jump_at_5s", ch04::last_time_above(tr, 1e-8, 5.0, 10.0));
    sum.add("fig4_7.last_time_error_above_1e-8_after_jump_at_10s", ch04::last_time_above(tr, 1e-8, 10.0, 15.0));
    sum.add("fig4_7.max_abs_error_7_to_10s", ch04::max_abs_error(tr, 7.0, 10.0));
    sum.add("fig4_7.max_abs_error_12_to_15s", ch04::max_abs_error(tr, 12.0, 15.0));
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch04_advanced_do: wrote %s/fig_4_{1..7}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch04_advanced_do: %s\n", e.what());
  return 1;
}
