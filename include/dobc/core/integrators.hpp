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
#include <limits>
#include <type_traits>
#include <utility>

#include "dobc/core/entries.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

namespace detail {
/// True for double and fixed-size Eigen vectors (stage temporaries may live on the stack).
template <class X>
constexpr bool fixed_size() {
  if constexpr (std::is_arithmetic_v<X>) return true;
  else return X::SizeAtCompileTime != -1;  // Eigen::Dynamic
}
template <class F, class T, class X>
DOBC_ALWAYS_INLINE inline void eval_rhs(F& f, T t, const X& x, X& dx) {
  if constexpr (std::is_invocable_v<F&, T, const X&, X&>) {
    f(t, x, dx);
  } else {
    dx = f(t, x);
  }
}
/// Fixed sizes up to this many entries combine the stages entry by entry (as odeint's
/// std::array algebra): a right-hand side writes its entries one by one, and whole-vector
/// (SIMD) reads of them cost a register shuffle or a store-to-load forwarding stall per stage.
constexpr int kScalarStages = 8;
/// True for a fixed-size Eigen vector of at most kScalarStages entries.
template <class X>
constexpr bool scalar_stages() {
  if constexpr (std::is_arithmetic_v<X>) return false;
  else return X::SizeAtCompileTime != -1 && X::SizeAtCompileTime <= kScalarStages;
}
/// Keeps a stage entry a scalar in a register: an empty asm statement (no instruction) that
/// the compiler must assume reads and writes `v`. Without it, GCC's basic-block vectorizer
/// (-O3, and -O2 since GCC 12) packs the entries of a small state into one SIMD register
/// and unpacks them again for the right-hand side, a shuffle on the integration's dependency
/// chain at every stage (benchmarks/bench_runner.cpp, run_continuous on the 2-state Chapter 1
/// loop, GCC 12: -O3 31.4 -> 27.4 ns per step, -O2 33.7 -> 29.4 ns). The arithmetic, and so
/// every result, is unchanged. Other compilers and targets: nothing.
DOBC_ALWAYS_INLINE inline void keep_scalar(double& v) {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__SSE2__))
  __asm__("" : "+x"(v));
#elif (defined(__GNUC__) || defined(__clang__)) && defined(__aarch64__)
  __asm__("" : "+w"(v));
#else
  (void)v;
