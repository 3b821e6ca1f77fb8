// Chapter 9 end to end: Figures 9.2-9.3 (scenario 1 of example (9.25), Table 9.1), 9.4-9.5
// (scenario 2, Table 9.2), 9.7-9.8 (example (9.26): FTDO-NTSMC, NTSMC, DO-LSMC, I-SMC), and
// the extension (9.43) for matched plus mismatched disturbances (no book figure). Every run is
// the sampled-data loop (Ts = 1 ms, ZOH; what a target runs): the reference of the figures.
// Usage: ch09_sliding_mode [--out DIR]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch09.hpp"

namespace {

struct Row {
  std::string method;
  const ch09::Trace* tr;
};

std::string num(double v, int prec = 4) {
  if (std::isinf(v)) return "not settled";
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

/// Summary lines and one Markdown table for the runs of one scenario.
void table(dobc::sim::Summary& sum, std::ofstream& md, const std::string& key,
           const std::string& caption, const std::vector<Row>& rows, double t_d, double t_ss) {
  md << "\n" << caption << "\n\n"
     << "| method | settling time after the disturbance [s] (band abs(x1) <= 0.02) | "
        "steady-state max abs(x1) | total variation of u | TV of u per second | "
        "peak-to-peak u in steady state | max abs(u) |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const ch09::Metrics m = ch09::metrics(*r.tr, t_d, t_ss);
    const std::string k = key + "." + r.method;
    sum.add(k + ".settling_time", m.settle);
    sum.add(k + ".steady_state_abs_x1", m.ss_x1);
    sum.add(k + ".total_variation_u", m.tv_u);
    sum.add(k + ".max_abs_u", m.max_u);
    sum.add(k + ".total_variation_u_per_s", m.tv_rate);
    sum.add(k + ".steady_state_peak_to_peak_u", m.ptp_u);
    md << "| " << r.method << " | " << num(m.settle) << " | " << num(m.ss_x1, 3) << " | "
       << num(m.tv_u, 5) << " | " << num(m.tv_rate, 4) << " | " << num(m.ptp_u, 3) << " | "
       << num(m.max_u) << " |\n";
  }
}

// the .meta of a figure with its panel labels
void meta(const std::string& path, const std::string& title,
          const std::vector<std::pair<std::string, std::string>>& labels) {
  std::string lines;
  for (const auto& l : labels) lines += "ylabel." + l.first + " = " + l.second + "\n";
  dobc::sim::write_meta(path, title, lines);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch09_sliding_mode");
  const ch09::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels",
          "FOUND: system (9.1)/(9.26), SMC c = 5, k = 3 (1), I-SMC c1 = 5, c2 = 6, k = 3 (1), "
          "the scenarios and disturbances. PROPOSED: a(x) = -2 x1 - x2 + e^x1, b = 1, DOB-SMC "
          "c = 5, l = 6, k = 3 (1), NTSMC/FTDO-NTSMC beta = 1, p/q = 5/3, k = 3, alpha = 0.5, "
          "FTDO (3, 1.5, 1.1), L = 10, Ts = 1 ms");
  sum.add("reference_form", "sampled-data (ZOH, Ts = 1 ms, 4 RK4 plant sub-steps per sample)");
  std::ofstream md(dir + "/tables.md");
  md << "Chapter 9 summary tables (written by ch09_sliding_mode; sampled-data runs, Ts = 1 ms)\n";

