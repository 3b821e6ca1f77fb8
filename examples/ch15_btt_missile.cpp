// Chapter 15 end to end: the bank-to-turn missile (15.1)-(15.6) under the DOBRC (15.17) (state
// DO (15.12)-(15.13), L = 20 I4, output estimate (15.10), Kdx, Kdy (15.22)-(15.23)) and under
// the LQR (15.15), with |delta| <= 21 deg in the loop. Figures 15.2-15.4 (external
// disturbances, side-overload step at 1 s, 0-4 s) and 15.5 (outputs), 15.5 (inputs; the book
// numbers two figures 15.5), 15.6 (parameter variation (15.31), 0-25 s).
// Usage: ch15_btt_missile [--out DIR]
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dobc/core/polynomial.hpp"
#include "dobc/sim/cli.hpp"
#include "scenarios/ch15.hpp"

namespace {
std::string mat(const Eigen::MatrixXd& m, int prec = 5) {
  std::ostringstream os;
  os.precision(prec);
  os << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << (j ? " " : "") << m(i, j);
    if (i + 1 < m.rows()) os << "; ";
  }
  os << "]";
  return os.str();
}

// one figure from the two runs: for each (column, panel) the DOBRC and LQR curves (and the
// setpoint column `ref` when given), every `every`-th sample
struct Panel {
  const char* col;
  const char* panel;
  const char* ref;  // nullptr: no setpoint curve
};
void write_fig(const std::string& path, const ch15::Trace (&tr)[2], const std::vector<Panel>& ps,
               std::size_t every) {
  std::vector<std::string> names;
  for (const Panel& p : ps) {
    if (p.ref) names.push_back(std::string(p.panel) + "_Setpoint");
    for (ch15::Method m : ch15::methods) names.push_back(std::string(p.panel) + "_" + ch15::name(m));
  }
  dobc::sim::Log fig(names);
  const auto& t = tr[0].log.time();
  for (std::size_t k = 0; k < t.size(); k += every) {
    std::vector<double> v;
    for (const Panel& p : ps) {
      if (p.ref) v.push_back(tr[0].log.column(p.ref)[k]);
      for (int j = 0; j < 2; ++j) v.push_back(tr[j].log.column(p.col)[k]);
    }
    fig.record(t[k], v);
  }
  dobc::sim::write_csv(path, fig);
}
}  // namespace

