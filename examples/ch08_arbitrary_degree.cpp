// Chapter 8 end to end: example (8.64) under the disturbances (8.67) with the NDOBC (8.51),
// the feedback-linearisation baseline (8.65) and integral control (8.66):
// Figure 8.1 (inputs u1, u2) and Figure 8.2 (outputs y1, y2 and the references).
// Usage: ch08_arbitrary_degree [--out DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch08.hpp"

namespace {
std::string matrix_string(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << (j ? " " : "") << m(i, j) + 0.0;  // no "-0"
    os << (i + 1 < m.rows() ? "; " : "");
  }
  os << "]";
  return os.str();
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch08_arbitrary_degree");
  const ch08::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels",
          "FOUND: x3' = x4 + u1, x4' = u2, y = (x1, x2), r = (10, 20), ci = (25, 30), "
          "disturbances (8.67). PROPOSED: x1' = x3 + sin x2 + w1, x2' = -x4 + 0.1 x1^2 + w2, "
          "c0 = 49, c1 = 14 ((s+7)^2), NDO lambda(x) = 10 (x1, x2), x(0) = 0, d_hat(0) = 0");

  const ch08::Design design = ch08::make_design(su);
  const auto& sig = design.input_relative_degrees();
  const auto& nu = design.disturbance_relative_degrees();
  sum.add("input_relative_degrees", "(" + std::to_string(sig[0]) + ", " + std::to_string(sig[1]) + ")");
  sum.add("disturbance_relative_degrees",
          "(" + std::to_string(nu[0]) + ", " + std::to_string(nu[1]) + ")");
  const auto T0 = design.terms(su.x0, su.r);
  sum.add("decoupling_matrix_A_at_x0", matrix_string(T0.A));
  sum.add("compensation_gain_Gamma_at_x0", matrix_string(T0.Gamma));
  sum.add("mismatch_D_at_x0", matrix_string(T0.D));
  sum.add("input_gain_of_dhat_Ainv_Gamma_at_x0", matrix_string(design.input_compensation_gain(su.x0)));
  {
    ch08::X xr = su.x0;
    xr(0) = su.r(0);
    xr(1) = su.r(1);
    sum.add("compensation_gain_Gamma_at_x1_10_x2_20", matrix_string(design.compensation_gain(xr)));
  }

  const ch08::Method methods[] = {ch08::Method::ndobc, ch08::Method::baseline,
                                  ch08::Method::integral};
  ch08::Trace tr[3];
  for (int k = 0; k < 3; ++k) tr[k] = ch08::run(su, methods[k]);

  // Figure 8.1: inputs; Figure 8.2: outputs (book captions and text: 8.1 inputs, 8.2 outputs)
  dobc::sim::Log f1{"u1_ndobc", "u1_integral", "u1_baseline", "u2_ndobc", "u2_integral",
                    "u2_baseline"};
  dobc::sim::Log f2{"y1_reference", "y1_ndobc", "y1_integral", "y1_baseline",
                    "y2_reference", "y2_ndobc", "y2_integral", "y2_baseline"};
  const auto& t = tr[0].log.time();
  for (std::size_t i = 0; i < t.size(); i += 10) {
    auto c = [&](int k, const char* col) { return tr[k].log.column(col)[i]; };
    f1.record(t[i], {c(0, "u1"), c(2, "u1"), c(1, "u1"), c(0, "u2"), c(2, "u2"), c(1, "u2")});
    f2.record(t[i], {su.r(0), c(0, "y1"), c(2, "y1"), c(1, "y1"), su.r(1), c(0, "y2"),
                     c(2, "y2"), c(1, "y2")});
  }
  dobc::sim::write_csv(dir + "/fig_8_1.csv", f1);
  dobc::sim::write_meta(dir + "/fig_8_1.meta",
                        "Figure 8.1: inputs of (8.64) under (8.67): NDOBC (8.51), integral "
                        "control (8.66), baseline (8.65)",
                        "ylabel.u1 = Input, u1\nylabel.u2 = Input, u2\n");
  dobc::sim::write_csv(dir + "/fig_8_2.csv", f2);
  dobc::sim::write_meta(dir + "/fig_8_2.meta",
                        "Figure 8.2: outputs of (8.64) under (8.67): NDOBC (8.51), integral "
                        "control (8.66), baseline (8.65)",
                        "ylabel.y1 = Output, y1\nylabel.y2 = Output, y2\n");

  {
    // nominal performance recovery (Remark 8.8): NDOBC = baseline before the disturbance
    const std::size_t i4 = ch08::index_at(tr[0], 4.0);
    double dy = 0.0, du = 0.0;
    for (std::size_t i = 0; i < i4; ++i)
      for (const char* c : {"y1", "y2", "u1", "u2"}) {
        const double e = std::abs(tr[0].log.column(c)[i] - tr[1].log.column(c)[i]);
        (c[0] == 'y' ? dy : du) = std::max(c[0] == 'y' ? dy : du, e);
      }
    sum.add("nominal_recovery.max_abs_y_ndobc_minus_baseline_0_4s", dy);
    sum.add("nominal_recovery.max_abs_u_ndobc_minus_baseline_0_4s", du);
  }
  // plain keys (no "=" or brackets: key = value lines): w = (2, -3) holds on [4, 8) s
  const ch08::V2 yb = ch08::baseline_steady_state(su, ch08::V2(2.0, -3.0));
  sum.add("baseline.predicted_steady_y_4_8s.y1", yb(0));
  sum.add("baseline.predicted_steady_y_4_8s.y2", yb(1));
  for (int k = 0; k < 3; ++k) {
    const std::string n = ch08::name(methods[k]);
    const std::size_t i8 = ch08::index_at(tr[k], 8.0);  // y at 8 s (continuous at the change)
    for (int ch = 0; ch < 2; ++ch) {
      const char* y = ch == 0 ? "y1" : "y2";
      const std::string p = n + "." + y + ".";
      const double r = su.r(ch);
      sum.add(p + "steady_error_at_8s", tr[k].log.column(y)[i8] - r);
      sum.add(p + "peak_0_4s", ch08::max_over(tr[k], y, 0.0, 4.0));
      sum.add(p + "overshoot_percent_0_4s", 100.0 * (ch08::max_over(tr[k], y, 0.0, 4.0) - r) / r);
      sum.add(p + "IAE_0_4s", ch08::iae(tr[k], y, r, 0.0, 4.0));
      sum.add(p + "IAE_4_8s", ch08::iae(tr[k], y, r, 4.0, 8.0));
      sum.add(p + "IAE_8_20s", ch08::iae(tr[k], y, r, 8.0, 20.0));
      sum.add(p + "peak_deviation_4_8s", ch08::peak_dev(tr[k], y, r, 4.0, 8.0));
      sum.add(p + "peak_deviation_8_20s", ch08::peak_dev(tr[k], y, r, 8.0, 20.0));
    }
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch08_arbitrary_degree: wrote %s/{fig_8_1,fig_8_2}.csv and summary.txt\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch08_arbitrary_degree: %s\n", e.what());
  return 1;
}
