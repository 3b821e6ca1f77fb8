#pragma once
/// @file
/// Numerical example (2.10) of Chapter 2 (book l.612-640; all values printed in the book,
/// FOUND): nominal model and true plant
/// @f[ G_n(s) = \frac{s+1}{(s+0.5)(s+2)}, \qquad G_p(s) = \frac{s+3}{(s+1)(s+4)}, @f]
/// filter @f$ Q = 1/(\lambda s + 1) @f$ (2.11), λ ∈ {2, 0.2, 0.02}, external disturbance
/// d = sin t (0 <= t <= 1), 1 + sin t (t > 1) entering at the input, Y = Gp (U + D) (2.1).
/// The plant Gp is realised in phase-variable form:
/// @f[ \dot x_1 = x_2,\quad \dot x_2 = -4 x_1 - 5 x_2 + u + d,\quad y = 3 x_1 + x_2 . @f]
/// The input u used in Figure 2.3 is not stated in the book: u = 0 (PROPOSED).
#include <cmath>

#include <Eigen/Core>

#include "dobc/lti/transfer_function.hpp"
#include "dobc/sim/signals.hpp"

namespace dobc {
namespace plants {

struct Example2_10 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 2, 1>;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;
  struct Params {};  ///< no free parameters (FOUND: (2.10) is complete in the book)
  Params p;

  /// Gp of (2.10) in phase-variable form.
  /// The time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the input disturbance
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), -4.0 * x(0) - 5.0 * x(1) + u(0) + d(0));
  }
  /// y = 3 x1 + x2; the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(3.0 * x(0) + x(1));
  }
  /// Nominal model Gn of (2.10).
  /// @return Gn; never throws (beyond std::bad_alloc)
  static lti::TransferFunction nominal() { return lti::make_tf({1, 1}, {1, 2.5, 1}); }
  /// True plant Gp of (2.10).
  /// @return Gp; never throws (beyond std::bad_alloc)
  static lti::TransferFunction true_plant() { return lti::make_tf({1, 3}, {1, 5, 4}); }
  /// External disturbance of Figure 2.3: sin t before 1 s, 1 + sin t from 1 s (a signal with
  /// its jump at 1 s as a breakpoint; the book writes t > 1, signals are right-continuous).
  /// @return the signal d(t); never throws
  static auto disturbance() { return signals::sine(1.0, 1.0) + signals::step(1.0, 1.0); }
};

}  // namespace plants
}  // namespace dobc
