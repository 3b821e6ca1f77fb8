#pragma once
/// @file
/// The three set-point regulators of Chapter 1 for system (1.1), x' = -a x + u + d, y = x,
/// with tracking error e_y = y_r - y (1.2):
///  - high-gain (proportional) control (1.3): @f[ u = k e_y + a y_r @f]
///    whose constant-disturbance offset is (1.9) @f[ e_y(\infty) = -\frac{d_c}{a + k} @f]
///  - integral control (1.4): @f[ u = k_1 e_y + k_0 \int_0^t e_y\,d\tau + a y_r @f]
///    with error dynamics (1.11)-(1.12), Hurwitz iff k0 > 0 and a + k1 > 0;
///  - basic DOBC (1.16): @f[ u = k e_y - \hat d + a y_r @f]
/// These laws are pure functions; the integral of e_y is the state of `ErrorIntegral`, a
/// dynamic compensator that plugs into the runner's observer slot.
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace controllers {

using Scalar1 = Eigen::Matrix<double, 1, 1>;

/// High-gain (proportional) control (1.3), u = k e_y + a y_r.
struct HighGainControl {
  double k, a, yr;
  HighGainControl(double k_, double a_, double yr_) : k(k_), a(a_), yr(yr_) {
    validate::finite(k, "k");
    validate::finite(a, "a");
    validate::finite(yr, "yr");
    validate::require(a + k > 0.0, "k", "a + k must be > 0 for a stable loop");
  }
  double operator()(double y) const noexcept { return k * (yr - y) + a * yr; }
  /// Steady-state tracking error (1.9) under a constant disturbance d_c.
  double offset(double dc) const noexcept { return -dc / (a + k); }
};

/// Integral control (1.4), u = k1 e_y + k0 ∫ e_y + a y_r; `integral` is the state of an
/// ErrorIntegral.
struct IntegralControl {
  double k0, k1, a, yr;
  IntegralControl(double k0_, double k1_, double a_, double yr_) : k0(k0_), k1(k1_), a(a_), yr(yr_) {
    validate::finite(k0, "k0");
    validate::finite(k1, "k1");
    validate::finite(a, "a");
    validate::finite(yr, "yr");
    validate::require(k0 > 0.0, "k0", "must be > 0 (A of (1.12) Hurwitz)");
    validate::require(a + k1 > 0.0, "k1", "a + k1 must be > 0 (A of (1.12) Hurwitz)");
  }
  double operator()(double y, double integral) const noexcept {
    return k1 * (yr - y) + k0 * integral + a * yr;
  }
};

/// Basic DOBC (1.16), u = k e_y - d_hat + a y_r.
struct BasicDobc {
  double k, a, yr;
  BasicDobc(double k_, double a_, double yr_) : k(k_), a(a_), yr(yr_) {
    validate::finite(k, "k");
    validate::finite(a, "a");
    validate::finite(yr, "yr");
    validate::require(a + k > 0.0, "k", "a + k must be > 0 for a stable loop");
  }
  double operator()(double y, double d_hat) const noexcept { return k * (yr - y) - d_hat + a * yr; }
};

/// Dynamic compensator z = ∫ (y_r - y) dt in the observer concept (docs/design.md), used by
/// integral control. `step()` integrates exactly for a measurement held over the interval.
class ErrorIntegral {
 public:
  static constexpr int nz = 1;
  static constexpr int nd = 1;
  using State = Scalar1;
  using Input = Scalar1;
  using Measurement = Scalar1;
  using Disturbance = Scalar1;  ///< the integral, in the observer slot

  explicit ErrorIntegral(double yr) : yr_(yr) { validate::finite(yr, "yr"); }

  State derivative(double, const State&, const Input&, const Measurement& y) const {
    return State(yr_ - y(0));
  }
  Disturbance disturbance_output(const State& z, const Measurement&) const { return z; }
  StepStatus step(double dt, const Input&, const Measurement& y) noexcept {
    if (!std::isfinite(y(0)) || !(std::isfinite(dt) && dt > 0.0)) return StepStatus::rejected_nonfinite;
    const double z = z_(0) + dt * (yr_ - y(0));
    if (!std::isfinite(z)) return StepStatus::rejected_nonfinite;
    z_(0) = z;
    return StepStatus::ok;
  }
  const Disturbance& disturbance_estimate() const { return z_; }
  const State& state() const { return z_; }
  void reset(const State& z0 = State::Zero(), double = 0.0) { z_ = z0; }

 private:
  double yr_;
  State z_ = State::Zero();
};

}  // namespace controllers
}  // namespace dobc
