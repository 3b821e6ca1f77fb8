#pragma once
/// @file
/// Numerical example (9.26) of Chapter 9 (book l.3175-3300; Yang, Li, Su, Yu, Automatica
/// 49(7), 2013), used for Figures 9.7-9.8: a second-order system with a mismatched
/// disturbance d and a matched disturbance d0,
/// @f[ \dot x_1 = x_2 + d(t),\qquad \dot x_2 = a(x) + b(x)\,u + d_0(t),\qquad y = x_1
///     \qquad (9.26) @f]
/// The structure is FOUND (the book prints it). a(x) and b(x) of the example are lost;
/// PROPOSED: the same functions as example (9.25), a(x) = -2 x1 - x2 + e^{x1}, b = 1
/// (docs/parameters.md). The disturbance vector is [d, d0]. The whole state is measured
/// (`output` = x); the book's output y = x1 is `output(...)(0)`.
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (9.26): x1' = x2 + d, x2' = a(x) + b u + d0.
struct Example9_26 {
  static constexpr int nx = 2, nu = 1, nd = 2, ny = 2;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;  ///< [d (mismatched), d0 (matched)]
  using Output = Eigen::Matrix<double, ny, 1>;
  /// a(x) = a1 x1 + a2 x2 + a3 e^{x1}, b(x) = b.
  struct Params {
    double a1 = -2.0;  ///< PROPOSED (book's a(x) lost; as (9.25))
    double a2 = -1.0;  ///< PROPOSED
    double a3 = 1.0;   ///< PROPOSED (coefficient of e^{x1})
    double b = 1.0;    ///< PROPOSED (input gain b(x), constant)
  };
  Params p;

  /// @param x the state
  /// @return a(x); never throws
  double a(const State& x) const { return a<double>(x); }
  /// a(x) in the scalar S of x (a float controller's model; for double the same bits as above).
  /// @param x the state
  /// @return a(x) in S; never throws
  template <class S>
  S a(const Eigen::Matrix<S, nx, 1>& x) const {
    return S(p.a1) * x(0) + S(p.a2) * x(1) + S(p.a3) * std::exp(x(0));
  }
  /// The state argument (unnamed) is not used (b is constant).
  /// @return b; never throws
  double b(const State&) const { return p.b; }
  /// b(x) in the scalar S of x.
  /// @return b in S; never throws
  template <class S>
  S b(const Eigen::Matrix<S, nx, 1>&) const {
    return S(p.b);
  }

  /// The time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbances [d (mismatched), d0 (matched)]
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1) + d(0), a(x) + b(x) * u(0) + d(1));
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

}  // namespace plants
}  // namespace dobc
