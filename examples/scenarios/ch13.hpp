#pragma once
// Chapter 13 scenarios (PMSM speed regulation), shared by the example binary
// examples/ch13_pmsm.cpp and the tests tests/test_ch13.cpp and tests/test_sundials_pmsm.cpp,
// so that the figures and the asserted numbers come from the same code.
//
// Book (FOUND, l.4962-4963): kq = 25, pq = 870, k = 1.2, p = 330; i_d* = 0; references 1000,
// 500 and 1500 rpm; load step at t = 0.1 s in the simulations (Figs. 13.4-13.6), load at about
// 1 s in the experiments (Figs. 13.8-13.10).
// PROPOSED (docs/parameters.md, Chapter 13): the motor (plants::PmsmParams), the PIs, the
// rates (current loop 20 kHz, speed loop 10 kHz), the simulated load TL = 2 N m, and the
// experiment's load: a resistive load T = c_r ω (generator into a resistor, Fig. 13.7) with
// c_r = 2 N m / (1000 rpm), switched on at 1 s; the motor starts at rest.
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/pmsm.hpp"
#include "dobc/plants/pmsm.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch13 {

using Plant = dobc::plants::Pmsm;
using V3 = Eigen::Vector3d;

enum class Method { speed_esoc, current_esoc };
inline const char* name(Method m) { return m == Method::speed_esoc ? "speed_esoc" : "current_esoc"; }

struct Setup {
  dobc::plants::PmsmParams motor;  // PROPOSED
  dobc::PmsmEsocGains gains;       // FOUND k, p, kq, pq; PROPOSED PIs and rates
  double TL = 2.0;                 // PROPOSED simulated load step [N m]
  double t_load = 0.1;             // FOUND (Figs. 13.4-13.6 windows [0.099, 0.103] s)
  double T_sim = 0.15;             // FOUND (Figs. 13.4-13.6 axes 0..0.15 s)
  double c_r = 2.0 / dobc::plants::rpm_to_rad_s(1000.0);  // PROPOSED resistive load [N m s]
  double t_r = 1.0;                // FOUND approximately (Fig. 13.8(c) from 1 s)
  double T_exp = 2.5;              // Figs. 13.8(c) / 13.9 / 13.10(b) axes up to 2-2.5 s
  // RK4 sub-steps per current-loop sample (h = Ts/substeps): chosen from the CVODE
  // measurement of tests/test_sundials_pmsm.cpp (docs/chapters/ch13.md, "Integrator step").
  int substeps = 1;
  double input_delay = 0.0;        // inverter dead time of (ud, uq) [s] (0: none)
};

/// Every sample of a run (speeds in rpm; a, z2 in rad/s^2; aq, z12 in A/s).
struct Trace {
  dobc::sim::Log log{"id", "iq", "w_rpm", "iq_ref", "ud", "uq", "u_norm", "TL",
                     "a", "z2", "aq", "z12"};
  double rpm_ref = 0.0;
  double t_load = 0.0;
};

/// The motor of a scenario: `experiment` adds the resistive load from t_r.
inline Plant plant(const Setup& su, bool experiment) {
  dobc::plants::PmsmParams p = su.motor;
  if (experiment) {
    p.c_r = su.c_r;
    p.t_r = su.t_r;
  }
  return Plant(p);
}

template <class LoopT>
Trace run_loop(const Setup& su, const Plant& m, LoopT loop, double rpm, bool experiment,
               int substeps) {
  Trace tr;
  tr.rpm_ref = rpm;
  tr.t_load = experiment ? su.t_r : su.t_load;
  const double w_ref = dobc::plants::rpm_to_rad_s(rpm);
  const double TL = experiment ? 0.0 : su.TL;
  const double T = experiment ? su.T_exp : su.T_sim;
  auto sim = dobc::sim::simulate(m, std::move(loop), dobc::signals::step(su.t_load, TL),
                                 dobc::signals::constant(w_ref));
  if (su.input_delay > 0.0) sim.input_delay(su.input_delay);
  sim.run_sampled(0.0, T, su.gains.Ts, substeps, V3::Zero(), [&](const auto& s) {
    const auto& c = s.loop->controller();
    const double iq_ref = dobc::iq_reference(c);
    const auto& ze = dobc::speed_observer(c).state();
    const double tl = m.load_torque(s.t, s.x(2), s.d(0));
    double z12 = 0.0;
    if constexpr (std::is_same_v<LoopT, dobc::PmsmCurrentEsoc>) z12 = dobc::current_observer(c).state()(1);
    tr.log.record(s.t, {s.x(0), s.x(1), dobc::plants::rad_s_to_rpm(s.x(2)), iq_ref, s.u(0), s.u(1),
                        s.u.norm(), tl, m.lumped_speed_disturbance(s.t, s.x, iq_ref, s.d(0)),
                        ze(1), m.lumped_current_disturbance(s.x), z12});
  });
  return tr;
}

/// One run of `method` at `rpm`: the simulation scenario (load step TL at t_load, 0..T_sim)
/// or the experiment scenario (resistive load from t_r, 0..T_exp). The motor starts at rest.
inline Trace run(const Setup& su, Method method, double rpm, bool experiment = false,
                 int substeps = 0) {
  const Plant m = plant(su, experiment);
  const int n = substeps > 0 ? substeps : su.substeps;
  if (method == Method::speed_esoc)
    return run_loop(su, m, dobc::make_speed_esoc(m, su.gains), rpm, experiment, n);
  return run_loop(su, m, dobc::make_current_esoc(m, su.gains), rpm, experiment, n);
}

/// The Table 13.1-like figures of merit of a run (speeds in rpm, times in s).
struct Metrics {
  double overshoot_rpm = 0.0;    // max(ω - ω*) before the load
  double overshoot_pct = 0.0;    // the same in % of ω*
  double settling_time = 0.0;    // start-up: last entry into |ω - ω*| <= 2 % ω* before the load
  double load_dip_rpm = 0.0;     // max(ω* - ω) after the load
  double recovery_time = 0.0;    // from the load to the last entry into |ω - ω*| <= 0.2 % ω*
};
inline Metrics metrics(const Trace& tr) {
  const auto& t = tr.log.time();
  const auto& w = tr.log.column("w_rpm");
  Metrics mt;
  const double r = tr.rpm_ref;
  double last_out = 0.0, last_out_rec = tr.t_load;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double e = w[k] - r;
    if (t[k] < tr.t_load) {
      mt.overshoot_rpm = std::max(mt.overshoot_rpm, e);
      if (std::abs(e) > 0.02 * r) last_out = t[k];
    } else {
      mt.load_dip_rpm = std::max(mt.load_dip_rpm, -e);
      if (std::abs(e) > 0.002 * r) last_out_rec = t[k];
    }
  }
  mt.overshoot_pct = 100.0 * mt.overshoot_rpm / r;
  // the sample after the last one outside the band
  const double Ts = t[1] - t[0];
  mt.settling_time = last_out + Ts;
  mt.recovery_time = last_out_rec + Ts - tr.t_load;
  return mt;
}

/// Rows of `tr` with t in [t0, t1].
inline std::pair<std::size_t, std::size_t> window(const Trace& tr, double t0, double t1) {
  const auto& t = tr.log.time();
  std::size_t a = 0;
  while (a < t.size() && t[a] < t0 - 1e-12) ++a;
  std::size_t b = a;
  while (b < t.size() && t[b] <= t1 + 1e-12) ++b;
  return {a, b};
}

}  // namespace ch13
