// Chapter 6 end to end: the GESOBC (6.14) with the compensation gain (6.15) on example (6.30).
// The book's four plots (real value, estimate, estimation error of x1, x2 and the extended
// state x3 = f; the control input; their captions are lost in the extracted text, numbered
// here 6.2-6.5 in the order printed) and a comparison of the output under GESOBC, the
// matched-compensation DOBC (K_d = -1) and the baseline u = K_x x (not a book figure).
// Usage: ch06_geso [--out DIR]
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch06.hpp"

namespace {
std::string vec(const Eigen::MatrixXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%.6g", i ? " " : "", v(i));
    s += b;
  }
  return s + "]";
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch06_geso");
  const ch06::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels", "model (6.30) A = [0 1; -2 -1], bu = [0; 1], bd = [1; 0], Cm = co = [1 0], "
                    "f = e^x1 + w: book (FOUND); x1' = x2 + f recovered from bd and f. PROPOSED: "
                    "Kx = [-23 -5], GESO poles at -5, x(0) = 0, x_hat(0) = 0, d_hat(0) = 0, "
                    "w = 1 from 6 s; composite law (6.14)");

  // gains
  const double kd = ch06::gesobc_gain(su);
  const Eigen::Vector3d L = ch06::geso_gain(su);
  const ch06::Geso geso = ch06::make_geso(su);
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(geso.error_matrix()), false);
  Eigen::Matrix2d Af = ch06::Plant::A() + ch06::Plant::bu() * su.Kx;
  Eigen::EigenSolver<Eigen::MatrixXd> esf(Eigen::MatrixXd(Af), false);
  sum.add("gains.Kx", vec(su.Kx.transpose()));
  sum.add("gains.Af_poles_re", vec(esf.eigenvalues().real()));
  sum.add("gains.Af_poles_im", vec(esf.eigenvalues().imag()));
  sum.add("gains.Kd_6_15", kd);
  sum.add("gains.Kd_closed_form_k2_minus_1", su.Kx(1) - 1.0);
  sum.add("gains.L", vec(L));
  sum.add("gains.observer_poles_re", vec(es.eigenvalues().real()));
  sum.add("gains.observer_poles_im", vec(es.eigenvalues().imag()));

  const ch06::Method methods[] = {ch06::Method::gesobc, ch06::Method::matched, ch06::Method::baseline};
  ch06::Trace tr[3];
  for (int i = 0; i < 3; ++i) {
    tr[i] = ch06::run(su, methods[i]);
    if (!tr[i].ok) throw std::runtime_error(std::string("run failed: ") + ch06::name(methods[i]));
  }

  // the book's four plots (GESOBC): real value, estimate value, estimate error
  const ch06::Trace& g = tr[0];
  const auto& t = g.log.time();
  struct Panel {
    const char* file;
    const char* real;
    const char* est;
    const char* title;
    const char* ylabel;
    const char* ylim;  // the book's axis (tick labels; chapters/ch06.md)
  };
  const Panel panels[] = {
      {"fig_6_2", "x1", "x1hat", "Figure 6.2 (number inferred): GESOBC on (6.30), state x1", "State x1", "-1, 1.5"},
      {"fig_6_3", "x2", "x2hat", "Figure 6.3 (number inferred): GESOBC on (6.30), state x2", "State x2", "-8, 2"},
      {"fig_6_4", "f", "fhat", "Figure 6.4 (number inferred): GESOBC on (6.30), extended state x3 = f", "State x3", "-2, 8"},
  };
  for (const Panel& p : panels) {
    dobc::sim::Log fig{"x_real", "x_estimate", "x_error"};
    for (std::size_t r = 0; r < t.size(); r += 10)
      fig.record(t[r], {g.log.column(p.real)[r], g.log.column(p.est)[r],
                        g.log.column(p.est)[r] - g.log.column(p.real)[r]});
    dobc::sim::write_csv(dir + "/" + p.file + ".csv", fig);
    dobc::sim::write_meta(dir + "/" + p.file + ".meta", p.title,
                          std::string("ylabel.x = ") + p.ylabel + "\nylim.x = " + p.ylim + "\n");
  }
  {
    dobc::sim::Log fig{"u_gesobc"};
    for (std::size_t r = 0; r < t.size(); r += 10) fig.record(t[r], {g.log.column("u")[r]});
    dobc::sim::write_csv(dir + "/fig_6_5.csv", fig);
    dobc::sim::write_meta(dir + "/fig_6_5.meta", "Figure 6.5 (number inferred): GESOBC on (6.30), control input",
                          "ylabel.u = Control input u\nylim.u = -15, 2\n");
  }
  // comparison (not a book figure): output and input of the three methods
  {
    dobc::sim::Log fig{"y_gesobc", "y_matched", "y_baseline", "u_gesobc", "u_matched", "u_baseline"};
    for (std::size_t r = 0; r < t.size(); r += 10)
      fig.record(t[r], {tr[0].log.column("x1")[r], tr[1].log.column("x1")[r], tr[2].log.column("x1")[r],
                        tr[0].log.column("u")[r], tr[1].log.column("u")[r], tr[2].log.column("u")[r]});
    dobc::sim::write_csv(dir + "/fig_6_comparison.csv", fig);
    dobc::sim::write_meta(dir + "/fig_6_comparison.meta",
                          "Chapter 6 comparison (not a book figure): GESOBC, matched-compensation DOBC (Kd = -1), baseline Kx x",
                          "ylabel.y = Output y = x1\nylabel.u = Control input u\n");
  }

  // per-method numbers: after the initial lumped disturbance (f(0) = 1, t in [0, 6]) and after
  // the step of w (t in [6, 12]); both windows exact (the log has a row at t = 6: the runner
  // lands a step on the jump of w), integrated by sim::metrics::iae
  for (int i = 0; i < 3; ++i) {
    const std::string m = ch06::name(methods[i]);
    const double kdm = ch06::kd_of(su, methods[i]);
    const double G = ch06::static_gain(su, kdm);
    const auto w0 = ch06::window(tr[i], 0.0, su.t_step);
    const auto w1 = ch06::window(tr[i], su.t_step, su.T);
    sum.add(m + ".Kd", kdm);
    sum.add(m + ".static_gain_G", G + 0.0);  // + 0.0: no "-0" for the (6.15) gain
    sum.add(m + ".y_before_step_at_5.999s", ch06::at(tr[i], "x1", su.t_step - 1e-3));
    sum.add(m + ".y_predicted_before_step", ch06::predicted_offset(G, 0.0));
    sum.add(m + ".steady_state_error_at_12s", w1.final_error);
    sum.add(m + ".y_predicted_after_step", ch06::predicted_offset(G, su.w_step));
    sum.add(m + ".iae_0_6s", w0.iae);
    sum.add(m + ".peak_abs_y_0_6s", w0.peak);
    sum.add(m + ".iae_6_12s", w1.iae);
    sum.add(m + ".peak_abs_y_6_12s", w1.peak);
  }
  // the same runs to 40 s: the matched DOBC is still settling at 12 s
  {
    ch06::Setup lng = su;
    lng.T = 40.0;
    for (const ch06::Method m : methods) {
      const ch06::Trace tl = ch06::run(lng, m);
      if (!tl.ok) throw std::runtime_error(std::string("40 s run failed: ") + ch06::name(m));
      sum.add(std::string(ch06::name(m)) + ".y_at_40s", tl.log.column("x1").back());
    }
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch06_geso: wrote %s/{fig_6_2..fig_6_5,fig_6_comparison}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch06_geso: %s\n", e.what());
  return 1;
}
