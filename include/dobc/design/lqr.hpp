#pragma once
/// @file
/// Linear-quadratic regulator (continuous time) and LQR with integral action.
///
/// `lqr(A, B, Q, R)` minimises @f$J = \int_0^\infty (x^T Q x + u^T R u)\,dt@f$ for
/// @f$\dot x = A x + B u@f$. With P the stabilising solution of the CARE (care.hpp),
/// @f[ K = R^{-1} B^T P , \qquad u = -K x , @f]
/// which is the MATLAB/Octave/SciPy convention: the closed loop is @f$\dot x = (A - BK) x@f$.
///
/// **The book's convention** is @f$u = K_x x@f$ (e.g. (12.20) @f$u = K_x x + K_d \hat d@f$),
/// so @f[ K_x = -K = -R^{-1} B^T P . @f]
/// `LqrResult::book_gain()` and `book_gain(K)` return @f$K_x@f$. Example: the MAGLEV LQR of
/// (12.31) (Q = I3, R = 0.1) gives K = [60.58, -591.18, -40061.27] and the book's
/// Kx = [-60.58, 591.18, 40061.27] (printed "[-61 -591 40061]": the middle dash is an
/// extraction artifact, see docs/plants/maglev.md).
///
/// `lqr_integral(A, B, C, Q_aug, R)` is the LQR of the system augmented with the integral of
/// the output, @f$x_a = [x;\ \int y\,dt]@f$, @f$y = C x@f$:
/// @f[ \dot x_a = \begin{bmatrix} A & 0 \\ C & 0 \end{bmatrix} x_a
///              + \begin{bmatrix} B \\ 0 \end{bmatrix} u , \qquad u = -K_a x_a , @f]
/// Q_aug of size (n+p) x (n+p). For the MAGLEV state [i, z', zt - z] and y = zt - z this is the
/// LQR+I design of Chapter 12 (Q = diag(1, 1, 1, 1e9), R = 0.1), whose book gain is
/// Kx = [-85.56, 1094.85, 46938.87, -1.0000e5] (ki = -1.0e5 as printed).
/// Integrating the tracking error e = y - r instead gives the same gain.
/// (tests/test_design_lqr.cpp.)
#include <complex>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/care.hpp"

namespace dobc {
namespace design {

/// Result of an LQR design: u = -K x, P the CARE solution, poles the eigenvalues of A - B K.
struct LqrResult {
  Eigen::MatrixXd K;         ///< m x n, u = -K x
  Eigen::MatrixXd P;         ///< n x n, stabilising CARE solution
  Eigen::VectorXcd poles;    ///< eigenvalues of A - B K
  /// The book's gain @f$K_x = -K@f$ for u = Kx x.
  /// @return -K; never throws (beyond std::bad_alloc)
  Eigen::MatrixXd book_gain() const { return -K; }
};

/// The book's gain @f$K_x = -K@f$ (u = Kx x) from a gain K for u = -K x (and vice versa).
/// @param K a gain for u = -K x
/// @return -K; never throws (beyond std::bad_alloc)
template <class D>
Eigen::MatrixXd book_gain(const Eigen::MatrixBase<D>& K) {
  return -Eigen::MatrixXd(K);
}

namespace detail {
/// lqr()'s kernel, in dynamic size for every size (dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
LqrResult lqr_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R) {
  LqrResult r;
  r.P = care_solve(A, B, Q, R, 4);
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  r.K = Rs.ldlt().solve(Eigen::MatrixXd(B.transpose() * r.P));
  r.poles = validate::detail::eigenvalues(Eigen::MatrixXd(A - B * r.K));
  return r;
}
#else
DOBC_KERNEL
LqrResult lqr_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R);
#endif

/// augment_with_integral()'s rank test of [A B; C 0] (dynamic size; dobc/core/config.hpp):
/// throws naming "(A, B, C)" when it is rank deficient.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
void require_integral_rank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& C) {
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + p, n + m);
  M << A, B, C, Eigen::MatrixXd::Zero(p, m);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  qr.setThreshold(1e-12);
  if (qr.rank() < n + p)
    validate::fail("(A, B, C)",
                   "[A B; C 0] is rank deficient (a transmission zero at s = 0, or more outputs "
                   "than inputs): the integral-augmented system is not stabilisable");
}
#else
DOBC_KERNEL
void require_integral_rank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& C);
#endif
}  // namespace detail

