#pragma once
/// @file
/// Actuator limits of the deployable loop: magnitude saturation and rate limits per input
/// channel. The loop applies them to every command and remembers the result as the input
/// that was really applied (what the controller and its observers are told).
///
/// For a command @f$ v_k @f$, the previous applied input @f$ u_{k-1} @f$ and the time since
/// it, @f$ \Delta t @f$:
/// @f[ u_k = \mathrm{sat}_{[lo,\,hi]}\big(\mathrm{sat}_{[u_{k-1} + \Delta t\,\rho_-,\;
///          u_{k-1} + \Delta t\,\rho_+]}(v_k)\big) @f]
/// (rate first, then magnitude; on the first sample, @f$ \Delta t = 0 @f$, no rate limit acts).
/// dobc::MagnitudeLimit limits the Euclidean norm of the input vector instead (voltage limit).
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {

/// No limits: the command is applied as it is.
struct NoLimits {
  static constexpr bool has_rate_limit = false;
  /// out = command. The previous input and the time step (unnamed) are not used.
  /// @param command the controller's command
  /// @param out     receives the applied input; never throws (noexcept)
  template <class U>
  void apply(const U& command, const U& /*previous*/, double /*dt*/, U& out) const noexcept {
    out = command;
  }
};

/// Saturation (and optionally a rate limit) of each input channel.
template <class Input>
class ActuatorLimits {
 public:
  static constexpr bool has_rate_limit = true;
  /// Elementwise bounds lo <= u <= hi (infinite bounds allowed); no rate limit until
  /// rate_limit() is called.
  /// @param lo the lower bound of each channel (may be -inf)
  /// @param hi the upper bound of each channel (may be +inf), >= lo
  /// @throws dobc::invalid_argument naming "hi" (sizes differ, or no channel), "lo" (an entry
  ///         of lo or hi NaN) or "hi" (lo > hi in a channel)
  ActuatorLimits(const Input& lo, const Input& hi) : lo_(lo), hi_(hi) {
    validate::require(lo.size() == hi.size() && lo.size() >= 1, "hi",
                      "must have as many channels as lo");
    for (Eigen::Index i = 0; i < lo.size(); ++i) {
      validate::require(!std::isnan(lo(i)) && !std::isnan(hi(i)), "lo", "must not be NaN");
      validate::require(lo(i) <= hi(i), "hi", "must be >= lo in every channel");
    }
    rate_lo_ = Input::Constant(lo.size(), -std::numeric_limits<double>::infinity());
    rate_hi_ = Input::Constant(lo.size(), std::numeric_limits<double>::infinity());
  }
  /// Adds a rate limit |du/dt| <= rate (per channel, > 0; +inf for none).
  /// @param rate the rate bound of each channel, > 0 (+inf: none on that channel)
  /// @return *this
  /// @throws dobc::invalid_argument naming "rate" (not as many channels as lo, or an entry not
  ///         > 0 or NaN); nothing is changed then
  ActuatorLimits& rate_limit(const Input& rate) {
    validate::require(rate.size() == lo_.size(), "rate", "must have as many channels as lo");
    for (Eigen::Index i = 0; i < rate.size(); ++i)
      validate::require(rate(i) > 0.0, "rate", "must be > 0 (+inf for no limit)");
    rate_lo_ = -rate;
    rate_hi_ = rate;
    rated_ = rate_limited();
    return *this;
  }
  /// The same rate limit on every channel.
  /// @param rate the rate bound, > 0 (+inf: none)
  /// @return *this
  /// @throws dobc::invalid_argument naming "rate" (not > 0, or NaN); nothing is changed then
  ActuatorLimits& rate_limit(double rate) {
    return rate_limit(Input::Constant(lo_.size(), rate));
  }

  /// The limits of the file comment: rate first (only when dt > 0), then magnitude; a NaN
  /// command entry passes through as NaN.
  /// @param command  the controller's command
  /// @param previous the input applied at the previous sample
  /// @param dt       the time since the previous sample (0 on the first sample: no rate limit)
  /// @param out      receives the applied input (as many entries as command, not resized);
  ///                 never throws (noexcept), allocates nothing
  template <class U>
  void apply(const U& command, const U& previous, double dt, U& out) const noexcept {
    using S = typename U::Scalar;  // the run-time scalar (double or float)
    for (Eigen::Index i = 0; i < command.size(); ++i) {
      S v = command(i);
      if (rated_ && dt > 0.0) {  // (no finite rate: the clamp would be to +-inf)
        const S h = static_cast<S>(dt);
        const S a = previous(i) + h * rate_lo_(i), b = previous(i) + h * rate_hi_(i);
        v = v < a ? a : (v > b ? b : v);
      }
      out(i) = v < lo_(i) ? lo_(i) : (v > hi_(i) ? hi_(i) : v);
    }
  }
  /// True when a finite rate limit is set on some channel.
  /// @return true if some channel has a finite rate limit; never throws
  bool rate_limited() const {
    for (Eigen::Index i = 0; i < rate_hi_.size(); ++i)
      if (std::isfinite(rate_hi_(i))) return true;
    return false;
  }
  /// @return the lower bounds; never throws
  const Input& lo() const { return lo_; }
  /// @return the upper bounds; never throws
  const Input& hi() const { return hi_; }

 private:
  Input lo_, hi_, rate_lo_, rate_hi_;
  bool rated_ = false;  // rate_limited(), kept by rate_limit()
};

/// Vector-magnitude limit (an inverter's voltage limit on (ud, uq), Chapter 13):
/// @f[ u = v \ \text{if } \|v\|_2 \le u_{max}, \qquad
///     u = v\,\frac{u_{max}}{\|v\|_2} \ \text{otherwise} @f]
/// (the direction of the command is kept, also for a finite command whose norm would overflow:
/// it is scaled by its largest entry first). No rate limit.
class MagnitudeLimit {
 public:
  static constexpr bool has_rate_limit = false;
  /// @param umax the largest Euclidean norm of the applied input
  /// @throws dobc::invalid_argument naming "umax" (not finite and > 0).
  explicit MagnitudeLimit(double umax) : umax_(umax) { validate::positive(umax, "umax"); }
  /// out = command, scaled down to the norm umax when it is longer (file comment). The previous
  /// input and the time step (unnamed) are not used.
  /// @param command the controller's command
  /// @param out     receives the applied input; never throws (noexcept)
  template <class U>
  void apply(const U& command, const U& /*previous*/, double /*dt*/, U& out) const noexcept {
    const double n = command.norm();
    if (n > umax_) {
      using S = typename U::Scalar;  // the run-time scalar (double or float)
      if (std::isfinite(n)) {
        out = command * static_cast<S>(umax_ / n);
      } else {
        // a finite command whose norm overflows (entries above ~1.3e154): scale by the
        // largest entry first, then by the norm of the scaled vector (no overflow)
        const S m = command.cwiseAbs().maxCoeff();
        out = command / m;
        out *= static_cast<S>(umax_ / out.norm());
      }
    } else {
      out = command;
    }
  }
  /// @return false (no rate limit); never throws
  bool rate_limited() const { return false; }
  /// @return umax; never throws
  double max_magnitude() const { return umax_; }

 private:
  double umax_;
};
/// `dobc::magnitude_limit(umax)`: |u|_2 <= umax.
/// @param umax the largest Euclidean norm of the applied input
/// @return the limit
/// @throws dobc::invalid_argument naming "umax" (not finite and > 0)
inline MagnitudeLimit magnitude_limit(double umax) { return MagnitudeLimit(umax); }

/// Saturation of a single input to [lo, hi]: `dobc::saturation(-2.0, 2.0)`.
/// @param lo the lower bound (may be -inf)
/// @param hi the upper bound (may be +inf), >= lo
/// @return the limits (no rate limit)
/// @throws dobc::invalid_argument naming "lo" (lo or hi NaN) or "hi" (lo > hi)
inline ActuatorLimits<Eigen::Matrix<double, 1, 1>> saturation(double lo, double hi) {
  return ActuatorLimits<Eigen::Matrix<double, 1, 1>>(Eigen::Matrix<double, 1, 1>(lo),
                                                     Eigen::Matrix<double, 1, 1>(hi));
}
/// Elementwise saturation of an input vector.
/// @param lo the lower bound of each channel (may be -inf)
/// @param hi the upper bound of each channel (may be +inf), >= lo
/// @return the limits (no rate limit)
/// @throws dobc::invalid_argument naming "hi" (sizes differ, or no channel), "lo" (an entry
///         of lo or hi NaN) or "hi" (lo > hi in a channel)
template <class Input>
ActuatorLimits<Input> saturation(const Input& lo, const Input& hi) {
  return ActuatorLimits<Input>(lo, hi);
}

}  // namespace dobc
