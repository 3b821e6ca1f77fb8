#pragma once
/// @file
/// The one signal library of dobc: references and disturbances as small value types that are
/// callables `double operator()(double t) const` (allocation-free, except piecewise_linear,
/// which owns its table). Compose with `+`, `shifted` and `after`.
///
/// Breakpoints: every signal with a discontinuity (in its value or its slope) reports it through
/// `double next_breakpoint(double t) const`, the first such time strictly after t (+inf if none).
/// The runner and `integrate` land a step exactly on each breakpoint and evaluate the step that
/// ends there with the left limit, so a jump costs no accuracy. `signals::next_breakpoint(s, t)`
/// works for any callable (+inf for those without the member, e.g. a lambda). Signals are
/// right-continuous: at a breakpoint t_b, s(t_b) is the value after the jump.
///
/// Every signal here declares its breakpoints (the smooth ones, `constant` and `sine`, declare
/// none). A raw callable (a lambda, a struct without `next_breakpoint`) says how it treats
/// them: `with_breakpoints(f, {t1, t2, ...})` (its jumps and kinks) or `smooth(f)` (none);
/// `sim::simulate` and the compositions here (`+`, `shifted`, `delayed`, `after`, `stacked`)
/// refuse a raw callable at compile time (`declares_breakpoints`), so a jump is never
/// integrated across by mistake. `stacked(s1, ..., sn)` is the vector signal
/// (s1(t), ..., sn(t)) of a plant with n_d > 1; `delayed(s, θ)` is s(t − θ) with its
/// breakpoints shifted by θ.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace signals {

/// No breakpoint.
inline constexpr double never = std::numeric_limits<double>::infinity();

/// The first breakpoint of `s` strictly after t (+inf for signals that declare none).
/// @param s any callable signal
/// @param t the time
/// @return the breakpoint (+inf if none); throws only what s.next_breakpoint throws
template <class S>
double next_breakpoint(const S& s, double t) {
  if constexpr (::dobc::detail::has_next_breakpoint<S>::value) return s.next_breakpoint(t);
  else return never;
}

/// True if S declares its breakpoints (has `double next_breakpoint(double) const`): every
/// signal of this file, `smooth(f)` and `with_breakpoints(f, ...)`; false for a raw callable.
template <class S>
inline constexpr bool declares_breakpoints = ::dobc::detail::has_next_breakpoint<S>::value;

namespace detail {
// the first k*period + offset strictly after t
inline double next_multiple(double t, double period, double offset) {
  double k = std::floor((t - offset) / period) + 1.0;
  double b = offset + k * period;
  if (b <= t) b = offset + (k + 1.0) * period;
  return b;
}
}  // namespace detail

/// c for all t.
struct Constant {
  double value = 0.0;
  /// @return the constant; never throws
  double operator()(double) const noexcept { return value; }
  /// @return +inf (smooth); never throws
  double next_breakpoint(double) const noexcept { return never; }
};
/// @param c the value
/// @return the constant signal
/// @throws dobc::invalid_argument naming "constant.value" if c is not finite
inline Constant constant(double c) {
  validate::finite(c, "constant.value");
  return Constant{c};
}

/// Step: `before` for t < t0, `after` for t >= t0.
/// @f[ s(t) = \text{before} + (\text{after}-\text{before})\,1(t - t_0) @f]
struct Step {
  double t0 = 0.0, after = 1.0, before = 0.0;
  /// @param t the time
  /// @return the value at t; never throws
  double operator()(double t) const noexcept { return t >= t0 ? after : before; }
  /// @param t the time
  /// @return t0 if t < t0, +inf otherwise; never throws
  double next_breakpoint(double t) const noexcept { return t < t0 ? t0 : never; }
};
/// @param t0     the switching time
/// @param after  the value from t0 on
/// @param before the value before t0 (0 by default)
/// @return the step
/// @throws dobc::invalid_argument naming "step.t0", "step.after" or "step.before" if not
///         finite
inline Step step(double t0, double after, double before = 0.0) {
  validate::finite(t0, "step.t0");
  validate::finite(after, "step.after");
  validate::finite(before, "step.before");
  return Step{t0, after, before};
}

/// Ramp: 0 for t < t0, slope (t - t0) afterwards.
struct Ramp {
  double t0 = 0.0, slope = 1.0;
  /// @param t the time
  /// @return the value at t; never throws
  double operator()(double t) const noexcept { return t >= t0 ? slope * (t - t0) : 0.0; }
  /// @param t the time
  /// @return t0 if t < t0, +inf otherwise; never throws
  double next_breakpoint(double t) const noexcept { return t < t0 ? t0 : never; }  // the kink
};
/// @param t0    the start time
/// @param slope the slope
/// @return the ramp
/// @throws dobc::invalid_argument naming "ramp.t0" or "ramp.slope" if not finite
inline Ramp ramp(double t0, double slope) {
  validate::finite(t0, "ramp.t0");
  validate::finite(slope, "ramp.slope");
  return Ramp{t0, slope};
}