/// Continuous LQR: K = R^-1 B^T P for u = -K x (book: Kx = -K). Errors as `care`.
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m
/// @param Q the state weight, n x n, symmetric
/// @param R the input weight, m x m, symmetric positive definite
/// @return K (m x n, u = -K x), P and the closed-loop poles eig(A - B K)
/// @throws dobc::invalid_argument naming "A", "B", "Q", "R", "(A, B)", "(Q, A)" or
///         "(A, B, Q, R)" (see care())
template <class DA, class DB, class DQ, class DR>
LqrResult lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
              const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R) {
  return detail::lqr_solve(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(Q),
                           Eigen::MatrixXd(R));
}

/// The system augmented with the output integral: Aa = [A 0; C 0], Ba = [B; 0].
struct IntegralAugmented {
  Eigen::MatrixXd A;  ///< (n+p) x (n+p)
  Eigen::MatrixXd B;  ///< (n+p) x m
};

/// Builds [A 0; C 0], [B; 0]. Throws naming `A`, `B`, `C` for inconsistent shapes and
/// "(A, B, C)" when [A B; C 0] is rank deficient (C has a transmission zero at s = 0 or p > m),
/// in which case the augmented system is not stabilisable.
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m
/// @param C the output matrix to integrate, p x n
/// @return Aa = [A 0; C 0] and Ba = [B; 0]
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "B" (wrong rows, no
///         column, not finite), "C" (wrong columns, no row, not finite) or "(A, B, C)"
///         ([A B; C 0] rank deficient)
template <class DA, class DB, class DC>
IntegralAugmented augment_with_integral(const Eigen::MatrixBase<DA>& A,
                                        const Eigen::MatrixBase<DB>& B,
                                        const Eigen::MatrixBase<DC>& C) {
  validate::square(A, "A");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows();
  validate::require(B.rows() == n && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  validate::finite(B, "B");
  validate::require(C.cols() == n && C.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  validate::finite(C, "C");
  const Eigen::Index m = B.cols(), p = C.rows();
  IntegralAugmented s;
  s.A = Eigen::MatrixXd::Zero(n + p, n + p);
  s.A.topLeftCorner(n, n) = A;
  s.A.bottomLeftCorner(p, n) = C;
  s.B = Eigen::MatrixXd::Zero(n + p, m);
  s.B.topRows(n) = B;
  detail::require_integral_rank(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(C));
  return s;
}

/// LQR with integral action on x_a = [x; int(C x) dt]: returns K_a (m x (n+p)) for
/// u = -K_a x_a, P ((n+p) x (n+p)) and the closed-loop poles. K_a.leftCols(n) is the state
/// part, K_a.rightCols(p) the integral part. Book: Kx = -K_a (u = Kx x_a).
/// @param A     the state matrix, n x n
/// @param B     the input matrix, n x m
/// @param C     the output matrix to integrate, p x n
/// @param Q_aug the augmented state weight, (n+p) x (n+p), symmetric
/// @param R     the input weight, m x m, symmetric positive definite
/// @return K_a (m x (n+p), u = -K_a x_a), P and the closed-loop poles
/// @throws dobc::invalid_argument naming "A", "B", "C" or "(A, B, C)" (see
///         augment_with_integral()), "Q_aug" (wrong size, not finite, not symmetric), "R", or
///         "(A, B)", "(Q, A)", "(A, B, Q, R)" (see care())
template <class DA, class DB, class DC, class DQ, class DR>
LqrResult lqr_integral(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                       const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DQ>& Q_aug,
                       const Eigen::MatrixBase<DR>& R) {
  const IntegralAugmented s = augment_with_integral(A, B, C);
  detail::validate_care(s.A, s.B, Eigen::MatrixXd(Q_aug), Eigen::MatrixXd(R), "Q_aug");
  return lqr(s.A, s.B, Q_aug, R);
}

}  // namespace design
}  // namespace dobc
