#pragma once
// Chapter 12 scenarios (MAGLEV suspension), shared by the example binary
// examples/ch12_maglev.cpp and the test tests/test_ch12.cpp, so that the figures and the
// asserted numbers come from the same code.
//
// Values (docs/parameters.md item a):
//   FOUND: Table 12.1/12.2 (plants/maglev.hpp), the track input of Fig. 12.3 (rail
//          acceleration trapezoid, 15 m/s x 5 % = 0.75 m/s), load 1000 -> 1400 kg, track
//          input at 15 s in the load test (book l.4512-4520), LQR Q = I3, R = 0.1 (12.31),
//          DO gain L = 40 I3 (12.32), LQR+I q_i = 1e9 (l.4419).
//   VERIFIED: Kx, Kd (12.26) and ki recomputed from these (test_design_lqr,
//          test_design_compensation, and here).
//   PROPOSED: the load ramp shape (linear 0 -> 10 s, then held), the "Constraints" table
//          (lost; values in parameters.md), x(0) = 0 and d_hat(0) = 0 (the suspension at its
//          operating point), RK4 step h = 1e-4 s.
// The controller always keeps the nominal linear model (Ms = 1000 kg).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/maglev.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"

namespace ch12 {

namespace pl = dobc::plants;
using V3 = Eigen::Vector3d;
using R3 = Eigen::RowVector3d;

/// The gains of Section 12.4, designed on the nominal linear model (12.12)-(12.17).
struct Gains {
  R3 Kx;              ///< LQR, Q = I3, R = 0.1, u = Kx x (book: [-61 591 40061])
  R3 Kd;              ///< (12.26) with Bld = I3 (book: [-2.1 36.0 742.2])
  Eigen::Matrix3d L;  ///< DO (12.19) gain, 40 I3 (12.32)
  R3 Kxi;             ///< LQR+I state part, Q = diag(1, 1, 1, 1e9), R = 0.1
  double ki = 0.0;    ///< LQR+I integral gain (book: -1.0e5)
};

inline Gains design_gains(const pl::MaglevParams& p = pl::MaglevParams{}, double l = 40.0,
                          double qi = 1e9) {
  namespace dd = dobc::design;
  const pl::MaglevLinearModel m = pl::linear_model(p);
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(0.1);
  Gains g;
  g.Kx = dd::lqr(m.A, m.Bu, Eigen::Matrix3d::Identity(), R).book_gain();
  g.Kd = dd::compensation_gain(m.A, m.Bu, m.C, g.Kx, m.Bld);
  g.L = l * Eigen::Matrix3d::Identity();
  Eigen::Vector4d q(1.0, 1.0, 1.0, qi);
  const Eigen::MatrixXd Ka =
      dd::lqr_integral(m.A, m.Bu, m.C, Eigen::Matrix4d(q.asDiagonal()), R).book_gain();
  g.Kxi = Ka.leftCols(3);
  g.ki = Ka(0, 3);
  return g;
}

/// The three methods of Figures 12.4-12.8.
enum class Method { dobc, lqri, lqr };
inline const char* name(Method m) {
  return m == Method::dobc ? "DOBC" : (m == Method::lqri ? "LQRI" : "LQR");
}
inline constexpr Method methods[3] = {Method::dobc, Method::lqri, Method::lqr};

/// The controllers, each a controller of the concept (controllers/controller.hpp).
using Do = dobc::LinearDo<3, 1, 3>;
using Lqr = dobc::StateFeedback<1, 3>;
using LqrI = dobc::StateFeedbackIntegral<1, 3, 1>;
using DobcCtrl = dobc::Dobc<Do, Lqr>;

/// DOBC (12.20): u = Kx x + Kd d_hat, the DO (12.19) on the nominal model with d_hat(0) = 0.
/// Ts > 0: the DO also has its exact sampled form at Ts (for run_sampled / a target).
inline DobcCtrl make_dobc(const Gains& g, const pl::MaglevParams& p = pl::MaglevParams{},
                          double Ts = 0.0) {
  const pl::MaglevLinearModel m = pl::linear_model(p);
  Do obs(m.A, m.Bu, m.Bld, g.L, Ts);
  obs.initialize(V3::Zero());
  return dobc::make_dobc(std::move(obs), Lqr(g.Kx), g.Kd);
}
/// LQR: u = Kx x.
inline Lqr make_lqr(const Gains& g) { return Lqr(g.Kx); }
/// LQR+I: u = Kxi x + ki ∫(zt - z) dt, the integral as controller state.
inline LqrI make_lqri(const Gains& g) {
  return LqrI(g.Kxi, Eigen::Matrix<double, 1, 1>::Constant(g.ki), R3(0.0, 0.0, 1.0));
}

/// One scenario on the nonlinear plant.
struct Scenario {
  double T = 6.0;            ///< run length [s]
  double track_t0 = 0.0;     ///< start of the track input [s]
  double track_scale = 1.0;  ///< 1: the FOUND 15 m/s, 5 % input
  pl::MaglevLoad load{};     ///< Ms_final = 0: no load variation
};
/// Figures 12.3-12.5: the track input at t = 0, 0..6 s.
inline Scenario track_scenario(double T = 6.0) {
  Scenario s;
  s.T = T;
  return s;
}
/// Figures 12.6-12.8: Ms 1000 -> 1400 kg over 0..10 s (PROPOSED linear ramp), held, the track
/// input at t = 15 s (FOUND), 0..20 s.
inline Scenario load_scenario(double T = 20.0) {
  Scenario s;
  s.T = T;
  s.track_t0 = 15.0;
  s.load.Ms_final = 1400.0;
  s.load.t_start = 0.0;
  s.load.t_end = 10.0;
  return s;
}

struct Setup {
  pl::MaglevParams p{};   // FOUND
  double h = 1e-4;        // RK4 step [s] (PROPOSED; see the chapter page for the check)
  int record_every = 10;  // record every 1 ms
};

/// What a run records (every record_every-th step).
struct Trace {
  dobc::sim::Log log{"i", "zdot", "gap", "u", "d", "mass", "dhat1", "dhat2", "dhat3"};
  bool ok = true;  // the run stayed finite and the gap positive (the magnet did not hit the rail)
  double t_end = 0.0;
};

namespace detail {
struct FullState {  // sensor: the whole state x is measured (Fig. 12.2)
  template <class X, class U, class D>
  V3 operator()(double, const X& x, const U&, const D&) const { return V3(x); }
};
struct ZeroReference {
  V3 operator()(double) const { return V3::Zero(); }
  double next_breakpoint(double) const { return dobc::signals::never; }  // smooth (constant)
};
inline double mass_of(const pl::MaglevNonlinear& p, double t) { return p.mass(t); }
inline double mass_of(const pl::MaglevLinear& p, double) { return p.params().Ms; }
}  // namespace detail

/// Runs controller `c` in dobc::Loop on `plant` (nonlinear or linear) under the scenario's track
/// input, continuous mode (plant, DO and integral integrated together by RK4), from the
/// operating point x(0) = 0. A run whose air gap closes (G <= 0.1 Go) is stopped and marked.
template <class PlantT, class Ctrl>
Trace run_with(const Setup& su, const PlantT& plant, Ctrl c, const Scenario& sc) {
  Trace tr;
  tr.log.reserve(static_cast<std::size_t>(sc.T / (su.h * su.record_every)) + 2);
  auto sim = dobc::sim::simulate(plant, dobc::make_loop(std::move(c)),
                                 pl::maglev_track_input(sc.track_t0, sc.track_scale),
                                 detail::ZeroReference{}, detail::FullState{});
  const double g_min = -0.9 * su.p.Go;
  bool hit = false;
  const auto res = sim.run_continuous(
      0.0, sc.T, su.h, V3::Zero(),
      [&](const auto& s) {
        if (hit) return;
        if (s.x(2) < g_min) hit = true;  // air gap G = Go + x3 nearly closed
        const V3 e = dobc::disturbance_estimate_or(s.loop->controller(), V3(V3::Constant(std::numeric_limits<double>::quiet_NaN())));
        tr.log.record(s.t, {s.x(0), s.x(1), s.x(2), s.u(0), s.d(0),
                            detail::mass_of(plant, s.t), e(0), e(1), e(2)});
      },
      su.record_every);
  tr.ok = res.ok() && !hit;
  tr.t_end = tr.log.time().empty() ? 0.0 : tr.log.time().back();
  return tr;
}

/// Runs `method` on the nonlinear plant (12.1)-(12.5) with the scenario's load variation.
inline Trace run(const Setup& su, Method method, const Scenario& sc, const Gains& g) {
  const pl::MaglevNonlinear plant(su.p, sc.load);
  switch (method) {
    case Method::dobc: return run_with(su, plant, make_dobc(g, su.p), sc);
    case Method::lqri: return run_with(su, plant, make_lqri(g), sc);
    default: return run_with(su, plant, make_lqr(g), sc);
  }
}
/// The same on the linear model (12.17) (no load variation: A is the nominal one).
inline Trace run_linear(const Setup& su, Method method, const Scenario& sc, const Gains& g) {
  const pl::MaglevLinear plant(su.p);
  switch (method) {
    case Method::dobc: return run_with(su, plant, make_dobc(g, su.p), sc);
    case Method::lqri: return run_with(su, plant, make_lqri(g), sc);
    default: return run_with(su, plant, make_lqr(g), sc);
  }
}

/// The summary numbers of one run.
struct Metrics {
  double peak_gap = 0.0;      ///< max |zt - z| [m] over the run
  double settling_time = 0.0; ///< from the track input start until |gap| stays <= band [s]; +inf: not settled
  double peak_voltage = 0.0;  ///< max |uc| [V]
  double steady_offset = 0.0; ///< mean gap over the last 0.5 s [m]
};
inline Metrics metrics(const Trace& tr, double track_t0, double band = 0.5e-3) {
  Metrics m;
  const auto& t = tr.log.time();
  const auto& gap = tr.log.column("gap");
  const auto& u = tr.log.column("u");
  double last_out = -1.0;
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    m.peak_gap = std::max(m.peak_gap, std::abs(gap[k]));
    m.peak_voltage = std::max(m.peak_voltage, std::abs(u[k]));
    if (t[k] >= track_t0 && std::abs(gap[k]) > band) last_out = t[k];
    if (t[k] >= t.back() - 0.5) {
      sum += gap[k];
      ++n;
    }
  }
  m.steady_offset = n > 0 ? sum / n : 0.0;
  if (!tr.ok || (!t.empty() && std::abs(gap.back()) > band))
    m.settling_time = std::numeric_limits<double>::infinity();
  else
    m.settling_time = last_out < 0.0 ? 0.0 : last_out - track_t0;
  return m;
}

