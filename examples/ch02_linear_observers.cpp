// Chapter 2 end to end: Figures 2.2 (Bode magnitude of 1 - Q), 2.3 (frequency-domain DOB on
// example (2.10)), 2.5 (non-minimum-phase delayed example (2.12)), 2.7 (time-domain DO on
// (2.21)) and 2.9 (linear ESO on (2.31)). Usage: ch02_linear_observers [--out DIR]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <stdexcept>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch02.hpp"

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch02_linear_observers");
  dobc::sim::Summary sum;
  sum.add("labels", "(2.10), its disturbance, the lambdas, the (2.12) structure and d = 3 from "
                    "2 s, and u = -4z1-4z2-z3 of (2.31): book. PROPOSED: u = 0 in Fig 2.3; "
                    "kp = 1, beta = 0.2, tau = 0.1, tau_p1 = 1, tau_p2 = 0.5, Gp = Gn of (2.12); "
                    "A, Bu, Bd, u = sin t, L = 20 I, d1, d2 of (2.21); plant, d, x(0), w_o = 10 "
                    "of (2.31); d = sin t / 1 (from 1 s) in Fig 2.3; ESO z(0) = [y(0), 0, 0] in Fig 2.9");

  // Figure 2.2
  {
    const auto log = ch02::fig_2_2();
    // A frequency response: the CSV's first column is omega in rad/s (the scenario's Log keeps
    // log10(omega) in its time column), plotted on a log axis by scripts/plot_figures.py.
    {
      const auto& names = log.names();
      dobc::sim::Log fig(std::vector<std::string>(names.begin() + 1, names.end()));
      std::vector<double> row(names.size() - 1);
      for (std::size_t r = 0; r < log.rows(); ++r) {
        for (std::size_t i = 1; i < names.size(); ++i) row[i - 1] = log.column(i)[r];
        fig.record(std::pow(10.0, log.time()[r]), row);
      }
      dobc::sim::write_csv(dir + "/fig_2_2.csv", fig, "omega");
    }
    dobc::sim::write_meta(dir + "/fig_2_2.meta",
                          "Figure 2.2: |1 - Q(jw)| of the realised DOB, Q = 1/(lambda s + 1)",
                          "xlabel = Frequency (rad/s)\nylabel.mag = Magnitude (dB)\n");
    for (double l : {2.0, 0.2, 0.02}) {
      const std::string n = ch02::lam_name(l);
      sum.add("fig2_2.mag_db_at_w1." + n, ch02::value_at(log, "mag_" + n, 0.0));
      sum.add("fig2_2.mag_db_at_w1_closed_form." + n, -10.0 * std::log10(1.0 + 1.0 / (l * l)));
    }
  }
  // Figure 2.3
  {
    const auto log = ch02::fig_2_3();
    dobc::sim::write_csv(dir + "/fig_2_3.csv", log);
    for (double l : ch02::lambdas()) {
      const std::string n = ch02::lam_name(l);
      sum.add("fig2_3.d_hat_at_3s." + n, ch02::value_at(log, "d_hat_" + n, 3.0));
      sum.add("fig2_3.max_abs_ed_5_10s." + n, ch02::max_abs(log, "ed_" + n, 5.0, 10.0));
    }
  }
  // Figure 2.5
  {
    const auto log = ch02::fig_2_5();
    dobc::sim::write_csv(dir + "/fig_2_5.csv", log);
    for (double l : ch02::lambdas()) {
      const std::string n = ch02::lam_name(l);
      // the minimum of the recorded curve (0.01 s grid) and the closed-form undershoot 3 s(t*)
      const double b = dobc::plants::Example2_12::Params{}.beta;
      sum.add("fig2_5.min_d_hat_on_0.01s_grid." + n, ch02::min_of(log, "d_hat_" + n));
      sum.add("fig2_5.min_d_hat_closed_form." + n,
              3.0 * ch02::allpass_step(ch02::allpass_step_argmin(b, l), b, l));
      sum.add("fig2_5.d_hat_at_20s." + n, ch02::value_at(log, "d_hat_" + n, 20.0));
    }
  }
  // Figure 2.7
  {
    const auto log = ch02::fig_2_7();
    dobc::sim::write_csv(dir + "/fig_2_7.csv", log);
    sum.add("fig2_7.error_eigenvalues_of_minus_L_Bd", "-20, -20");
    sum.add("fig2_7.dhat1_at_0.6s", ch02::value_at(log, "d1_dhat1", 0.6));
    sum.add("fig2_7.dhat1_at_0.6s_closed_form", 2.0 * (1.0 - std::exp(-2.0)));
    sum.add("fig2_7.dhat2_at_1.1s", ch02::value_at(log, "d2_dhat2", 1.1));
    sum.add("fig2_7.dhat2_at_1.1s_closed_form", 3.0 * (1.0 - std::exp(-2.0)));
    sum.add("fig2_7.max_abs_ed_1.5_2s", std::max(ch02::max_abs(log, "d1_ed1", 1.5, 2.0),
                                                  ch02::max_abs(log, "d2_ed2", 1.5, 2.0)));
  }
  // Figure 2.9 (continuous) and the same loop with the sampled exact-ZOH ESO at Ts = 10 ms
  {
    const auto log = ch02::fig_2_9();
    dobc::sim::write_csv(dir + "/fig_2_9.csv", log);
    const auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.0);  // gains only
    sum.add("fig2_9.beta1", eso.gains()(0));
    sum.add("fig2_9.beta2", eso.gains()(1));
    sum.add("fig2_9.beta3", eso.gains()(2));
    sum.add("fig2_9.x1_at_15s", ch02::value_at(log, "x1_x1", 15.0));
    sum.add("fig2_9.max_abs_e1_2_15s", ch02::max_abs(log, "x1_e1", 2.0, 15.0));
    sum.add("fig2_9.max_abs_e3_3_6s", ch02::max_abs(log, "x3_e3", 3.0, 6.0));
    const auto ls = ch02::fig_2_9(0.01);
    double dmax = 0.0;
    for (std::size_t i = 0; i < ls.rows() && i < log.rows(); ++i)
      dmax = std::max(dmax, std::abs(ls.column("x1_x1")[i] - log.column("x1_x1")[i]));
    sum.add("fig2_9.sampled_Ts0.01.max_abs_x1_difference", dmax);
  }
  sum.write(dir + "/summary.txt");
  std::printf("wrote %s/fig_2_{2,3,5,7,9}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 1;
}
