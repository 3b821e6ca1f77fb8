#pragma once
/// @file
/// Numerical example (4.32) of Chapter 4 (book l.1395-1440, Figure 4.6), the extended
/// high-gain observer example:
/// @f[ \dot x_1 = x_2,\qquad \dot x_2 = \sin x_1 + e^{x_1} + u + d,\qquad y = x_1 \qquad (4.32) @f]
/// (FOUND: the book prints the model). The scenario of Fig. 4.6 (observer α = (3, 3, 1),
/// ε = 0.01, target feedback φ(x) = -x1 - 2x2, saturation |u| <= M = 10, d(t) = 2 sin t,
/// x(0) = [0.3, 0]; all PROPOSED, docs/parameters.md) lives in examples/scenarios/ch04.hpp.
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (4.32): a chain of two integrators with a nonlinear drift, output x1.
struct Example4_32 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  struct Params {};  ///< the model has no parameters (scenario values: examples/scenarios/ch04.hpp)
  Params p;

  /// b(x) = sin x1 + e^{x1} (known), a(x) = 1.
  /// @param x the state
  /// @return sin x1 + e^{x1}; never throws
  static double b(const State& x) { return std::sin(x(0)) + std::exp(x(0)); }
  /// (4.32); the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), b(x) + u(0) + d(0));
  }
  /// y = x1; the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(x(0));
  }
};

}  // namespace plants
}  // namespace dobc
