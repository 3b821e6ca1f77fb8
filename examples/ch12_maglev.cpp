// Chapter 12 end to end: the nonlinear MAGLEV suspension (12.1)-(12.5) under DOBC (DO (12.19),
// L = 40 I3, law (12.20)), LQR+I and LQR. Figure 12.3 (track input), 12.4-12.5 (track input at
// t = 0), 12.6 (load 1000 -> 1400 kg), 12.7-12.8 (load variation, track input at 15 s).
// Usage: ch12_maglev [--out DIR]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch12.hpp"

namespace {
std::string row(const Eigen::RowVectorXd& v, int prec = 6) {
  std::ostringstream os;
  os.precision(prec);
  os << "[";
  for (Eigen::Index j = 0; j < v.size(); ++j) os << (j ? " " : "") << v(j);
  os << "]";
  return os.str();
}
const char* yes(bool b) { return b ? "yes" : "no"; }

// legend names of the columns (book legend: DOBC, LQR + I, LQR)
const char* legend(ch12::Method m) {
  return m == ch12::Method::dobc ? "DOBC" : (m == ch12::Method::lqri ? "LQR+I" : "LQR");
}

// one figure of two panels from the three runs: column `a` as panel pa, column `b` as panel
// pb, every `every`-th record up to t_max; a run that stopped early is padded with NaN
void write_pair(const std::string& path, const ch12::Trace (&tr)[3], const char* a,
                const char* pa, const char* b, const char* pb, std::size_t every, double t_max) {
  std::vector<std::string> names;
  for (const char* p : {pa, pb})
    for (ch12::Method m : ch12::methods) names.push_back(std::string(p) + "_" + legend(m));
  dobc::sim::Log fig(names);
  const auto& t = tr[0].log.time();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < t.size() && t[k] <= t_max + 1e-9; k += every) {
    std::vector<double> v;
    for (const char* c : {a, b})
      for (int j = 0; j < 3; ++j)
        v.push_back(k < tr[j].log.rows() ? tr[j].log.column(c)[k] : nan);
    fig.record(t[k], v);
  }
  dobc::sim::write_csv(path, fig);
}

