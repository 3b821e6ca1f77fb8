#pragma once
/// @file
/// Numerical example (6.30) of Chapter 6 (book l.1866-1875), the GESOBC example: a
/// non-integral-chain second-order system whose lumped disturbance does not enter through the
/// input channel (mismatched):
/// @f[ \dot x_1 = x_2 + e^{x_1} + w(t),\qquad \dot x_2 = -2 x_1 - x_2 + u,\qquad y = x_1 \qquad (6.30) @f]
/// i.e. @f$ \dot x = A x + b_u u + b_d f @f$, @f$ y = c_o x @f$ with
/// @f$ A = [0\ 1; -2\ -1] @f$, @f$ b_u = [0; 1] @f$, @f$ b_d = [1; 0] @f$,
/// @f$ C_m = c_o = [1\ 0] @f$ and the lumped disturbance @f$ f(x, w, t) = e^{x_1} + w @f$.
/// Labels: A, b_u, b_d, C_m, c_o and f FOUND (book l.1868-1875, printed); the first line of
/// (6.30) is lost in the extracted text and is recovered from b_d and f (VERIFIED: it is the
/// only first row consistent with A, b_d and f). The scenario (w, x(0), K_x, observer poles;
/// all PROPOSED) lives in examples/scenarios/ch06.hpp; docs/plants/example_6_30.md.
/// `Params::nonlinear = false` drops the e^{x1} term (f = w): the linear plant on which the
/// nominal-recovery check has d = 0 before the disturbance.
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (6.30): the disturbance w is the plant's Disturbance input; the lumped disturbance
/// seen by the GESO is f = e^{x1} + w.
struct Example6_30 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  struct Params {
    bool nonlinear = true;  ///< include e^{x1} in f (book, FOUND); false: f = w
  };
  Params p;

  /// A of (6.30) (FOUND).
  static Eigen::Matrix2d A() {
    Eigen::Matrix2d a;
    a << 0.0, 1.0, -2.0, -1.0;
    return a;
  }
  /// b_u = [0; 1] (FOUND).
  static Eigen::Vector2d bu() { return Eigen::Vector2d(0.0, 1.0); }
  /// b_d = [1; 0] (FOUND): the disturbance acts on x1, not on the input channel x2.
  static Eigen::Vector2d bd() { return Eigen::Vector2d(1.0, 0.0); }
  /// C_m = c_o = [1 0] (FOUND).
  static Eigen::RowVector2d C() { return Eigen::RowVector2d(1.0, 0.0); }

  /// The lumped disturbance f = e^{x1} + w (or w with nonlinear = false).
  /// @param x the state, @param w the external disturbance
  /// @return f; never throws
  double lumped(const State& x, double w) const {
    return (p.nonlinear ? std::exp(x(0)) : 0.0) + w;
  }
  /// (6.30); the time (unnamed) is not used.
  /// @param x the state, @param u the input, @param d the external disturbance w
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1) + lumped(x, d(0)), -2.0 * x(0) - x(1) + u(0));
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
