#pragma once
// Chapter 6 scenarios (example (6.30), GESOBC), shared by the example binary
// examples/ch06_geso.cpp and the test tests/test_ch06.cpp, so that the figures and the
// asserted numbers come from the same code.
//
// FOUND (book l.1866-1875): A = [0 1; -2 -1], b_u = [0; 1], b_d = [1; 0], C_m = c_o = [1 0],
// f = e^{x1} + w; the first line of (6.30), x1' = x2 + e^{x1} + w, is recovered from b_d and f.
// PROPOSED (the book does not print them; chosen for the axis ranges of the Chapter 6
// figures and so that the baseline and the matched-compensation DOBC keep an equilibrium,
// docs/chapters/ch06.md):
//   K_x = [-23 -5] (closed-loop poles -3 +/- 4i), so K_d = k2 - 1 = -6 from (6.15);
//   GESO poles all at -5: L = [14, -66, 125];
//   x(0) = [0, 0]; the GESO starts from the first measurement with x_hat(0) = C^+ y(0) = 0 and
//   d_hat(0) = 0 (the lumped disturbance f(0) = e^0 = 1 is unknown to it);
//   w = 1 for t >= 6 s; 12 s (the time axis of the book's figures); RK4 step h = 1e-3 s.
// The composite law is (6.14), u = K_x x_hat + K_d d_hat (the GESO measures y = x1 only);
// the baseline is u = K_x x with the state measured; the matched-compensation DOBC is (6.14)
// with K_d = -1 (the basic ESOBC rule u = K_x x_hat - d_hat, which ignores the mismatch).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/geso.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/geso.hpp"
#include "dobc/plants/example_6_30.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch06 {

using Plant = dobc::plants::Example6_30;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using RowK = Eigen::Matrix<double, 1, 2>;
using Geso = dobc::GeneralizedEso<2, 1, 1, 1>;
using Feedback = dobc::StateFeedback<1, 2>;
using Gesobc = dobc::Dobc<Geso, Feedback, dobc::feedback::estimated>;

struct Setup {
  RowK Kx = RowK(-23.0, -5.0);  // PROPOSED: poles -3 +/- 4i
  double omega_o = 5.0;         // PROPOSED: GESO poles all at -5
  V2 x0 = V2(0.0, 0.0);         // PROPOSED
  double t_step = 6.0;          // PROPOSED: w = w_step for t >= t_step
  double w_step = 1.0;          // PROPOSED
  double T = 12.0;              // the book's time axis, 0..12 s
  double h = 1e-3;              // RK4 step [s]
  bool nonlinear = true;        // f = e^{x1} + w (book); false: f = w
};

enum class Method { gesobc, matched, baseline };
inline const char* name(Method m) {
  switch (m) {
    case Method::gesobc: return "gesobc";
    case Method::matched: return "matched";
    default: return "baseline";
  }
}

/// K_d of (6.15) from (A, b_u, b_d, c_o, K_x): design::compensation_gain.
inline double gesobc_gain(const Setup& su) {
  return dobc::design::compensation_gain(Plant::A(), Plant::bu(), Plant::C(), su.Kx, Plant::bd())(0, 0);
}
/// The GESO gain L (all poles at -omega_o), design::geso_bandwidth_gain on (Abar, Cbar).
inline V3 geso_gain(const Setup& su) {
  return dobc::design::geso_bandwidth_gain(Plant::A(), Plant::bd(), Plant::C(), su.omega_o);
}
inline Geso make_geso(const Setup& su, double Ts = 0.0) {
  Geso g(Plant::A(), Plant::bu(), Plant::bd(), Plant::C(), geso_gain(su), Ts);
  g.initialize(V1(su.x0(0)), 0.0);
  return g;
}
/// The compensation gain of each method: (6.15), -1 (matched rule), 0 (baseline).
inline double kd_of(const Setup& su, Method m) {
  return m == Method::gesobc ? gesobc_gain(su) : (m == Method::matched ? -1.0 : 0.0);
}
/// (6.14) with compensation gain kd: u = K_x x_hat + kd d_hat.
inline Gesobc make_composite(const Setup& su, double kd, double Ts = 0.0) {
  return dobc::make_dobc_estimated(make_geso(su, Ts), Feedback(su.Kx), kd);
}

/// Static gain from a constant lumped disturbance f to y for u = K_x x + kd f (exact f):
/// y_ss = G f, G = -c_o (A + b_u K_x)^{-1} (b_d + b_u kd). G = 0 for the (6.15) gain.
inline double static_gain(const Setup& su, double kd) {
  const Eigen::Matrix2d Af = Plant::A() + Plant::bu() * su.Kx;
  return -(Plant::C() * Af.inverse() * (Plant::bd() + Plant::bu() * kd))(0, 0);
}
/// The equilibrium output of the loop with static gain G on (6.30): y = G (e^y + w) (the lower
/// root, reached from y = 0; Newton), or y = G w for the linear plant. NaN if none exists.
inline double predicted_offset(double G, double w, bool nonlinear = true) {
  if (!nonlinear) return G * w;
  double y = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double g = G * (std::exp(y) + w) - y, dg = G * std::exp(y) - 1.0;
    if (!(dg < 0.0)) return std::nan("");
    const double dy = g / dg;
    y -= dy;
    if (std::abs(dy) < 1e-15) return y;
  }
  return std::nan("");
}