void add_metrics(dobc::sim::Summary& sum, const std::string& pre, const ch12::Trace& tr,
                 const ch12::Metrics& m) {
  sum.add(pre + ".peak_gap_m", m.peak_gap);
  if (std::isinf(m.settling_time)) sum.add(pre + ".settling_time_0.5mm_s", "not settled");
  else sum.add(pre + ".settling_time_0.5mm_s", m.settling_time);
  sum.add(pre + ".peak_voltage_V", m.peak_voltage);
  if (tr.ok) sum.add(pre + ".steady_gap_offset_m", m.steady_offset);
  else sum.add(pre + ".steady_gap_offset_m", "none (air gap closed at t = " + std::to_string(tr.t_end) + " s)");
  sum.add(pre + ".meets.max_gap_7.5mm", yes(m.peak_gap <= ch12::Constraints{}.max_gap));
  sum.add(pre + ".meets.settling_3s", yes(ch12::meets_settling(m)));
  sum.add(pre + ".meets.max_voltage_300V", yes(ch12::meets_voltage(m)));
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch12_maglev");
  const ch12::Setup su;
  const ch12::Gains g = ch12::design_gains(su.p);
  dobc::sim::Summary sum;
  sum.add("labels", "Table 12.1/12.2, track input (15 m/s, 5 %), load 1000 -> 1400 kg with the "
                    "track input at 15 s, Q = I3, R = 0.1, L = 40 I3, q_i = 1e9: FOUND (book and "
                    "Castillo's script). Kx, Kd, ki: VERIFIED. PROPOSED: linear load ramp over "
                    "0..10 s, the Constraints table (lost in the book), x(0) = 0, d_hat(0) = 0, "
                    "RK4 h = 1e-4 s");
  sum.add("gains.Kx", row(g.Kx));
  sum.add("gains.Kx_book", "[-61 591 40061]");
  sum.add("gains.Kd", row(g.Kd));
  sum.add("gains.Kd_book", "[-2.1 36.0 742.2]");
  sum.add("gains.ki", g.ki);
  sum.add("gains.ki_book", -1.0e5);
  sum.add("gains.Kx_lqri_state_part", row(g.Kxi));
  sum.add("gains.L", "40 I3");
  const ch12::Constraints cons;
  sum.add("constraints.max_gap_m", cons.max_gap);
  sum.add("constraints.max_settling_s", cons.max_settling);
  sum.add("constraints.max_voltage_V", cons.max_voltage);
  sum.add("constraints.rms_rows", "not evaluated (need the random track input, not in the book's chapter)");

  // Figure 12.3: the track input
  {
    const dobc::plants::MaglevTrackInput tr = dobc::plants::maglev_track_input();
    dobc::sim::Log fig{"track_velocity", "track_acceleration"};
    for (int k = 0; k <= 6000; ++k) {
      const double t = 1e-3 * k;
      fig.record(t, {tr(t), tr.acceleration(t)});
    }
    dobc::sim::write_csv(dir + "/fig_12_3.csv", fig);
    dobc::sim::write_meta(dir + "/fig_12_3.meta",
         "Figure 12.3: track input, 15 m/s and 5 % gradient (d = rail velocity, m/s; "
         "acceleration, m/s^2)",
         "ylabel.track = Track input\nylim.track = 0, 2.5\n");
    sum.add("fig12_3.rail_velocity_end_m_per_s", tr(6.0));
    sum.add("fig12_3.rail_position_at_2s_m", tr.position(2.0));
  }

  // Figures 12.4, 12.5: track input at t = 0 (run 0..10 s, figures 0..6 s)
  {
    const ch12::Scenario sc = ch12::track_scenario(10.0);
    const ch12::Trace tr[3] = {ch12::run(su, ch12::Method::dobc, sc, g),
                               ch12::run(su, ch12::Method::lqri, sc, g),
                               ch12::run(su, ch12::Method::lqr, sc, g)};
    write_pair(dir + "/fig_12_4.csv", tr, "gap", "gap", "u", "voltage", 1, 6.0);
    dobc::sim::write_meta(dir + "/fig_12_4.meta",
         "Figure 12.4: track input, (a) air gap zt - z, (b) coil voltage uc",
         "ylabel.gap = Airgap (m)\nylabel.voltage = The voltage (V)\n"
         "ylim.gap = -0.001, 0.007\nylim.voltage = -10, 50\n");
    write_pair(dir + "/fig_12_5.csv", tr, "i", "current", "zdot", "velocity", 1, 6.0);
    dobc::sim::write_meta(dir + "/fig_12_5.meta",
         "Figure 12.5: track input, (a) current i, (b) electromagnet vertical velocity",
         "ylabel.current = Current (A)\nylabel.velocity = Vertical velocity (m/s)\n"
         "ylim.current = -1, 5\nylim.velocity = 0, 0.8\n");
    for (int j = 0; j < 3; ++j)
      add_metrics(sum, std::string("fig12_4.") + ch12::name(ch12::methods[j]), tr[j],
                  ch12::metrics(tr[j], sc.track_t0));
    const ch12::V3 xss = ch12::lqr_steady_state(g, 0.75, su.p);
    sum.add("fig12_4.LQR.gap_offset_predicted_m", xss(2));  // -C (A + Bu Kx)^-1 Bd 0.75
    sum.add("fig12_4.DOBC.gap_max_abs_after_7s_m",
            [&] {
              double m = 0.0;
              for (std::size_t k = 0; k < tr[0].log.rows(); ++k)
                if (tr[0].log.time()[k] >= 7.0) m = std::max(m, std::abs(tr[0].log.column("gap")[k]));
              return m;
            }());
    sum.add("fig12_4.DOBC.d_hat_end", row(Eigen::RowVector3d(tr[0].log.column("dhat1").back(),
                                                             tr[0].log.column("dhat2").back(),
                                                             tr[0].log.column("dhat3").back())));
  }

  // Figures 12.6-12.8: load variation 1000 -> 1400 kg, track input at 15 s, 0..20 s
  {
    const ch12::Scenario sc = ch12::load_scenario();
    const ch12::Trace tr[3] = {ch12::run(su, ch12::Method::dobc, sc, g),
                               ch12::run(su, ch12::Method::lqri, sc, g),
                               ch12::run(su, ch12::Method::lqr, sc, g)};
    {
      dobc::sim::Log fig{"mass"};
      for (std::size_t k = 0; k < tr[0].log.rows(); k += 5)
        fig.record(tr[0].log.time()[k], {tr[0].log.column("mass")[k]});
      dobc::sim::write_csv(dir + "/fig_12_6.csv", fig);
      dobc::sim::write_meta(dir + "/fig_12_6.meta", "Figure 12.6: load variation (PROPOSED linear ramp)",
           "ylabel.mass = Mass, kg\nylim.mass = 1000, 1500\n");
    }
    write_pair(dir + "/fig_12_7.csv", tr, "gap", "gap", "u", "voltage", 5, 20.0);
    dobc::sim::write_meta(dir + "/fig_12_7.meta",
         "Figure 12.7: load variation, (a) air gap zt - z, (b) coil voltage uc",
         "ylabel.gap = Airgap (m)\nylabel.voltage = The voltage (V)\n"
         "ylim.gap = -0.001, 0.007\nylim.voltage = -10, 70\n");
    write_pair(dir + "/fig_12_8.csv", tr, "i", "current", "zdot", "velocity", 5, 20.0);
    dobc::sim::write_meta(dir + "/fig_12_8.meta",
         "Figure 12.8: load variation, (a) current i, (b) electromagnet vertical velocity",
         "ylabel.current = Current (A)\nylabel.velocity = Vertical velocity (m/s)\n"
         "ylim.current = -1, 7\nylim.velocity = -0.1, 0.8\n");
    for (int j = 0; j < 3; ++j)
      add_metrics(sum, std::string("fig12_7.") + ch12::name(ch12::methods[j]), tr[j],
                  ch12::metrics(tr[j], sc.track_t0));
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch12_maglev: wrote %s/fig_12_{3..8}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch12_maglev: %s\n", e.what());
  return 1;
}
