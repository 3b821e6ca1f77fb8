// Chapter 10 end to end: the level tank under the MPC / PI cascade (Figure 10.4), DMC against
// DOB-MPC: Figures 10.5-10.6 (simulation: disturbance inflow) and 10.7-10.8 (the experiment's
// set-point step, simulated on a mismatched tank; time in seconds).
// Usage: ch10_level_tank [--out DIR]
#include <cstdio>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch10.hpp"

namespace {
// every `every`-th sample of two runs, time scaled by `tscale`
void write_pair(const std::string& path, const std::string& a_name, const std::vector<double>& a,
                const std::string& b_name, const std::vector<double>& b,
                const std::vector<double>& t, double tscale, std::size_t every) {
  dobc::sim::Log log{a_name, b_name};
  for (std::size_t k = 0; k < t.size(); k += every) log.record(tscale * t[k], {a[k], b[k]});
  dobc::sim::write_csv(path, log);
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch10_level_tank");
  const ch10::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels", "model (10.29) 9.98 e^{-1.8s}/(11.965 s + 1) (gain read per 10 L/h), "
                    "Q = 1/(0.3 s + 1), P = 8, M = 1, Ts = 1/6 min, We = I, Wu = 1: FOUND. "
                    "PROPOSED: horizon after the dead time (offset 10), N = 600, inner PI kp = 1, "
                    "Ti = 0.1 min at 1 s (Ts/10), valve lag 0.05 min, valve in [0, 400] L/h, disturbance "
                    "+80 L/h at 20 min; experiment: set-point 327 -> 360 mm, +20 L/h at 4 min, "
                    "tank gain +15 %; the DOB and DMC are fed the measured flow");
  const ch10::Plant nominal;
  // Figures 10.5-10.6
  {
    const ch10::Run mpc = ch10::run_simulation(su, ch10::make_mpc_loop(su));
    const ch10::Run dob = ch10::run_simulation(su, ch10::make_dob_mpc_loop(su));
    write_pair(dir + "/fig_10_5.csv", "level_DOB-MPC", dob.level, "level_MPC", mpc.level, dob.t,
               1.0, 10);
    dobc::sim::write_meta(dir + "/fig_10_5.meta",
                          "Figure 10.5: tank level (simulation), inflow +80 L/h at 20 min",
                          "xlabel = Time, min\nylabel.level = Level, mm\nylim.level = 200, 450\n");
    write_pair(dir + "/fig_10_6.csv", "flow_DOB-MPC", dob.flow, "flow_MPC", mpc.flow, dob.t, 1.0,
               10);
    dobc::sim::write_meta(dir + "/fig_10_6.meta",
                          "Figure 10.6: input flow rate (simulation)",
                          "xlabel = Time, min\nylabel.flow = Flow rate, L/h\nylim.flow = 50, 300\n");
    const auto rm = ch10::rejection_metrics(mpc, nominal.p.h0, su.t_qd);
    const auto rd = ch10::rejection_metrics(dob, nominal.p.h0, su.t_qd);
    sum.add("fig10_5.peak_deviation_mm.MPC", rm.peak);
    sum.add("fig10_5.peak_deviation_mm.DOB-MPC", rd.peak);
    sum.add("fig10_5.IAE_mm_min.MPC", rm.iae);
    sum.add("fig10_5.IAE_mm_min.DOB-MPC", rd.iae);
    sum.add("fig10_5.settling_2pct_min.MPC", rm.settling);
    sum.add("fig10_5.settling_2pct_min.DOB-MPC", rd.settling);
    sum.add("fig10_5.final_error_mm.MPC", rm.final_error);
    sum.add("fig10_5.final_error_mm.DOB-MPC", rd.final_error);
  }
  // Figures 10.7-10.8 (experiment, simulated)
  {
    const ch10::Run mpc = ch10::run_experiment(su, ch10::make_mpc_loop(su));
    const ch10::Run dob = ch10::run_experiment(su, ch10::make_dob_mpc_loop(su));
    write_pair(dir + "/fig_10_7.csv", "level_DOB-MPC", dob.level, "level_MPC", mpc.level, dob.t,
               60.0, 1);
    dobc::sim::write_meta(dir + "/fig_10_7.meta",
                          "Figure 10.7: tank level (experiment, simulated)",
                          "xlabel = Time, sec\nylabel.level = Level, mm\nylim.level = 300, 440\n");
    write_pair(dir + "/fig_10_8.csv", "flow_DOB-MPC", dob.flow, "flow_MPC", mpc.flow, dob.t, 60.0,
               1);
    dobc::sim::write_meta(dir + "/fig_10_8.meta",
                          "Figure 10.8: input flow rate (experiment, simulated)",
                          "xlabel = Time, sec\nylabel.flow = Flow rate, L/h\nylim.flow = 0, 400\n");
    const auto sm = ch10::step_metrics(mpc, su.h_step, su.band),
               sd = ch10::step_metrics(dob, su.h_step, su.band);
    sum.add("fig10_7.overshoot_pct.MPC", sm.overshoot);
    sum.add("fig10_7.overshoot_pct.DOB-MPC", sd.overshoot);
    sum.add("fig10_7.overshoot_pct.book_experiment", "33 (MPC), 28 (DOB-MPC)");
    sum.add("fig10_7.settling_5pct_s.MPC", 60.0 * sm.settling);
    sum.add("fig10_7.settling_5pct_s.DOB-MPC", 60.0 * sd.settling);
    sum.add("fig10_7.settling_s.book_experiment", "540 (MPC), 190 (DOB-MPC)");
    sum.add("fig10_7.IAE_mm_min.MPC", sm.iae);
    sum.add("fig10_7.IAE_mm_min.DOB-MPC", sd.iae);
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch10_level_tank: wrote %s/{fig_10_5..fig_10_8}.csv and summary.txt\n", dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch10_level_tank: %s\n", e.what());
  return 1;
}
