#pragma once
/// @file
/// Stability tests for continuous-time matrices and polynomials: the spectral abscissa (the one
/// in dobc::validate, re-exported), `is_hurwitz`, the characteristic polynomial of a matrix,
/// the monic polynomial with given roots, and the Routh-Hurwitz test of a real polynomial.
///
/// A square matrix @f$A@f$ is Hurwitz when every eigenvalue has a negative real part,
/// @f[ \alpha(A) = \max_i \operatorname{Re}\lambda_i(A) < 0 , @f]
/// where @f$\alpha(A)@f$ is the spectral abscissa. With a margin @f$m \ge 0@f$,
/// `is_hurwitz(A, m)` requires @f$\alpha(A) < -m@f$.
///
/// Polynomials are stored as coefficient vectors in DESCENDING powers, monic for the
/// characteristic polynomial:
/// @f[ \det(sI - A) = s^n + c_1 s^{n-1} + \dots + c_{n-1} s + c_n
///     \;\leftrightarrow\; (1, c_1, \dots, c_n) . @f]
/// (tests/test_design_hurwitz.cpp.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/validate.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace design {

/// Largest real part of the eigenvalues, @f$\alpha(A)@f$ (the one implementation lives in
/// dobc::validate; this is the same function).
using ::dobc::validate::spectral_abscissa;

/// True when the square matrix `A` is Hurwitz with margin `margin`: @f$\alpha(A) < -m@f$.
/// Returns false for a matrix containing NaN/Inf. Throws dobc::invalid_argument (naming `A`)
/// if `A` is not square, and (naming `margin`) if `margin` is negative or not finite.
template <class Derived>
bool is_hurwitz(const Eigen::MatrixBase<Derived>& A, double margin = 0.0) {
  validate::square(A, "A");
  validate::nonnegative(margin, "margin");
  if (!validate::all_finite(A)) return false;
  return spectral_abscissa(A) < -margin;
}

/// Coefficients (descending powers, monic) of @f$\prod_i (s - r_i)@f$; complex roots must
/// come in conjugate pairs (else throws naming `roots`). The one implementation is
/// lti::poly_from_roots (lti/transfer_function.hpp); this overload set accepts any Eigen column.
inline Eigen::VectorXd polynomial_from_roots(const Eigen::VectorXcd& roots) {
  return lti::poly_from_roots(roots);
}
/// Any real or complex Eigen column vector of roots.
template <class D>
Eigen::VectorXd polynomial_from_roots(const Eigen::MatrixBase<D>& roots) {
  static_assert(D::ColsAtCompileTime == 1 || D::ColsAtCompileTime == Eigen::Dynamic,
                "dobc::design::polynomial_from_roots: roots must be a column vector");
  if constexpr (Eigen::NumTraits<typename D::Scalar>::IsComplex) {
    return polynomial_from_roots(Eigen::VectorXcd(roots));
  } else {
    return polynomial_from_roots(Eigen::VectorXcd(roots.template cast<std::complex<double>>()));
  }
}

/// Characteristic polynomial @f$\det(sI - A)@f$ of a square real matrix, coefficients in
/// descending powers (size n+1, leading 1). Computed from the eigenvalues (QR algorithm), which
/// is better conditioned than the Faddeev-LeVerrier recursion; intended for small matrices,
/// tests and documentation.
template <class Derived>
Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixBase<Derived>& A) {
  validate::square(A, "A");
  validate::finite(A, "A");
  using M = Eigen::MatrixXd;
  if (A.rows() == 0) return Eigen::VectorXd::Ones(1);
  Eigen::EigenSolver<M> es(M(A.template cast<double>()), false);
  return polynomial_from_roots(Eigen::VectorXcd(es.eigenvalues()));
}

/// Routh-Hurwitz test: true when every root of the real polynomial `c` (descending powers,
/// c(0) != 0) lies in the open left half plane. Uses the Routh array; a zero in the first
/// column (a root on or a pair symmetric about the imaginary axis) returns false.
inline bool is_hurwitz_polynomial(const Eigen::VectorXd& c) {
  validate::require(c.size() >= 1, "c", "must have at least one coefficient");
  validate::finite(c, "c");
  validate::require(c(0) != 0.0, "c", "leading coefficient must be nonzero");
  const Eigen::Index n = c.size() - 1;  // degree
  if (n == 0) return true;
  const Eigen::Index w = n / 2 + 1;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(n + 1, w + 1);
  for (Eigen::Index j = 0; j <= n; ++j) r(j % 2, j / 2) = c(j) / c(0);
  for (Eigen::Index i = 2; i <= n; ++i) {
    const double piv = r(i - 1, 0);
    if (piv == 0.0) return false;
    for (Eigen::Index j = 0; j < w; ++j)
      r(i, j) = (piv * r(i - 2, j + 1) - r(i - 2, 0) * r(i - 1, j + 1)) / piv;
  }
  for (Eigen::Index i = 0; i <= n; ++i)
    if (!(r(i, 0) > 0.0)) return false;
  return true;
}

}  // namespace design
}  // namespace dobc
