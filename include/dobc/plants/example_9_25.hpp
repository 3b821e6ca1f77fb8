#pragma once
/// @file
/// Numerical example (9.25) of Chapter 9 (book l.2985-3150; Yang, Li, Yu, IEEE TIE 60(1),
/// 2013), used for Figures 9.2-9.5: the system class (9.1) with a mismatched disturbance,
/// @f[ \dot x_1 = x_2 + d,\qquad \dot x_2 = a(x) + b(x)\,u,\qquad y = x_1 \qquad (9.1) @f]
/// The structure (9.1) is FOUND (the book prints it). The example's a(x) and b(x) are lost in
/// the extracted text; PROPOSED (the plant family of (6.30), the same group's papers):
/// @f[ a(x) = -2 x_1 - x_2 + e^{x_1},\qquad b(x) = 1 \qquad (9.25) @f]
/// chosen so that the curves of Figures 9.2-9.5 stay inside the book's axis ranges
/// (tests/test_ch09.cpp checks them). The whole state is measured (`output` = x, the NDO (9.10)
/// and the surfaces need x1 and x2); the book's output y = x1 is `output(...)(0)`.
#include <cmath>

#include <Eigen/Core>

namespace dobc {
namespace plants {

/// Example (9.25): x1' = x2 + d, x2' = a(x) + b u (mismatched disturbance d).
struct Example9_25 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  /// a(x) = a1 x1 + a2 x2 + a3 e^{x1}, b(x) = b.
  struct Params {
    double a1 = -2.0;  ///< PROPOSED (book's a(x) lost)
    double a2 = -1.0;  ///< PROPOSED
    double a3 = 1.0;   ///< PROPOSED (coefficient of e^{x1})
    double b = 1.0;    ///< PROPOSED (input gain b(x), constant)
  };
  Params p;

  /// a(x) of (9.1) (PROPOSED form above).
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
  /// b(x) of (9.1).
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
  /// @param d the mismatched disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1) + d(0), a(x) + b(x) * u(0));
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

}  // namespace plants
}  // namespace dobc
