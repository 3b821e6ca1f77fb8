#pragma once
// Chapter 8 scenarios (example (8.64)), shared by the example binary
// examples/ch08_arbitrary_degree.cpp and the test tests/test_ch08.cpp.
//
// FOUND (book l.2836-2870): ẋ3 = x4 + u1, ẋ4 = u2, y = (x1, x2); r = (10, 20); integral gains
// c_i = (25, 30) of (8.66); disturbances (8.67):
//   w = (0, 0) for t < 4;  w = (2, -3) for 4 <= t < 8;
//   w = (0.6 sin(πt/2) + 2, -0.8 sin(πt + π/2) - 3) for 8 <= t <= 20.
// PROPOSED (not printed): the first two state equations (plants/example_8_64.hpp);
// p_0^i(s) = (s + 7)^2, i.e. c_0 = 49, c_1 = 14 for both outputs (so that |u2(0)| = 49·20 = 980
// stays inside the book's u2 axis -1200..600); NDO (8.36) design function λ(x) = (10 x1, 10 x2),
// so l(x) p(x) = 10 I; x(0) = 0, d̂(0) = 0; RK4 step h = 1e-3 s.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_8_64.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch08 {

using Plant = dobc::plants::Example8_64;
using X = Plant::State;
using V2 = Eigen::Vector2d;

struct Setup {
  X x0 = X::Zero();              // PROPOSED
  V2 r = V2(10.0, 20.0);         // FOUND
  double c0 = 49.0, c1 = 14.0;   // PROPOSED: (s + 7)^2 for both outputs
  double lambda = 10.0;          // PROPOSED: NDO λ(x) = lambda (x1, x2)
  V2 ci = V2(25.0, 30.0);        // FOUND: integral gains of (8.66)
  double h = 1e-3;               // RK4 step [s]
  double T = 20.0;               // FOUND: time axis 0..20 s
};

/// The disturbances (8.67) (FOUND), with breakpoints at 4 s and 8 s.
struct Disturbance867 {
  /// @return w(t)
  V2 operator()(double t) const {
    const double pi = 3.14159265358979323846;
    if (t < 4.0) return V2::Zero();
    if (t < 8.0) return V2(2.0, -3.0);
    return V2(0.6 * std::sin(pi * t / 2.0) + 2.0, -0.8 * std::sin(pi * t + pi / 2.0) - 3.0);
  }
  /// @return the next jump after t
  double next_breakpoint(double t) const {
    return t < 4.0 ? 4.0 : (t < 8.0 ? 8.0 : dobc::signals::never);
  }
};

/// The NDO design function λ(x) = k (x1, x2) (generic, for the AutoDiff gain l = ∂λ/∂x).
struct Lambda {
  double k = 10.0;
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 2, 1> operator()(const Xv& x) const {
    return Eigen::Matrix<typename Xv::Scalar, 2, 1>(k * x(0), k * x(1));
  }
};
using Ndo = dobc::NonlinearDo<4, 2, 2, Plant::F, Plant::G, Plant::P, Lambda>;
using Design = dobc::ArbitraryDegreeDesign<4, 2, 2, 2, Plant::F, Plant::G, Plant::P, Plant::H>;

/// The Chapter 8 design for (8.64): relative degrees, A(x), Γ(x) from the Lie derivatives.
inline Design make_design(const Setup& su, const Plant& plant = Plant{}) {
  return Design(plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, su.x0,
                {{su.c0, su.c1}, {su.c0, su.c1}});
}
/// The NDO (8.36), its error dynamics (8.38) checked Hurwitz, started at x(0) with d̂(0) = 0
/// (Remark 8.8).
inline Ndo make_ndo(const Setup& su, const Plant& plant = Plant{}) {
  Ndo obs(plant.f(), Plant::G{}, Plant::P{}, Lambda{su.lambda});
  obs.require_hurwitz_at(su.x0);  // -l(x) p(x) = -lambda I (constant): throws naming "p" if not
  obs.initialize(su.x0, 0.0);
  return obs;
}

enum class Method { ndobc, baseline, integral };
inline const char* name(Method m) {
  return m == Method::ndobc ? "ndobc" : (m == Method::baseline ? "baseline" : "integral");
}

struct Trace {
  dobc::sim::Log log{"y1", "y2", "u1", "u2", "w1", "w2", "dhat1", "dhat2"};
};


