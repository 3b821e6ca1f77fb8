#pragma once
/// @file
/// Numerical example (4.6) of Chapter 4 (book l.1178-1330, Figures 4.1-4.5): "a simple
/// first-order dynamic system". The book's equation is lost in the text; the disturbance
/// observer's error dynamics do not depend on f, so dobc uses (PROPOSED, parameters.md item i)
/// @f[ \dot x = -a x + b u + d,\qquad y = x @f]
/// with a = 1, b = 1 (F = 1), u = 0, x(0) = 0.
#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (4.6) (PROPOSED first-order system).
struct Example4_6 {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  struct Params {
    double a = 1.0;  ///< pole, 1/s (PROPOSED)
    double b = 1.0;  ///< input gain (PROPOSED)
  };
  Params p;

  /// The known part f(x, u) = -a x + b u of (4.1) (F = 1).
  /// @param x the state
  /// @param u the input
  /// @return f(x, u); never throws
  State f(const State& x, const Input& u) const { return State(-p.a * x(0) + p.b * u(0)); }
  /// x' = f(x, u) + d; the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(f(x, u)(0) + d(0));
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

}  // namespace plants
}  // namespace dobc
