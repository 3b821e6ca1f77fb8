// Chapter 13 end to end: PMSM speed regulation, speed ESOC (ESO on the speed loop, PI current
// loops) against current ESOC (ESO also in the q-axis current loop), Figures 13.4-13.6 (load
// step at 0.1 s, 1000 rpm; also 500 and 1500 rpm) and the experiment scenarios of Figures
// 13.8-13.10 simulated (resistive load from 1 s), with the Table 13.1-like summary.
// Usage: ch13_pmsm [--out DIR]
#include <cstdio>
#include <fstream>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch13.hpp"

namespace {

void add_metrics(dobc::sim::Summary& sum, const std::string& key, const ch13::Metrics& mt) {
  sum.add(key + ".overshoot_rpm", mt.overshoot_rpm);
  sum.add(key + ".overshoot_percent", mt.overshoot_pct);
  sum.add(key + ".settling_time_2pct_s", mt.settling_time);
  sum.add(key + ".load_dip_rpm", mt.load_dip_rpm);
  sum.add(key + ".recovery_time_0.2pct_s", mt.recovery_time);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch13_pmsm");
  const ch13::Setup su;
  const ch13::Plant motor(su.motor);
  const double b = motor.b();
  dobc::sim::Summary sum;
  sum.add("labels", "kq = 25, pq = 870, k = 1.2, p = 330, id* = 0, references 1000/500/1500 rpm, "
                    "load at 0.1 s (simulation) / about 1 s (experiment): book (FOUND). PROPOSED: "
                    "motor np = 4, Rs = 2.875 Ohm, L = 1.8 mH, psi_f = 0.175 Wb, J = 0.8e-3 kg m^2, "
                    "B = 1e-3 N m s, i_max = 12 A, V_dc = 311 V (|u| <= V_dc/sqrt 3); d-axis PI kp = 25, "
                    "ki = 5000, q-axis PI of the speed ESOC kp = 15, ki = 3000 (reproduces the "
                    "book's ordering of the dips and overshoots at 1000 rpm), back-calculation "
                    "kt = 1/kp; current loop 20 kHz, speed loop 10 kHz; "
                    "TL = 2 N m step; experiment load T = c_r w, c_r = 2 N m per 1000 rpm, from 1 s");
  sum.add("b_rad_per_s2_per_A", b);  // b = 3 np psi_f / (2 J) of (13.7); plain key
  sum.add("voltage_limit_V", motor.voltage_limit());
  sum.add("rk4_substeps_per_sample", su.substeps);  // from tests/test_sundials_pmsm.cpp

  const ch13::Method methods[2] = {ch13::Method::speed_esoc, ch13::Method::current_esoc};
  const double rpms[3] = {1000.0, 500.0, 1500.0};
  ch13::Trace sim[3][2], exp[3][2];
  ch13::Metrics ms[3][2], me[3][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      sim[i][j] = ch13::run(su, methods[j], rpms[i]);
      exp[i][j] = ch13::run(su, methods[j], rpms[i], true);
      ms[i][j] = ch13::metrics(sim[i][j]);
      me[i][j] = ch13::metrics(exp[i][j]);
      const std::string r = std::to_string(static_cast<int>(rpms[i]));
      add_metrics(sum, std::string("simulation.") + ch13::name(methods[j]) + "." + r + "rpm", ms[i][j]);
      add_metrics(sum, std::string("experiment.") + ch13::name(methods[j]) + "." + r + "rpm", me[i][j]);
    }
  sum.add("book.experiment.load_dip_1000rpm.speed_esoc_rpm", 20.0);    // l.4969
  sum.add("book.experiment.load_dip_1000rpm.current_esoc_rpm", 13.25); // l.4970

  // Figure 13.4: iq, iq* (1000 rpm), every sample (50 us)
  {
    dobc::sim::Log fig{"speedESOC_iq", "speedESOC_iqref", "currentESOC_iq", "currentESOC_iqref"};
    const auto& s = sim[0][0].log;
    const auto& c = sim[0][1].log;
    for (std::size_t k = 0; k < s.rows(); ++k)
      fig.record(s.time()[k], {s.column("iq")[k], s.column("iq_ref")[k], c.column("iq")[k],
                               c.column("iq_ref")[k]});
    dobc::sim::write_csv(dir + "/fig_13_4.csv", fig);
    dobc::sim::write_meta(dir + "/fig_13_4.meta",
        "Figure 13.4: iq, iq* under speed ESOC and current ESOC, 1000 rpm, TL at 0.1 s",
        "ylabel.speedESOC = iq, iq* [A] (speed ESOC)\n"
        "ylabel.currentESOC = iq, iq* [A] (current ESOC)\n");
  }
  // Figure 13.5: speed (1000 rpm as in the book; 500 and 1500 rpm added)
  {
    dobc::sim::Log fig{"rpm1000_speedESOC", "rpm1000_currentESOC", "rpm500_speedESOC",
                       "rpm500_currentESOC", "rpm1500_speedESOC", "rpm1500_currentESOC"};
    const auto& t = sim[0][0].log.time();
    for (std::size_t k = 0; k < t.size(); ++k)
      fig.record(t[k], {sim[0][0].log.column("w_rpm")[k], sim[0][1].log.column("w_rpm")[k],
                        sim[1][0].log.column("w_rpm")[k], sim[1][1].log.column("w_rpm")[k],
                        sim[2][0].log.column("w_rpm")[k], sim[2][1].log.column("w_rpm")[k]});
    dobc::sim::write_csv(dir + "/fig_13_5.csv", fig);
    dobc::sim::write_meta(dir + "/fig_13_5.meta",
        "Figure 13.5: speed under speed ESOC and current ESOC, TL = 2 N m at 0.1 s",
        "ylabel.rpm1000 = Speed [rpm]\nylabel.rpm500 = Speed [rpm]\nylabel.rpm1500 = Speed [rpm]\n");
  }
  // Figure 13.6: lumped disturbances and estimates under current ESOC (1000 rpm), in the
  // book's sign: -a/b, -z2/b [A] and -aq, -z12 [A/s]
  {
    dobc::sim::Log fig{"a_actual", "a_z2", "aq_actual", "aq_z12"};
    const auto& c = sim[0][1].log;
    for (std::size_t k = 0; k < c.rows(); ++k)
      fig.record(c.time()[k], {-c.column("a")[k] / b, -c.column("z2")[k] / b, -c.column("aq")[k],
                               -c.column("z12")[k]});
    dobc::sim::write_csv(dir + "/fig_13_6.csv", fig);
    dobc::sim::write_meta(dir + "/fig_13_6.meta",
        "Figure 13.6: lumped disturbances and ESO estimates (current ESOC, 1000 rpm)",
        "ylabel.a = -a/b, -z2/b [A]\nylabel.aq = -aq, -z12 [A/s]\n");
  }
  // Figures 13.8-13.10: experiment scenarios, every 10th sample (0.5 ms)
  const char* fig_exp[3] = {"fig_13_8", "fig_13_9", "fig_13_10"};
  const char* fig_name[3] = {"13.8", "13.9", "13.10"};
  for (int i = 0; i < 3; ++i) {
    dobc::sim::Log fig{"speed_speedESOC", "speed_currentESOC", "iq_speedESOC", "iq_ref_speedESOC",
                       "iq_currentESOC", "iq_ref_currentESOC"};
    const auto& s = exp[i][0].log;
    const auto& c = exp[i][1].log;
    for (std::size_t k = 0; k < s.rows(); k += 10)
      fig.record(s.time()[k], {s.column("w_rpm")[k], c.column("w_rpm")[k], s.column("iq")[k],
                               s.column("iq_ref")[k], c.column("iq")[k], c.column("iq_ref")[k]});
    dobc::sim::write_csv(dir + "/" + fig_exp[i] + ".csv", fig);
    dobc::sim::write_meta(dir + "/" + fig_exp[i] + ".meta",
        std::string("Figure ") + fig_name[i] + " (experiment scenario simulated): " +
            std::to_string(static_cast<int>(rpms[i])) + " rpm, resistive load from 1 s",
        "ylabel.speed = Speed [rpm]\nylabel.iq = iq, iq* [A]\n");
  }
  sum.write(dir + "/summary.txt");

  // Table 13.1 (lost in the extracted book) as Markdown: the same numbers as summary.txt
  {
    std::ofstream md(dir + "/table_13_1.md");
    md << "| scenario | speed [rpm] | method | overshoot [rpm] | overshoot [%] | settling time "
          "(2 %) [ms] | load dip [rpm] | recovery time (0.2 %) [ms] | book load dip [rpm] |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    char buf[256];
    for (int sc = 0; sc < 2; ++sc)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 2; ++j) {
          const ch13::Metrics& mt = sc == 0 ? ms[i][j] : me[i][j];
          const char* book = (sc == 1 && i == 0) ? (j == 0 ? "20" : "13.25") : "–";
          std::snprintf(buf, sizeof buf, "| %s | %.0f | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %s |\n",
                        sc == 0 ? "simulation (TL = 2 N m step)" : "experiment (resistive load)",
                        rpms[i], j == 0 ? "speed ESOC" : "current ESOC", mt.overshoot_rpm,
                        mt.overshoot_pct, 1e3 * mt.settling_time, mt.load_dip_rpm,
                        1e3 * mt.recovery_time, book);
          md << buf;
        }
  }
  std::printf("ch13_pmsm: wrote %s/{fig_13_4,fig_13_5,fig_13_6,fig_13_8,fig_13_9,fig_13_10}.csv, "
              "summary.txt and table_13_1.md\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch13_pmsm: %s\n", e.what());
  return 1;
}
