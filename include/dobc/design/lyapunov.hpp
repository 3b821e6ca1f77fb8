#pragma once
/// @file
/// Sylvester and continuous Lyapunov equations by the Bartels-Stewart method on complex Schur
/// forms (Eigen's ComplexSchur), O(n^3), any size.
///
/// Sylvester equation (solved by `sylvester(A, B, C)`):
/// @f[ A X + X B = C , @f]
/// uniquely solvable iff @f$\lambda_i(A) + \mu_j(B) \neq 0@f$ for all eigenvalue pairs.
/// With @f$A = U S U^H@f$, @f$B = V T V^H@f$ (S, T upper triangular), @f$Y = U^H X V@f$ and
/// @f$F = U^H C V@f$ the equation becomes @f$S Y + Y T = F@f$, solved column by column:
/// @f[ (S + t_{jj} I)\, y_j = f_j - \sum_{k<j} t_{kj}\, y_k . @f]
///
/// Continuous Lyapunov equation (solved by `lyapunov(A, Q)`), the form whose solution gives the
/// Lyapunov function @f$V = x^T X x@f$ of @f$\dot x = A x@f$:
/// @f[ A^T X + X A + Q = 0 . @f]
/// For Hurwitz A it has the unique solution @f$X = \int_0^\infty e^{A^T t} Q e^{A t}\,dt@f$,
/// symmetric positive (semi)definite when Q is. `lyapunov` rejects a non-Hurwitz A.
/// (tests/test_design_lyapunov.cpp checks the residual, an analytic 2x2 solution, the integral
/// form and the rejections.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

namespace detail {
/// Bartels-Stewart without validation. Returns false if a diagonal pivot vanishes (the
/// equation is singular); `X` is then unspecified.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
bool sylvester_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& C, Eigen::MatrixXd& X) {
  using CM = Eigen::MatrixXcd;
  const Eigen::Index n = A.rows(), m = B.rows();
  X.resize(n, m);
  if (n == 0 || m == 0) return true;
  Eigen::ComplexSchur<CM> sa(CM(A.cast<std::complex<double>>()));
  Eigen::ComplexSchur<CM> sb(CM(B.cast<std::complex<double>>()));
  if (sa.info() != Eigen::Success || sb.info() != Eigen::Success) return false;
  const CM& S = sa.matrixT();
  const CM& T = sb.matrixT();
  const CM F = sa.matrixU().adjoint() * C.cast<std::complex<double>>() * sb.matrixU();
  CM Y = CM::Zero(n, m);
  const double scale = std::max(S.cwiseAbs().maxCoeff(), T.cwiseAbs().maxCoeff());
  const double tiny = std::numeric_limits<double>::epsilon() * (scale > 0.0 ? scale : 1.0);
  Eigen::VectorXcd rhs(n);
  for (Eigen::Index j = 0; j < m; ++j) {
    rhs = F.col(j);
    for (Eigen::Index k = 0; k < j; ++k) rhs -= T(k, j) * Y.col(k);
    // back substitution with the upper triangular S + t_jj I
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      std::complex<double> acc = rhs(i);
      for (Eigen::Index k = i + 1; k < n; ++k) acc -= S(i, k) * Y(k, j);
      const std::complex<double> piv = S(i, i) + T(j, j);
      if (std::abs(piv) <= tiny) return false;
      Y(i, j) = acc / piv;
    }
  }
  X = (sa.matrixU() * Y * sb.matrixU().adjoint()).real();
  return validate::all_finite(X);
}
#else
DOBC_KERNEL
bool sylvester_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& C, Eigen::MatrixXd& X);
#endif

/// Solves A^T X + X A + Q = 0 without validation (used by the CARE refinement).
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
bool lyapunov_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                        Eigen::MatrixXd& X) {
  const bool ok = sylvester_unchecked(A.transpose(), A, -Q, X);
  if (ok && (Q - Q.transpose()).cwiseAbs().maxCoeff() == 0.0) X = 0.5 * (X + X.transpose()).eval();
  return ok;
}
#else
DOBC_KERNEL
bool lyapunov_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                        Eigen::MatrixXd& X);
#endif
}  // namespace detail

/// Solves the Sylvester equation @f$A X + X B = C@f$ (A n x n, B m x m, C n x m).
/// Throws dobc::invalid_argument naming `A`, `B` or `C` for wrong shapes or non-finite entries,
/// and naming "(A, B)" when A and -B share an eigenvalue (no unique solution).
/// @param A n x n
/// @param B m x m
/// @param C n x m
/// @return X, n x m
/// @throws dobc::invalid_argument naming "A" or "B" (not square, not finite), "C" (not
///         n x m, not finite) or "(A, B)" (A and -B share an eigenvalue)
template <class DA, class DB, class DC>
Eigen::MatrixXd sylvester(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                          const Eigen::MatrixBase<DC>& C) {
  validate::square(A, "A");
  validate::square(B, "B");
  validate::shape(C, A.rows(), B.rows(), "C");
  validate::finite(A, "A");
  validate::finite(B, "B");
  validate::finite(C, "C");
  Eigen::MatrixXd X;
  if (!detail::sylvester_unchecked(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(C), X))
    validate::fail("(A, B)", "A and -B have a common eigenvalue: A X + X B = C has no unique solution");
  return X;
}

/// Solves the continuous Lyapunov equation @f$A^T X + X A + Q = 0@f$ for a Hurwitz A.
/// If Q is symmetric the returned X is exactly symmetric.
/// Throws dobc::invalid_argument naming `A` (not square, not finite, not Hurwitz) or `Q`
/// (wrong shape, not finite).
/// @param A a Hurwitz n x n matrix
/// @param Q n x n
/// @return X, n x n
/// @throws dobc::invalid_argument naming "A" (not square, not finite, not Hurwitz, or the
///         equation numerically singular) or "Q" (not n x n, not finite)
template <class DA, class DQ>
Eigen::MatrixXd lyapunov(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DQ>& Q) {
  validate::hurwitz(A, "A", "A (Lyapunov equation A^T X + X A + Q = 0)");
  validate::shape(Q, A.rows(), A.rows(), "Q");
  validate::finite(Q, "Q");
  Eigen::MatrixXd X;
  if (!detail::lyapunov_unchecked(Eigen::MatrixXd(A), Eigen::MatrixXd(Q), X))
    validate::fail("A", "Lyapunov equation is numerically singular");
  return X;
}

/// Frobenius norm of the Lyapunov residual @f$\|A^T X + X A + Q\|_F@f$.
/// @param A n x n
/// @param Q n x n
/// @param X the candidate solution, n x n
/// @return the residual norm; sizes are not checked; never throws (beyond std::bad_alloc)
template <class DA, class DQ, class DX>
double lyapunov_residual(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DQ>& Q,
                         const Eigen::MatrixBase<DX>& X) {
  return (A.transpose() * X + X * A + Q).norm();
}

/// Residual relative to the size of the terms:
/// @f$\|A^T X + X A + Q\|_F / (2\|A^T X\|_F + \|Q\|_F)@f$.
/// @param A n x n
/// @param Q n x n
/// @param X the candidate solution, n x n
/// @return the relative residual (the denominator is replaced by 1 when it is 0); sizes are
///         not checked; never throws (beyond std::bad_alloc)
template <class DA, class DQ, class DX>
double lyapunov_relative_residual(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DQ>& Q,
                                  const Eigen::MatrixBase<DX>& X) {
  const double den = 2.0 * (A.transpose() * X).norm() + Q.norm();
  return lyapunov_residual(A, Q, X) / (den > 0.0 ? den : 1.0);
}

}  // namespace design
}  // namespace dobc
