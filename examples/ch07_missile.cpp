// Chapter 7 end to end: the pitch-axis missile (7.25)-(7.30) under NDOBRC (7.50) (NDO (7.2),
// β(x) of (7.19)), NDIC (7.31) and NDIC+I (7.52). Figures 7.2-7.3 (external disturbances),
// 7.4-7.5 (f1, f2 +20 %), 7.6-7.7 (f1 −20 %, f2 −7 %).
// Usage: ch07_missile [--out DIR]
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch07.hpp"

namespace {
const ch07::Method methods[3] = {ch07::Method::ndobrc, ch07::Method::ndic, ch07::Method::ndici};

std::string row(const Eigen::RowVector3d& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[" << v(0) << " " << v(1) << " " << v(2) << "]";
  return os.str();
}

// one figure: panels `panels` (column of the trace, panel name), the three methods each, every
// `every`-th record; `with_reference` adds the reference ω to the first panel
void write_fig(const std::string& path, const ch07::Trace (&tr)[3],
               const std::vector<std::pair<const char*, const char*>>& panels, bool with_reference,
               std::size_t every = 10) {
  std::vector<std::string> names;
  bool first = true;
  for (const auto& p : panels) {
    if (first && with_reference) names.push_back(std::string(p.second) + "_Reference");
    for (ch07::Method m : methods) names.push_back(std::string(p.second) + "_" + ch07::name(m));
    first = false;
  }
  dobc::sim::Log fig(names);
  const auto& t = tr[0].log.time();
  for (std::size_t k = 0; k < t.size(); k += every) {
    std::vector<double> v;
    first = true;
    for (const auto& p : panels) {
      if (first && with_reference) v.push_back(tr[0].log.column("w")[k]);
      for (int j = 0; j < 3; ++j) v.push_back(tr[j].log.column(p.first)[k]);
      first = false;
    }
    fig.record(t[k], v);
  }
  dobc::sim::write_csv(path, fig);
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch07_missile");
  const ch07::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels",
          "missile data and coefficients, kq = 0.06, k0 = 20, uncertainty cases: book (FOUND; "
          "-0.170 alpha term of f1 from the model's sources). PROPOSED: k1 = 100, k2 = 20, "
          "prefilter wn = 6, zeta = 0.8, w_cmd = 10 deg, NDO L = 20 I3, x(0) = 0, d1 = 1 "
          "from 1 s, d2 = 20 from 2 s, d3 = -10 from 3 s");

  // trim and beta at the trim
  {
    const Eigen::Vector3d x = ch07::trim(su.p, 10.2);
    sum.add("trim.y_deg", 10.2);
    sum.add("trim.alpha_deg", x(0));  // book: 10
    sum.add("trim.q_deg_per_s", x(1));  // book: 3.72
    sum.add("trim.delta_deg", x(2));  // book: -5.95
    const dobc::NdobrcLaw<ch07::Model> law(ch07::make_ndic(su));
    const Eigen::Vector3d xa = ch07::trim_at_alpha(su.p, 10.0);
    sum.add("trim_at_alpha_10.y_deg", xa(0) + su.p.kq * xa(1));  // book: 10.2
    sum.add("trim_at_alpha_10.q_deg_per_s", xa(1));  // book: 3.72
    sum.add("trim_at_alpha_10.delta_deg", xa(2));  // book: -5.95
    sum.add("trim_at_alpha_10.beta_7_19", row(law.beta(xa)));
    sum.add("trim_at_alpha_10.beta_closed_form", row(ch07::beta_closed_form(su, xa)));
  }

