// Chapter 16 end to end: the airbreathing hypersonic vehicle (16.1)-(16.8) under the NDOBC
// (16.15) with the finite-time disturbance observer (16.12), against the nonlinear dynamic
// inversion baseline: Figures 16.1 (states under the external disturbances), 16.2 (the FTDO
// estimates against the true w_i), 16.3 (Case I, Δ = +0.25) and 16.4 (Case II, Δ = -0.25).
// Usage: ch16_hypersonic [--out DIR]
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch16.hpp"

namespace {
std::string matrix_string(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << (j ? " " : "") << m(i, j) + 0.0;
    os << (i + 1 < m.rows() ? "; " : "");
  }
  os << "]";
  return os.str();
}

std::string meta_lines(const std::vector<ch16::Axis>& axes) {
  std::string s;
  const char* labels[][2] = {{"V", "Velocity V, ft/s"},          {"h", "Altitude h, ft"},
                             {"deltae", "Elevator deflection, rad"}, {"betac", "Throttle command"},
                             {"gamma", "Flight path angle, rad"}, {"alpha", "Angle of attack, rad"},
                             {"q", "Pitch rate q, rad/s"},       {"beta", "Throttle setting"}};
  for (const auto& l : labels) s += std::string("ylabel.") + l[0] + " = " + l[1] + "\n";
  for (const auto& a : axes) {
    std::ostringstream os;
    os.precision(8);
    os << "ylim." << a.prefix << " = " << a.lo << ", " << a.hi << "\n";
    s += os.str();
  }
  return s;
}

// max over the curves of a panel of the distance outside the book's axis (0: inside)
double outside(const dobc::sim::Log& f, const ch16::Axis& a) {
  double m = 0.0;
  for (const auto& c : ch16::panel_columns(f, a.prefix))
    for (double v : f.column(c)) m = std::max(m, std::max(a.lo - v, v - a.hi));
  return m;
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch16_hypersonic");
  dobc::sim::Summary sum;
  sum.add("labels",
          "FOUND: aerodynamic/thrust coefficients, m, Iyy, S, cbar, ce, engine zeta = 0.7, "
          "omega_n = 5, rho, mu, RE; FTDO lambda = (3, 1.5, 1.1); commands 15060 -> 15180 ft/s, "
          "110000 -> 112000 ft; Case II Delta = -0.25. VERIFIED: trim. PROPOSED: gains (s+0.6)^3, "
          "(s+0.6)^4, prefilters 1/(10s+1)^2, FTDO L = (10, 0.01, 100, 0.1, 10, 1, 1), "
          "disturbances w1..w6, Delta-set (16.7) shape, Case I Delta = +0.25; loop Ts = 0.01 s");
  const ch16::Setup su0;
  const auto tr = ch16::trim(su0);
  sum.add("trim.alpha_rad", tr.alpha);
  sum.add("trim.beta", tr.beta);
  sum.add("trim.delta_e_rad", tr.delta_e);
  const ch16::Design design = ch16::make_design(su0);
  const auto& sig = design.input_relative_degrees();
  const auto& nu = design.disturbance_relative_degrees();
  sum.add("input_relative_degrees", "(" + std::to_string(sig[0]) + ", " + std::to_string(sig[1]) + ")");
  sum.add("disturbance_relative_degrees",
          "(" + std::to_string(nu[0]) + ", " + std::to_string(nu[1]) + ")");
  const auto T0 = design.terms(tr.x, ch16::V2(su0.Vc, su0.hc));
  sum.add("decoupling_matrix_A_at_trim", matrix_string(T0.A));
  sum.add("compensation_gain_Gamma_at_trim", matrix_string(T0.Gamma));

  for (int fig : {1, 3, 4}) {
    const ch16::Setup su = ch16::figure_setup(fig);
    const auto nd = ch16::run(su, ch16::Method::ndobc, su.T, 10);
    const auto bl = ch16::run(su, ch16::Method::baseline, su.T, 10);
    const auto f = ch16::figure_states(nd, bl);
    const auto axes = fig == 1 ? ch16::axes_16_1() : (fig == 3 ? ch16::axes_16_3() : ch16::axes_16_4());
    const std::string name = "fig_16_" + std::to_string(fig);
    dobc::sim::write_csv(dir + "/" + name + ".csv", f);
    const char* title = fig == 1 ? "Figure 16.1: AHV under the external disturbances w1..w6: NDOBC "
                                   "(16.15) with the FTDO (16.12) vs the NDI baseline"
                        : fig == 3 ? "Figure 16.3: AHV, Case I (Delta = +0.25): NDOBC vs NDI baseline"
                                   : "Figure 16.4: AHV, Case II (Delta = -0.25): NDOBC vs NDI baseline";
    dobc::sim::write_meta(dir + "/" + name + ".meta", title, meta_lines(axes));
    const std::string p = "fig16_" + std::to_string(fig) + ".";
    sum.add(p + "ndobc.V_minus_command_at_end_ft_s", ch16::last(nd, "V") - su.Vc);
    sum.add(p + "ndobc.h_minus_command_at_end_ft", ch16::last(nd, "h") - su.hc);
    sum.add(p + "baseline.V_minus_command_at_end_ft_s", ch16::last(bl, "V") - su.Vc);
    sum.add(p + "baseline.h_minus_command_at_end_ft", ch16::last(bl, "h") - su.hc);
    sum.add(p + "ndobc.peak_abs_V_minus_reference_ft_s", ch16::peak_dev(nd, "V", "Vr", 0.0, su.T));
    sum.add(p + "ndobc.peak_abs_h_minus_reference_ft", ch16::peak_dev(nd, "h", "hr", 0.0, su.T));
    sum.add(p + "baseline.peak_abs_V_minus_reference_ft_s", ch16::peak_dev(bl, "V", "Vr", 0.0, su.T));
    sum.add(p + "baseline.peak_abs_h_minus_reference_ft", ch16::peak_dev(bl, "h", "hr", 0.0, su.T));
    for (const auto& a : axes) sum.add(p + "outside_book_axis." + a.prefix, outside(f, a));
    if (fig == 1) {
      const auto e = ch16::figure_estimates(nd);
      dobc::sim::write_csv(dir + "/fig_16_2.csv", e);
      std::string m;
      for (int k = 1; k <= 6; ++k) m += "ylabel.w" + std::to_string(k) + " = w" + std::to_string(k) + "\n";
      for (const auto& a : ch16::axes_16_2()) {
        std::ostringstream os;
        os.precision(8);
        os << "ylim." << a.prefix << " = " << a.lo << ", " << a.hi << "\n";
        m += os.str();
      }
      dobc::sim::write_meta(dir + "/fig_16_2.meta",
                            "Figure 16.2: FTDO (16.12) estimates against the true disturbances", m);
      for (const auto& a : ch16::axes_16_2()) sum.add("fig16_2.outside_book_axis." + std::string(a.prefix), outside(e, a));
    }
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch16_hypersonic: wrote %s/{fig_16_1,fig_16_2,fig_16_3,fig_16_4}.csv and summary.txt\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch16_hypersonic: %s\n", e.what());
  return 1;
}
