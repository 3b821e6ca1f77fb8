#pragma once
/// @file
/// Real polynomials as coefficient vectors, highest power first (MATLAB order): trim, degree,
/// product, sum, difference, derivative, Horner evaluation, the companion matrix, roots (its
/// eigenvalues), the monic polynomial with given roots, the characteristic polynomial of a
/// matrix and the Routh-Hurwitz test. The one polynomial module of dobc, below both lti/ (transfer
/// functions) and design/ (stability tests, placement), which re-export these names
/// (`lti::poly_roots` and `dobc::poly_roots` are the same function).
/// Configuration-time code (it allocates). tests/test_lti_transfer_function.cpp and
/// tests/test_design_hurwitz.cpp verify every formula here.
#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/validate.hpp"

namespace dobc {

// ---- polynomials (coefficient vectors, highest power first) --------------------------------

/// Removes exact leading zeros; the zero polynomial becomes [0] (one coefficient).
/// @param p coefficients, highest power first (may be empty)
/// @return the trimmed coefficients (at least one); never throws
inline Eigen::VectorXd poly_trim(const Eigen::VectorXd& p) {
  if (p.size() == 0) return Eigen::VectorXd::Zero(1);
  Eigen::Index k = 0;
  while (k + 1 < p.size() && p(k) == 0.0) ++k;
  return p.tail(p.size() - k);
}

/// True for the zero polynomial (all coefficients exactly 0, or no coefficient).
/// @param p coefficients, highest power first; never throws
inline bool poly_is_zero(const Eigen::VectorXd& p) { return p.size() == 0 || (p.array() == 0.0).all(); }

/// Degree after trimming leading zeros; -1 for the zero polynomial.
/// @param p coefficients, highest power first; never throws
inline int poly_degree(const Eigen::VectorXd& p) {
  if (poly_is_zero(p)) return -1;
  return static_cast<int>(poly_trim(p).size()) - 1;
}

/// Product (convolution) of two polynomials:
/// @f[ (a b)_k = \sum_{i+j=k} a_i b_j . @f]
/// @param a coefficients, highest power first (empty counts as 0)
/// @param b coefficients, highest power first (empty counts as 0)
/// @return size(a) + size(b) - 1 coefficients (not trimmed); never throws
inline Eigen::VectorXd poly_multiply(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() == 0 || b.size() == 0) return Eigen::VectorXd::Zero(1);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c(i + j) += a(i) * b(j);
  return c;
}

/// Sum of two polynomials (aligned at the constant term), leading zeros trimmed.
/// @param a coefficients, highest power first
/// @param b coefficients, highest power first
/// @return a + b, trimmed; never throws
inline Eigen::VectorXd poly_add(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = std::max(a.size(), b.size());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  c.tail(a.size()) += a;
  c.tail(b.size()) += b;
  return poly_trim(c);
}

/// Difference a - b of two polynomials (aligned at the constant term), leading zeros trimmed.
/// @param a coefficients, highest power first
/// @param b coefficients, highest power first
/// @return a - b, trimmed; never throws
inline Eigen::VectorXd poly_subtract(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return poly_add(a, -b);
}

/// Derivative of a polynomial.
/// @param p coefficients, highest power first
/// @return dp/ds ([0] for a constant); never throws
inline Eigen::VectorXd poly_derivative(const Eigen::VectorXd& p) {
  const Eigen::VectorXd q = poly_trim(p);
  const Eigen::Index n = q.size() - 1;  // degree
  if (n <= 0) return Eigen::VectorXd::Zero(1);
  Eigen::VectorXd d(n);
  for (Eigen::Index i = 0; i < n; ++i) d(i) = q(i) * static_cast<double>(n - i);
  return d;
}

/// Horner evaluation @f$ p(s) = (\dots(p_0 s + p_1) s + \dots) s + p_n @f$ at a complex point.
/// @param p coefficients, highest power first (empty: 0)
/// @param s the point
/// @return p(s); never throws
inline std::complex<double> poly_eval(const Eigen::VectorXd& p, std::complex<double> s) {
  std::complex<double> v(0.0, 0.0);
  for (Eigen::Index i = 0; i < p.size(); ++i) v = v * s + p(i);
  return v;
}
/// Horner evaluation at a real point.
/// @param p coefficients, highest power first (empty: 0)
/// @param s the point
/// @return p(s); never throws
inline double poly_eval(const Eigen::VectorXd& p, double s) {
  double v = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) v = v * s + p(i);
  return v;
}

