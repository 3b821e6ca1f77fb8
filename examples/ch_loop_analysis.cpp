// Loop analysis of the book's linear DOBC loops (issue 30, docs/analysis.md): Bode magnitude
// of L, S and T with the phase of L, the margins in the titles and in summary.txt, for the
// loops of Chapter 1 (linear DO + high-gain law), Chapter 2 (the ESO law (2.31), sampled) and
// Chapter 12 (MAGLEV DOBC (12.20), loop broken at the voltage input), Chapter 13 (the PMSM's
// q-axis current ESO loop and speed ESO loop, each with the other ideal), and the
// observer-bandwidth trade-off curves of the README's ADRC loop and of the FD-DOB's Q-filter
// (Chapter 2's example (2.10) against an unmodelled delay). Not a chapter of the book: the name fits the
// examples' glob (ch*.cpp). Usage: ch_loop_analysis [--out DIR]
#include <cmath>
#include <cstdio>
#include <string>

#include "dobc/analysis/analysis.hpp"
#include "dobc/controllers/pmsm.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/plants/pmsm.hpp"
#include "dobc/sim/cli.hpp"
#include "dobc/sim/log.hpp"
#include "scenarios/ch12.hpp"

namespace {
namespace an = dobc::analysis;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Matrix<double, 2, 1>;

std::string margins_text(const an::Margins& m) {
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "GM %.3g (%.1f dB) at %.4g rad/s, PM %.1f deg at %.4g rad/s, DM %.3g s, 1/||S|| %.3g",
      m.gain_margin, 20.0 * std::log10(m.gain_margin), m.gain_margin_w, m.phase_margin_deg,
      m.crossover_w, m.delay_margin, m.modulus_margin);
  return buf;
}

