#pragma once
/// @file
/// Continuous-time algebraic Riccati equation (CARE)
/// @f[ A^T P + P A - P B R^{-1} B^T P + Q = 0 , @f]
/// solved for its unique stabilising solution @f$P = P^T \succeq 0@f$ (the one for which
/// @f$A - B R^{-1} B^T P@f$ is Hurwitz).
///
/// Method (`care`):
///  1. Hamiltonian matrix
///     @f[ H = \begin{bmatrix} A & -B R^{-1} B^T \\ -Q & -A^T \end{bmatrix} , @f]
///     whose eigenvalues are symmetric about the imaginary axis; with (A, B) stabilisable and
///     no unobservable mode of (Q, A) on the imaginary axis, exactly n lie in Re s < 0.
///  2. Complex Schur form @f$H = U T U^H@f$ (Eigen's ComplexSchur), reordered by Givens swaps
///     of adjacent diagonal entries (as LAPACK's ztrexc) so that the n stable eigenvalues come
///     first; the first n Schur vectors @f$[U_{11}; U_{21}]@f$ span the stable invariant
///     subspace and @f$P = U_{21} U_{11}^{-1}@f$.
///  3. Newton-Kleinman refinement: with @f$K = R^{-1} B^T P@f$ and the residual
///     @f$\mathcal R(P)@f$, solve @f$(A-BK)^T \Delta + \Delta (A-BK) + \mathcal R(P) = 0@f$
///     and set @f$P \leftarrow P + \Delta@f$, while the residual decreases (at most
///     `refinement_steps` times).
///
/// Errors (dobc::invalid_argument, at call time):
///  - `A` not square / not finite; `B` with a row count different from A's; `Q` not n x n,
///    not symmetric or not positive semidefinite; `R` not m x m, not symmetric or not positive
///    definite;
///  - "(A, B)": not stabilisable (PBH test: a mode with Re s >= 0 is uncontrollable);
///  - "(Q, A)": an unobservable mode of (Q, A) on the imaginary axis (PBH test on the eigenvalues
///    of A with zero real part, and the Hamiltonian's eigenvalues: none may have a damping ratio
///    below 1e-7), so no stabilising solution exists.
///
/// `care_residual` returns @f$\|\mathcal R(P)\|_F@f$ and `care_relative_residual` divides it by
/// @f$\|Q\|_F + 2\|A^T P\|_F + \|P B R^{-1} B^T P\|_F@f$.
/// (tests/test_design_care.cpp: MAGLEV, double integrator with analytic P, a fixed random
/// 4-state 2-input system, an unstable system; references from SciPy.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/Jacobi>

#include "dobc/core/validate.hpp"
#include "dobc/design/lyapunov.hpp"

namespace dobc {
namespace design {

/// Frobenius norm of @f$A^T P + P A - P B R^{-1} B^T P + Q@f$.
template <class DA, class DB, class DQ, class DR, class DP>
double care_residual(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                     const Eigen::MatrixBase<DP>& P) {
  const Eigen::MatrixXd Pm = P;
  const Eigen::MatrixXd BtP = B.transpose() * Pm;
  const Eigen::MatrixXd KR = Eigen::MatrixXd(R).ldlt().solve(BtP);  // R^-1 B^T P
  const Eigen::MatrixXd res = A.transpose() * Pm + Pm * A - BtP.transpose() * KR + Q;
  return res.norm();
}

/// @f$\|\mathcal R(P)\|_F / (\|Q\|_F + 2\|A^T P\|_F + \|P B R^{-1} B^T P\|_F)@f$.
template <class DA, class DB, class DQ, class DR, class DP>
double care_relative_residual(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                              const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                              const Eigen::MatrixBase<DP>& P) {
  const Eigen::MatrixXd Pm = P;
  const Eigen::MatrixXd BtP = B.transpose() * Pm;
  const Eigen::MatrixXd KR = Eigen::MatrixXd(R).ldlt().solve(BtP);
  const double den =
      Q.norm() + 2.0 * (A.transpose() * Pm).norm() + (BtP.transpose() * KR).norm();
  return care_residual(A, B, Q, R, P) / (den > 0.0 ? den : 1.0);
}

namespace detail {

inline void check_symmetric(const Eigen::MatrixXd& M, const std::string& param) {
  const double s = std::max(1.0, M.cwiseAbs().maxCoeff());
  if (!((M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * s))
    validate::fail(param, "must be symmetric");
}

/// Validates the CARE data; returns nothing, throws with the parameter named.
inline void validate_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                          const std::string& qname = "Q") {
  validate::square(A, "A");
  validate::require(A.rows() >= 1, "A", "must have at least one row");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows();
  validate::require(B.rows() == n && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  validate::finite(B, "B");
  const Eigen::Index m = B.cols();
  validate::shape(Q, n, n, qname);
  validate::finite(Q, qname);
  check_symmetric(Q, qname);
  validate::shape(R, m, m, "R");
  validate::finite(R, "R");
  check_symmetric(R, "R");
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Q + Q.transpose()), Eigen::EigenvaluesOnly);
    const double qmax = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
    if (!(es.eigenvalues().minCoeff() >= -1e-12 * qmax)) {
      std::ostringstream os;
      os << "must be positive semidefinite (smallest eigenvalue " << es.eigenvalues().minCoeff() << ")";
      validate::fail(qname, os.str());
    }
  }
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (R + R.transpose()), Eigen::EigenvaluesOnly);
    const double rmax = es.eigenvalues().cwiseAbs().maxCoeff();
    if (!(es.eigenvalues().minCoeff() > 1e-14 * rmax && rmax > 0.0)) {
      std::ostringstream os;
      os << "must be positive definite (smallest eigenvalue " << es.eigenvalues().minCoeff() << ")";
      validate::fail("R", os.str());
    }
  }
}