int main(int argc, char** argv) try {
  namespace pl = dobc::plants;
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch15_btt_missile");
  const ch15::Setup su;
  const dobc::LinearDobrcGains g = ch15::design_gains(su.nominal);
  const pl::BttLinearModel mn = pl::btt_linear_model(su.nominal);
  dobc::sim::Summary sum;
  sum.add("labels",
          "model (15.1)-(15.6), Q, R (15.15), |delta| <= 21 deg, |beta| < 5 deg, command step "
          "at 1 s: FOUND. Nominal point (a1..b5, wx, vt; e1 = e2 = 0, inertia ratios -/+0.95): "
          "FITTED to the printed Kdx, Kdy (NOT Table 15.1, which is lost). Time-varying table "
          "(15.31): PROPOSED (synthetic). PROPOSED: L = 20 I4, the external disturbance steps "
          "at 2 s, n_y command 10, Ts = 1 ms, x(0) = 0, d_hat(0) = 0");

  // gains (Section 15.4)
  sum.add("gains.Kx", mat(g.Kx));
  sum.add("gains.Kdx", mat(g.Kdx, 4));
  sum.add("gains.Kdx_book", "[0.0055 0.1883 0.0033 0.1252; -0.0004 -0.0407 0.0065 0.0364]");
  sum.add("gains.Kdy", mat(g.Kdy, 4));
  sum.add("gains.Kdy_book", "[-1.232 0.1475; -0.0964 -0.1695]");
  sum.add("gains.N_reference_feedforward", mat(g.N, 4));
  {
    const Eigen::Matrix4d Acl = mn.A + mn.Bu * Eigen::Matrix<double, 2, 4>(g.Kx);
    const Eigen::VectorXd cp = dobc::characteristic_polynomial(Acl);
    sum.add("lqr.closed_loop_polynomial", mat(cp.transpose(), 6));
    sum.add("lqr.closed_loop_polynomial_parameters_md", "[1 47.52 765.0 7473.6 20652]");
    double worst = 0.0;
    const pl::BttSchedule sch = pl::btt_proposed_schedule(su.nominal);
    for (const pl::BttAero& p : sch.values()) {
      const dobc::LinearDobrcGains gj = ch15::design_gains(p);
      const pl::BttLinearModel m = pl::btt_linear_model(p);
      worst = std::max(worst, (gj.Kdx * m.Bu + Eigen::MatrixXd::Identity(2, 2) + gj.Kdy * m.Du)
                                  .cwiseAbs()
                                  .maxCoeff());
    }
    sum.add("identity_KdxBn_plus_I_plus_KdyDn.max_over_table", worst);
  }

  for (ch15::Case cs : {ch15::Case::external, ch15::Case::variation}) {
    const ch15::Trace tr[2] = {ch15::run(su, ch15::Method::dobrc, cs, g),
                               ch15::run(su, ch15::Method::lqr, cs, g)};
    const bool ext = cs == ch15::Case::external;
    const std::size_t every = ext ? 5 : 10;  // 5 ms / 10 ms per row
    const std::string what = ext ? "external disturbances" : "model uncertainties (parameter variation)";
    const std::string yo =
        "ylabel.nz = Normal overload, nz\nylabel.ny = Side overload, ny\n"
        "ylim.nz = -2, 2\nylim.ny = -2, 12\n";
    const std::string yi = std::string("ylabel.deltaz = Pitch actuator deflection (deg)\n"
                                       "ylabel.deltay = Yaw actuator deflection (deg)\n") +
                           (ext ? "ylim.deltaz = -6, 2\n" : "ylim.deltaz = -8, 2\n") +
                           "ylim.deltay = -1, 2\n";
    const std::string ys = std::string(
                               "ylabel.omegaz = Pitch rate (deg/s)\nylabel.alpha = Angle of attack (deg)\n"
                               "ylabel.omegay = Yaw rate (deg/s)\nylabel.beta = Sideslip angle (deg)\n") +
                           (ext ? "ylim.omegaz = -4, 12\n" : "ylim.omegaz = -2, 12\n") +
                           "ylim.alpha = -2, 6\nylim.omegay = -40, 10\nylim.beta = -2, 2\n";
    const std::vector<Panel> outs = {{"nz", "nz", "rz"}, {"ny", "ny", "ry"}};
    const std::vector<Panel> ins = {{"dz", "deltaz", nullptr}, {"dy", "deltay", nullptr}};
    const std::vector<Panel> sts = {{"wz", "omegaz", nullptr}, {"alpha", "alpha", nullptr},
                                    {"wy", "omegay", nullptr}, {"beta", "beta", nullptr}};
    const std::string f_out = ext ? "fig_15_2" : "fig_15_5";
    const std::string f_in = ext ? "fig_15_3" : "fig_15_5_inputs";
    const std::string f_st = ext ? "fig_15_4" : "fig_15_6";
    const std::string n_out = ext ? "15.2" : "15.5", n_in = ext ? "15.3" : "15.5 (inputs)",
                      n_st = ext ? "15.4" : "15.6";
    write_fig(dir + "/" + f_out + ".csv", tr, outs, every);
    dobc::sim::write_meta(dir + "/" + f_out + ".meta",
                          "Figure " + n_out + ": output responses, " + what + " (overloads in g)", yo);
    write_fig(dir + "/" + f_in + ".csv", tr, ins, every);
    dobc::sim::write_meta(dir + "/" + f_in + ".meta",
                          "Figure " + n_in + ": input time histories, " + what, yi);
    write_fig(dir + "/" + f_st + ".csv", tr, sts, every);
    dobc::sim::write_meta(dir + "/" + f_st + ".meta", "Figure " + n_st + ": state responses, " + what, ys);

    const std::string pre = ext ? "fig15_2." : "fig15_5.";
    for (int j = 0; j < 2; ++j) {
      const std::string pm = pre + ch15::name(ch15::methods[j]) + ".";
      const ch15::Trace& t = tr[j];
      sum.add(pm + "finite_and_no_rejected_sample", t.ok ? "yes" : "no");
      sum.add(pm + "nz_error_at_end", ch15::last(t, "nz") - ch15::last(t, "rz"));
      sum.add(pm + "ny_error_at_end", ch15::last(t, "ny") - ch15::last(t, "ry"));
      if (!ext) {
        sum.add(pm + "max_abs_nz_error_3_25s", ch15::max_abs_error(t, "nz", "rz", 3.0));
        sum.add(pm + "max_abs_ny_error_3_25s", ch15::max_abs_error(t, "ny", "ry", 3.0));
      } else {
        sum.add(pm + "max_abs_nz_error_2_4s", ch15::max_abs_error(t, "nz", "rz", 2.0));
      }
      sum.add(pm + "max_abs_beta_deg", ch15::max_abs(t, "beta"));
      sum.add(pm + "beta_below_5deg", ch15::max_abs(t, "beta") < 5.0 ? "yes" : "no");
      sum.add(pm + "max_abs_delta_z_deg", ch15::max_abs(t, "dz"));
      sum.add(pm + "max_abs_delta_y_deg", ch15::max_abs(t, "dy"));
    }
    if (ext) {
      const ch15::V2 y = ch15::lqr_steady_output(g, su.nominal, su.dist.head<4>(), su.dist.tail<2>(),
                                                 ch15::V2(0.0, su.ny_cmd));
      sum.add(pre + "LQR.predicted_steady_nz", y(0));
      sum.add(pre + "LQR.predicted_steady_ny", y(1));
    } else {
      const pl::BttAero p7 = pl::btt_proposed_schedule(su.nominal).values().back();
      const ch15::V2 y = ch15::lqr_steady_output(g, p7, ch15::V4::Zero(), ch15::V2::Zero(),
                                                 ch15::V2(0.0, su.ny_cmd));
      sum.add(pre + "LQR.quasi_static_nz_at_t7", y(0));
      sum.add(pre + "LQR.quasi_static_ny_at_t7", y(1));
    }
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch15_btt_missile: wrote %s/fig_15_{2..6}.csv, fig_15_5_inputs.csv and summary.txt\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch15_btt_missile: %s\n", e.what());
  return 1;
}
