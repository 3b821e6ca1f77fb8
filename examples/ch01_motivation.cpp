// Chapter 1 end to end: Figures 1.2 (high-gain control), 1.4 (integral control) and 1.6
// (DOBC vs integral vs high-gain) for system (1.1). Usage: ch01_motivation [--out DIR]
#include <algorithm>
#include <cstdio>
#include <string>

#include "dobc/sim/cli.hpp"
#include "dobc/sim/metrics.hpp"
#include "scenarios/ch01.hpp"

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch01_motivation");
  namespace met = dobc::sim::metrics;
  const ch01::Setup su;
  dobc::sim::Summary sum;
  sum.add("a", su.a);
  sum.add("yr", su.yr);
  sum.add("observer_gain_l", su.l);
  sum.add("labels", "a, yr, k, k0, k1, disturbance of Figs 1.4/1.6: book; Fig 1.2 d = 2 from "
                    "t = 0, k = 6 in Fig 1.6 and l = 10: PROPOSED");

  // Figure 1.2: high-gain control, k = 6, 20, 200, d = 2 from t = 0 (PROPOSED), 0..2 s.
  {
    auto d = dobc::signals::constant(2.0);
    dobc::sim::Log fig{"y_k6", "y_k20", "y_k200", "u_k6", "u_k20", "u_k200"};
    const double ks[3] = {6.0, 20.0, 200.0};
    ch01::Trace tr[3];
    for (int i = 0; i < 3; ++i) tr[i] = ch01::run_high_gain(su, ks[i], d, 2.0);
    const auto& t = tr[0].log.time();
    for (std::size_t r = 0; r < t.size(); r += 2)
      fig.record(t[r], {tr[0].log.column("y")[r], tr[1].log.column("y")[r],
                        tr[2].log.column("y")[r], tr[0].log.column("u")[r],
                        tr[1].log.column("u")[r], tr[2].log.column("u")[r]});
    dobc::sim::write_csv(dir + "/fig_1_2.csv", fig);
    for (int i = 0; i < 3; ++i) {
      const std::string k = std::to_string(static_cast<int>(ks[i]));
      const double e_end = su.yr - tr[i].log.column("y").back();
      sum.add("fig1_2.e_inf_sim.k" + k, e_end);
      sum.add("fig1_2.e_inf_1_9.k" + k, -2.0 / (su.a + ks[i]));  // (1.9)
      sum.add("fig1_2.u0.k" + k, tr[i].log.column("u").front());
    }
  }

  auto dist = ch01::book_disturbance();
  // Figure 1.4: integral control k0 = 6, k1 = 15, 0..50 s.
  const ch01::Trace pi = ch01::run_integral(su, 6.0, 15.0, dist, 50.0);
  {
    dobc::sim::Log fig{"y_integral", "u_integral", "d_disturbance"};
    const auto& t = pi.log.time();
    for (std::size_t r = 0; r < t.size(); r += 10)
      fig.record(t[r], {pi.log.column("y")[r], pi.log.column("u")[r], pi.log.column("d")[r]});
    dobc::sim::write_csv(dir + "/fig_1_4.csv", fig);
    sum.add("fig1_4.harmonic_amplitude_sim", ch01::half_peak_to_peak(pi.log, "y", 40.0, 50.0));
    sum.add("fig1_4.harmonic_amplitude_analytic",
            ch01::integral_harmonic_amplitude(su.a, 6.0, 15.0, 2.0, 1.0));
    sum.add("fig1_4.e_at_19.99s", su.yr - ch01::value_at(pi.log, "y", 19.99));
  }
  // Figure 1.6: DOBC vs integral vs high-gain (k = 6), 0..40 s.
  {
    const ch01::Trace ob = ch01::run_dobc(su, 6.0, dist, 40.0);
    const ch01::Trace hg = ch01::run_high_gain(su, 6.0, dist, 40.0);
    dobc::sim::Log fig{"y_DOBC", "y_integral", "y_highgain", "u_DOBC", "u_integral",
                       "u_highgain", "d_disturbance", "d_estimate"};
    const auto& t = ob.log.time();
    for (std::size_t r = 0; r < t.size(); r += 10)
      fig.record(t[r], {ob.log.column("y")[r], pi.log.column("y")[r], hg.log.column("y")[r],
                        ob.log.column("u")[r], pi.log.column("u")[r], hg.log.column("u")[r],
                        ob.log.column("d")[r], ob.log.column("dhat")[r]});
    dobc::sim::write_csv(dir + "/fig_1_6.csv", fig);
    sum.add("fig1_6.dobc_harmonic_amplitude_sim", ch01::half_peak_to_peak(ob.log, "y", 30.0, 40.0));
    sum.add("fig1_6.dobc_harmonic_amplitude_analytic",
            ch01::dobc_harmonic_amplitude(su.a, 6.0, su.l, 2.0, 1.0));
    sum.add("fig1_6.highgain_offset_step", su.yr - ch01::value_at(hg.log, "y", 19.99));
    // IAE of e_y over 0..40 s (the integral run is 50 s long: cut to the same window)
    dobc::sim::Log pi40{"y"};
    for (std::size_t r = 0; r < pi.log.rows() && pi.log.time()[r] <= 40.0 + 1e-9; ++r)
      pi40.record(pi.log.time()[r], {pi.log.column("y")[r]});
    sum.add("fig1_6.iae_dobc", met::iae(ob.log, "y", su.yr));
    sum.add("fig1_6.iae_integral", met::iae(pi40, "y", su.yr));
    sum.add("fig1_6.iae_highgain", met::iae(hg.log, "y", su.yr));
    // set-point overshoot of integral control (nominal phase, before the disturbance at 10 s)
    // and, separately, the peak deviation above y_r during the harmonic phase
    sum.add("fig1_6.setpoint_overshoot_percent_integral",
            met::overshoot_percent(pi40, "y", su.yr, 0.0, 10.0 - 1e-9));
    double peak = -1e300;
    for (std::size_t r = 0; r < pi40.rows(); ++r)
      if (pi40.time()[r] >= 20.0) peak = std::max(peak, pi40.column("y")[r]);
    sum.add("fig1_6.harmonic_peak_percent_integral", 100.0 * (peak - su.yr) / su.yr);
  }
  sum.write(dir + "/summary.txt");
  std::printf("ch01_motivation: wrote fig_1_2, fig_1_4, fig_1_6 and summary.txt to %s\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 1;
}