struct Trace {
  dobc::sim::Log log{"x1", "x2", "f", "x1hat", "x2hat", "fhat", "u", "w"};
  bool ok = false;
};

struct FullState {  // sensor of the baseline: the whole state is measured
  template <class X, class U, class D>
  V2 operator()(double, const X& x, const U&, const D&) const { return V2(x); }
};
struct ZeroReference {
  V2 operator()(double) const { return V2::Zero(); }
  double next_breakpoint(double) const { return dobc::signals::never; }  // smooth (constant)
};

inline auto disturbance(const Setup& su) { return dobc::signals::step(su.t_step, su.w_step); }
inline Plant plant_of(const Setup& su) {
  Plant p;
  p.p.nonlinear = su.nonlinear;
  return p;
}

/// Runs one method on (6.30) in continuous mode (plant and GESO integrated together by RK4,
/// step su.h), 0..su.T, recording every step. The baseline has no observer: its x_hat and
/// f_hat columns hold x and 0.
inline Trace run(const Setup& su, Method m) {
  Trace tr;
  tr.log.reserve(static_cast<std::size_t>(su.T / su.h) + 2);
  const Plant plant = plant_of(su);
  if (m == Method::baseline) {
    auto sim = dobc::sim::simulate(plant, dobc::make_loop(Feedback(su.Kx)), disturbance(su),
                                   ZeroReference{}, FullState{});
    const auto res = sim.run_continuous(0.0, su.T, su.h, su.x0, [&](const auto& s) {
      tr.log.record(s.t, {s.x(0), s.x(1), plant.lumped(s.x, s.d(0)), s.x(0), s.x(1), 0.0,
                          s.u(0), s.d(0)});
    });
    tr.ok = res.ok();
    return tr;
  }
  auto sim = dobc::sim::simulate(plant, dobc::make_loop(make_composite(su, kd_of(su, m))),
                                 disturbance(su), ZeroReference{});
  const auto res = sim.run_continuous(0.0, su.T, su.h, su.x0, [&](const auto& s) {
    const auto& obs = s.loop->controller().observer();
    tr.log.record(s.t, {s.x(0), s.x(1), plant.lumped(s.x, s.d(0)), obs.state_estimate()(0),
                        obs.state_estimate()(1), obs.disturbance_estimate()(0), s.u(0), s.d(0)});
  });
  tr.ok = res.ok();
  return tr;
}

/// The same composite loop in sampled-data form (what a target runs): the GESO's own step()
/// at Ts with the input held, the plant sub-stepped by RK4. Returns y at the samples.
inline Trace run_sampled(const Setup& su, Method m, double Ts, int substeps) {
  Trace tr;
  const Plant plant = plant_of(su);
  auto sim = dobc::sim::simulate(plant, dobc::make_loop(make_composite(su, kd_of(su, m), Ts)),
                                 disturbance(su), ZeroReference{});
  const auto res = sim.run_sampled(0.0, su.T, Ts, substeps, su.x0, [&](const auto& s) {
    const auto& obs = s.loop->controller().observer();
    tr.log.record(s.t, {s.x(0), s.x(1), plant.lumped(s.x, s.d(0)), obs.state_estimate()(0),
                        obs.state_estimate()(1), obs.disturbance_estimate()(0), s.u(0), s.d(0)});
  });
  tr.ok = res.ok() && res.rejected_samples == 0;
  return tr;
}

/// Metrics of y = x1 (reference 0) over [t0, t1].
struct WindowMetrics {
  double iae = 0.0, peak = 0.0, final_error = 0.0;
};
inline WindowMetrics window(const Trace& tr, double t0, double t1) {
  const auto& t = tr.log.time();
  const auto& y = tr.log.column("x1");
  std::vector<double> tt, yy;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 - 1e-12 && t[i] <= t1 + 1e-12) {
      tt.push_back(t[i]);
      yy.push_back(y[i]);
    }
  WindowMetrics w;
  if (tt.size() < 2) return w;
  w.iae = dobc::sim::metrics::iae(tt, yy);
  for (double v : yy) w.peak = std::max(w.peak, std::abs(v));
  w.final_error = yy.back();
  return w;
}
/// Value of a column at time t (the nearest record).
inline double at(const Trace& tr, const std::string& col, double t) {
  const auto& tv = tr.log.time();
  const auto it = std::lower_bound(tv.begin(), tv.end(), t - 1e-9);
  const std::size_t i = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
      it - tv.begin(), static_cast<std::ptrdiff_t>(tv.size()) - 1));
  return tr.log.column(col)[i];
}

}  // namespace ch06
