// Chapter 10 end to end: the level tank under the MPC / PI cascade of Figure 10.4, from the
// scenario code of examples/ch10_level_tank.cpp.
//  - Figs 10.5-10.6 (simulation, disturbance inflow +80 L/h at 20 min): before the disturbance
//    the two loops sit at the operating point and coincide (d̂ = 0 there); after it both are
//    offset-free (DMC's output correction; the DOB with Q(0) = 1, (10.17)), and DOB-MPC rejects
//    the disturbance with a lower IAE (asserted < 0.5 x), a lower peak and a shorter settling
//    time; the valve command stays within [0, 400] L/h;
//  - Figs 10.7-10.8 (the experiment's set-point step, simulated on a tank with 15 % more gain,
//    inflow +20 L/h during the response): DOB-MPC has the smaller overshoot and the shorter
//    settling time, the book's ordering (28 % vs 33 %, 190 s vs 540 s in the experiment; the
//    simulated numbers are reported, not fitted);
//  - every curve inside the book's axis ranges (Figs 10.5: 200-450 mm, 10.6: 50-300 L/h,
//    10.7: 300-440 mm, 10.8: 0-400 L/h, extracted tick labels).
#include <cmath>
#include <cstdio>

#include "../examples/scenarios/ch10.hpp"
#include "support/check.hpp"
#include "support/axis_range.hpp"

namespace {
dobc::sim::Log as_log(const ch10::Run& a, const ch10::Run& b, bool level) {
  dobc::sim::Log log{"a", "b"};
  for (std::size_t k = 0; k < a.t.size(); ++k)
    log.record(a.t[k], {level ? a.level[k] : a.flow[k], level ? b.level[k] : b.flow[k]});
  return log;
}
}  // namespace

int main() {
  const ch10::Setup su;
  const ch10::Plant nominal;
  {
    const ch10::Run mpc = ch10::run_simulation(su, ch10::make_mpc_loop(su));
    const ch10::Run dob = ch10::run_simulation(su, ch10::make_dob_mpc_loop(su));
    CHECK(mpc.t.size() == dob.t.size() && mpc.t.size() == 12001);  // 200 min at 1 s
    double before = 0.0, valve_lo = 1e300, valve_hi = -1e300;
    for (std::size_t k = 0; k < mpc.t.size(); ++k) {
      if (mpc.t[k] < su.t_qd)
        before = std::max(before, std::max(std::abs(mpc.level[k] - dob.level[k]),
                                           std::abs(mpc.flow[k] - dob.flow[k])));
      valve_lo = std::min({valve_lo, mpc.valve[k], dob.valve[k]});
      valve_hi = std::max({valve_hi, mpc.valve[k], dob.valve[k]});
    }
    CHECK(before < 1e-9);
    CHECK(valve_lo >= su.v_min && valve_hi <= su.v_max);
    const auto rm = ch10::rejection_metrics(mpc, nominal.p.h0, su.t_qd);
    const auto rd = ch10::rejection_metrics(dob, nominal.p.h0, su.t_qd);
    std::printf("Fig 10.5: peak %.2f / %.2f mm, IAE %.1f / %.1f mm min, settling %.1f / %.1f min, "
                "final error %.1e / %.1e mm (MPC / DOB-MPC)\n",
                rm.peak, rd.peak, rm.iae, rd.iae, rm.settling, rd.settling, rm.final_error,
                rd.final_error);
    CHECK(std::abs(rm.final_error) < 1e-3 && std::abs(rd.final_error) < 1e-3);
    CHECK(rm.peak > 5.0);  // the disturbance does move the level
    CHECK(rd.iae < 0.5 * rm.iae);
    CHECK(rd.peak < rm.peak);
    CHECK(rd.settling < rm.settling);
    // the flow settles where the disturbance is cancelled: q = q0 - Qd
    CHECK_NEAR(mpc.flow.back(), nominal.p.q0 - su.qd, 1e-3);
    CHECK_NEAR(dob.flow.back(), nominal.p.q0 - su.qd, 1e-3);
    CHECK_AXIS_RANGE("Fig. 10.5 level", as_log(dob, mpc, true), 200.0, 450.0, "a", "b");
    CHECK_AXIS_RANGE("Fig. 10.6 flow", as_log(dob, mpc, false), 50.0, 300.0, "a", "b");
  }
  {
    const ch10::Run mpc = ch10::run_experiment(su, ch10::make_mpc_loop(su));
    const ch10::Run dob = ch10::run_experiment(su, ch10::make_dob_mpc_loop(su));
    const auto sm = ch10::step_metrics(mpc, su.h_step, su.band);
    const auto sd = ch10::step_metrics(dob, su.h_step, su.band);
    std::printf("Fig 10.7: overshoot %.1f / %.1f %%, settling (5 %%) %.0f / %.0f s (MPC / DOB-MPC; "
                "book experiment 33 / 28 %%, 540 / 190 s)\n",
                sm.overshoot, sd.overshoot, 60.0 * sm.settling, 60.0 * sd.settling);
    CHECK(sd.overshoot < sm.overshoot);
    CHECK(sd.settling < sm.settling);
    CHECK(sd.iae < sm.iae);
    CHECK_AXIS_RANGE("Fig. 10.7 level", as_log(dob, mpc, true), 300.0, 440.0, "a", "b");
    CHECK_AXIS_RANGE("Fig. 10.8 flow", as_log(dob, mpc, false), 0.0, 400.0, "a", "b");
  }
  return dobc_test::report("test_ch10");
}