  // ---- scenario 1: Figures 9.2, 9.3 (Table 9.1) ------------------------------------------
  const ch09::Scenario s1 = ch09::scenario1();
  const ch09::Runs925 r1 = ch09::run_925(su, s1);
  {
    dobc::sim::Log f2{"x1_DOB-SMC", "x1_I-SMC", "x1_SMC", "x2_DOB-SMC", "x2_I-SMC", "x2_SMC"};
    dobc::sim::Log f3{"DOB-SMC_u", "SMC_u", "I-SMC_u"};
    const auto& t = r1.smc.log.time();
    for (std::size_t i = 0; i < t.size(); ++i) {
      f2.record(t[i], {r1.dobsmc.log.column("x1")[i], r1.ismc.log.column("x1")[i],
                       r1.smc.log.column("x1")[i], r1.dobsmc.log.column("x2")[i],
                       r1.ismc.log.column("x2")[i], r1.smc.log.column("x2")[i]});
      f3.record(t[i], {r1.dobsmc.log.column("u")[i], r1.smc.log.column("u")[i],
                       r1.ismc.log.column("u")[i]});
    }
    dobc::sim::write_csv(dir + "/fig_9_2.csv", f2);
    dobc::sim::write_csv(dir + "/fig_9_3.csv", f3);
    meta(dir + "/fig_9_2.meta", "Figure 9.2: states, x(0) = [-1, 1], d = 0.5 from 6 s (Table 9.1)",
         {{"x1", "State, x1"}, {"x2", "State, x2"}});
    meta(dir + "/fig_9_3.meta", "Figure 9.3: control, scenario 1 (k = 3)",
         {{"DOB-SMC", "DOB-SMC: control, u"}, {"SMC", "SMC: control, u"},
          {"I-SMC", "I-SMC: control, u"}});
    table(sum, md, "scenario1", "Scenario 1 (Table 9.1 gains, k = 3; x(0) = [-1, 1], d = 0.5 from 6 s; steady state over 9-10 s)",
          {{"DOB-SMC", &r1.dobsmc}, {"I-SMC", &r1.ismc}, {"SMC", &r1.smc}}, s1.t_d, 9.0);
    sum.add("scenario1.SMC.sliding_offset_closed_form_d_over_c", s1.d / su.c);
    sum.add("scenario1.max_abs_x1_DOB-SMC_minus_SMC_before_6s",
            ch09::max_diff_before(r1.dobsmc, r1.smc, "x1", s1.t_d));
  }

  // ---- scenario 2: Figures 9.4, 9.5 (Table 9.2) ------------------------------------------
  const ch09::Scenario s2 = ch09::scenario2();
  const ch09::Runs925 r2 = ch09::run_925(su, s2);
  {
    dobc::sim::Log f4{"x1_DOB-SMC", "x1_I-SMC", "x1_SMC", "x2_DOB-SMC", "x2_I-SMC", "x2_SMC"};
    dobc::sim::Log f5{"u_DOB-SMC", "u_I-SMC", "u_SMC"};
    const auto& t = r2.smc.log.time();
    for (std::size_t i = 0; i < t.size(); ++i) {
      f4.record(t[i], {r2.dobsmc.log.column("x1")[i], r2.ismc.log.column("x1")[i],
                       r2.smc.log.column("x1")[i], r2.dobsmc.log.column("x2")[i],
                       r2.ismc.log.column("x2")[i], r2.smc.log.column("x2")[i]});
      f5.record(t[i], {r2.dobsmc.log.column("u")[i], r2.ismc.log.column("u")[i],
                       r2.smc.log.column("u")[i]});
    }
    dobc::sim::write_csv(dir + "/fig_9_4.csv", f4);
    dobc::sim::write_csv(dir + "/fig_9_5.csv", f5);
    meta(dir + "/fig_9_4.meta", "Figure 9.4: states, x(0) = 0, d = -0.5 from 2 s (Table 9.2, k = 1)",
         {{"x1", "State, x1"}, {"x2", "State, x2"}});
    meta(dir + "/fig_9_5.meta", "Figure 9.5: control, scenario 2 (k = 1)", {{"u", "Control, u"}});
    // the gain SMC and I-SMC need to reject d = -0.5 (k > c |d| = 2.5): k = 3 on scenario 2
    const auto d = dobc::signals::step(s2.t_d, s2.d);
    const ch09::Trace smc3 = ch09::run_sampled<ch09::Plant1>(su, ch09::smc(su, 3.0), d, s2.x0, s2.T);
    const ch09::Trace ismc3 = ch09::run_sampled<ch09::Plant1>(su, ch09::ismc(su, 3.0), d, s2.x0, s2.T);
    table(sum, md, "scenario2", "Scenario 2 (Table 9.2 gains, k = 1; x(0) = 0, d = -0.5 from 2 s; steady state over 5-6 s), with SMC and I-SMC also at k = 3 (the smallest tabulated gain above c|d| = 2.5 that they need)",
          {{"DOB-SMC", &r2.dobsmc}, {"I-SMC", &r2.ismc}, {"SMC", &r2.smc},
           {"I-SMC_k3", &ismc3}, {"SMC_k3", &smc3}},
          s2.t_d, 5.0);
    // k = 1 < c|d|: SMC leaves the surface for good; then x2 -> k/c and x1' -> k/c + d
    sum.add("scenario2.SMC.x1_drift_rate_closed_form_k_over_c_plus_d", s2.k / su.c + s2.d);
    // I-SMC off its surface: x2 -> -d, x1 -> (k - c1 (-d)) / c2
    sum.add("scenario2.I-SMC.offset_closed_form", (s2.k + su.c1 * s2.d) / su.c2);
  }

