#pragma once
/// @file
/// Numerical example (2.12) of Chapter 2 (book l.681-737): a non-minimum-phase nominal model
/// with dead time
/// @f[ G_n(s) = \frac{k_p(-\beta s + 1)}{(\tau_{p1} s + 1)(\tau_{p2} s + 1)} e^{-\tau s} @f]
/// (structure FOUND in the book). The parameter line of the book is lost: kp = 1, β = 0.2,
/// τ = 0.1 s, τ_p1 = 1 s, τ_p2 = 0.5 s and Gp = Gn are PROPOSED (parameters.md item i).
/// Disturbance (book): d = 3 for t >= 2 s at the input; λ ∈ {0.02, 0.2, 2} (book).
///
/// State (phase of the rational part): @f$ \dot x_1 = (-x_1 + v)/\tau_{p1} @f$,
/// @f$ \dot x_2 = (-x_2 + x_1)/\tau_{p2} @f$, @f$ y = k_p (x_2 - \beta \dot x_2) @f$ with
/// @f$ v = u(t - \tau) + d(t - \tau) @f$: derivative() takes the DELAYED input and
/// disturbance (the caller keeps the history; for a sampled input the delay is a whole number
/// of samples when τ/Ts is an integer).
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace plants {

struct Example2_12 {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 2, 1>;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;
  struct Params {
    double kp = 1.0;     ///< static gain [-] (PROPOSED)
    double beta = 0.2;   ///< RHP zero at 1/beta [s] (PROPOSED)
    double tau = 0.1;    ///< dead time [s] (PROPOSED)
    double tau_p1 = 1.0; ///< time constant [s] (PROPOSED)
    double tau_p2 = 0.5; ///< time constant [s] (PROPOSED)
  };
  Params p;
  /// The PROPOSED default parameters; never throws.
  Example2_12() = default;
  /// Checks the parameters (the default constructor uses the PROPOSED defaults).
  /// @param q the parameters
  /// @throws dobc::invalid_argument naming "kp" (zero or not finite), "beta", "tau_p1" or
  ///         "tau_p2" (not finite and > 0) or "tau" (negative or not finite)
  explicit Example2_12(const Params& q) : p(q) {
    validate::require(std::isfinite(p.kp) && p.kp != 0.0, "kp", "must be finite and nonzero");
    validate::positive(p.beta, "beta");
    validate::nonnegative(p.tau, "tau");
    validate::positive(p.tau_p1, "tau_p1");
    validate::positive(p.tau_p2, "tau_p2");
  }

  /// Rational part, driven by the delayed input u(t - tau) and disturbance d(t - tau).
  /// The time (unnamed) is not used.
  /// @param x         the state
  /// @param u_delayed the input u(t - tau)
  /// @param d_delayed the disturbance d(t - tau)
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u_delayed, const Disturbance& d_delayed) const {
    const double v = u_delayed(0) + d_delayed(0);
    return State((-x(0) + v) / p.tau_p1, (-x(1) + x(0)) / p.tau_p2);
  }
  /// y = kp (x2 - β x2'); the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(p.kp * (x(1) - p.beta * (-x(1) + x(0)) / p.tau_p2));
  }
  /// Gn of (2.12) with the delay.
  /// @return Gn with its delay tau
  /// @throws dobc::invalid_argument naming "num", "den" or "delay" (lti::make_tf) only if the
  ///         public member p was set to bad values after construction (kp or beta not finite,
  ///         tau_p1 tau_p2 = 0, tau negative or not finite)
  lti::TransferFunction nominal() const {
    return lti::make_tf({-p.kp * p.beta, p.kp}, {p.tau_p1 * p.tau_p2, p.tau_p1 + p.tau_p2, 1.0}, p.tau);
  }
};

}  // namespace plants
}  // namespace dobc
