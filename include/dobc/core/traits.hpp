#pragma once
/// @file
/// Small compile-time helpers shared by the composition layer (controllers, loop, runner):
/// size arithmetic over `Eigen::Dynamic`, scalar <-> 1-vector conversion (so that SISO laws
/// may take and return `double`), detection of optional members, and DOBC_ALWAYS_INLINE.
#include <type_traits>
#include <utility>

#include <Eigen/Core>

/// Asks GCC and Clang to inline a function (or a lambda: `[&](...) DOBC_ALWAYS_INLINE {...}`)
/// at every call; empty for other compilers. Used where a composed function is called at
/// several sites of a hot loop (the runner's right-hand side, four RK4 stages): at -O2 GCC
/// does not inline a body of that size called from several places, and each stage then
/// passes the state through memory; and on the fixed-size products of the observers'
/// sampled steps (detail::matvec, LinearDo::step), which GCC otherwise inlined or not
/// depending on the rest of the translation unit. A function template marked with it must
/// also be declared `inline` (GCC warns otherwise).
#if defined(__GNUC__) || defined(__clang__)
#define DOBC_ALWAYS_INLINE __attribute__((always_inline))
#else
#define DOBC_ALWAYS_INLINE
#endif
/// DOBC_UNLIKELY(c): c, with the hint that it is rarely true (a rejected sample, the first
/// one): the compiler lays the common path of a per-sample function out straight.
#if defined(__GNUC__) || defined(__clang__)
#define DOBC_UNLIKELY(c) __builtin_expect(static_cast<bool>(c), 0)
#else
#define DOBC_UNLIKELY(c) static_cast<bool>(c)
#endif