/// Runs one method on (8.64) in continuous mode (RK4 at su.h) from 0 to T, recording every step.
template <class LoopT>
Trace run_loop(const Setup& su, LoopT loop, double T) {
  Trace tr;
  const V2 r = su.r;
  auto sim = dobc::sim::simulate(Plant{}, std::move(loop), Disturbance867{},
                                 dobc::signals::smooth([r](double) { return r; }));
  sim.run_continuous(0.0, T, su.h, su.x0, [&](const auto& s) {
    const V2 dh = dobc::disturbance_estimate_or(s.loop->controller(), V2(V2::Zero()));
    tr.log.record(s.t, {s.x(0), s.x(1), s.u(0), s.u(1), s.d(0), s.d(1), dh(0), dh(1)});
  });
  return tr;
}

inline auto make_ndobc_loop(const Setup& su) {
  return dobc::make_loop(dobc::make_arbitrary_degree_ndobc(make_ndo(su), make_design(su)));
}
inline auto make_baseline_loop(const Setup& su) {
  return dobc::make_loop(dobc::make_feedback_linearisation(make_design(su)));
}
inline auto make_integral_loop(const Setup& su) {
  return dobc::make_loop(dobc::make_decoupling_integral_control(make_design(su), su.ci));
}

inline Trace run(const Setup& su, Method m, double T = -1.0) {
  if (T < 0.0) T = su.T;
  switch (m) {
    case Method::ndobc: return run_loop(su, make_ndobc_loop(su), T);
    case Method::baseline: return run_loop(su, make_baseline_loop(su), T);
    default: return run_loop(su, make_integral_loop(su), T);
  }
}

/// The baseline's steady state under a constant w (closed-loop gains, by hand for (8.64)):
/// ξ̇ = 0 gives L_f h_i = -w_i and 0 = -c0 (y_i - r_i) + c1 w_i + D_i(x) w, with
/// D = [0 cos x2; 0.2 x1 0] (a12 = 1, a21 = 0.1), i.e.
///   y1 - r1 = (c1 w1 + cos(y2) w2)/c0,  y2 - r2 = (c1 w2 + 0.2 y1 w1)/c0,
/// solved by fixed-point iteration (a contraction: the coupling terms are O(|w|/c0)).
inline V2 baseline_steady_state(const Setup& su, const V2& w) {
  V2 y = su.r;
  for (int it = 0; it < 200; ++it)
    y = V2(su.r(0) + (su.c1 * w(0) + std::cos(y(1)) * w(1)) / su.c0,
           su.r(1) + (su.c1 * w(1) + 0.2 * y(0) * w(0)) / su.c0);
  return y;
}

/// Index of the first sample at or after time t.
inline std::size_t index_at(const Trace& tr, double t) {
  const auto& tt = tr.log.time();
  return static_cast<std::size_t>(std::lower_bound(tt.begin(), tt.end(), t - 1e-9) - tt.begin());
}
/// Integral of |y - r| over exactly [a, b] (dobc::sim::metrics::iae, the trapezoidal rule on
/// the recorded grid; a and b must be recorded times, as 0, 4, 8 and 20 s are).
inline double iae(const Trace& tr, const char* col, double ref, double a, double b) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(col);
  std::vector<double> tt, e;
  for (std::size_t i = index_at(tr, a); i < t.size() && t[i] <= b + 1e-9; ++i) {
    tt.push_back(t[i]);
    e.push_back(v[i] - ref);
  }
  dobc::validate::require(!tt.empty() && std::abs(tt.front() - a) <= 1e-9, "a",
                          "must be a recorded time");
  dobc::validate::require(std::abs(tt.back() - b) <= 1e-9, "b", "must be a recorded time");
  return dobc::sim::metrics::iae(tt, e);
}
/// max |y - r| over [a, b].
inline double peak_dev(const Trace& tr, const char* col, double ref, double a, double b) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(col);
  double m = 0.0;
  for (std::size_t i = index_at(tr, a); i < t.size() && t[i] <= b + 1e-12; ++i)
    m = std::max(m, std::abs(v[i] - ref));
  return m;
}
/// max of a column over [a, b].
inline double max_over(const Trace& tr, const char* col, double a, double b) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(col);
  double m = -1e300;
  for (std::size_t i = index_at(tr, a); i < t.size() && t[i] <= b + 1e-12; ++i) m = std::max(m, v[i]);
  return m;
}

}  // namespace ch08