#endif
}
/// The scalar the stages of a state X are combined in: X itself for a number, X::Scalar for an
/// Eigen vector (double, or float for the float observers: the stage sums then stay in float),
/// double otherwise.
template <class X, class = void>
struct stage_scalar {
  using type = std::conditional_t<std::is_floating_point_v<X>, X, double>;
};
template <class X>
struct stage_scalar<X, std::void_t<typename X::Scalar>> {
  using type = typename X::Scalar;
};
/// y = x + a k (entry by entry for small fixed sizes, else as an expression: the same
/// operations, so the same bits), in the state's scalar (a cast once to it). The entry-by-entry
/// form (keep_scalar) is for double; other scalars (the float observers) take the expression.
template <class X>
DOBC_ALWAYS_INLINE inline void axpy(X& y, const X& x, double a, const X& k) {
  using S = typename stage_scalar<X>::type;
  const S as = static_cast<S>(a);
  if constexpr (scalar_stages<X>() && std::is_same<S, double>::value) {
    auto entry = [&](int i) DOBC_ALWAYS_INLINE {
      S v = x.coeff(i) + as * k.coeff(i);
      keep_scalar(v);
      y.coeffRef(i) = v;
    };
    for_each_entry(entry, std::make_index_sequence<X::SizeAtCompileTime>());
  } else {
    y = x + as * k;
  }
}
/// x += a (k1 + 2 k2 + 2 k3 + k4), summed left to right.
template <class X>
DOBC_ALWAYS_INLINE inline void rk4_sum(X& x, double a, const X& k1, const X& k2, const X& k3,
                                       const X& k4) {
  using S = typename stage_scalar<X>::type;
  const S as = static_cast<S>(a), two = 2;
  if constexpr (scalar_stages<X>() && std::is_same<S, double>::value) {
    auto entry = [&](int i) DOBC_ALWAYS_INLINE {
      S v = x.coeff(i) + as * (k1.coeff(i) + two * k2.coeff(i) + two * k3.coeff(i) + k4.coeff(i));
      keep_scalar(v);
      x.coeffRef(i) = v;
    };
    for_each_entry(entry, std::make_index_sequence<X::SizeAtCompileTime>());
  } else {
    x += as * (k1 + two * k2 + two * k3 + k4);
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
///
/// For fixed-size states (and double) the stage vectors are locals, which the compiler keeps
/// in registers, and up to 8 entries the stages are combined entry by entry
/// (detail::axpy, detail::rk4_sum); the scratch is used for dynamic sizes only (no allocation
/// per step). Both forms perform the same operations in the same order.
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
  DOBC_ALWAYS_INLINE static void step(F&& f, double t, X& x, double h, StepScratch<X>& s) {
    stages(f, t, x, h, s);
  }
  /// One step of a right-hand side that changes only between the three points of the step,
  /// its start, its midpoint (shared by the stages 2 and 3) and its end: `f(point, x)` or
  /// `f(point, x, dxdt)` with point = 0, 1, 2 for t, t + h/2, t + h. The same stages as
  /// step() (which is this with f evaluated at t + point h/2); for a right-hand side whose
  /// costly part depends on the point only (a model evaluated at a sampled, interpolated
  /// measurement: the nonlinear observers' sampled step), evaluated once per point.
  /// @param f right-hand side, `f(int point, x)` or `f(int point, x, dxdt)`
  /// @param x state, advanced over the step in place
  /// @param h step size (not checked)
  /// @param s scratch sized like `x`. Never throws unless `f` does.
  template <class F, class X>
  DOBC_ALWAYS_INLINE static void step_points(F&& f, X& x, double h, StepScratch<X>& s) {
    stages(f, Points{}, x, h, s);
  }

 private:
  // step_points' clock: the stages' "times" are the points 0, 1, 2
  struct Points {};
  static double start(double t) { return t; }
  static double mid(double t, double h2) { return t + h2; }
  static double end(double t, double h) { return t + h; }
  static int start(Points) { return 0; }
  static int mid(Points, double) { return 1; }
  static int end(Points, double) { return 2; }

  template <class F, class T, class X>
  DOBC_ALWAYS_INLINE static void stages(F& f, T t, X& x, double h, StepScratch<X>& s) {
    if constexpr (detail::fixed_size<X>()) {
      X k1, k2, k3, k4, tmp;
      body(f, t, x, h, k1, k2, k3, k4, tmp);
    } else {
      body(f, t, x, h, s.k1, s.k2, s.k3, s.k4, s.tmp);
    }
  }
  template <class F, class T, class X>
  DOBC_ALWAYS_INLINE static void body(F& f, T t, X& x, double h, X& k1, X& k2, X& k3, X& k4,
                                      X& tmp) {
    const double h2 = 0.5 * h, h6 = h / 6.0;
    detail::eval_rhs(f, start(t), x, k1);
    detail::axpy(tmp, x, h2, k1);
    detail::eval_rhs(f, mid(t, h2), tmp, k2);
    detail::axpy(tmp, x, h2, k2);
    detail::eval_rhs(f, mid(t, h2), tmp, k3);
    detail::axpy(tmp, x, h, k3);
    detail::eval_rhs(f, end(t, h), tmp, k4);
    detail::rk4_sum(x, h6, k1, k2, k3, k4);
  }
};

namespace detail {
/// Time at which the right-hand side is evaluated inside a segment ending at `end`: stages at
/// (or, by rounding, past) the end of a segment that ends on a breakpoint see the left limit,
/// the largest double below the breakpoint.
struct StageClock {
  double end = 0.0, left = 0.0;
  bool at_breakpoint = false;
  double operator()(double tau) const noexcept {
    return (at_breakpoint && tau >= left) ? left : tau;
  }
};

/// Advances x from ta to tb in ceil((tb - ta)/h) equal steps, landing on every breakpoint that
/// next_bp(t) reports in (ta, tb] and calling f with the left limit at each one (StageClock).
/// Returns the number of steps.
template <class Stepper, class F, class X, class Bp>
long advance(F& f, double ta, double tb, X& x, double h, StepScratch<X>& s, const Bp& next_bp) {
  long steps = 0;
  double a = ta;
  while (a < tb) {
    double bp = next_bp(a);
    if (!(bp > a)) bp = tb;  // a breakpoint that does not advance (rounding): ignore it
    const bool at_bp = bp <= tb;
    const double b = at_bp ? bp : tb;
    long n = static_cast<long>(std::ceil((b - a) / h - 1e-9));
    if (n < 1) n = 1;
    const double hk = (b - a) / static_cast<double>(n);
    if (at_bp) {
      StageClock clock{b, std::nextafter(b, -std::numeric_limits<double>::infinity()), true};
      auto fl = [&f, &clock](double tau, const X& xx, X& dx) { eval_rhs(f, clock(tau), xx, dx); };
      for (long k = 0; k < n; ++k) Stepper::step(fl, a + static_cast<double>(k) * hk, x, hk, s);
    } else {  // no breakpoint up to tb: the clock would be the identity
      for (long k = 0; k < n; ++k) Stepper::step(f, a + static_cast<double>(k) * hk, x, hk, s);
    }
    steps += n;
    a = b;
  }
  return steps;
}

inline void check_span(double t0, double t1, double h, double max_steps = 1e12) {
  validate::finite(t0, "t0");
  validate::require(std::isfinite(t1) && t1 > t0, "t1", "must be finite and > t0");
  validate::positive(h, "h");
  validate::require((t1 - t0) / h <= max_steps, "h",
                    "is too small for the span (more than 1e12 steps)");
}
}  // namespace detail

/// Integrates from t0 to t1 in N = ceil((t1 - t0)/h) equal steps (so the last step lands on
/// t1 exactly and no step exceeds h); `x` is advanced in place. Returns N.
/// @tparam Stepper Euler, Heun or Rk4
/// @param f  right-hand side, `f(t, x)` or `f(t, x, dxdt)`
/// @param t0 start time
/// @param t1 end time (> t0)
/// @param x  state at t0, advanced in place to t1
/// @param h  largest step size (> 0)
/// @param s  scratch sized like `x` (the overload without it allocates one)
/// @return the number of steps N.
/// @throws dobc::invalid_argument naming "t0", "t1" (not finite, or not after t0) or "h" (not
///         finite and > 0, or more than 1e12 steps).
template <class Stepper, class F, class X>
long integrate(F&& f, double t0, double t1, X& x, double h, StepScratch<X>& s) {
  return integrate<Stepper>(f, t0, t1, x, h, s, [](double) {
    return std::numeric_limits<double>::infinity();
  });
}
/// As above, landing a step exactly on every breakpoint `next_bp(t)` reports (the first
/// discontinuity of the right-hand side strictly after t, e.g. `signals::next_breakpoint(d, t)`,
/// +inf for none); the step that ends on a breakpoint evaluates f with its left limit.
template <class Stepper, class F, class X, class Bp>
long integrate(F&& f, double t0, double t1, X& x, double h, StepScratch<X>& s, const Bp& next_bp) {
  detail::check_span(t0, t1, h);
  return detail::advance<Stepper>(f, t0, t1, x, h, s, next_bp);
}
/// integrate() with its own scratch (allocates it for dynamic sizes); same parameters.
template <class Stepper, class F, class X>
long integrate(F&& f, double t0, double t1, X& x, double h) {
  StepScratch<X> s(x);
  return integrate<Stepper>(f, t0, t1, x, h, s);
}

}  // namespace dobc
