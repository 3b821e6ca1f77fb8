#pragma once
/// @file
/// Numerical example (2.31) of Chapter 2 for the linear ESO (book l.840-910). The book gives
/// only the control law u = -4 z1 - 4 z2 - z3 (b = 1; nominal closed-loop double pole at -2,
/// FOUND). The plant, disturbance and initial state are PROPOSED (parameters.md item i,
/// a Han-style ADRC example consistent with the ranges of Figure 2.9):
/// @f[ \dot x_1 = x_2,\quad \dot x_2 = -(1 + 0.5\cos t) x_1 - (1 - 0.5 \sin t) x_2 + d(t) + u,
///     \quad y = x_1, @f]
/// @f$ d(t) = 0.5\,\mathrm{sign}(\sin 0.5 t) @f$, x(0) = [1, 0]; ESO (2.29) with all poles at
/// -ω_o, ω_o = 10: β = 30, 300, 1000 (PROPOSED). The extended state is
/// @f$ x_3 = f = -(1 + 0.5\cos t) x_1 - (1 - 0.5\sin t) x_2 + d @f$.
#include <cmath>

#include <Eigen/Core>

#include "dobc/sim/signals.hpp"

namespace dobc {
namespace plants {

struct Example2_31 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 2, 1>;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;
  struct Params {
    double b = 1.0;  ///< input gain (book: b = 1)
  };
  Params p;

  /// The lumped disturbance f(x, d, t) (the ESO's extended state x3).
  /// @param t time
  /// @param x the state
  /// @param d the disturbance d(t)
  /// @return f; never throws
  static double lumped(double t, const State& x, double d) {
    return -(1.0 + 0.5 * std::cos(t)) * x(0) - (1.0 - 0.5 * std::sin(t)) * x(1) + d;
  }
  /// @param t time
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @return dx/dt; never throws
  State derivative(double t, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), lumped(t, x, d(0)) + p.b * u(0));
  }
  /// y = x1; the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(x(0));
  }
  /// d(t) = 0.5 sign(sin(0.5 t)) (PROPOSED); jumps at t = 2 pi k.
  /// @return the signal d(t); never throws
  static signals::Square disturbance() { return signals::square(0.5, 4.0 * std::acos(-1.0)); }
  /// The book's control law (2.31) context: u = -4 z1 - 4 z2 - z3.
  /// @param z the ESO state [z1, z2, z3]
  /// @return u; never throws
  template <class Z>
  static double law(const Z& z) { return -4.0 * z(0) - 4.0 * z(1) - z(2); }
};

}  // namespace plants
}  // namespace dobc