/// Companion matrix of a polynomial of degree n >= 1 (first-row form, as MATLAB's `compan`):
/// @f[ \mathcal{C}(p) = \begin{bmatrix} -p_1/p_0 & -p_2/p_0 & \cdots & -p_n/p_0
///     \\     1 & 0 & \cdots & 0 \\ & \ddots & & \vdots \\ 0 & \cdots & 1 & 0 \end{bmatrix},
///     \qquad \det(sI - \mathcal{C}(p)) = p(s)/p_0 . @f]
/// The one companion builder of dobc (roots, stability radii of the observers' polynomials).
/// @param p coefficients, highest power first, p(0) != 0, at least two of them
/// @return the n x n companion matrix
/// @throws dobc::invalid_argument naming "p" (fewer than two coefficients, p(0) = 0, non-finite)
inline Eigen::MatrixXd companion_matrix(const Eigen::VectorXd& p) {
  validate::require(p.size() >= 2, "p", "must have degree >= 1 (at least two coefficients)");
  validate::finite(p, "p");
  validate::require(p(0) != 0.0, "p", "leading coefficient must be nonzero");
  const Eigen::Index n = p.size() - 1;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) c(0, j) = -p(j + 1) / p(0);
  for (Eigen::Index i = 1; i < n; ++i) c(i, i - 1) = 1.0;
  return c;
}

/// Roots of a polynomial as the eigenvalues of its (balanced) companion matrix
/// @f[ \mathcal{C} = \begin{bmatrix} -p_1/p_0 & -p_2/p_0 & \cdots & -p_n/p_0
///     \\     1 & 0 & \cdots & 0 \\ & \ddots & & \vdots \\ 0 & \cdots & 1 & 0 \end{bmatrix}, @f]
/// (as MATLAB's `roots`). Trailing zero coefficients give exact roots at 0. The order of the
/// roots is unspecified. Throws dobc::invalid_argument naming "p" for the zero polynomial or a
/// non-finite coefficient. Multiple roots are, as always, ill-conditioned (a root of
/// multiplicity m is accurate to about eps^(1/m)).
/// @param p_in coefficients, highest power first (leading zeros allowed)
/// @return the deg(p) roots
/// @throws dobc::invalid_argument naming "p" for the zero polynomial or a non-finite
///         coefficient
template <int = 0>
Eigen::VectorXcd poly_roots(const Eigen::VectorXd& p_in) {
  validate::finite(p_in, "p");
  validate::require(!poly_is_zero(p_in), "p", "the zero polynomial has no well-defined roots");
  const Eigen::VectorXd p = poly_trim(p_in);
  Eigen::Index n = p.size() - 1;
  Eigen::Index zeros_at_origin = 0;
  while (n > 0 && p(n) == 0.0) {
    --n;
    ++zeros_at_origin;
  }
  Eigen::VectorXcd r = Eigen::VectorXcd::Zero(n + zeros_at_origin);
  if (n == 0) return r;
  Eigen::MatrixXd c = companion_matrix(p.head(n + 1));
  // Parlett-Reinsch balancing (powers of 2, so exact) improves the eigenvalue accuracy.
  for (bool converged = false; !converged;) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double col = 0.0, row = 0.0;
      for (Eigen::Index k = 0; k < n; ++k)
        if (k != i) {
          col += std::abs(c(k, i));
          row += std::abs(c(i, k));
        }
      if (col == 0.0 || row == 0.0) continue;
      double f = 1.0;
      const double s = col + row;
      while (col < row / 2.0) {
        col *= 2.0;
        row /= 2.0;
        f *= 2.0;
      }
      while (col >= row * 2.0) {
        col /= 2.0;
        row *= 2.0;
        f /= 2.0;
      }
      if ((col + row) < 0.95 * s) {
        converged = false;
        c.col(i) *= f;
        c.row(i) /= f;
      }
    }
  }
  r.head(n) = validate::detail::eigenvalues(c);  // the one eigenvalue kernel
  return r;
}