/// @f[ s(t) = A \sin(\omega t + \varphi) + \text{offset} @f]
struct Sine {
  double amplitude = 1.0, omega = 1.0, phase = 0.0, offset = 0.0;
  /// @param t the time
  /// @return the value at t; never throws
  double operator()(double t) const noexcept {
    return amplitude * std::sin(omega * t + phase) + offset;
  }
  /// @return +inf (smooth); never throws
  double next_breakpoint(double) const noexcept { return never; }
};
/// @param amplitude A
/// @param omega     ω (rad per time unit)
/// @param phase     φ (0 by default)
/// @param offset    the offset (0 by default)
/// @return the sine
/// @throws dobc::invalid_argument naming "sine.amplitude", "sine.omega", "sine.phase" or
///         "sine.offset" if not finite
inline Sine sine(double amplitude, double omega, double phase = 0.0, double offset = 0.0) {
  validate::finite(amplitude, "sine.amplitude");
  validate::finite(omega, "sine.omega");
  validate::finite(phase, "sine.phase");
  validate::finite(offset, "sine.offset");
  return Sine{amplitude, omega, phase, offset};
}

/// Square wave of the given period: +A on the first half of each period, -A on the second
/// (i.e. A·sign(sin(2πt/period)) with the value +A at the switching instants t = k·period).
struct Square {
  double amplitude = 1.0, period = 1.0, offset = 0.0;
  /// @param t the time
  /// @return the value at t; never throws
  double operator()(double t) const noexcept {
    const double ph = t / period - std::floor(t / period);
    return (ph < 0.5 ? amplitude : -amplitude) + offset;
  }
  /// @param t the time
  /// @return the next switching instant (a multiple of period/2) after t; never throws
  double next_breakpoint(double t) const noexcept {
    return detail::next_multiple(t, 0.5 * period, 0.0);
  }
};
/// @param amplitude A
/// @param period    the period, > 0
/// @param offset    the offset (0 by default)
/// @return the square wave
/// @throws dobc::invalid_argument naming "square.amplitude" or "square.offset" (not finite)
///         or "square.period" (not finite and > 0)
inline Square square(double amplitude, double period, double offset = 0.0) {
  validate::finite(amplitude, "square.amplitude");
  validate::positive(period, "square.period");
  validate::finite(offset, "square.offset");
  return Square{amplitude, period, offset};
}

/// Sawtooth rising from `low` to `high` over each period, then dropping back:
/// @f[ s(t) = \text{low} + (\text{high}-\text{low})\,\frac{\operatorname{mod}(t, T)}{T} @f]
struct Sawtooth {
  double low = 0.0, high = 1.0, period = 1.0;
  /// @param t the time
  /// @return the value at t; never throws
  double operator()(double t) const noexcept {
    const double ph = t / period - std::floor(t / period);
    return low + (high - low) * ph;
  }
  /// @param t the time
  /// @return the next multiple of the period after t; never throws
  double next_breakpoint(double t) const noexcept { return detail::next_multiple(t, period, 0.0); }
};
/// @param low    the value at the start of each period
/// @param high   the value approached at the end of each period
/// @param period the period T, > 0
/// @return the sawtooth
/// @throws dobc::invalid_argument naming "sawtooth.low" or "sawtooth.high" (not finite) or
///         "sawtooth.period" (not finite and > 0)
inline Sawtooth sawtooth(double low, double high, double period) {
  validate::finite(low, "sawtooth.low");
  validate::finite(high, "sawtooth.high");
  validate::positive(period, "sawtooth.period");
  return Sawtooth{low, high, period};
}

/// Linear interpolation in a table of (t, value) breakpoints with strictly increasing t;
/// held constant before the first and after the last breakpoint.
class PiecewiseLinear {
 public:
  /// @param times  the breakpoint times, non-empty, finite, strictly increasing
  /// @param values the values, as many as times, finite
  /// @throws dobc::invalid_argument naming "piecewise_linear.times" (empty, not finite, not
  ///         strictly increasing) or "piecewise_linear.values" (wrong size, not finite)
  PiecewiseLinear(std::vector<double> times, std::vector<double> values)
      : t_(std::move(times)), v_(std::move(values)) {
    validate::require(!t_.empty(), "piecewise_linear.times", "must not be empty");
    validate::require(t_.size() == v_.size(), "piecewise_linear.values",
                      "must have as many entries as times");
    for (std::size_t i = 0; i < t_.size(); ++i) {
      validate::finite(t_[i], "piecewise_linear.times");
      validate::finite(v_[i], "piecewise_linear.values");
      if (i > 0)
        validate::require(t_[i] > t_[i - 1], "piecewise_linear.times",
                          "must be strictly increasing");
    }
  }
  /// @param t the time
  /// @return the interpolated value; never throws
  double operator()(double t) const noexcept {
    if (t <= t_.front()) return v_.front();
    if (t >= t_.back()) return v_.back();
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const std::size_t i = static_cast<std::size_t>(it - t_.begin());
    const double w = (t - t_[i - 1]) / (t_[i] - t_[i - 1]);
    return v_[i - 1] + w * (v_[i] - v_[i - 1]);
  }
  /// The next table time (a kink of the interpolant).
  /// @param t the time
  /// @return the first table time after t (+inf if none); never throws
  double next_breakpoint(double t) const noexcept {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    return it == t_.end() ? never : *it;
  }