  const ch07::Case cases[3] = {ch07::Case::external, ch07::Case::plus20, ch07::Case::minus20_7};
  const int fig_out[3] = {2, 4, 6};
  for (int ci = 0; ci < 3; ++ci) {
    const ch07::Case c = cases[ci];
    const ch07::Trace tr[3] = {ch07::run(su, methods[0], c), ch07::run(su, methods[1], c),
                               ch07::run(su, methods[2], c)};
    const std::string fo = std::to_string(fig_out[ci]), fs = std::to_string(fig_out[ci] + 1);
    const std::string what =
        c == ch07::Case::external ? "external disturbances"
        : c == ch07::Case::plus20 ? "f1, f2 +20 %"
                                  : "f1 -20 %, f2 -7 %";
    // the book's axis ranges (tick labels around each caption)
    const char* lim_a[3] = {"ylim.output = -2, 12\nylim.fin = -8, 2\n",
                            "ylim.output = 0, 12\nylim.fin = -8, 2\n",
                            "ylim.output = -100, 150\nylim.fin = -150, 50\n"};
    const char* lim_b[3] = {
        "ylim.alpha = -2, 12\nylim.pitchrate = -10, 30\nylim.delta = -8, 2\n",
        "ylim.alpha = 0, 12\nylim.pitchrate = -10, 30\nylim.delta = -8, 2\n",
        "ylim.alpha = -50, 100\nylim.pitchrate = -50, 100\nylim.delta = -100, 50\n"};
    write_fig(dir + "/fig_7_" + fo + ".csv", tr, {{"y", "output"}, {"u", "fin"}}, true);
    dobc::sim::write_meta(dir + "/fig_7_" + fo + ".meta",
                          "Figure 7." + fo + ": output and commanded fin deflection, " + what,
                          std::string("ylabel.output = Output y (deg)\nylabel.fin = Commanded fin "
                                      "u (deg)\n") + lim_a[ci]);
    write_fig(dir + "/fig_7_" + fs + ".csv", tr,
              {{"alpha", "alpha"}, {"q", "pitchrate"}, {"delta", "delta"}}, false);
    dobc::sim::write_meta(dir + "/fig_7_" + fs + ".meta", "Figure 7." + fs + ": states, " + what,
                          std::string("ylabel.alpha = Angle of attack (deg)\nylabel.pitchrate = "
                                      "Pitch rate (deg/s)\nylabel.delta = Tail fin deflection "
                                      "(deg)\n") + lim_b[ci]);
    const std::string pre = std::string("fig7_") + fo + "." + ch07::name(c) + ".";
    for (int j = 0; j < 3; ++j) {
      const std::string pm = pre + ch07::name(methods[j]) + ".";
      const double T = ch07::case_duration(c);
      sum.add(pm + "finite", tr[j].ok ? "yes" : "no");
      sum.add(pm + "steady_state_error_deg", ch07::window(tr[j], T - 1e-9, T).end_error);
      if (c == ch07::Case::external) {
        const double t_on[4] = {su.dist.t_on(0), su.dist.t_on(1), su.dist.t_on(2), T};
        for (int k = 0; k < 3; ++k) {
          const ch07::Window w = ch07::window(tr[j], t_on[k], t_on[k + 1]);
          const std::string pk = pm + "after_d" + std::to_string(k + 1) + ".";
          sum.add(pk + "IAE_deg_s", w.iae);
          sum.add(pk + "peak_deviation_deg", w.peak);
          sum.add(pk + "error_at_end_deg", w.end_error);
        }
      } else {
        const ch07::Window w = ch07::window(tr[j], 0.0, T);
        sum.add(pm + "IAE_deg_s", w.iae);
        sum.add(pm + "peak_deviation_deg", w.peak);
      }
    }
    if (c != ch07::Case::external) {
      // NDIC's offset: the true plant's closed-loop steady state, and the gain formula with the
      // lumped disturbance [Δf1(x), Δf2(x), 0] there
      const auto p = ch07::case_params(su, c);
      const Eigen::Vector3d xs = ch07::ndic_steady_state(su, p, Eigen::Vector3d::Zero(), su.wcmd);
      const dobc::plants::MissileAero a(su.p);
      const Eigen::Vector3d dl((p.f1_scale - 1.0) * a.f1(xs(0)), (p.f2_scale - 1.0) * a.f2(xs(0)), 0.0);
      sum.add(pre + "NDIC.offset_predicted_deg", ch07::ndic_offset_predicted(su, xs, dl));
      sum.add(pre + "NDIC.offset_steady_state_solve_deg", xs(0) + su.p.kq * xs(1) - su.wcmd);
      for (int j : {0, 2})
        sum.add(pre + ch07::name(methods[j]) + ".peak_deviation_percent_of_step",
                100.0 * ch07::window(tr[j], 0.0, 10.0).peak / su.wcmd);
    }
    if (c == ch07::Case::external) {
      Eigen::Matrix3d C;  // companion matrix of s^3 + k2 s^2 + k1 s + k0 (7.53)
      C << -su.k2, -su.k1, -su.k0, 1, 0, 0, 0, 1, 0;
      const Eigen::Vector3cd ev = C.eigenvalues();
      std::ostringstream os;
      os.precision(5);
      for (int i = 0; i < 3; ++i) os << (i ? " " : "") << ev(i).real();
      sum.add("ndici.roots_of_7_53", os.str());
      const Eigen::Vector3d d = su.dist(1e9);
      const Eigen::Vector3d xs = ch07::ndic_steady_state(su, su.p, d, su.wcmd);
      sum.add(pre + "NDIC.offset_predicted_deg", ch07::ndic_offset_predicted(su, xs, d));
      sum.add(pre + "NDIC.offset_steady_state_solve_deg", xs(0) + su.p.kq * xs(1) - su.wcmd);
    }
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch07_missile: wrote %s/fig_7_{2..7}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch07_missile: %s\n", e.what());
  return 1;
}