// omega, magdb_L, magdb_S, magdb_T, phase_L (deg, unwrapped) over lo..hi (log10), n points
void bode_figure(const an::SisoLoop& l, double lo, double hi, int n, const std::string& path,
                 const std::string& title, dobc::sim::Summary& sum, const std::string& key) {
  dobc::sim::Log log{"magdb_L", "magdb_S", "magdb_T", "phase_L"};
  const Eigen::VectorXd w = dobc::lti::logspace(lo, hi, n);
  Eigen::VectorXd ph(n);
  for (int i = 0; i < n; ++i) ph(i) = dobc::lti::phase_deg(l.L(w(i)));
  dobc::lti::unwrap_deg(ph);
  if (ph(0) > 0.0) ph.array() -= 360.0;  // the low-frequency phase in (-360, 0]
  for (int i = 0; i < n; ++i)
    log.record(w(i), {dobc::lti::magnitude_db(l.L(w(i))), dobc::lti::magnitude_db(l.S(w(i))),
                      dobc::lti::magnitude_db(l.T(w(i))), ph(i)});
  dobc::sim::write_csv(path + ".csv", log, "omega");
  const an::Margins m = l.margins();
  dobc::sim::write_meta(path + ".meta", title + ": " + margins_text(m),
                        "xlabel = Frequency (rad/s)\nylabel.magdb = Magnitude (dB)\n"
                        "ylabel.phase = Phase of L (deg)\nylim.magdb = -60, 40\n");
  sum.add(key + ".gain_margin", m.gain_margin);
  sum.add(key + ".gain_margin_w", m.gain_margin_w);
  sum.add(key + ".phase_margin_deg", m.phase_margin_deg);
  sum.add(key + ".crossover_w", m.crossover_w);
  sum.add(key + ".delay_margin_s", m.delay_margin);
  sum.add(key + ".modulus_margin", m.modulus_margin);
  sum.add(key + ".bandwidth_T", m.bandwidth);
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch_loop_analysis");
  dobc::sim::Summary sum;
  sum.add("labels",
          "loops as in the chapters' examples (Ch1: a 0.7, k 6, l 10 PROPOSED; Ch2: "
          "w_o 10, law -4 z1 - 4 z2, b 1, Ts 10 ms, on the nominal chain b/s^2; Ch12: "
          "Kx, Kd VERIFIED, L = 40 I3; Ch13: k, p, k_q, p_q FOUND, motor and rates PROPOSED); "
          "tuning: b0 0.5, w_c 10, Ts 1 ms, 2 samples delay PROPOSED; fdob: G_n (2.10) FOUND, "
          "tau 0.1 s and W = 2.2 tau s/(tau s + 1) PROPOSED");
  // Chapter 1: x' = -a x + u + d, linear DO (2.22) l = 10, u = k (r - y) + a r - d_hat, k = 6
  {
    dobc::LinearDo<1, 1, 1> obs(V1(-0.7), V1(1.0), V1(1.0), V1(10.0), 0.0);
    const auto c = dobc::basic_dobc(6.0, 0.7, obs);
    const dobc::lti::StateSpaceXd P(V1(-0.7), V1(1.0), V1(1.0), V1(0.0));
    const an::SisoLoop l(P, 0.0, an::equivalent_controller(c));
    bode_figure(l, -2, 3, 400, dir + "/fig_1_loop", "Chapter 1 DOBC loop (k 6, l 10)", sum, "ch1");
  }
  // Chapter 2: the ESO loop of (2.31), w_o = 10, sampled at 10 ms, on y'' = b u (b = 1)
  {
    const auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    auto base = dobc::law<V1, V2, double>(
        [](double, const V2& xh, double) { return V1(-4.0 * xh(0) - 4.0 * xh(1)); });
    const auto c = dobc::make_dobc_estimated(eso, base, -1.0);
    Eigen::Matrix2d A;
    A << 0, 1, 0, 0;
    const dobc::lti::StateSpaceXd P(A, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(1.0, 0.0),
                                    V1(0.0));
    const an::SisoLoop l(P, 0.0, an::equivalent_controller(c));
    bode_figure(l, -2, std::log10(3.14159265358979 / 0.01), 400, dir + "/fig_2_eso_loop",
                "Chapter 2 ESO loop (2.31), Ts 10 ms", sum, "ch2");
  }
  // Chapter 12: MAGLEV DOBC (12.20) on the linear model, loop broken at the voltage input
  {
    const ch12::Gains g = ch12::design_gains();
    const auto c = ch12::make_dobc(g);
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    const dobc::lti::StateSpaceXd P(Eigen::MatrixXd(m.A), Eigen::MatrixXd(m.Bu),
                                    Eigen::MatrixXd(Eigen::Matrix3d::Identity()),
                                    Eigen::MatrixXd::Zero(3, 1));
    const an::SisoLoop l(P, 0.0, an::equivalent_controller(c), 0, 2);
    bode_figure(l, -1, 4, 400, dir + "/fig_12_loop", "Chapter 12 MAGLEV DOBC loop at the input",
                sum, "ch12");
  }
  // Chapter 13: the PMSM's two ESO loops on their linear models (the cascade itself has no
  // linear model: each loop is analysed with the other ideal). The q-axis current loop of the
  // current ESOC, (13.11)-(13.12): ESO p_q = 870, b0 = 1/L, u_q = k_q (iq* - iq) - L f_hat,
  // k_q = 25, Ts = 50 us, on L diq/dt = u_q - Rs iq (the back-EMF and the coupling are the
  // lumped disturbance); the speed loop (13.8)-(13.9): ESO p = 330, b0 = b = 1.5 np psi_f / J,
  // iq* = k (w* - w) - f_hat / b, k = 1.2, at 10 kHz, on J dw/dt = 1.5 np psi_f iq - B w with
  // iq = iq* (an ideal current loop; the current limit not active)
  {
    const dobc::plants::Pmsm motor;
    const dobc::plants::PmsmParams& pm = motor.params();
    const dobc::PmsmEsocGains g;
    using Prop = dobc::ProportionalControl;
    {
      auto eso = dobc::LinearEso<1>::bandwidth(g.pq, 1.0 / pm.L, g.Ts);
      const dobc::EsoProportional c(std::move(eso), Prop(dobc::ProportionalLaw{g.kq}), -pm.L);
      const dobc::lti::StateSpaceXd P(V1(-pm.Rs / pm.L), V1(1.0 / pm.L), V1(1.0), V1(0.0));
      const an::SisoLoop l(P, 0.0, an::equivalent_controller(c));
      bode_figure(l, 0, std::log10(3.14159265358979 / g.Ts), 400, dir + "/fig_13_current_loop",
                  "Chapter 13 q-axis current ESOC loop (p_q 870, k_q 25, 20 kHz)", sum,
                  "ch13_current");
    }
    {
      const double Ts_w = g.Ts * g.speed_divider;
      auto eso = dobc::LinearEso<1>::bandwidth(g.p, motor.b(), Ts_w);
      const dobc::EsoProportional c(std::move(eso), Prop(dobc::ProportionalLaw{g.k}),
                                    -1.0 / motor.b());
      const dobc::lti::StateSpaceXd P(V1(-pm.B / pm.J), V1(motor.b()), V1(1.0), V1(0.0));
      const an::SisoLoop l(P, 0.0, an::equivalent_controller(c));
      bode_figure(l, -1, std::log10(3.14159265358979 / Ts_w), 400, dir + "/fig_13_speed_loop",
                  "Chapter 13 speed ESOC loop (p 330, k 1.2, 10 kHz, ideal current loop)", sum,
                  "ch13_speed");
    }
  }
  // the FD-DOB's Q-filter (Chapter 2, (2.10)-(2.11), no baseline) against an unmodelled input
  // delay tau = 0.1 s (weight W = 2.2 tau s/(tau s + 1)): ||W T||inf of the nominal loop, and
  // the phase margin and noise gain of the loop with the delayed plant, against the Q bandwidth
  // 1/lambda (tests/test_analysis_tuning.cpp checks lambda_min = 1.2 tau)
  {
    const double tau = 0.1;
    an::FdobTuning f;
    f.gn = dobc::lti::TransferFunction(Eigen::Vector2d(1.0, 1.0), Eigen::Vector3d(1.0, 2.5, 1.0));
    f.check_weight = true;
    f.W = dobc::lti::TransferFunction(Eigen::Vector2d(2.2 * tau, 0.0), Eigen::Vector2d(tau, 1.0));
    const an::LambdaResult r = an::fdob_min_lambda(f, 1e-3, 10.0, 61);
    an::FdobTuning t = f;
    t.check_weight = false;
    t.input_delay = tau;
    const an::LambdaResult rt = an::fdob_min_lambda(t, 1e-3, 10.0, 61);
    dobc::sim::Log log{"wt_nominal", "pm_delayed", "noise_delayed"};
    for (std::size_t i = 0; i < r.curve.size(); ++i) {
      const an::LambdaPoint& a = r.curve[i];
      const an::LambdaPoint& b = rt.curve[i];
      log.record(1.0 / a.lambda,
                 {a.wt, b.phase_margin_deg, 20.0 * std::log10(b.noise_peak)});
    }
    dobc::sim::write_csv(dir + "/fig_fdob_lambda.csv", log, "omega");
    char ttl[240];
    std::snprintf(ttl, sizeof ttl,
                  "FD-DOB Q = 1/(lambda s + 1) of (2.10), unmodelled delay 0.1 s: ||W T|| < 1 for "
                  "lambda >= %.4g; the delayed loop is stable for lambda > %.4g",
                  r.lambda_min, rt.lambda_min);
    dobc::sim::write_meta(dir + "/fig_fdob_lambda.meta", ttl,
                          "xlabel = Q bandwidth 1/lambda (rad/s)\nylabel.wt = ||W T||inf\n"
                          "ylabel.pm = PM (deg)\nylabel.noise = ||K S|| (dB)\nylim.wt = 0, 2.5\n");
    sum.add("fdob.lambda_min_wt", r.lambda_min);
    sum.add("fdob.wt_at_min", r.at_min.wt);
    sum.add("fdob.lambda_min_delayed_loop", rt.lambda_min);
    sum.add("fdob.pm_delayed_at_lambda_min_wt", an::fdob_tuning_point(t, r.lambda_min).phase_margin_deg);
  }
  // trade-off curves of the README ADRC loop against w_o
  {
    an::AdrcTuning q;
    q.b0 = 0.5;
    q.omega_c = 10.0;
    q.Ts = 1e-3;
    q.input_delay = 2e-3;
    q.noise_sigma = 1e-3;
    q.min_phase_margin_deg = 40.0;
    const an::TuningResult r = an::adrc_max_bandwidth(q, 20.0, 2000.0, 60);
    dobc::sim::Log log{"pm_deg",     "gm_db",       "noise_peakdB",
                       "noise_rmsudB", "dist_peakdB", "dist_lowdB"};
    for (const auto& p : r.curve)
      log.record(p.omega_o,
                 {p.phase_margin_deg, 20.0 * std::log10(p.gain_margin),
                  20.0 * std::log10(p.noise_peak), 20.0 * std::log10(p.noise_rms_u),
                  20.0 * std::log10(p.disturbance_peak), 20.0 * std::log10(p.disturbance_low)});
    dobc::sim::write_csv(dir + "/fig_tuning.csv", log, "omega");
    char t[200];
    std::snprintf(t, sizeof t,
                  "ADRC trade-off vs w_o (b0 0.5, w_c 10, Ts 1 ms, 2 samples delay): PM >= 40 deg "
                  "for w_o in [%.4g, %.4g] rad/s",
                  r.omega_o_min, r.omega_o_max);
    dobc::sim::write_meta(dir + "/fig_tuning.meta", t,
                          "xlabel = Observer bandwidth w_o (rad/s)\nylabel.pm = PM (deg)\n"
                          "ylabel.gm = GM (dB)\nylabel.noise = ||KS||, RMS u (dB)\n"
                          "ylabel.dist = |P S| (dB)\n");
    sum.add("tuning.omega_o_min", r.omega_o_min);
    sum.add("tuning.omega_o_max", r.omega_o_max);
    sum.add("tuning.omega_o_max_Ts", r.omega_o_max * q.Ts);
    sum.add("tuning.pm_at_max", r.at_max.phase_margin_deg);
    sum.add("tuning.noise_peak_at_max", r.at_max.noise_peak);
    sum.add("tuning.euler_eso_bound", an::euler_eso_bound(q.Ts));
  }
  sum.write(dir + "/summary.txt");
  std::printf(
      "ch_loop_analysis: wrote fig_1_loop, fig_2_eso_loop, fig_12_loop, fig_13_current_loop, "
      "fig_13_speed_loop, fig_fdob_lambda, fig_tuning and summary.txt "
      "to %s\n",
      dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 1;
}
