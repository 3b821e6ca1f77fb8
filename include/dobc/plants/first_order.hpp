#pragma once
/// @file
/// The motivating example of Chapter 1, system (1.1):
/// @f[ \dot x = -a x + u + d, \qquad y = x @f]
/// a = 0.7 (book, l.287 and l.340: FOUND in the book text), set-point y_r = 2.
#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// System (1.1) of the book: a first-order lag with a matched input disturbance.
struct FirstOrder {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 1, 1>;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;

  struct Params {
    double a = 0.7;  ///< system parameter a [1/s] (book value, Chapter 1)
  };

  /// The book value a = 0.7; never throws.
  FirstOrder() = default;
  /// @param params the parameters
  /// @throws dobc::invalid_argument naming "a" if not finite
  explicit FirstOrder(const Params& params) : p(params) { validate::finite(p.a, "a"); }

  /// (1.1): x' = -a x + u + d.
  /// The time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the matched disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(-p.a * x(0) + u(0) + d(0));
  }
  /// y = x.
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }

  Params p;
};

}  // namespace plants
}  // namespace dobc
