#pragma once
/// @file
/// Lie derivatives by automatic differentiation (Eigen's unsupported AutoDiff module), for the
/// relative degrees, decoupling matrices and compensation gains of Chapter 8 (and any
/// input-affine design @f$ \dot x = f(x) + g(x) u + p(x) d,\ y = h(x) @f$).
///
/// With the Jacobian @f$ J_k(x) = \partial (L_f^k h)/\partial x @f$,
/// @f[ L_f^0 h = h,\qquad L_f^{k} h = J_{k-1}(x)\, f(x),\qquad
///     L_v L_f^k h = J_k(x)\, v(x) , @f]
/// where v is a vector field (an Nx-vector) or a matrix of columns v = [v_1, ..., v_m]
/// (then the result has one column L_{v_j} L_f^k h per field, e.g. the rows of the decoupling
/// matrix (8.35) for v = g). Each order is one more level of nested forward-mode AutoDiff:
/// `AutoDiffScalar<Matrix<S, Nx, 1>>` over the scalar S of the level below, all sizes fixed, so
/// nothing is allocated and the derivatives are exact to round-off (no finite differences).
///
/// **The callables** must be generic in the scalar type, so that they can be evaluated on
/// nested AutoDiff scalars:
/// @code
/// auto f = [](const auto& x) {            // x: Eigen::Matrix<S, Nx, 1>, S any scalar
///   using S = typename std::decay_t<decltype(x)>::Scalar;
///   using std::sin;                       // ADL finds Eigen's AutoDiff sin for AD scalars
///   return Eigen::Matrix<S, 2, 1>(x(1), sin(x(0)));
/// };
/// auto h = [](const auto& x) { return Eigen::Matrix<typename std::decay_t<decltype(x)>::Scalar, 1, 1>(x(0)); };
/// Eigen::Matrix<double, 1, 1> L2 = dobc::lie_derivative<2>(f, h, x);     // L_f^2 h
/// Eigen::Matrix<double, 1, 1> LgLf = dobc::lie_derivative<1>(g, f, h, x); // L_g L_f h
/// @endcode
/// h returns an Ny column, f an Nx column, v an Nx x m matrix (m = 1: a column), each with
/// the scalar type of its argument. The cost of order K grows like Nx^K per operation: meant
/// for the small orders of relative-degree designs (tests/test_lie_derivative.cpp checks
/// orders 1-3 against hand-derived derivatives to 1e-12).
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace dobc {
namespace lie {

/// The scalar type of an Eigen vector argument.
template <class X>
using scalar_of = typename std::decay_t<X>::Scalar;

/// Value and Jacobian of a generic vector function at x.
template <class S, int M, int N>
struct ValueJacobian {
  Eigen::Matrix<S, M, 1> value;     ///< fn(x)
  Eigen::Matrix<S, M, N> jacobian;  ///< ∂fn/∂x at x
};

/// fn(x) and its Jacobian ∂fn/∂x by one level of forward-mode AutoDiff over the scalar S of x
/// (S may itself be an AutoDiff scalar: that is how the orders nest).
/// @param fn a generic callable, fn(Eigen::Matrix<T, N, 1>) -> Eigen::Matrix<T, M, 1> for any T
/// @param x  the point, Eigen::Matrix<S, N, 1>
/// @return value and Jacobian (M x N); throws only what fn throws; allocates nothing (fixed
///         sizes)
template <class Fn, class S, int N>
auto value_jacobian(const Fn& fn, const Eigen::Matrix<S, N, 1>& x) {
  static_assert(N > 0, "dobc::lie: the state size must be fixed and positive");
  using Der = Eigen::Matrix<S, N, 1>;
  using A = Eigen::AutoDiffScalar<Der>;
  Eigen::Matrix<A, N, 1> xa;
  for (int i = 0; i < N; ++i) {
    xa(i).value() = x(i);
    xa(i).derivatives() = Der::Unit(i);
  }
  using R = std::decay_t<decltype(fn(xa))>;
  constexpr int M = R::RowsAtCompileTime;
  static_assert(M > 0 && R::ColsAtCompileTime == 1,
                "dobc::lie: the function must return a fixed-size Eigen column vector");
  const Eigen::Matrix<A, M, 1> ya = fn(xa);
  ValueJacobian<S, M, N> out;
  for (int r = 0; r < M; ++r) {
    out.value(r) = ya(r).value();
    if (ya(r).derivatives().size() == N)
      out.jacobian.row(r) = ya(r).derivatives().transpose();
    else  // a constant entry (e.g. a literal 0 in fn) carries no derivatives
      out.jacobian.row(r).setZero();
  }
  return out;
}

/// Jacobian ∂fn/∂x at x (see value_jacobian).
/// @param fn a generic callable returning a fixed-size column
/// @param x  the point
/// @return the Jacobian, M x N; throws only what fn throws
template <class Fn, class S, int N>
auto jacobian(const Fn& fn, const Eigen::Matrix<S, N, 1>& x) {
  return value_jacobian(fn, x).jacobian;
}

}  // namespace lie

/// @f$ L_f^K h(x) @f$, the K-th Lie derivative of the output map h along f (K >= 0; K = 0
/// gives h(x)). f and h generic callables (file comment).
/// @tparam K the order (compile time: each order is one level of nested AutoDiff)
/// @param f the drift vector field, f(x) -> Nx column
/// @param h the output map, h(x) -> Ny column
/// @param x the point, Eigen::Matrix<S, Nx, 1> (S = double, or an AutoDiff scalar)
/// @return L_f^K h(x), an Ny column of scalar S; throws only what f and h throw; allocates
///         nothing
template <int K, class F, class H, class S, int N>
auto lie_derivative(const F& f, const H& h, const Eigen::Matrix<S, N, 1>& x) {
  static_assert(K >= 0, "dobc::lie_derivative: the order K must be >= 0");
  if constexpr (K == 0) {
    using R = std::decay_t<decltype(h(x))>;
    return Eigen::Matrix<S, R::RowsAtCompileTime, 1>(h(x));
  } else {
    const auto J = lie::jacobian([&](const auto& y) { return lie_derivative<K - 1>(f, h, y); }, x);
    const Eigen::Matrix<S, N, 1> fx = f(x);
    using JT = std::decay_t<decltype(J)>;
    return Eigen::Matrix<S, JT::RowsAtCompileTime, 1>(J * fx);
  }
}

/// @f$ L_v L_f^K h(x) = \partial(L_f^K h)/\partial x \cdot v(x) @f$ for a vector field v or a
/// matrix of fields v = [v_1 ... v_m] (e.g. g or p of an input-affine system): entry (i, j) is
/// @f$ L_{v_j} L_f^K h_i(x) @f$.
/// @tparam K the order of the inner derivative along f (K >= 0)
/// @param v the field(s), v(x) -> Nx x m matrix (m = 1: an Nx column)
/// @param f the drift, f(x) -> Nx column
/// @param h the output map, h(x) -> Ny column
/// @param x the point
/// @return the Ny x m matrix of L_{v_j} L_f^K h_i(x); throws only what the callables throw;
///         allocates nothing
template <int K, class V, class F, class H, class S, int N>
auto lie_derivative(const V& v, const F& f, const H& h, const Eigen::Matrix<S, N, 1>& x) {
  static_assert(K >= 0, "dobc::lie_derivative: the order K must be >= 0");
  const auto J = lie::jacobian([&](const auto& y) { return lie_derivative<K>(f, h, y); }, x);
  using JT = std::decay_t<decltype(J)>;
  using VT = std::decay_t<decltype(v(x))>;
  static_assert(VT::RowsAtCompileTime == N,
                "dobc::lie_derivative: the field v(x) must have Nx rows");
  const Eigen::Matrix<S, N, VT::ColsAtCompileTime> vx = v(x);
  return Eigen::Matrix<S, JT::RowsAtCompileTime, VT::ColsAtCompileTime>(J * vx);
}

}  // namespace dobc