/// PBH stabilisability test: throws naming "(A, B)" if a mode with Re s >= -tol is
/// uncontrollable.
inline void require_stabilisable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const double scale = std::max(1.0, std::max(A.norm(), B.norm()));
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lam = es.eigenvalues()(k);
    if (lam.real() < -1e-10 * scale) continue;
    Eigen::MatrixXcd M(n, n + m);
    M.leftCols(n) = A.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lam;
    M.rightCols(m) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double smin = svd.singularValues()(n - 1);
    if (!(smin > 1e-10 * scale)) {
      std::ostringstream os;
      os << "not stabilisable: the mode at s = " << lam.real()
         << (lam.imag() >= 0 ? " + " : " - ") << std::abs(lam.imag())
         << "i (Re s >= 0) is uncontrollable (PBH: smallest singular value of [A - sI, B] = "
         << smin << ")";
      validate::fail("(A, B)", os.str());
    }
  }
}

/// PBH detectability test restricted to the imaginary axis: throws naming "(Q, A)" if an
/// eigenvalue of A with (numerically) zero real part has an eigenvector in the kernel of Q.
/// (Defective eigenvalues split by about sqrt(eps), hence the loose tolerances.)
inline void require_no_unobservable_axis_mode(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  // each block normalised by its own norm, so that a large weight does not hide A
  const double sa = A.norm() > 0.0 ? A.norm() : 1.0;
  const double sq = Q.norm() > 0.0 ? Q.norm() : 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lam = es.eigenvalues()(k);
    if (std::abs(lam.real()) > 1e-6 * std::max(1.0, std::abs(lam))) continue;
    const std::complex<double> s(0.0, lam.imag());  // project onto the axis
    Eigen::MatrixXcd M(2 * n, n);
    M.topRows(n) = A.cast<std::complex<double>>() / sa;
    M.topRows(n).diagonal().array() -= s / sa;
    M.bottomRows(n) = Q.cast<std::complex<double>>() / sq;
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double smin = svd.singularValues()(n - 1);
    if (!(smin > 1e-7)) {
      std::ostringstream os;
      os << "not detectable on the imaginary axis: the mode at s = " << lam.imag()
         << "i is unobservable through Q (PBH: smallest singular value of "
         << "[(A - sI)/|A|; Q/|Q|] = " << smin << "), no stabilising solution";
      validate::fail("(Q, A)", os.str());
    }
  }
}

/// Moves the eigenvalues of the upper triangular T with Re < 0 to the leading positions by
/// unitary swaps of adjacent diagonal entries, accumulating the rotations in U. Returns the
/// number of stable eigenvalues.
inline Eigen::Index reorder_stable_first(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U) {
  const Eigen::Index N = T.rows();
  Eigen::Index next = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    if (!(T(i, i).real() < 0.0)) continue;
    for (Eigen::Index j = i; j > next; --j) {
      // swap the diagonal entries at (j-1, j-1) and (j, j)
      const std::complex<double> a = T(j - 1, j - 1), c = T(j, j);
      Eigen::JacobiRotation<std::complex<double>> G;
      G.makeGivens(T(j - 1, j), c - a);
      T.applyOnTheLeft(j - 1, j, G.adjoint());
      T.applyOnTheRight(j - 1, j, G);
      U.applyOnTheRight(j - 1, j, G);
      T(j, j - 1) = 0.0;
      T(j - 1, j - 1) = c;
      T(j, j) = a;
    }
    ++next;
  }
  return next;
}

}  // namespace detail

