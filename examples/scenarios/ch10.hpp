#pragma once
// Chapter 10 scenarios (shared by examples/ch10_level_tank.cpp and tests/test_ch10.cpp): the
// level tank (plants/level_tank.hpp) under the cascade of Figure 10.4 — an outer level
// controller (DMC, or DOB-MPC: DMC with the FOPDT DOB (10.15)-(10.30) as feed-forward) at the
// MPC period Ts = 1/6 min, giving the flow set-point of an inner PI flow loop with anti-windup
// at a ten times faster rate; valve command limited to [0, 400] L/h. Time in minutes.
//  - simulation (Figs 10.5, 10.6): nominal tank, disturbance inflow +80 L/h from 20 min;
//  - experiment simulated (Figs 10.7, 10.8; time axis in seconds): a level set-point step
//    327 -> 360 mm at t = 0 on a tank whose gain is 15 % above the model's (PROPOSED
//    "experimental" tank), with a disturbance inflow step of 20 L/h at 4 min.
// Values: docs/parameters.md (Chapter 10).
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/adapters.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/mpc/dmc.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/plants/level_tank.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch10 {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using Plant = dobc::plants::LevelTank;

struct Setup {
  // model (10.29) and DOB filter (10.30): FOUND (gain read per 10 L/h: plants/level_tank.hpp)
  double K = 0.998, T = 11.965, theta = 1.8, lambda = 0.3;
  // MPC (l.3541): P = 8, M = 1, Ts = 1/6 min, We = I, Wu = 1 (FOUND); Wu = 1 per (10 L/h)^2 is
  // 0.01 per (L/h)^2 with the input in L/h; the horizon counts after the dead time (PROPOSED:
  // offset 10 samples, see docs/mpc/dmc.md); model horizon N = 600 samples = 100 min (PROPOSED)
  int P = 8, M = 1, offset = 10, N = 600;
  double Ts = 1.0 / 6.0, We = 1.0, Wu = 0.01;
  // inner flow loop (PROPOSED): PI kp = 1, Ti = 0.1 min, back-calculation gain 10 /min, at
  // Ts_inner = Ts/10 (1/60 min = 1 s); valve command in [0, 400] L/h
  int inner_divider = 10;
  double kp = 1.0, Ti = 0.1, kt = 10.0, v_min = 0.0, v_max = 400.0;
  // simulation scenario (PROPOSED): disturbance inflow +80 L/h from 20 min, 200 min
  double qd = 80.0, t_qd = 20.0, t_end = 200.0;
  // experiment scenario (PROPOSED): set-point 327 -> 360 mm at 0, disturbance inflow +20 L/h
  // from 4 min, 700 s; the "experimental" tank's gain is 15 % above the model's (lag and dead
  // time as the model); settling band 5 % of the step
  double h_step = 360.0, qd_exp = 20.0, t_qd_exp = 4.0, t_end_exp = 700.0 / 60.0;
  double exp_gain = 1.15, exp_lag = 1.0, exp_theta = 1.8, band = 0.05;
  double Ts_inner() const { return Ts / inner_divider; }
};

// The controllers take the run-time scalar S (default double; float: the float loop of
// tests/test_float_mpc.cpp, designed in double and cast once).
template <class S = double>
dobc::Dmc<1, 1, S> make_dmc(const Setup& su) {
  dobc::DmcSettings s;
  s.P = su.P;
  s.M = su.M;
  s.horizon_offset = su.offset;
  // 1x1 weights built in dynamic size (assigning a fixed 1x1 temporary to the MatrixXd made
  // GCC 12 -O3 report a false -Warray-bounds on its vectorised copy)
  s.We = Eigen::MatrixXd::Constant(1, 1, su.We);
  s.Wu = Eigen::MatrixXd::Constant(1, 1, su.Wu);
  return dobc::Dmc<1, 1, S>(dobc::lti::step_response_model(
                                dobc::lti::make_tf({su.K}, {su.T, 1.0}, su.theta), su.Ts, su.N),
                            s);
}
template <class S = double>
dobc::FrequencyDob<1, 1, S> make_dob(const Setup& su, const Plant& nominal) {
  dobc::FrequencyDob<1, 1, S> dob = dobc::fopdt_dob<S>(su.K, su.T, su.theta, su.lambda, su.Ts);
  dob.set_operating_point(nominal.p.q0, nominal.p.h0);  // d̂ = 0 at the operating point
  return dob;
}
// the inner PI flow loop u = kp e + (kp/Ti) η (dobc::IntegralControl with a = 0), on channel 0,
// started at the operating point (η = q0 Ti / kp: the valve at q0)
template <class S = double>
auto make_inner(const Setup& su, const Plant& nominal) {
  using W1 = Eigen::Matrix<S, 1, 1>;
  dobc::IntegralControlOf<S> pi(su.kp / su.Ti, su.kp, 0.0, su.kt);
  pi.set_state(0.0, W1(static_cast<S>(nominal.p.q0 * su.Ti / su.kp)), W1(static_cast<S>(nominal.p.q0)));
  return dobc::on_channel<0, Eigen::Matrix<S, 2, 1>>(std::move(pi));
}
template <class Outer>
auto make_cascade_loop(const Setup& su, const Plant& nominal, Outer outer) {
  using S = typename Outer::Input::Scalar;
  using W1 = Eigen::Matrix<S, 1, 1>;
  auto c = dobc::Cascade<Outer, decltype(make_inner<S>(su, nominal))>(std::move(outer),
                                                                      make_inner<S>(su, nominal));
  c.set_inner_reference(W1(static_cast<S>(nominal.p.q0)));
  return dobc::make_loop(std::move(c), dobc::saturation(W1(static_cast<S>(su.v_min)),
                                                        W1(static_cast<S>(su.v_max))));
}
/// The baseline: DMC on the level (channel 1), every inner_divider-th sample; its past moves
/// are those of the measured flow (channel 0), which the valve limit may hold below the
/// set-point.
template <class S = double>
auto make_mpc_loop(const Setup& su) {
  const Plant nominal;
  return make_cascade_loop(
      su, nominal,
      dobc::decimated(dobc::on_channel_measured_input<1, 0, Eigen::Matrix<S, 2, 1>>(make_dmc<S>(su)),
                      su.inner_divider));
}
/// DOB-MPC: u = u_DMC - d̂ (10.23), the composite dobc::Dobc over the FOPDT DOB and DMC; the
/// DOB is fed the measured flow (Figure 10.4), DMC its share of it.
template <class S = double>
auto make_dob_mpc_loop(const Setup& su) {
  const Plant nominal;
  return make_cascade_loop(
      su, nominal,
      dobc::decimated(dobc::on_channel_measured_input<1, 0, Eigen::Matrix<S, 2, 1>>(
                          dobc::make_dobc(make_dob<S>(su, nominal), make_dmc<S>(su), -1.0)),
                      su.inner_divider));
}

struct Run {
  std::vector<double> t, level, flow, valve, setpoint;  // level as measured (after the dead time)
};
// noise_sigma: optional white measurement noise (flow, level) with the seed (tests/test_float_mpc.cpp:
// the loop's sensitivity to rounding-size errors); none by default
template <class LoopT, class Dist, class Ref>
Run run(const Plant& plant, LoopT loop, Dist dist, Ref ref, double t_end, const Setup& su,
        const V2& noise_sigma = V2::Zero(), std::uint64_t seed = 0) {
  auto sim = dobc::sim::simulate(plant, std::move(loop), std::move(dist), std::move(ref));
  sim.measurement_delay(V2(0.0, plant.p.theta));
  if (noise_sigma.cwiseAbs().maxCoeff() > 0.0) sim.measurement_noise(noise_sigma, seed);
  Run r;
  const double Ts = su.Ts_inner();
  sim.run_sampled(0.0, t_end, Ts, 4, plant.steady_state(plant.p.q0),
                  [&](const auto& s) {
                    r.t.push_back(s.t);
                    r.level.push_back(s.y_meas(1));
                    r.flow.push_back(s.y(0));
                    r.valve.push_back(s.u(0));
                    r.setpoint.push_back(s.r(0));
                  },
                  V1(plant.p.q0));
  return r;
}

/// Figures 10.5-10.6: nominal tank, disturbance inflow from t_qd, set-point h0.
template <class LoopT>
Run run_simulation(const Setup& su, LoopT loop, const V2& noise_sigma = V2::Zero(),
                   std::uint64_t seed = 0) {
  const Plant plant;
  return run(plant, std::move(loop), dobc::signals::step(su.t_qd, su.qd),
             dobc::signals::constant(plant.p.h0), su.t_end, su, noise_sigma, seed);
}
inline Plant experimental_tank(const Setup& su) {
  Plant::Params p;
  p.K *= su.exp_gain;
  p.T *= su.exp_lag;
  p.theta = su.exp_theta;
  return Plant(p);
}
/// Figures 10.7-10.8 (simulated): the "experimental" tank, set-point step and disturbance.
template <class LoopT>
Run run_experiment(const Setup& su, LoopT loop, const V2& noise_sigma = V2::Zero(),
                   std::uint64_t seed = 0) {
  const Plant plant = experimental_tank(su);
  return run(plant, std::move(loop), dobc::signals::step(su.t_qd_exp, su.qd_exp),
             dobc::signals::constant(su.h_step), su.t_end_exp, su, noise_sigma, seed);
}

/// Overshoot (%) and settling time (band: fraction of the step; in the run's time unit) of a
/// set-point response from the run's first level to `target`.
struct StepMetrics {
  double overshoot = 0.0, settling = 0.0, iae = 0.0;
};
inline StepMetrics step_metrics(const Run& r, double target, double band) {
  StepMetrics m;
  m.overshoot = dobc::sim::metrics::overshoot_percent(r.t, r.level, target);
  m.settling = dobc::sim::metrics::settling_time(r.t, r.level, target, band);
  std::vector<double> e(r.level.size());
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = r.level[k] - target;
  m.iae = dobc::sim::metrics::iae(r.t, e);
  return m;
}
/// Peak deviation from h0 and IAE after t_from (the disturbance-rejection numbers).
struct RejectionMetrics {
  double peak = 0.0, iae = 0.0, final_error = 0.0, settling = 0.0;
};
inline RejectionMetrics rejection_metrics(const Run& r, double h0, double t_from) {
  RejectionMetrics m;
  std::vector<double> t, e;
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (r.t[k] >= t_from) {
      t.push_back(r.t[k]);
      e.push_back(r.level[k] - h0);
      m.peak = std::max(m.peak, std::abs(r.level[k] - h0));
    }
  m.iae = dobc::sim::metrics::iae(t, e);
  m.final_error = e.back();
  // time after t_from until |e| stays within 2 % of the peak
  std::size_t k = e.size();
  while (k > 0 && std::abs(e[k - 1]) <= 0.02 * m.peak) --k;
  m.settling = (k == e.size() ? t.back() : t[k]) - t_from;
  return m;
}

}  // namespace ch10
