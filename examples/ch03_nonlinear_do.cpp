// Chapter 3 end to end: Figure 3.2 (constant NDO (3.5) on example (3.8), λ = 1 and 10) and
// Figure 3.4 (harmonic NDO (3.13) with the exosystem A = [0 2; -2 0], C = [1 0]).
// Usage: ch03_nonlinear_do [--out DIR]
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch03.hpp"

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch03_nonlinear_do");
  const ch03::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels", "model (3.8), k1 = 10, k2 = 30, p = lambda x2 (lambda = 1, 10), d = 5 from "
                    "6 s, A = [0 2; -2 0], C = [1 0], lambda1 = lambda2 = 10: book (FOUND). "
                    "PROPOSED: x(0) = [1, 0], xi(0) = [0, 3] (d = 3 sin 2t), d_hat(0) = 0");

  // Figure 3.2
  {
    const ch03::Trace t1 = ch03::run_constant(su, 1.0), t10 = ch03::run_constant(su, 10.0);
    dobc::sim::Log fig{"d_disturbance", "d_estimate_lambda1", "d_estimate_lambda10"};
    const auto& t = t1.log.time();
    for (std::size_t r = 0; r < t.size(); r += 10)
      fig.record(t[r], {t1.log.column("d")[r], t1.log.column("dhat")[r], t10.log.column("dhat")[r]});
    dobc::sim::write_csv(dir + "/fig_3_2.csv", fig);
    dobc::sim::write_meta(dir + "/fig_3_2.meta", "Figure 3.2: constant NDO on (3.8), d = 5 from 6 s",
                          "ylabel.d = Disturbance and estimation\n");
    for (double lam : {1.0, 10.0}) {
      const ch03::Trace& tr = lam == 1.0 ? t1 : t10;
      const std::string n = lam == 1.0 ? "lambda1" : "lambda10";
      sum.add("fig3_2.error_rate." + n, lam);  // l(x) g2(x) = lambda (3.7)
      sum.add("fig3_2.max_dev_from_5(1-exp(-lambda(t-6)))." + n,
              ch03::max_deviation(tr, "dhat", [&](double tt) {
                return ch03::constant_estimate_analytic(su, lam, tt);
              }));
      sum.add("fig3_2.d_hat_at_7s." + n, tr.log.column("dhat")[7000]);
      sum.add("fig3_2.d_hat_at_7s_analytic." + n, ch03::constant_estimate_analytic(su, lam, 7.0));
    }
  }
  // Figure 3.4
  {
    const ch03::Trace tr = ch03::run_harmonic(su);
    dobc::sim::Log fig{"d_disturbance", "d_estimate", "d_error"};
    const auto& t = tr.log.time();
    for (std::size_t r = 0; r < t.size(); r += 5)
      fig.record(t[r], {tr.log.column("d")[r], tr.log.column("dhat")[r],
                        tr.log.column("dhat")[r] - tr.log.column("d")[r]});
    dobc::sim::write_csv(dir + "/fig_3_4.csv", fig);
    dobc::sim::write_meta(dir + "/fig_3_4.meta",
                          "Figure 3.4: harmonic NDO on (3.8), d = C xi, A = [0 2; -2 0]",
                          "ylabel.d = Disturbance, estimate, error\n");
    const auto obs = ch03::make_harmonic_ndo();
    const Eigen::Matrix2d Axi = obs.error_matrix(su.x0);
    Eigen::Vector2d ev = Axi.eigenvalues().real();
    if (ev(0) > ev(1)) std::swap(ev(0), ev(1));
    sum.add("fig3_4.A_xi", "[" + std::to_string(Axi(0, 0)) + " " + std::to_string(Axi(0, 1)) +
                               "; " + std::to_string(Axi(1, 0)) + " " +
                               std::to_string(Axi(1, 1)) + "]");
    sum.add("fig3_4.eig_A_xi_1", ev(0));  // book l.1112: -6
    sum.add("fig3_4.eig_A_xi_2", ev(1));  // book l.1112: -4
    sum.add("fig3_4.max_dev_from_3(exp(-6t)-exp(-4t))",
            ch03::max_deviation(tr, "dhat", [&](double tt) {
              return ch03::harmonic_error_analytic(tt) +
                     (su.xi0(0) * std::cos(2.0 * tt) + su.xi0(1) * std::sin(2.0 * tt));
            }));
    sum.add("fig3_4.abs_error_at_6s", std::abs(tr.log.column("dhat").back() - tr.log.column("d").back()));
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch03_nonlinear_do: wrote %s/{fig_3_2,fig_3_4}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch03_nonlinear_do: %s\n", e.what());
  return 1;
}