/// Stabilising solution P of the CARE @f$A^T P + P A - P B R^{-1} B^T P + Q = 0@f$
/// (A n x n, B n x m, Q n x n symmetric PSD, R m x m symmetric PD). See the file comment for
/// the method and the errors. `refinement_steps` bounds the Newton-Kleinman steps (>= 0).
template <class DA, class DB, class DQ, class DR>
Eigen::MatrixXd care(const Eigen::MatrixBase<DA>& A_, const Eigen::MatrixBase<DB>& B_,
                     const Eigen::MatrixBase<DQ>& Q_, const Eigen::MatrixBase<DR>& R_,
                     int refinement_steps = 4) {
  validate::require(refinement_steps >= 0, "refinement_steps", "must be >= 0");
  const Eigen::MatrixXd A = A_, B = B_, Q = Q_, R = R_;
  detail::validate_care(A, B, Q, R);
  detail::require_stabilisable(A, B);
  detail::require_no_unobservable_axis_mode(A, Q);
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  const Eigen::MatrixXd Qs = 0.5 * (Q + Q.transpose());
  const Eigen::LDLT<Eigen::MatrixXd> Rf(Rs);
  const Eigen::MatrixXd G = B * Rf.solve(B.transpose());

  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Qs, -A.transpose();
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(H.cast<std::complex<double>>());
  if (schur.info() != Eigen::Success) validate::fail("A", "Schur decomposition of the Hamiltonian did not converge");
  Eigen::MatrixXcd T = schur.matrixT();
  Eigen::MatrixXcd U = schur.matrixU();
  const double hscale = std::max(1.0, H.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    // "on the axis": damping ratio below 1e-7 (a defective imaginary pair splits by about
    // sqrt(eps) in floating point), or an (almost) exact zero
    const std::complex<double> lam = T(i, i);
    if (std::abs(lam.real()) <= 1e-7 * std::abs(lam) + 1e-13 * hscale) {
      std::ostringstream os;
      os << "the Hamiltonian matrix has an eigenvalue on the imaginary axis (" << lam.real()
         << (lam.imag() >= 0 ? " + " : " - ") << std::abs(lam.imag())
         << "i): (Q, A) has an unobservable mode on the imaginary axis, no stabilising solution";
      validate::fail("(Q, A)", os.str());
    }
  }
  const Eigen::Index ns = detail::reorder_stable_first(T, U);
  if (ns != n) validate::fail("(A, B)", "the Hamiltonian does not have n stable eigenvalues");
  const Eigen::MatrixXcd U11 = U.topLeftCorner(n, n);
  const Eigen::MatrixXcd U21 = U.bottomLeftCorner(n, n);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(U11);
  const double rc = svd.singularValues()(n - 1) / svd.singularValues()(0);
  if (!(rc > 1e-13))
    validate::fail("(A, B)", "the stable invariant subspace of the Hamiltonian is not a graph "
                             "(U11 singular): (A, B) is not stabilisable");
  // P U11 = U21  ->  U11^T P^T = U21^T
  Eigen::MatrixXd P = Eigen::MatrixXcd(U11.transpose().fullPivLu().solve(U21.transpose()))
                          .transpose()
                          .real();
  P = (0.5 * (P + P.transpose())).eval();

  double res = care_residual(A, B, Qs, Rs, P);
  Eigen::MatrixXd Rp, Delta, Pn, K, Ak;
  for (int it = 0; it < refinement_steps && res > 0.0; ++it) {
    K = Rf.solve(B.transpose() * P);
    Ak = A - B * K;
    Rp = A.transpose() * P + P * A - P * G * P + Qs;
    Rp = (0.5 * (Rp + Rp.transpose())).eval();
    if (!detail::lyapunov_unchecked(Ak, Rp, Delta)) break;
    Pn = P + 0.5 * (Delta + Delta.transpose());
    const double rn = care_residual(A, B, Qs, Rs, Pn);
    if (!(rn < res)) break;
    P = Pn;
    res = rn;
  }
  K = Rf.solve(B.transpose() * P);
  if (!(validate::spectral_abscissa(Eigen::MatrixXd(A - B * K)) < 0.0))
    validate::fail("(A, B)", "no stabilising solution found (A - B R^-1 B^T P is not Hurwitz)");
  return P;
}

}  // namespace design
}  // namespace dobc
