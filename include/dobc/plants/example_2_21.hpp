#pragma once
/// @file
/// Numerical example (2.21) of Chapter 2 for the time-domain DO (2.22) (book l.780-830):
/// @f$ \dot x = A x + B_u u + B_d d @f$, y = C x. The book's matrices are lost; the values
/// below are PROPOSED (parameters.md item i), consistent with Figure 2.7 (two disturbances
/// over 0-2 s, d1 up to about 2, d2 up to about 3-4):
/// @f[ A = \begin{bmatrix} 0 & 1 \\ -1 & -2 \end{bmatrix},\; B_u = \begin{bmatrix}0\\1
///     \end{bmatrix},\; B_d = I_2,\; C = I_2,\; u = \sin t, @f]
/// d1 = 2·1(t >= 0.5), d2 = 3·1(t >= 1). The observer gain of Fig. 2.7 (L = 20 I, PROPOSED) is
/// a scenario value: examples/scenarios/ch02.hpp.
#include <cmath>

#include <algorithm>

#include <Eigen/Core>

#include "dobc/sim/signals.hpp"

namespace dobc {
namespace plants {

struct Example2_21 {
  static constexpr int nx = 2, nu = 1, nd = 2, ny = 2;
  using State = Eigen::Matrix<double, 2, 1>;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 2, 1>;
  using Output = Eigen::Matrix<double, 2, 1>;
  struct Params {};  ///< matrices fixed below (PROPOSED)
  Params p;

  /// @return A; never throws
  static Eigen::Matrix2d A() { return (Eigen::Matrix2d() << 0, 1, -1, -2).finished(); }
  /// @return Bu; never throws
  static Eigen::Vector2d Bu() { return Eigen::Vector2d(0, 1); }
  /// @return Bd = I2; never throws
  static Eigen::Matrix2d Bd() { return Eigen::Matrix2d::Identity(); }

  /// The time (unnamed) is not used.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbances [d1, d2]
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return A() * x + Bu() * u(0) + Bd() * d;
  }
  /// y = C x = x (full state measured).
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
  /// u = sin t (PROPOSED).
  /// @param t time
  /// @return sin t; never throws
  static double input(double t) { return std::sin(t); }
  /// d1 = 2 for t >= 0.5, d2 = 3 for t >= 1 (PROPOSED).
  /// The two disturbance steps as one vector signal with their breakpoints.
  struct DisturbanceSignal {
    signals::Step d1 = signals::step(0.5, 2.0), d2 = signals::step(1.0, 3.0);
    /// @param t time
    /// @return [d1(t), d2(t)]; never throws
    Disturbance operator()(double t) const { return Disturbance(d1(t), d2(t)); }
    /// @param t time
    /// @return the first step time after t (+inf after the last); never throws
    double next_breakpoint(double t) const {
      return std::min(d1.next_breakpoint(t), d2.next_breakpoint(t));
    }
  };
  /// @return the disturbance signal; never throws
  static DisturbanceSignal disturbance() { return DisturbanceSignal{}; }
};

}  // namespace plants
}  // namespace dobc