 private:
  std::vector<double> t_, v_;
};
/// @param times  the breakpoint times, non-empty, finite, strictly increasing
/// @param values the values, as many as times, finite
/// @return the signal
/// @throws dobc::invalid_argument naming "piecewise_linear.times" or
///         "piecewise_linear.values" (see the constructor)
inline PiecewiseLinear piecewise_linear(std::vector<double> times, std::vector<double> values) {
  return PiecewiseLinear(std::move(times), std::move(values));
}

/// a(t) + b(t).
template <class A, class B>
struct Sum {
  static_assert(declares_breakpoints<A> && declares_breakpoints<B>,
                "dobc::signals::sum: a raw callable does not say how it treats breakpoints: wrap it in signals::with_breakpoints(f, {t1, ...}) (its jumps and kinks) or signals::smooth(f) (none)");
  A a;
  B b;
  /// @param t the time
  /// @return a(t) + b(t); throws only what a or b throws
  double operator()(double t) const { return a(t) + b(t); }
  /// @param t the time
  /// @return the earlier of the two signals' next breakpoints; throws only what theirs throw
  double next_breakpoint(double t) const {
    return std::min(signals::next_breakpoint(a, t), signals::next_breakpoint(b, t));
  }
};
/// @param a the first signal
/// @param b the second signal
/// @return a + b; throws only what copying the signals throws
template <class A, class B>
Sum<A, B> sum(A a, B b) {
  return Sum<A, B>{std::move(a), std::move(b)};
}

/// s(t - delay).
template <class S>
struct Shifted {
  static_assert(declares_breakpoints<S>,
                "dobc::signals::shifted: a raw callable does not say how it treats breakpoints: wrap it in signals::with_breakpoints(f, {t1, ...}) (its jumps and kinks) or signals::smooth(f) (none)");
  S s;
  double delay;
  /// @param t the time
  /// @return s(t - delay); throws only what s throws
  double operator()(double t) const { return s(t - delay); }
  /// @param t the time
  /// @return s's next breakpoint after t - delay, plus delay; throws only what s's throws
  double next_breakpoint(double t) const { return signals::next_breakpoint(s, t - delay) + delay; }
};
/// @param s     the signal
/// @param delay the delay (may be negative: an advance)
/// @return s(t - delay)
/// @throws dobc::invalid_argument naming "shifted.delay" if not finite
template <class S>
Shifted<S> shifted(S s, double delay) {
  validate::finite(delay, "shifted.delay");
  return Shifted<S>{std::move(s), delay};
}

/// A dead time: s(t - theta), theta >= 0, with s's breakpoints shifted by theta (a step of s
/// at t_b is a breakpoint at t_b + theta). The same type as shifted().
/// @param s     the signal (declaring its breakpoints)
/// @param theta the dead time, >= 0
/// @return s(t - theta)
/// @throws dobc::invalid_argument naming "delayed.theta" if negative or not finite
template <class S>
Shifted<S> delayed(S s, double theta) {
  validate::nonnegative(theta, "delayed.theta");
  return Shifted<S>{std::move(s), theta};
}

/// s(t) for t >= t0, 0 before ("switched on at t0", not shifted).
template <class S>
struct After {
  static_assert(declares_breakpoints<S>,
                "dobc::signals::after: a raw callable does not say how it treats breakpoints: wrap it in signals::with_breakpoints(f, {t1, ...}) (its jumps and kinks) or signals::smooth(f) (none)");
  S s;
  double t0;
  /// @param t the time
  /// @return s(t) for t >= t0, 0 before; throws only what s throws
  double operator()(double t) const { return t >= t0 ? s(t) : 0.0; }
  /// @param t the time
  /// @return t0 if t < t0, otherwise s's next breakpoint; throws only what s's throws
  double next_breakpoint(double t) const {
    return t < t0 ? t0 : signals::next_breakpoint(s, t);
  }
};
/// @param t0 the switch-on time
/// @param s  the signal
/// @return the switched-on signal
/// @throws dobc::invalid_argument naming "after.t0" if not finite
template <class S>
After<S> after(double t0, S s) {
  validate::finite(t0, "after.t0");
  return After<S>{std::move(s), t0};
}

