#pragma once
/// @file
/// Numerical example (8.64) of Chapter 8 (book l.2785-2870), the MIMO system with disturbance
/// relative degrees (1, 1) strictly below its input relative degrees (2, 2), used for
/// Figures 8.1 and 8.2:
/// @f[ \dot x_1 = x_3 + \sin x_2 + w_1,\quad \dot x_2 = -x_4 + 0.1 x_1^2 + w_2,\quad
///     \dot x_3 = x_4 + u_1,\quad \dot x_4 = u_2,\qquad y_1 = x_1,\ y_2 = x_2 . @f]
/// Labels:
/// - FOUND (book l.2836-2838): ẋ3 = x4 + u1, ẋ4 = u2, y1 = x1, y2 = x2; the book states
///   (σ1, σ2) = (2, 2) and (ν1, ν2) = (1, 1).
/// - PROPOSED: the first two lines are lost in the text. ẋ1 = x3 + sin x2 + w1 and
///   ẋ2 = ∓x4 + 0.1 x1² + w2 are consistent with the stated relative degrees (the disturbances
///   enter at DRD 1, the inputs at IRD 2); the sign of x4 in ẋ2 is PROPOSED negative so that
///   u2 is mostly negative while y2 rises to 20, as the u2 axis of the book's input figure
///   (-1200 .. 600) requires (with +x4, u2(0) = +c_0 r_2 lies above that axis for any c_0 that
///   lets u1 reach its axis). Then A(x) = diag(1, -1).
///
/// f(x) = [x3 + sin x2, -x4 + 0.1 x1², x4, 0]^T, g = [e3, e4], p = [e1, e2], h = [x1, x2]^T,
/// as static generic callables (any scalar type, for the AutoDiff Lie derivatives of
/// controllers/arbitrary_degree.hpp). The plant output is the whole state (the NDO (8.36) and
/// the law (8.51) need it); the performance outputs are y = h(x) = (x1, x2).
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (8.64) (file comment).
struct Example8_64 {
  static constexpr int nx = 4, nu = 2, nd = 2, ny = 4;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  /// Model parameters (all PROPOSED, see the file comment).
  struct Params {
    double a12 = 1.0;    ///< coefficient of sin x2 in ẋ1 (PROPOSED)
    double b24 = -1.0;   ///< coefficient of x4 in ẋ2 (PROPOSED sign, see the file comment)
    double a21 = 0.1;    ///< coefficient of x1² in ẋ2 (PROPOSED)
  };
  Params p;

  /// f(x) (generic in the scalar type).
  struct F {
    Params p;
    /// @param x the state (any scalar type)
    /// @return f(x); never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 4, 1> operator()(const X& x) const {
      using std::sin;
      using S = typename X::Scalar;
      return Eigen::Matrix<S, 4, 1>(x(2) + p.a12 * sin(x(1)), p.b24 * x(3) + p.a21 * x(0) * x(0),
                                    x(3), S(0.0));
    }
  };
  /// g(x) = [e3, e4] (4 x 2).
  struct G {
    /// @return g; never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 4, 2> operator()(const X&) const {
      Eigen::Matrix<typename X::Scalar, 4, 2> g;
      g << 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0;
      return g;
    }
  };
  /// p(x) = [e1, e2] (4 x 2): w1 enters ẋ1, w2 enters ẋ2.
  struct P {
    /// @return p; never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 4, 2> operator()(const X&) const {
      Eigen::Matrix<typename X::Scalar, 4, 2> p;
      p << 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0;
      return p;
    }
  };
  /// h(x) = [x1, x2]^T.
  struct H {
    /// @return h(x); never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
      return Eigen::Matrix<typename X::Scalar, 2, 1>(x(0), x(1));
    }
  };
  /// @return the drift f as a callable; never throws
  F f() const { return F{p}; }

  /// (8.64); the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param w the disturbance (w1, w2)
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& w) const {
    State dx = F{p}(x);
    dx(0) += w(0);
    dx(1) += w(1);
    dx(2) += u(0);
    dx(3) += u(1);
    return dx;
  }
  /// The whole state is measured (y = x); the time, input and disturbance are not used.
  /// @param x the state
  /// @return x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

}  // namespace plants
}  // namespace dobc