  // ---- Figures 9.7, 9.8: example (9.26) ----------------------------------------------------
  const ch09::Runs926 r3 = ch09::run_926(su);
  {
    dobc::sim::Log f7{"x1_FTDO-NTSMC", "x1_NTSMC", "x1_DO-LSMC", "x1_I-SMC",
                      "x2_FTDO-NTSMC", "x2_NTSMC", "x2_DO-LSMC", "x2_I-SMC"};
    dobc::sim::Log f8{"FTDO-NTSMC_u", "NTSMC_u", "DO-LSMC_u", "I-SMC_u"};
    const auto& t = r3.ntsmc.log.time();
    for (std::size_t i = 0; i < t.size(); ++i) {
      f7.record(t[i], {r3.ftdo_ntsmc.log.column("x1")[i], r3.ntsmc.log.column("x1")[i],
                       r3.dolsmc.log.column("x1")[i], r3.ismc.log.column("x1")[i],
                       r3.ftdo_ntsmc.log.column("x2")[i], r3.ntsmc.log.column("x2")[i],
                       r3.dolsmc.log.column("x2")[i], r3.ismc.log.column("x2")[i]});
      f8.record(t[i], {r3.ftdo_ntsmc.log.column("u")[i], r3.ntsmc.log.column("u")[i],
                       r3.dolsmc.log.column("u")[i], r3.ismc.log.column("u")[i]});
    }
    dobc::sim::write_csv(dir + "/fig_9_7.csv", f7);
    dobc::sim::write_csv(dir + "/fig_9_8.csv", f8);
    meta(dir + "/fig_9_7.meta",
         "Figure 9.7: states of (9.26), d = 0 / 0.6 / 0.6 + 0.2 sin 2 pi t from 5 s / 10 s",
         {{"x1", "State, x1"}, {"x2", "State, x2"}});
    meta(dir + "/fig_9_8.meta", "Figure 9.8: control of (9.26)",
         {{"FTDO-NTSMC", "FTDO-NTSMC: u"}, {"NTSMC", "NTSMC: u"}, {"DO-LSMC", "DO-LSMC: u"},
          {"I-SMC", "I-SMC: u"}});
    table(sum, md, "fig9_7", "Example (9.26) (Figures 9.7-9.8; settling after the step at 5 s; steady state = max |x1| over 12-15 s, under the harmonic disturbance)",
          {{"FTDO-NTSMC", &r3.ftdo_ntsmc}, {"NTSMC", &r3.ntsmc}, {"DO-LSMC", &r3.dolsmc},
           {"I-SMC", &r3.ismc}},
          5.0, 12.0);
    sum.add("fig9_7.max_abs_x1_FTDO-NTSMC_minus_NTSMC_before_5s",
            ch09::max_diff_before(r3.ftdo_ntsmc, r3.ntsmc, "x1", 5.0));
    // the (9.43) extension with a matched step d0 = 0.5 from 5 s as well (no book figure)
    ch09::Dist926 dm;
    dm.d0_amp = 0.5;
    const ch09::Trace m43 = ch09::run_sampled<ch09::Plant2>(su, ch09::ftdo_ntsmc_matched(su), dm,
                                                            ch09::x0_926(), 15.0);
    const ch09::Trace m34 = ch09::run_sampled<ch09::Plant2>(su, ch09::ftdo_ntsmc(su), dm,
                                                            ch09::x0_926(), 15.0);
    table(sum, md, "eq9_43", "Extension (9.43): the disturbances of Fig. 9.7 plus a matched d0 = 0.5 from 5 s (no book figure)",
          {{"FTDO-NTSMC_(9.43)", &m43}, {"FTDO-NTSMC_(9.34)", &m34}}, 5.0, 12.0);
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch09_sliding_mode: wrote %s/{fig_9_2,fig_9_3,fig_9_4,fig_9_5,fig_9_7,fig_9_8}.csv, "
              "summary.txt and tables.md\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch09_sliding_mode: %s\n", e.what());
  return 1;
}
