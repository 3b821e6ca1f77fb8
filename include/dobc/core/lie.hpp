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
/// orders 1-3 against hand-derived derivatives to 1e-12). A nested fixed-size scalar of depth
/// d holds (Nx + 1)^d doubles, so this form stops at about Nx^K ~ 10^3 (Eigen refuses stack
/// objects above 128 KB: Nx = 7, K = 4 is out of reach).
///
/// **Taylor mode** (`lie::lie_derivatives<K>(f, h, x)`, all orders 0..K at once): the flow of f
/// through x is expanded as a truncated Taylor series x(t) = Σ_k x_k t^k (lie::Jet, K Picard
/// sweeps x_{k+1} = [f(x(t))]_k / (k + 1), each making one more coefficient exact), and
/// @f$ L_f^k h(x) = k!\,[h(x(t))]_k @f$. The cost grows like K² per operation instead of
/// Nx^K, and one level of AutoDiff over the jets (x an AutoDiff vector) gives every Jacobian
/// ∂(L_f^k h)/∂x at once: this is what controllers/arbitrary_degree.hpp evaluates at every
/// sample (Chapter 16: Nx = 7, relative degree 4). The callables see the scalar lie::Jet<S, K>
/// (arithmetic, sin, cos, exp, sqrt; literals as doubles or through lie::constant).
#include <array>
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace dobc {
namespace lie {

/// The scalar type of an Eigen vector argument.
template <class X>
using scalar_of = typename std::decay_t<X>::Scalar;

/// The constant c as the scalar S, built level by level (an AutoDiff scalar nested more than
/// twice cannot be made from a literal in one conversion, which Eigen's Unit and setZero try).
/// @param c the value
/// @return c with zero derivatives at every level; never throws
template <class S>
S constant(double c) {
  if constexpr (std::is_arithmetic_v<S>) return static_cast<S>(c);
  else return S(constant<typename S::Real>(c));
}

/// A truncated Taylor polynomial c_0 + c_1 t + ... + c_K t^K over the scalar S (double or an
/// AutoDiff scalar): the arithmetic of the Taylor-mode Lie derivatives (file comment). Only
/// what generic vector fields use: + - * / with jets, S and double, sin, cos, exp, sqrt.
template <class S, int K>
struct Jet {
  static_assert(K >= 0, "dobc::lie::Jet: the degree K must be >= 0");
  using Real = S;            ///< the coefficient type (lie::constant builds through it)
  std::array<S, K + 1> c;    ///< the coefficients, c[0] the value
  Jet() { c.fill(constant<S>(0.0)); }
  /// @param v the constant value (higher coefficients zero)
  Jet(const S& v) {  // NOLINT: implicit, as a scalar
    c.fill(constant<S>(0.0));
    c[0] = v;
  }
  /// @param v the constant value, for an S that is not double
  template <class D, class = std::enable_if_t<std::is_arithmetic_v<D> && !std::is_same_v<S, D>>>
  Jet(D v) {  // NOLINT: implicit, as a scalar
    c.fill(constant<S>(0.0));
    c[0] = constant<S>(static_cast<double>(v));
  }
  /// @return the value c_0
  const S& value() const { return c[0]; }
  Jet& operator+=(const Jet& b) {
    for (int k = 0; k <= K; ++k) c[k] = c[k] + b.c[k];
    return *this;
  }
  Jet& operator-=(const Jet& b) {
    for (int k = 0; k <= K; ++k) c[k] = c[k] - b.c[k];
    return *this;
  }
  friend Jet operator+(Jet a, const Jet& b) { return a += b; }
  friend Jet operator-(Jet a, const Jet& b) { return a -= b; }
  friend Jet operator-(const Jet& a) {
    Jet r;
    for (int k = 0; k <= K; ++k) r.c[k] = -a.c[k];
    return r;
  }
  friend Jet operator+(const Jet& a) { return a; }
  friend Jet operator*(const Jet& a, const Jet& b) {
    Jet r;
    for (int k = 0; k <= K; ++k) {
      S s = a.c[0] * b.c[k];
      for (int j = 1; j <= k; ++j) s = s + a.c[j] * b.c[k - j];
      r.c[k] = s;
    }
    return r;
  }
  friend Jet operator/(const Jet& a, const Jet& b) {
    Jet q;
    for (int k = 0; k <= K; ++k) {
      S s = a.c[k];
      for (int j = 0; j < k; ++j) s = s - q.c[j] * b.c[k - j];
      q.c[k] = s / b.c[0];
    }
    return q;
  }
  friend Jet operator*(double a, const Jet& b) {
    Jet r;
    for (int k = 0; k <= K; ++k) r.c[k] = b.c[k] * constant<S>(a);
    return r;
  }
  friend Jet operator*(const Jet& b, double a) { return a * b; }
  friend Jet operator/(const Jet& b, double a) { return (1.0 / a) * b; }
  friend Jet operator/(double a, const Jet& b) { return Jet(a) / b; }
  friend Jet operator+(double a, const Jet& b) { return Jet(a) + b; }
  friend Jet operator+(const Jet& b, double a) { return b + Jet(a); }
  friend Jet operator-(double a, const Jet& b) { return Jet(a) - b; }
  friend Jet operator-(const Jet& b, double a) { return b - Jet(a); }
};

/// sin and cos of a jet together: k s_k = Σ j u_j c_{k-j}, k c_k = -Σ j u_j s_{k-j}.
template <class S, int K>
void sin_cos(const Jet<S, K>& u, Jet<S, K>& s, Jet<S, K>& c) {
  using std::cos;
  using std::sin;
  s.c[0] = sin(u.c[0]);
  c.c[0] = cos(u.c[0]);
  for (int k = 1; k <= K; ++k) {
    S ss = constant<S>(0.0), cc = constant<S>(0.0);
    for (int j = 1; j <= k; ++j) {
      const double w = static_cast<double>(j) / k;
      ss = ss + u.c[j] * c.c[k - j] * constant<S>(w);
      cc = cc - u.c[j] * s.c[k - j] * constant<S>(w);
    }
    s.c[k] = ss;
    c.c[k] = cc;
  }
}
/// @return sin u
template <class S, int K>
Jet<S, K> sin(const Jet<S, K>& u) {
  Jet<S, K> s, c;
  sin_cos(u, s, c);
  return s;
}
/// @return cos u
template <class S, int K>
Jet<S, K> cos(const Jet<S, K>& u) {
  Jet<S, K> s, c;
  sin_cos(u, s, c);
  return c;
}
/// @return exp u (k e_k = Σ j u_j e_{k-j})
template <class S, int K>
Jet<S, K> exp(const Jet<S, K>& u) {
  using std::exp;
  Jet<S, K> e;
  e.c[0] = exp(u.c[0]);
  for (int k = 1; k <= K; ++k) {
    S s = constant<S>(0.0);
    for (int j = 1; j <= k; ++j) s = s + u.c[j] * e.c[k - j] * constant<S>(static_cast<double>(j) / k);
    e.c[k] = s;
  }
  return e;
}
/// @return sqrt u (2 r_0 r_k = u_k - Σ_{0<j<k} r_j r_{k-j})
template <class S, int K>
Jet<S, K> sqrt(const Jet<S, K>& u) {
  using std::sqrt;
  Jet<S, K> r;
  r.c[0] = sqrt(u.c[0]);
  for (int k = 1; k <= K; ++k) {
    S s = u.c[k];
    for (int j = 1; j < k; ++j) s = s - r.c[j] * r.c[k - j];
    r.c[k] = s / (constant<S>(2.0) * r.c[0]);
  }
  return r;
}

/// L_f^k h(x) for k = 0..K in Taylor mode (file comment): K sweeps of f on jets of degree K.
/// @param f the drift, f(x) -> Nx column (generic: called with lie::Jet<S, K> entries)
/// @param h the output map, h(x) -> Ny column
/// @param x the point (S = double, or an AutoDiff scalar for the Jacobians)
/// @return {L_f^0 h, ..., L_f^K h}, Ny columns of S; throws only what f and h throw;
///         allocates nothing (fixed sizes)
template <int K, class F, class H, class S, int N>
auto lie_derivatives(const F& f, const H& h, const Eigen::Matrix<S, N, 1>& x) {
  static_assert(K >= 0, "dobc::lie_derivatives: the order K must be >= 0");
  static_assert(N > 0, "dobc::lie_derivatives: the state size must be fixed and positive");
  using J = Jet<S, K>;
  Eigen::Matrix<J, N, 1> xt;
  for (int i = 0; i < N; ++i) xt(i) = J(x(i));
  for (int sweep = 0; sweep < K; ++sweep) {
    const Eigen::Matrix<J, N, 1> ft = f(xt);
    for (int i = 0; i < N; ++i)
      for (int k = sweep; k < K; ++k)  // coefficients 0..sweep of f(x(t)) are exact now
        xt(i).c[k + 1] = ft(i).c[k] * constant<S>(1.0 / (k + 1));
  }
  using R = std::decay_t<decltype(h(xt))>;
  constexpr int M = R::RowsAtCompileTime;
  static_assert(M > 0 && R::ColsAtCompileTime == 1,
                "dobc::lie_derivatives: h must return a fixed-size Eigen column vector");
  const R hy = h(xt);
  std::array<Eigen::Matrix<S, M, 1>, K + 1> out;
  double fact = 1.0;
  for (int k = 0; k <= K; ++k) {
    if (k > 0) fact *= k;
    for (int r = 0; r < M; ++r) out[k](r) = hy(r).c[k] * constant<S>(fact);
  }
  return out;
}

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
    for (int j = 0; j < N; ++j) xa(i).derivatives()(j) = constant<S>(i == j ? 1.0 : 0.0);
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
      for (int j = 0; j < N; ++j) out.jacobian(r, j) = constant<S>(0.0);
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

namespace Eigen {
/// Eigen's scalar traits for dobc::lie::Jet (storage and coefficient access only).
template <class S, int K>
struct NumTraits<dobc::lie::Jet<S, K>> : GenericNumTraits<dobc::lie::Jet<S, K>> {
  using Real = dobc::lie::Jet<S, K>;
  using NonInteger = dobc::lie::Jet<S, K>;
  using Nested = dobc::lie::Jet<S, K>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (K + 1) * NumTraits<S>::ReadCost,
    AddCost = (K + 1) * NumTraits<S>::AddCost,
    MulCost = (K + 1) * (K + 2) / 2 * NumTraits<S>::MulCost
  };
};
}  // namespace Eigen
