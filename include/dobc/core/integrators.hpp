#pragma once
/// @file
/// Fixed-step explicit integrators: Euler (order 1), Heun (order 2), classic Runge-Kutta
/// (order 4). They are stateless steppers over any callable right-hand side, in the style of
/// boost odeint:
///
///   - `f(t, x)` returning dx/dt, or
///   - `f(t, x, dxdt)` writing dx/dt into a pre-sized `dxdt` (no allocation for dynamic sizes).
///
/// The state `x` may be a `double`, a fixed-size or a dynamic-size Eigen column vector.
/// The scratch variant `step(f, t, x, h, scratch)` advances `x` in place with caller-owned
/// temporaries: with fixed sizes, or with the in-place callable form, it allocates nothing.
///
/// One step from t to t+h of dx/dt = f(t, x):
/// @f[ \text{Euler: } x_{k+1} = x_k + h f(t_k, x_k) @f]
/// @f[ \text{Heun: } k_1 = f(t_k,x_k),\; k_2 = f(t_k+h, x_k+h k_1),\;
///     x_{k+1} = x_k + \tfrac{h}{2}(k_1+k_2) @f]
/// @f[ \text{RK4: } x_{k+1} = x_k + \tfrac{h}{6}(k_1 + 2k_2 + 2k_3 + k_4) @f]
/// (tests/test_integrators.cpp measures the orders 1, 2, 4.)
#include <cmath>
#include <type_traits>
#include <utility>

namespace dobc {

namespace detail {
template <class F, class X>
inline void eval_rhs(F& f, double t, const X& x, X& dx) {
  if constexpr (std::is_invocable_v<F&, double, const X&, X&>) {
    f(t, x, dx);
  } else {
    dx = f(t, x);
  }
}
}  // namespace detail

/// Caller-owned temporaries for the steppers (sized like the state).
template <class X>
struct StepScratch {
  X k1, k2, k3, k4, tmp;
  StepScratch() = default;
  /// @param like a state of the right size (dynamic sizes: allocates here, once)
  explicit StepScratch(const X& like) : k1(like), k2(like), k3(like), k4(like), tmp(like) {}
};

/// The returning form shared by all steppers: `x1 = Stepper::step(f, t, x0, h)`.
template <class Derived>
struct StepperBase {
  /// One step from t to t + h, returning the new state (allocates its temporaries for
  /// dynamic sizes; use the scratch form in a real-time loop).
  /// @param f right-hand side, `f(t, x)` returning dx/dt or `f(t, x, dxdt)` writing it
  /// @param t time at the start of the step
  /// @param x state at t
  /// @param h step size (not checked)
  /// @return the state at t + h. Never throws unless `f` does.
  template <class F, class X>
  static X step(F&& f, double t, const X& x, double h) {
    X y = x;
    StepScratch<X> s(x);
    Derived::step(f, t, y, h, s);
    return y;
  }
};

/// Explicit (forward) Euler, order 1.
struct Euler : StepperBase<Euler> {
  using StepperBase<Euler>::step;
  static constexpr int order = 1;
  /// One step in place with caller-owned temporaries (allocates nothing).
  /// @param f right-hand side, `f(t, x)` or `f(t, x, dxdt)`
  /// @param t time at the start of the step
  /// @param x state, advanced from t to t + h in place
  /// @param h step size (not checked)
  /// @param s scratch sized like `x`. Never throws unless `f` does.
  template <class F, class X>
  static void step(F&& f, double t, X& x, double h, StepScratch<X>& s) {
    detail::eval_rhs(f, t, x, s.k1);
    x += h * s.k1;
  }
};

/// Heun's method (explicit trapezoid, RK2), order 2.
struct Heun : StepperBase<Heun> {
  using StepperBase<Heun>::step;
  static constexpr int order = 2;
  /// One step in place with caller-owned temporaries (allocates nothing).
  /// @param f right-hand side, `f(t, x)` or `f(t, x, dxdt)`
  /// @param t time at the start of the step
  /// @param x state, advanced from t to t + h in place
  /// @param h step size (not checked)
  /// @param s scratch sized like `x`. Never throws unless `f` does.
  template <class F, class X>
  static void step(F&& f, double t, X& x, double h, StepScratch<X>& s) {
    detail::eval_rhs(f, t, x, s.k1);
    s.tmp = x + h * s.k1;
    detail::eval_rhs(f, t + h, s.tmp, s.k2);
    x += (0.5 * h) * (s.k1 + s.k2);
  }
};

/// Classic fourth-order Runge-Kutta, order 4.
struct Rk4 : StepperBase<Rk4> {
  using StepperBase<Rk4>::step;
  static constexpr int order = 4;
  /// One step in place with caller-owned temporaries (allocates nothing).
  /// @param f right-hand side, `f(t, x)` or `f(t, x, dxdt)`
  /// @param t time at the start of the step
  /// @param x state, advanced from t to t + h in place
  /// @param h step size (not checked)
  /// @param s scratch sized like `x`. Never throws unless `f` does.
  template <class F, class X>
  static void step(F&& f, double t, X& x, double h, StepScratch<X>& s) {
    const double h2 = 0.5 * h;
    detail::eval_rhs(f, t, x, s.k1);
    s.tmp = x + h2 * s.k1;
    detail::eval_rhs(f, t + h2, s.tmp, s.k2);
    s.tmp = x + h2 * s.k2;
    detail::eval_rhs(f, t + h2, s.tmp, s.k3);
    s.tmp = x + h * s.k3;
    detail::eval_rhs(f, t + h, s.tmp, s.k4);
    x += (h / 6.0) * (s.k1 + 2.0 * s.k2 + 2.0 * s.k3 + s.k4);
  }
};

/// Integrates from t0 to t1 in N = ceil((t1 - t0)/h) equal steps (so the last step lands on
/// t1 exactly and no step exceeds h); `x` is advanced in place. Returns N.
/// @tparam Stepper Euler, Heun or Rk4
/// @param f  right-hand side, `f(t, x)` or `f(t, x, dxdt)`
/// @param t0 start time
/// @param t1 end time; nothing is done (returns 0) unless t1 > t0
/// @param x  state at t0, advanced in place to t1
/// @param h  largest step size; nothing is done (returns 0) unless h > 0
/// @param s  scratch sized like `x` (the overload without it allocates one)
/// @return the number of steps N. Never throws unless `f` does.
template <class Stepper, class F, class X>
long integrate(F&& f, double t0, double t1, X& x, double h, StepScratch<X>& s) {
  if (!(t1 > t0) || !(h > 0.0)) return 0;
  const double span = t1 - t0;
  long n = static_cast<long>(std::ceil(span / h - 1e-9));
  if (n < 1) n = 1;
  const double hk = span / static_cast<double>(n);
  for (long k = 0; k < n; ++k) Stepper::step(f, t0 + static_cast<double>(k) * hk, x, hk, s);
  return n;
}
/// integrate() with its own scratch (allocates it for dynamic sizes); same parameters.
template <class Stepper, class F, class X>
long integrate(F&& f, double t0, double t1, X& x, double h) {
  StepScratch<X> s(x);
  return integrate<Stepper>(f, t0, t1, x, h, s);
}

}  // namespace dobc
