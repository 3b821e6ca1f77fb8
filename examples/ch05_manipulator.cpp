// Chapter 5 end to end: the NDOBC procedure on the two-link manipulator. Computed-torque control
// (5.23) with kp = 30, kv = 7.5 as the baseline κ(t, x, r, d), the harmonic NDO (3.13) on the
// link-2 torque with the exosystem A = [0 2; -2 0], C = [1 0], and the NDOBC κ(t, x, r, d̂):
// Figure 5.2 (link 1), Figure 5.3 (link 2), Figure 5.4 (disturbance and its estimate).
// Usage: ch05_manipulator [--out DIR]
#include <cmath>
#include <cstdio>
#include <string>

#include "dobc/design/harmonic_gain.hpp"
#include "dobc/sim/cli.hpp"
#include "scenarios/ch05.hpp"

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch05_manipulator");
  const ch05::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels",
          "J(theta) theta'' + G = u + c2 d, c2 = [0; 1], CTC (5.23) kp = 30, kv = 7.5, "
          "A = [0 2; -2 0], C = [1 0]: book (FOUND). PROPOSED: point-mass arm m1 = 10 kg, "
          "m2 = 2 kg, l1 = l2 = 1 m, g = 9.81; d = 10 sin 2t from t = 0; theta_d1 = "
          "0.75(1 - cos(pi t/5)) then 1.5, theta_d2 = 1 - (1 + 2t) exp(-2t); x(0) = 0; "
          "p(x) = K c2^T J(theta) theta', K = [10; 10]; xi_hat(0) = 0; RK4 h = 1e-3 s");

  // observer gain: Theorem 3.2 (3.27)-(3.28) with alpha0 = 1, Q = diag(160, 240)
  {
    const Eigen::Matrix2d Q = Eigen::Vector2d(160.0, 240.0).asDiagonal();
    const auto des = dobc::design::design_harmonic_gain(ch05::exo_A(su.omega), ch05::exo_C(), 1.0, Q);
    sum.add("observer.K_design.k1", des.K(0, 0));
    sum.add("observer.K_design.k2", des.K(1, 0));
    sum.add("observer.K_used.k1", su.K(0));
    sum.add("observer.K_used.k2", su.K(1));
    const auto obs = ch05::make_ndo(su);
    const Eigen::Matrix2d Abar = obs.error_matrix(su.x0);  // = A - K C at every state
    // eigenvalues of the 2x2 matrix from its trace and determinant (real for this design)
    const double tr = Abar.trace(), disc = std::sqrt(tr * tr / 4.0 - Abar.determinant());
    const Eigen::Vector2d ev(tr / 2.0 - disc, tr / 2.0 + disc);
    sum.add("observer.error_matrix", "[" + std::to_string(Abar(0, 0)) + " " +
                                         std::to_string(Abar(0, 1)) + "; " +
                                         std::to_string(Abar(1, 0)) + " " +
                                         std::to_string(Abar(1, 1)) + "]");
    sum.add("observer.error_eigenvalue_1", ev(0));
    sum.add("observer.error_eigenvalue_2", ev(1));
  }

  const ch05::Runs runs = ch05::run_all(su);
  const ch05::Figures f = ch05::figures(runs, 10);
  dobc::sim::write_csv(dir + "/fig_5_2.csv", f.fig_5_2);
  dobc::sim::write_meta(dir + "/fig_5_2.meta", "Figure 5.2: position tracking of link 1 (CTC and NDOBC)",
                        "ylabel.theta1 = Position tracking of link 1 (rad)\nylim.theta1 = -0.5, 2\n");
  dobc::sim::write_csv(dir + "/fig_5_3.csv", f.fig_5_3);
  dobc::sim::write_meta(dir + "/fig_5_3.meta", "Figure 5.3: position tracking of link 2 (CTC and NDOBC)",
                        "ylabel.theta2 = Position tracking of link 2 (rad)\nylim.theta2 = -0.5, 1.5\n");
  dobc::sim::write_csv(dir + "/fig_5_4.csv", f.fig_5_4);
  dobc::sim::write_meta(dir + "/fig_5_4.meta", "Figure 5.4: disturbance on link 2 and its NDO estimate",
                        "ylabel.d = Disturbance and estimation (N m)\nylim.d = -10.5, 15\n");

  // estimation error against the closed form 10(e^{-6t} - e^{-4t})
  {
    const ch05::Trace& dob = runs.ndobc_disturbed;
    const auto& t = dob.log.time();
    double dev = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i)
      dev = std::max(dev, std::abs(dob.col("dhat")[i] - dob.col("d")[i] -
                                   ch05::estimation_error_analytic(su, t[i])));
    sum.add("fig5_4.max_dev_from_closed_form", dev);  // 10 (e^-6t - e^-4t); plain key
    sum.add("fig5_4.abs_error_at_2s", std::abs(dob.col("dhat")[2000] - dob.col("d")[2000]));
    sum.add("fig5_4.abs_error_at_10s", std::abs(dob.col("dhat").back() - dob.col("d").back()));
  }
  // tracking errors per method: RMS and peak after convergence (t >= 5 s: the reference has
  // settled and |d_hat - d| < 2e-8), and the peak deviation from the nominal CTC trajectory
  // after the disturbance starts (t >= 0)
  const double t_conv = 5.0;
  struct M {
    const char* name;
    const ch05::Trace* tr;
  };
  for (const M m : {M{"ctc_no_disturbance", &runs.ctc_nominal}, M{"ctc_disturbance", &runs.ctc_disturbed},
                    M{"dobc_disturbance", &runs.ndobc_disturbed}}) {
    for (int link = 1; link <= 2; ++link) {
      const std::string k = std::string("link") + std::to_string(link) + "." + m.name;
      const auto e = ch05::tracking_error(*m.tr, link);
      const ch05::Stats s = ch05::stats_after(m.tr->log, e, t_conv);
      sum.add("tracking." + k + ".rms_after_5s", s.rms);
      sum.add("tracking." + k + ".peak_after_5s", s.peak);
      if (m.tr == &runs.ctc_nominal) continue;
      const char* c = link == 1 ? "th1" : "th2";
      std::vector<double> dev(e.size());
      for (std::size_t i = 0; i < e.size(); ++i) dev[i] = m.tr->col(c)[i] - runs.ctc_nominal.col(c)[i];
      sum.add("deviation_from_nominal_ctc." + k + ".peak", ch05::stats_after(m.tr->log, dev, 0.0).peak);
    }
  }
  // CTC's steady error amplitude against its closed loop at omega = 2 rad/s
  {
    const Eigen::Vector2d pred = ch05::ctc_amplitude_predicted(su);
    const ch05::Trace& ctc = runs.ctc_disturbed;
    sum.add("ctc.error_amplitude_link1_sim",
            ch05::fundamental_amplitude(ctc.log, ch05::tracking_error(ctc, 1), su.omega));
    sum.add("ctc.error_amplitude_link1_predicted", pred(0));
    sum.add("ctc.error_amplitude_link2_sim",
            ch05::fundamental_amplitude(ctc.log, ch05::tracking_error(ctc, 2), su.omega));
    sum.add("ctc.error_amplitude_link2_predicted", pred(1));
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch05_manipulator: wrote %s/{fig_5_2,fig_5_3,fig_5_4}.csv and summary.txt\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch05_manipulator: %s\n", e.what());
  return 1;
}
