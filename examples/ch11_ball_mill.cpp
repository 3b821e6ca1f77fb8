// Chapter 11 end to end: the ball-mill grinding circuit under the 2x2 DMC (MPC) and DOB-MPC
// (the same DMC with the two modified DOBs of Fig. 11.3 as feed-forward), Cases I-IV:
// Figures 11.6-11.8 (step disturbances, nominal and mismatch), 11.9-11.11 (sinusoidal ore
// hardness), Tables 11.2 / 11.3 (peak deviation and IAE of both outputs, Cases I / III).
// Usage: ch11_ball_mill [--out DIR]
#include <cstdio>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch11.hpp"

namespace {
void add_table(dobc::sim::Summary& sum, const std::string& key, const ch11::Run& mpc,
               const ch11::Run& dob) {
  const ch11::Metrics m1 = ch11::metrics(mpc.t, mpc.y1, 70.0), d1 = ch11::metrics(dob.t, dob.y1, 70.0);
  const ch11::Metrics m2 = ch11::metrics(mpc.t, mpc.y2, 150.0), d2 = ch11::metrics(dob.t, dob.y2, 150.0);
  sum.add(key + ".size.peak_pct200mesh.MPC", m1.peak);
  sum.add(key + ".size.peak_pct200mesh.DOB-MPC", d1.peak);
  sum.add(key + ".size.IAE.MPC", m1.iae);
  sum.add(key + ".size.IAE.DOB-MPC", d1.iae);
  sum.add(key + ".load.peak_t_h.MPC", m2.peak);
  sum.add(key + ".load.peak_t_h.DOB-MPC", d2.peak);
  sum.add(key + ".load.IAE.MPC", m2.iae);
  sum.add(key + ".load.IAE.DOB-MPC", d2.iae);
}
void write(const std::string& dir, const std::string& name, const dobc::sim::Log& log,
           const std::string& title, const std::string& meta) {
  dobc::sim::write_csv(dir + "/" + name + ".csv", log);
  dobc::sim::write_meta(dir + "/" + name + ".meta", title, "xlabel = Time, min\n" + meta);
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch11_ball_mill");
  const ch11::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels", "G11, G21, G22, H11..H22, P11, P21, P22, the constraints, the cases: FOUND. "
                    "PROPOSED: G12 = 0.26 e^{-1.5s}/(3s+1), P12 = 0.20 e^{-1.0s}/(4s+1), "
                    "operating point y* = (70, 150), u0 = (65, 45), disturbances as fractions "
                    "(0.2), DMC Ts = 0.5 min, P = 20, M = 2, We = I, Wu = 0.1 I, N = 80, rate "
                    "1 per sample, DOB lambda1 = 0.5 min, lambda2 = 4 min");
  const ch11::Pair step = ch11::run_pair(su, false), sine = ch11::run_pair(su, true);
  const ch11::Figures fs = ch11::figures(step), fw = ch11::figures(sine);
  write(dir, "fig_11_6", fs.outputs,
        "Figure 11.6: particle size and circulating load, step disturbances (Cases I, III)",
        "ylabel.size = Particle size, % -200 mesh\nylabel.load = Circulating load, t/h\n"
        "ylim.size = 69, 71\nylim.load = 147, 153\n");
  write(dir, "fig_11_7", fs.inputs, "Figure 11.7: fresh ore feed and dilution water (Cases I, III)",
        "ylabel.ore = Fresh ore feed rate, t/h\nylabel.water = Dilution water, m3/h\n"
        "ylim.ore = 60, 70\nylim.water = 43, 47\n");
  write(dir, "fig_11_8", fs.effects,
        "Figure 11.8: effects of the disturbances on the outputs and their DOB estimates K_ii d_hat_i "
        "(Cases I, III)",
        "ylabel.size = Effect on particle size\nylabel.load = Effect on circulating load\n"
        "ylim.size = -1.5, 1.0\n");
  write(dir, "fig_11_9", fw.outputs,
        "Figure 11.9: particle size and circulating load, sinusoidal ore hardness (Cases II, IV)",
        "ylabel.size = Particle size, % -200 mesh\nylabel.load = Circulating load, t/h\n"
        "ylim.size = 69, 71\nylim.load = 147, 153\n");
  write(dir, "fig_11_10", fw.inputs, "Figure 11.10: fresh ore feed and dilution water (Cases II, IV)",
        "ylabel.ore = Fresh ore feed rate, t/h\nylabel.water = Dilution water, m3/h\n"
        "ylim.ore = 61, 69\nylim.water = 43, 47\n");
  write(dir, "fig_11_11", fw.effects,
        "Figure 11.11: effects of the sinusoidal disturbance and their DOB estimates (Cases II, IV)",
        "ylabel.size = Effect on particle size\nylabel.load = Effect on circulating load\n"
        "ylim.size = -1.5, 1.5\nylim.load = -6, 6\n");
  add_table(sum, "table11_2_caseI", step.mpc_nom, step.dob_nom);
  add_table(sum, "table11_3_caseIII", step.mpc_mis, step.dob_mis);
  add_table(sum, "caseII", sine.mpc_nom, sine.dob_nom);
  add_table(sum, "caseIV", sine.mpc_mis, sine.dob_mis);
  sum.add("tables.book", "Tables 11.2 / 11.3: numbers not in the text; DOB-MPC smaller peak and IAE "
                         "on both outputs");
  sum.write(dir + "/summary.txt");
  std::printf("ch11_ball_mill: wrote %s/{fig_11_6..fig_11_11}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch11_ball_mill: %s\n", e.what());
  return 1;
}