/// The PROPOSED "Constraints" table (parameters.md item a; the book's table is lost) as far as
/// the deterministic scenarios can check it (the RMS rows need the random track input).
struct Constraints {
  double max_gap = 0.0075;     ///< m
  double max_settling = 3.0;   ///< s
  double max_voltage = 300.0;  ///< V (3 Vo)
};
inline bool meets_gap(const Metrics& m, const Constraints& c = {}) { return m.peak_gap <= c.max_gap; }
inline bool meets_settling(const Metrics& m, const Constraints& c = {}) {
  return m.settling_time <= c.max_settling;
}
inline bool meets_voltage(const Metrics& m, const Constraints& c = {}) {
  return m.peak_voltage <= c.max_voltage;
}

/// The LQR steady state under a constant track velocity v, x_ss = -(A + Bu Kx)^-1 Bd v; its
/// third entry is the air-gap offset -C (A + Bu Kx)^-1 Bd v.
inline V3 lqr_steady_state(const Gains& g, double v, const pl::MaglevParams& p = pl::MaglevParams{}) {
  const pl::MaglevLinearModel m = pl::linear_model(p);
  const Eigen::Matrix3d Acl = m.A + m.Bu * g.Kx;
  return -Acl.partialPivLu().solve(m.Bd * v);
}

}  // namespace ch12
