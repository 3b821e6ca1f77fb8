#pragma once
/// @file
/// Numerical example (4.40) of Chapter 4 (book l.1450-1465, Figure 4.7), the finite-time
/// disturbance observer example:
/// @f[ \dot x_1 = x_2,\qquad \dot x_2 = -4 x_1 - 4 x_2 + u + d \qquad (4.40) @f]
/// (FOUND: the book prints the model without an input; dobc adds u on the x2 channel for the
/// plant concept, and the example uses u = 0). y = x. Observer (FOUND, book l.1463):
/// l = 3, λ = (8, 3, 1.5, 1.1), L = 5, on the x2 channel. Disturbance (PROPOSED,
/// parameters.md item i): d = 0 for t < 5, 0.4 for 5 <= t < 10, 0.8 + 0.2 sin 2(t - 10) for
/// t >= 10.
#include <cmath>

#include <Eigen/Core>

#include "dobc/sim/signals.hpp"

namespace dobc {
namespace plants {

/// Example (4.40): a stable second-order linear system with a matched disturbance.
struct Example4_40 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  struct Params {
    double a1 = 4.0, a2 = 4.0;  ///< x2' = -a1 x1 - a2 x2 + u + d (FOUND, (4.40))
  };
  Params p;

  /// Known part f(x, u) of (4.34): [x2, -a1 x1 - a2 x2 + u].
  /// @param x the state
  /// @param u the input
  /// @return f(x, u); never throws
  State f(const State& x, const Input& u) const {
    return State(x(1), -p.a1 * x(0) - p.a2 * x(1) + u(0));
  }
  /// (4.40) with u; the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the matched disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return f(x, u) + State(0.0, d(0));
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }

  /// The PROPOSED disturbance of Fig. 4.7 as a signal, with its jumps at 5 s and 10 s as
  /// breakpoints (the runner lands a step on each): 0 before 5 s, 0.4 from 5 s, 0.8 +
  /// 0.2 sin 2(t - 10) from 10 s. Jumps of 0.4 keep d_hat - d (= -0.4 at each jump) inside the
  /// book's -0.5..1.5 axis.
  /// @return the signal d(t); never throws
  static auto disturbance() {
    return signals::step(5.0, 0.4) + signals::step(10.0, 0.4) +
           signals::after(10.0, signals::sine(0.2, 2.0, -20.0));
  }
};

}  // namespace plants
}  // namespace dobc
