#pragma once
/// @file
/// Stability tests for continuous-time matrices and polynomials: the spectral abscissa (the one
/// in dobc::validate, re-exported), `is_hurwitz`, and (re-exported from core/polynomial.hpp,
/// where the polynomials live) the characteristic polynomial of a matrix and the Routh-Hurwitz
/// test of a real polynomial.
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
#include "dobc/core/polynomial.hpp"

namespace dobc {
namespace design {

/// Largest real part of the eigenvalues, @f$\alpha(A)@f$ (the one implementation lives in
/// dobc::validate; this is the same function).
using ::dobc::validate::spectral_abscissa;

/// True when the square matrix `A` is Hurwitz with margin `margin`: @f$\alpha(A) < -m@f$.
/// Returns false for a matrix containing NaN/Inf. Throws dobc::invalid_argument (naming `A`)
/// if `A` is not square, and (naming `margin`) if `margin` is negative or not finite.
/// @param A      a square matrix
/// @param margin the margin m >= 0 (0 by default)
/// @return true if α(A) < -m (false for a non-finite A)
/// @throws dobc::invalid_argument naming "A" (not square) or "margin" (negative, not finite)
template <class Derived>
bool is_hurwitz(const Eigen::MatrixBase<Derived>& A, double margin = 0.0) {
  validate::square(A, "A");
  validate::nonnegative(margin, "margin");
  if (!validate::all_finite(A)) return false;
  return spectral_abscissa(A) < -margin;
}

/// Characteristic polynomial and Routh-Hurwitz test: the one implementation is
/// core/polynomial.hpp (same functions, re-exported here).
using ::dobc::characteristic_polynomial;
using ::dobc::is_hurwitz_polynomial;

}  // namespace design
}  // namespace dobc