/// Monic polynomial with the given roots, @f$ \prod_i (s - r_i) @f$, with real coefficients.
/// Complex roots must come in conjugate pairs; otherwise throws dobc::invalid_argument naming
/// "roots". An empty root vector gives [1].
/// @param roots the roots (complex ones in conjugate pairs)
/// @return the size(roots) + 1 real coefficients, highest power first
/// @throws dobc::invalid_argument naming "roots" (non-finite, or not in conjugate pairs)
inline Eigen::VectorXd poly_from_roots(const Eigen::VectorXcd& roots) {
  validate::require(validate::all_finite(roots.real()) && validate::all_finite(roots.imag()),
                    "roots", "must be finite (contains NaN or Inf)");
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(roots.size() + 1);
  c(0) = 1.0;
  for (Eigen::Index k = 0; k < roots.size(); ++k) {
    // multiply by (s - r_k): c_new(i) = c(i) - r_k c(i-1)
    for (Eigen::Index i = k + 1; i >= 1; --i) c(i) -= roots(k) * c(i - 1);
  }
  double scale = 0.0;
  for (Eigen::Index i = 0; i < c.size(); ++i) scale = std::max(scale, std::abs(c(i)));
  const double tol = 1e-9 * std::max(1.0, scale);
  for (Eigen::Index i = 0; i < c.size(); ++i)
    validate::require(std::abs(c(i).imag()) <= tol, "roots",
                      "complex roots must come in conjugate pairs (the polynomial would have "
                      "complex coefficients)");
  return c.real();
}
/// Monic polynomial with the given real roots.
/// @param roots the roots
/// @return the size(roots) + 1 coefficients, highest power first
/// @throws dobc::invalid_argument naming "roots" if a root is not finite
inline Eigen::VectorXd poly_from_roots(const Eigen::VectorXd& roots) {
  return poly_from_roots(Eigen::VectorXcd(roots.cast<std::complex<double>>()));
}
/// Monic polynomial with the given roots, for any real or complex Eigen column vector.
/// @param roots the roots (complex ones in conjugate pairs)
/// @return the size(roots) + 1 real coefficients, highest power first
/// @throws dobc::invalid_argument naming "roots" (non-finite, or not in conjugate pairs)
template <class D>
Eigen::VectorXd poly_from_roots(const Eigen::MatrixBase<D>& roots) {
  static_assert(D::ColsAtCompileTime == 1 || D::ColsAtCompileTime == Eigen::Dynamic,
                "dobc::poly_from_roots: roots must be a column vector");
  if constexpr (Eigen::NumTraits<typename D::Scalar>::IsComplex) {
    return poly_from_roots(Eigen::VectorXcd(roots));
  } else {
    return poly_from_roots(Eigen::VectorXcd(roots.template cast<std::complex<double>>()));
  }
}

/// Characteristic polynomial @f$\det(sI - A)@f$ of a square real matrix, coefficients in
/// descending powers (size n+1, leading 1). Computed from the eigenvalues (QR algorithm), which
/// is better conditioned than the Faddeev-LeVerrier recursion; intended for small matrices,
/// tests and documentation.
/// @param A square real matrix
/// @return n + 1 coefficients, highest power first, leading 1
/// @throws dobc::invalid_argument naming "A" (not square, not finite)
template <class Derived>
Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixBase<Derived>& A) {
  validate::square(A, "A");
  validate::finite(A, "A");
  using M = Eigen::MatrixXd;
  if (A.rows() == 0) return Eigen::VectorXd::Ones(1);
  return poly_from_roots(validate::detail::eigenvalues(M(A.template cast<double>())));
}

/// Routh-Hurwitz test: true when every root of the real polynomial `c` (descending powers,
/// c(0) != 0) lies in the open left half plane. Uses the Routh array; a zero in the first
/// column (a root on or a pair symmetric about the imaginary axis) returns false.
/// @param c coefficients, highest power first
/// @return true when c is Hurwitz
/// @throws dobc::invalid_argument naming "c" (empty, non-finite, c(0) = 0)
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

}  // namespace dobc