/// A raw callable declared smooth: f(t), no breakpoint (its value and slope are continuous for
/// all t; the integration error of a step is then that of the stepper's order).
template <class F>
struct Smooth {
  static_assert(!declares_breakpoints<F>,
                "dobc::signals::smooth: the callable declares its own breakpoints (next_breakpoint): "
                "pass it as it is");
  F f;
  /// @param t the time
  /// @return f(t); throws only what f throws
  auto operator()(double t) const { return f(t); }
  /// @return +inf: declared smooth; never throws
  double next_breakpoint(double) const noexcept { return never; }
};
/// @param f a callable f(t) (double or an Eigen vector), smooth in t
/// @return the signal f, declaring no breakpoint; throws only what copying f throws
template <class F>
Smooth<F> smooth(F f) {
  return Smooth<F>{std::move(f)};
}

/// A raw callable with a declared list of breakpoints (the times of its jumps and kinks; the
/// list is sorted, repeated times count once). Owns its list (allocated at construction).
template <class F>
class WithBreakpoints {
 public:
  /// @param f     the callable f(t) (double or an Eigen vector)
  /// @param times its breakpoints, finite (any order)
  /// @throws dobc::invalid_argument naming "with_breakpoints.times" if one is not finite
  WithBreakpoints(F f, std::vector<double> times) : f_(std::move(f)), t_(std::move(times)) {
    for (double b : t_) validate::finite(b, "with_breakpoints.times");
    std::sort(t_.begin(), t_.end());
    t_.erase(std::unique(t_.begin(), t_.end()), t_.end());
  }
  /// @param t the time
  /// @return f(t); throws only what f throws
  auto operator()(double t) const { return f_(t); }
  /// @param t the time
  /// @return the first declared time strictly after t (+inf if none; or f's own, if earlier);
  ///         throws only what f's next_breakpoint throws
  double next_breakpoint(double t) const {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const double b = it == t_.end() ? never : *it;
    return std::min(b, signals::next_breakpoint(f_, t));
  }
  /// @return the declared breakpoints, sorted; never throws
  const std::vector<double>& breakpoints() const noexcept { return t_; }

 private:
  F f_;
  std::vector<double> t_;
};
/// @param f     the callable f(t)
/// @param times the times of its jumps and kinks, finite
/// @return f with the declared breakpoints
/// @throws dobc::invalid_argument naming "with_breakpoints.times" if one is not finite
template <class F>
WithBreakpoints<F> with_breakpoints(F f, std::vector<double> times) {
  return WithBreakpoints<F>(std::move(f), std::move(times));
}

/// The vector signal (s1(t), ..., sn(t)) (an Eigen::Matrix<double, n, 1>) of scalar signals,
/// with the breakpoints of all of them: the disturbance of a plant with n_d = n channels.
template <class... S>
struct Stacked {
  static_assert(sizeof...(S) >= 1, "dobc::signals::stacked: at least one signal");
  static_assert((declares_breakpoints<S> && ...),
                "dobc::signals::stacked: a raw callable does not say how it treats breakpoints: "
                "wrap it in signals::with_breakpoints(f, {t1, ...}) (its jumps and kinks) or "
                "signals::smooth(f) (none)");
  static constexpr int n = static_cast<int>(sizeof...(S));
  using Value = Eigen::Matrix<double, n, 1>;
  std::tuple<S...> s;
  /// @param t the time
  /// @return (s1(t), ..., sn(t)); throws only what the signals throw
  Value operator()(double t) const {
    return std::apply(
        [t](const S&... si) {
          Value v;
          int i = 0;
          ((v.coeffRef(i++) = static_cast<double>(si(t))), ...);
          return v;
        },
        s);
  }
  /// @param t the time
  /// @return the earliest of the signals' next breakpoints; throws only what theirs throw
  double next_breakpoint(double t) const {
    return std::apply(
        [t](const S&... si) { return std::min({never, signals::next_breakpoint(si, t)...}); }, s);
  }
};
/// @param s the scalar signals, in channel order
/// @return the vector signal; throws only what copying the signals throws
template <class... S>
Stacked<S...> stacked(S... s) {
  return Stacked<S...>{std::tuple<S...>(std::move(s)...)};
}

/// Any two signal types add with `+`.
/// @param a the first signal
/// @param b the second signal
/// @return Sum{a, b}; throws only what copying the signals throws
template <class A, class B,
          class = decltype(std::declval<const A&>()(0.0) + std::declval<const B&>()(0.0))>
Sum<A, B> operator+(A a, B b) {
  return Sum<A, B>{std::move(a), std::move(b)};
}

}  // namespace signals
}  // namespace dobc
