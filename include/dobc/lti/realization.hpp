#pragma once
/// @file
/// State-space realisation of a proper SISO transfer function in controllable canonical
/// (phase-variable) form. For
/// @f[ G(s) = \frac{b_0 s^n + b_1 s^{n-1} + \dots + b_n}{s^n + a_1 s^{n-1} + \dots + a_n} @f]
/// (the denominator is first made monic, and a numerator of lower degree is padded with
/// leading zeros) the direct feed-through is the leading ratio @f$ D = b_0 @f$ (0 when G is
/// strictly proper), the strictly proper remainder is
/// @f$ G(s) - D = (c_1 s^{n-1} + \dots + c_n)/\mathrm{den}(s) @f$ with
/// @f$ c_i = b_i - b_0 a_i @f$, and
/// @f[ A = \begin{bmatrix} 0 & 1 & & \\ & \ddots & \ddots & \\ & & 0 & 1
///     \\       -a_n & -a_{n-1} & \cdots & -a_1 \end{bmatrix},\quad
///     B = \begin{bmatrix} 0 \\ \vdots \\ 0 \\ 1 \end{bmatrix},\quad
///     C = \begin{bmatrix} c_n & c_{n-1} & \cdots & c_1 \end{bmatrix},\quad D = b_0 . @f]
/// The state is @f$ x = [\xi, \dot\xi, \dots, \xi^{(n-1)}]^T @f$ with
/// @f$ \xi = U(s)/\mathrm{den}(s) @f$. The pair (A, B) is always controllable; the realisation
/// is minimal (also observable) exactly when num and den are coprime -- common factors are
/// not cancelled. A constant G = k gives a system with no states and D = k.
///
/// The delay is NOT realised: realize() requires `tf.delay == 0` and throws
/// dobc::invalid_argument naming "tf.delay" otherwise (a dead time has no finite-dimensional
/// realisation; in a sampled loop use DelayLine, and realise `tf.rational_part()`).
/// An improper G (deg num > deg den) throws naming "tf".
/// to_transfer_function() goes back from a SISO model to num/den.
/// tests/test_lti_realization.cpp verifies the frequency response (to 1e-12) and the step
/// response against closed forms, and the round trip tf -> ss -> tf.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <cmath>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace lti {

namespace detail {
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
void check_realizable(const TransferFunction& tf) {
  tf.validate();
  validate::require(tf.delay == 0.0, "tf.delay",
                    "must be 0 to realise (a dead time has no finite state-space realisation; "
                    "realise tf.rational_part() and delay the signal with a DelayLine)");
  if (!tf.is_proper()) {
    validate::Message os;
    os << "is improper (numerator degree " << tf.num_degree() << " > denominator degree "
       << tf.den_degree() << "): it has no state-space realisation";
    validate::fail("tf", os.str());
  }
}
#else
DOBC_KERNEL
void check_realizable(const TransferFunction& tf);
#endif

template <class SS>
void fill_canonical(const TransferFunction& tf, SS& ss) {
  const Eigen::Index n = tf.den_degree();
  const double a0 = tf.den(0);
  const Eigen::VectorXd num = poly_trim(tf.num);     // members may have been edited by hand
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 1);  // numerator padded to degree n, / a0
  b.tail(num.size()) = num / a0;
  const double d = b(0);
  ss.A.setZero();
  ss.B.setZero();
  ss.C.setZero();
  for (Eigen::Index i = 0; i + 1 < n; ++i) ss.A(i, i + 1) = 1.0;
  for (Eigen::Index i = 1; i <= n; ++i) {
    const double ai = tf.den(i) / a0;
    ss.A(n - 1, n - i) = -ai;
    ss.C(0, n - i) = b(i) - d * ai;
  }
  if (n > 0) ss.B(n - 1, 0) = 1.0;
  ss.D(0, 0) = d;
}
}  // namespace detail

/// Controllable canonical realisation (see the file comment) with run-time sizes:
/// nx = deg den, nu = ny = 1.
/// @param tf a proper transfer function without delay
/// @return the validated realisation (A, B, C, D)
/// @throws dobc::invalid_argument naming "tf.delay" (delay > 0), "tf" (improper), or
///         "num"/"den" (invalid coefficients)
template <class = void>  // a template (not `int`: realize<Nx> below is the fixed-size overload)
StateSpaceXd realize(const TransferFunction& tf) {
  detail::check_realizable(tf);
  const Eigen::Index n = tf.den_degree();
  StateSpaceXd ss;
  ss.A.resize(n, n);
  ss.B.resize(n, 1);
  ss.C.resize(1, n);
  ss.D.resize(1, 1);
  detail::fill_canonical(tf, ss);
  ss.validate();
  return ss;
}