namespace dobc {
namespace detail {

/// a + b, Dynamic if either is.
constexpr int size_sum(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}
/// True when two compile-time sizes may agree (equal, or one of them Dynamic).
constexpr bool sizes_compatible(int a, int b) {
  return a == Eigen::Dynamic || b == Eigen::Dynamic || a == b;
}

template <class T>
struct is_eigen : std::is_base_of<Eigen::EigenBase<std::decay_t<T>>, std::decay_t<T>> {};
template <class T>
inline constexpr bool is_eigen_v = is_eigen<T>::value;

/// Converts the value a law returned (a `double`, or any Eigen expression) to the vector type
/// V. A `double` is accepted only for a 1-vector V (checked at compile time).
template <class V, class T>
V to_vector(const T& v) {
  if constexpr (is_eigen_v<T>) {
    return V(v);
  } else {
    static_assert(std::is_arithmetic_v<T>,
                  "dobc: a law must return an Eigen vector of the input size, or a double "
                  "for a single input");
    static_assert(V::RowsAtCompileTime == 1 || V::RowsAtCompileTime == Eigen::Dynamic,
                  "dobc: a law returned a double, but the input has more than one channel");
    V out;
    if constexpr (V::RowsAtCompileTime == Eigen::Dynamic) out.resize(1);
    out(0) = static_cast<double>(v);
    return out;
  }
}

/// The scalar view of a 1-vector (for SISO laws written with doubles), else the vector itself.
template <class V>
decltype(auto) scalar_if_siso(const V& v) {
  if constexpr (is_eigen_v<V>) {
    if constexpr (std::decay_t<V>::RowsAtCompileTime == 1 && std::decay_t<V>::ColsAtCompileTime == 1)
      return static_cast<double>(v(0));
    else
      return (v);
  } else {
    return (v);
  }
}

// ---- optional members -------------------------------------------------------------------
template <class T, class = void>
struct has_set_time : std::false_type {};
template <class T>
struct has_set_time<T, std::void_t<decltype(std::declval<T&>().set_time(0.0))>> : std::true_type {};

template <class T, class = void>
struct has_state_estimate : std::false_type {};
template <class T>
struct has_state_estimate<T, std::void_t<decltype(std::declval<const T&>().state_estimate())>>
    : std::true_type {};

template <class T, class = void>
struct has_next_breakpoint : std::false_type {};
template <class T>
struct has_next_breakpoint<
    T, std::void_t<decltype(std::declval<const T&>().next_breakpoint(0.0))>> : std::true_type {};

// ---- optional in-place forms (run-time sizes: no temporary per call) ---------------------
// The simulator (sim/runner.hpp), dobc::Loop and dobc::Dobc use these forms, when a component
// provides them, on their run-time-sized paths; the by-value forms stay the concept (a user's
// own plant or controller needs only those). Fixed sizes keep the by-value forms.

/// A plant with `void derivative(t, x, u, d, State& dx) const` (dx pre-sized).
template <class P, class = void>
struct has_derivative_into : std::false_type {};
template <class P>
struct has_derivative_into<
    P, std::void_t<decltype(std::declval<const P&>().derivative(
           0.0, std::declval<const typename P::State&>(), std::declval<const typename P::Input&>(),
           std::declval<const typename P::Disturbance&>(), std::declval<typename P::State&>()))>>
    : std::true_type {};
/// A plant with `void output(t, x, u, d, Output& y) const` (y pre-sized).
template <class P, class = void>
struct has_output_into : std::false_type {};
template <class P>
struct has_output_into<
    P, std::void_t<decltype(std::declval<const P&>().output(
           0.0, std::declval<const typename P::State&>(), std::declval<const typename P::Input&>(),
           std::declval<const typename P::Disturbance&>(), std::declval<typename P::Output&>()))>>
    : std::true_type {};
/// A controller with `void output(t, c, y, r, Input& u) const` (continuous form, u pre-sized).
template <class C, class = void>
struct has_control_output_into : std::false_type {};
template <class C>
struct has_control_output_into<
    C, std::void_t<decltype(std::declval<const C&>().output(
           0.0, std::declval<const typename C::State&>(),
           std::declval<const typename C::Measurement&>(),
           std::declval<const typename C::Reference&>(), std::declval<typename C::Input&>()))>>
    : std::true_type {};
/// An observer with `void derivative(t, z, u, y, State& dz) const`.
template <class O, class U, class = void>
struct has_observer_derivative_into : std::false_type {};
template <class O, class U>
struct has_observer_derivative_into<
    O, U, std::void_t<decltype(std::declval<const O&>().derivative(
              0.0, std::declval<const typename O::State&>(), std::declval<const U&>(),
              std::declval<const typename O::Measurement&>(), std::declval<typename O::State&>()))>>
    : std::true_type {};
/// An observer with `void disturbance_output(z, y, Disturbance& d) const`.
template <class O, class = void>
struct has_disturbance_output_into : std::false_type {};
template <class O>
struct has_disturbance_output_into<
    O, std::void_t<decltype(std::declval<const O&>().disturbance_output(
           std::declval<const typename O::State&>(), std::declval<const typename O::Measurement&>(),
           std::declval<typename O::Disturbance&>()))>> : std::true_type {};
/// An observer with `void state_output(z, y, StateEstimate& x) const`.
template <class O, class = void>
struct has_state_output_into : std::false_type {};
template <class O>
struct has_state_output_into<
    O, std::void_t<decltype(std::declval<const O&>().state_output(
           std::declval<const typename O::State&>(), std::declval<const typename O::Measurement&>(),
           std::declval<typename O::StateEstimate&>()))>> : std::true_type {};

/// True for an Eigen type with a run-time size (a double is not).
template <class T>
constexpr bool runtime_sized() {
  if constexpr (is_eigen_v<T>) return std::decay_t<T>::SizeAtCompileTime == Eigen::Dynamic;
  else return false;
}
/// True when any of the types is an Eigen type with a run-time size.
template <class... T>
constexpr bool any_runtime_sized() {
  return (runtime_sized<T>() || ...);
}

}  // namespace detail
}  // namespace dobc
