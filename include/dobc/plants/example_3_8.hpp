#pragma once
/// @file
/// Numerical example (3.8) of Chapter 3 (book l.1013-1030), used for Figures 3.2 and 3.4:
/// @f[ \dot x_1 = x_2,\qquad \dot x_2 = x_1 x_2 + (1 + \sin^2 x_1)\,u + d \qquad (3.8) @f]
/// i.e. f(x) = [x2, x1 x2]^T, g1(x) = [0, 1 + sin^2 x1]^T, g2(x) = [0, 1]^T (FOUND: the book
/// prints the model). The whole state is measured (y = x), as the NDO (3.5) requires.
/// The book's composite law u = (-k1 x1 - k2 x2 - x1 x2 - d̂)/(1 + sin^2 x1) (k1 = 10, k2 = 30,
/// FOUND, l.1036-1041) is scenario code: `ch03::book_law` in examples/scenarios/ch03.hpp.
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (3.8): a second-order nonlinear system with a matched disturbance.
struct Example3_8 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  struct Params {};  ///< the model has no parameters
  Params p;

  /// The state in the scalar S: double for the simulation, float for a controller on a
  /// target, an automatic-differentiation scalar where an NDO forms l(x) = ∂p/∂x or a Jacobian.
  template <class S>
  using StateOf = Eigen::Matrix<S, nx, 1>;

  /// f(x) = [x2, x1 x2]^T (3.8), in the scalar of x.
  /// @param x the state (any 2-vector expression)
  /// @return f(x); never throws
  template <class X>
  static StateOf<typename X::Scalar> f(const Eigen::MatrixBase<X>& x) {
    return StateOf<typename X::Scalar>(x(1), x(0) * x(1));
  }
  /// g1(x) = [0, 1 + sin^2 x1]^T (3.8), in the scalar of x.
  /// @param x the state (any 2-vector expression)
  /// @return g1(x); never throws
  template <class X>
  static StateOf<typename X::Scalar> g1(const Eigen::MatrixBase<X>& x) {
    using S = typename X::Scalar;
    using std::sin;
    const S s = sin(x(0));
    return StateOf<S>(S(0), S(1) + s * s);
  }
  /// g2(x) = [0, 1]^T (3.8), in the scalar of x.
  /// The state argument (unnamed) is not used (g2 is constant).
  /// @return g2; never throws
  template <class X>
  static StateOf<typename X::Scalar> g2(const Eigen::MatrixBase<X>&) {
    using S = typename X::Scalar;
    return StateOf<S>(S(0), S(1));
  }

  /// (3.8); the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the matched disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return f(x) + g1(x) * u(0) + g2(x) * d(0);
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

}  // namespace plants
}  // namespace dobc