/// The same realisation with compile-time sizes, `realize<Nx>(tf)`; throws
/// dobc::invalid_argument naming "tf" unless deg den == Nx.
/// @tparam Nx the number of states, deg den
/// @param tf a proper transfer function without delay, deg den == Nx
/// @return the validated realisation with fixed sizes (Nx, 1, 1)
/// @throws dobc::invalid_argument naming "tf.delay" (delay > 0), "tf" (improper, or
///         deg den != Nx), or "num"/"den" (invalid coefficients)
template <int Nx>
StateSpace<Nx, 1, 1> realize(const TransferFunction& tf) {
  static_assert(Nx >= 0, "dobc::lti::realize<Nx>: Nx must be a fixed size >= 0 (use realize(tf) for Dynamic)");
  detail::check_realizable(tf);
  if (tf.den_degree() != Nx) {
    validate::Message os;
    os << "has denominator degree " << tf.den_degree() << ", but realize<" << Nx
       << "> needs degree " << Nx;
    validate::fail("tf", os.str());
  }
  StateSpace<Nx, 1, 1> ss;
  detail::fill_canonical(tf, ss);
  ss.validate();
  return ss;
}

/// Transfer function of a SISO state-space model (the inverse of realize(), up to the
/// choice of coordinates), num/den with den = det(sI - A) (monic) and the numerator from the
/// Markov parameters @f$ h_0 = D,\ h_k = C A^{k-1} B @f$ (den from
/// dobc::characteristic_polynomial of core/polynomial.hpp, i.e. from the eigenvalues of A):
/// @f[ \mathrm{den}(s) = \sum_{j=0}^n a_j s^{n-j},\quad
///     \mathrm{num}(s) = \sum_{m=0}^{n} \Big(\sum_{j=0}^{m} a_j h_{m-j}\Big) s^{n-m} , @f]
/// (the coefficients of den(s) G(s), G(s) = sum_k h_k s^{-k}). Nothing is cancelled, so
/// deg den = nx. For a sampled model (c2d_zoh/c2d_tustin) the polynomials are in z.
/// Numerator coefficients with |c| <= zero_tol * max|c| are set to 0 before the leading zeros
/// are trimmed (default 0: keep rounding noise; e.g. 1e-12 removes it so that the relative
/// degree is right for models that are not in canonical form). Throws naming "ss" (not
/// SISO) or "zero_tol".
/// @param ss       a SISO model (continuous or sampled)
/// @param zero_tol relative threshold for zeroing numerator coefficients, finite and >= 0
/// @return num/den (monic den of degree nx, delay 0)
/// @throws dobc::invalid_argument naming "ss" (not SISO), "zero_tol", or "A"/"B"/"C"/"D"
///         (invalid model)
template <int Nx, int Nu, int Ny>
TransferFunction to_transfer_function(const StateSpace<Nx, Nu, Ny>& ss, double zero_tol = 0.0) {
  static_assert((Nu == Eigen::Dynamic || Nu == 1) && (Ny == Eigen::Dynamic || Ny == 1),
                "dobc::lti::to_transfer_function needs a SISO StateSpace (Nu = Ny = 1)");
  ss.validate();
  validate::require(ss.nu() == 1 && ss.ny() == 1, "ss", "must be SISO (one input, one output)");
  validate::nonnegative(zero_tol, "zero_tol");
  const Eigen::Index n = ss.nx();
  const Eigen::VectorXd a = characteristic_polynomial(ss.A);
  Eigen::VectorXd h(n + 1);
  h(0) = ss.D(0, 0);
  Eigen::MatrixXd akb = ss.B;  // A^{k-1} B
  for (Eigen::Index k = 1; k <= n; ++k) {
    h(k) = (ss.C * akb)(0, 0);
    akb = ss.A * akb;
  }
  Eigen::VectorXd num = Eigen::VectorXd::Zero(n + 1);
  for (Eigen::Index m = 0; m <= n; ++m)
    for (Eigen::Index j = 0; j <= m; ++j) num(m) += a(j) * h(m - j);
  const double scale = num.cwiseAbs().maxCoeff();
  for (Eigen::Index m = 0; m <= n; ++m)
    if (std::abs(num(m)) <= zero_tol * scale) num(m) = 0.0;
  return TransferFunction(poly_trim(num), a, 0.0);
}

}  // namespace lti
}  // namespace dobc
