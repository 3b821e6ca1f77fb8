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
///  2. Diagonal balancing @f$H_b = D^{-1} H D@f$ (powers of two, exact), complex Schur form
///     @f$H_b = U T U^H@f$ (Eigen's RealSchur, then MATLAB's rsf2csf), reordered by Givens swaps
///     of adjacent diagonal entries (as LAPACK's ztrexc) so that the n stable eigenvalues come
///     first; the first n Schur vectors, scaled back by D, @f$[U_{11}; U_{21}]@f$ span the
///     stable invariant subspace of H and @f$P = U_{21} U_{11}^{-1}@f$.
///  3. Newton-Kleinman refinement: with @f$K = R^{-1} B^T P@f$ and the residual
///     @f$\mathcal R(P)@f$, solve @f$(A-BK)^T \Delta + \Delta (A-BK) + \mathcal R(P) = 0@f$
///     and set @f$P \leftarrow P + \Delta@f$, while the residual decreases (at most
///     `refinement_steps` times).
///
/// Existence (no sign condition on Q): for R positive definite and Q symmetric, a stabilising
/// solution exists iff (A, B) is stabilisable, the Hamiltonian has no eigenvalue on the
/// imaginary axis and the stable invariant subspace is a graph (U11 invertible). For
/// @f$Q \succeq 0@f$ the last two follow from "no unobservable mode of (Q, A) on the axis"; for an
/// indefinite Q (CAREX 3, 4) they are checked directly and the result is verified
/// (A - B R^-1 B^T P Hurwitz) instead of assuming it.
///
/// Imaginary-axis bound (documented, used for the refusal): every Hamiltonian eigenvalue
/// @f$\lambda@f$ must satisfy
/// @f[ |\operatorname{Re}\lambda| > 2n\,\epsilon\,\|H_b\|_F\,\kappa(\lambda) , @f]
/// @f$\kappa(\lambda) = \|x\|\|y\|/|y^H x|@f$ its condition number (left and right
/// eigenvectors of the Schur factor T, by triangular substitution): the first-order bound on how
/// far a backward-stable Schur form can move it. Otherwise the stable/unstable split cannot be
/// resolved: either there is no stabilising solution (an eigenvalue exactly on the axis, e.g.
/// CAREX 11 whose Hamiltonian polynomial is @f$(s^2+1)^2@f$: a defective pair, computed at
/// @f$\pm 2.4\cdot 10^{-9} \pm i@f$ with @f$\kappa \approx 10^8@f$), or its closed-loop
/// margin is below what double precision can resolve. A well-conditioned eigenvalue close to
/// the axis is fine (CAREX 14: closed-loop poles @f$-5\cdot 10^{-13} \pm i@f$, @f$\kappa = 1@f$,
/// bound 1.1e-14).
///
/// Errors (dobc::invalid_argument, at call time):
///  - `A` not square / not finite; `B` with a row count different from A's; `Q` not n x n or
///    not symmetric; `R` not m x m, not symmetric or not positive definite;
///  - "(A, B)": not stabilisable (the PBH test of controllability.hpp on the modes with
///    Re s >= 0 to working accuracy; the message gives the mode and its normalised margin);
///  - "(Q, A)": Q is positive semidefinite, a Hamiltonian eigenvalue is within the bound above
///    and the PBH test finds an unobservable mode of (Q, A) on the axis: "no stabilising
///    solution: (Q, A) has the unobservable mode s = ..." (with its margin);
///  - "(A, B, Q, R)": an eigenvalue within the bound and Q indefinite ("no stabilising solution
///    to working accuracy: ..."); within the bound, Q >= 0 and no unobservable axis mode
///    ("closed-loop margin below the documented bound: a stabilising solution exists ..." —
///    CAREX 20); U11 singular; or the verified closed loop is not Hurwitz. The messages print
///    the eigenvalue, |Re s|, the bound and kappa.
///
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/Jacobi>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/controllability.hpp"
#include "dobc/design/lyapunov.hpp"

namespace dobc {
namespace design {

/// Frobenius norm of @f$A^T P + P A - P B R^{-1} B^T P + Q@f$.
/// @param A n x n
/// @param B n x m
/// @param Q n x n
/// @param R m x m, invertible
/// @param P the candidate solution, n x n
/// @return the residual norm; sizes are not checked; never throws (beyond std::bad_alloc)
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
/// @param A n x n
/// @param B n x m
/// @param Q n x n
/// @param R m x m, invertible
/// @param P the candidate solution, n x n
/// @return the relative residual (the denominator is replaced by 1 when it is 0); sizes are
///         not checked; never throws (beyond std::bad_alloc)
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

#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
void check_symmetric(const Eigen::MatrixXd& M, const std::string& param) {
  const double s = std::max(1.0, M.cwiseAbs().maxCoeff());
  if (!((M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * s))
    validate::fail(param, "must be symmetric");
}
#else
DOBC_KERNEL
void check_symmetric(const Eigen::MatrixXd& M, const std::string& param);
#endif

/// Validates the CARE data; returns nothing, throws with the parameter named.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
void validate_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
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
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (R + R.transpose()), Eigen::EigenvaluesOnly);
    const double rmax = es.eigenvalues().cwiseAbs().maxCoeff();
    if (!(es.eigenvalues().minCoeff() > 1e-14 * rmax && rmax > 0.0)) {
      validate::Message os;
      os << "must be positive definite (smallest eigenvalue " << es.eigenvalues().minCoeff() << ")";
      validate::fail("R", os.str());
    }
  }
}
#else
DOBC_KERNEL
void validate_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                   const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                   const std::string& qname = "Q");
#endif

/// Complex Schur form H = U T U^H of a real matrix through the (faster, real-arithmetic) real
/// Schur form and MATLAB's rsf2csf: each 2x2 block of a complex pair is triangularised by one
/// complex Givens rotation. Returns false if the QR iteration did not converge.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
bool complex_schur_of_real(const Eigen::MatrixXd& H, Eigen::MatrixXcd& T,
                           Eigen::MatrixXcd& U) {
  using C = std::complex<double>;
  Eigen::RealSchur<Eigen::MatrixXd> rs(H);
  if (rs.info() != Eigen::Success) return false;
  T = rs.matrixT().cast<C>();
  U = rs.matrixU().cast<C>();
  const Eigen::Index N = T.rows();
  for (Eigen::Index m = N - 1; m >= 1; --m) {
    if (T(m, m - 1) == C(0.0)) continue;
    const C a = T(m - 1, m - 1), b = T(m - 1, m), c = T(m, m - 1), d = T(m, m);
    const C disc = std::sqrt(0.25 * (a - d) * (a - d) + b * c);
    const C mu = 0.5 * (a + d) + disc - d;  // an eigenvalue of the block minus T(m, m)
    const double r = std::hypot(std::abs(mu), std::abs(c));
    const C cs = mu / r, sn = c / r;
    // G = [conj(cs) sn; -sn cs]: rows (m-1, m) from column m-1 on, then columns (m-1, m)
    for (Eigen::Index j = m - 1; j < N; ++j) {
      const C t1 = T(m - 1, j), t2 = T(m, j);
      T(m - 1, j) = std::conj(cs) * t1 + sn * t2;
      T(m, j) = -sn * t1 + cs * t2;
    }
    // right multiplication by G^H = [cs -conj(sn); conj(sn) conj(cs)]
    for (Eigen::Index i = 0; i <= m; ++i) {
      const C t1 = T(i, m - 1), t2 = T(i, m);
      T(i, m - 1) = cs * t1 + std::conj(sn) * t2;
      T(i, m) = -std::conj(sn) * t1 + std::conj(cs) * t2;
    }
    for (Eigen::Index i = 0; i < N; ++i) {
      const C t1 = U(i, m - 1), t2 = U(i, m);
      U(i, m - 1) = cs * t1 + std::conj(sn) * t2;
      U(i, m) = -std::conj(sn) * t1 + std::conj(cs) * t2;
    }
    T(m, m - 1) = 0.0;
  }
  return true;
}
#else
DOBC_KERNEL
bool complex_schur_of_real(const Eigen::MatrixXd& H, Eigen::MatrixXcd& T,
                           Eigen::MatrixXcd& U);
#endif

/// Moves the eigenvalues of the upper triangular T with Re < 0 to the leading positions by
/// unitary swaps of adjacent diagonal entries, accumulating the rotations in U. Returns the
/// number of stable eigenvalues.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
Eigen::Index reorder_stable_first(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U) {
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
#else
DOBC_KERNEL
Eigen::Index reorder_stable_first(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U);
#endif

/// Condition number kappa = |x| |y| / |y^H x| of the eigenvalue T(i, i) of the upper triangular
/// T, from its right and left eigenvectors by triangular substitution (an exactly repeated
/// diagonal entry is perturbed by eps |T|, as LAPACK's ztrsna does, giving a huge kappa).
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
double schur_eigenvalue_condition(const Eigen::MatrixXcd& T, Eigen::Index i, double tnorm) {
  const Eigen::Index N = T.rows();
  const std::complex<double> lam = T(i, i);
  const double tiny = std::numeric_limits<double>::epsilon() * tnorm;
  auto piv = [&](Eigen::Index j) {
    std::complex<double> d = T(j, j) - lam;
    if (std::abs(d) < tiny) d = tiny;
    return d;
  };
  Eigen::VectorXcd x = Eigen::VectorXcd::Zero(i + 1);  // right: x_i = 1, x_j = 0 for j > i
  x(i) = 1.0;
  for (Eigen::Index j = i - 1; j >= 0; --j) {
    std::complex<double> s = 0.0;
    for (Eigen::Index k = j + 1; k <= i; ++k) s += T(j, k) * x(k);
    x(j) = -s / piv(j);
  }
  Eigen::VectorXcd w = Eigen::VectorXcd::Zero(N - i);  // left (row): w T = lam w, w_i = 1
  w(0) = 1.0;
  for (Eigen::Index j = i + 1; j < N; ++j) {
    std::complex<double> s = 0.0;
    for (Eigen::Index k = i; k < j; ++k) s += w(k - i) * T(k, j);
    w(j - i) = -s / piv(j);
  }
  return x.norm() * w.norm();  // w x = w_i x_i = 1
}
#else
DOBC_KERNEL
double schur_eigenvalue_condition(const Eigen::MatrixXcd& T, Eigen::Index i, double tnorm);
#endif

/// The refusal when the Hamiltonian eigenvalue `lam` is on the imaginary axis to working
/// accuracy (|Re lam| <= bound): names the true cause.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
[[noreturn]] void fail_axis_eigenvalue(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                                       std::complex<double> lam, double bound, double kappa) {
  validate::Message where;
  where << "the Hamiltonian eigenvalue s = " << format_mode(lam)
        << " cannot be separated from the imaginary axis in double precision (|Re s| = "
        << std::abs(lam.real()) << " <= 2n eps |H_b|_F kappa = " << bound
        << ", eigenvalue condition kappa = " << kappa << ")";
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Q, Eigen::EigenvaluesOnly);
  const double qmax = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
  validate::Message os;
  if (es.eigenvalues().minCoeff() >= -1e-12 * qmax) {
    // Q >= 0 and (A, B) stabilisable: an axis eigenvalue means an unobservable axis mode of
    // (Q, A); say so only when the PBH test finds one (modes of A within 1e-6 |s| of the axis:
    // a defective axis pair splits by ~sqrt(eps); the cluster mean is tested too)
    const PbhMode w = pbh_weakest(Eigen::MatrixXd(A.transpose()), Q, [](std::complex<double> s) {
      return std::abs(s.real()) <= 1e-6 * std::abs(s);
    });
    if (w.tested && w.margin <= pbh_tolerance) {
      os << "no stabilising solution: (Q, A) has the unobservable mode s = " << format_mode(w.mode)
         << " on the imaginary axis (PBH margin of [A - sI; Q] normalised = " << w.margin
         << " <= " << pbh_tolerance << "); " << where.str();
      validate::fail("(Q, A)", os.str());
    }
    os << "closed-loop margin below the documented bound: a stabilising solution exists ((A, B) "
          "is stabilisable, Q >= 0 and no mode of A on the axis is unobservable through Q), but "
       << where.str();
  } else {
    os << "no stabilising solution to working accuracy: " << where.str()
       << "; Q is indefinite: either no stabilising solution exists or its closed-loop margin is "
          "below the bound";
  }
  validate::fail("(A, B, Q, R)", os.str());
}
#else
DOBC_KERNEL
[[noreturn]] void fail_axis_eigenvalue(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                                       std::complex<double> lam, double bound, double kappa);
#endif

}  // namespace detail

namespace detail {
/// care()'s kernel, in dynamic size for every size (dobc/core/config.hpp); the arguments as
/// care()'s, converted.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           int refinement_steps) {
  validate::require(refinement_steps >= 0, "refinement_steps", "must be >= 0");
  detail::validate_care(A, B, Q, R);
  detail::require_pbh(stabilisability_margin(A, B), "(A, B)", "stabilisable");
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  const Eigen::MatrixXd Qs = 0.5 * (Q + Q.transpose());
  const Eigen::LDLT<Eigen::MatrixXd> Rf(Rs);
  const Eigen::MatrixXd G = B * Rf.solve(B.transpose());

  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Qs, -A.transpose();
  // diagonal (power-of-two, exact) balancing Hb = D^-1 H D: the Schur form and the axis bound
  // are computed on Hb (for badly scaled weights, e.g. Q = diag(1, 1, 1, 1e9), |H|_F kappa is
  // far more pessimistic than |Hb|_F kappa_b); the stable subspace of H is D times that of Hb
  const Eigen::VectorXd dh = detail::balancing_scales(H);
  const Eigen::MatrixXd Hb = dh.cwiseInverse().asDiagonal() * H * dh.asDiagonal();
  Eigen::MatrixXcd T, U;
  if (!detail::complex_schur_of_real(Hb, T, U))
    validate::fail("A", "Schur decomposition of the Hamiltonian did not converge");
  const double hnorm = Hb.norm();
  const double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const std::complex<double> lam = T(i, i);
    const double kappa = detail::schur_eigenvalue_condition(T, i, hnorm);
    const double bound = 2.0 * static_cast<double>(n) * eps * hnorm * kappa;
    if (!(std::abs(lam.real()) > bound)) detail::fail_axis_eigenvalue(A, Qs, lam, bound, kappa);
  }
  const Eigen::Index ns = detail::reorder_stable_first(T, U);
  if (ns != n) validate::fail("(A, B, Q, R)", "the Hamiltonian does not have n stable eigenvalues");
  const Eigen::MatrixXcd U11 = dh.head(n).cast<std::complex<double>>().asDiagonal() * U.topLeftCorner(n, n);
  const Eigen::MatrixXcd U21 = dh.tail(n).cast<std::complex<double>>().asDiagonal() * U.bottomLeftCorner(n, n);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(U11);
  const double rc = svd.singularValues()(n - 1) / svd.singularValues()(0);
  if (!(rc > 1e-13)) {
    validate::Message os;
    os << "no stabilising solution: the stable invariant subspace of the Hamiltonian is not a "
          "graph (U11 singular, reciprocal condition "
       << rc << " <= 1e-13)";
    validate::fail("(A, B, Q, R)", os.str());
  }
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
  const double alpha = validate::spectral_abscissa(Eigen::MatrixXd(A - B * K));
  if (!(alpha < 0.0)) {
    validate::Message os;
    os << "no stabilising solution found: A - B R^-1 B^T P is not Hurwitz (largest real part "
       << alpha << ")";
    validate::fail("(A, B, Q, R)", os.str());
  }
  return P;
}
#else
DOBC_KERNEL
Eigen::MatrixXd care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           int refinement_steps);
#endif
}  // namespace detail

/// Stabilising solution P of the CARE @f$A^T P + P A - P B R^{-1} B^T P + Q = 0@f$
/// (A n x n, B n x m, Q n x n symmetric (indefinite allowed), R m x m symmetric PD). See the
/// file comment for the method, the existence test and the errors. `refinement_steps` bounds
/// the Newton-Kleinman steps (>= 0).
/// @param A_ the state matrix, n x n (n >= 1), finite
/// @param B_ the input matrix, n x m (m >= 1), finite
/// @param Q_ the state weight, n x n, symmetric (indefinite allowed)
/// @param R_ the input weight, m x m, symmetric positive definite
/// @param refinement_steps the largest number of Newton-Kleinman steps, >= 0 (4 by default)
/// @return the stabilising solution P (symmetric)
/// @throws dobc::invalid_argument naming "refinement_steps" (negative), "A" (not square,
///         empty, not finite, or the Schur iteration did not converge), "B" (wrong rows, no
///         column, not finite), "Q" (wrong size, not finite, not symmetric), "R" (wrong size,
///         not finite, not symmetric, not positive definite), "(A, B)" (not stabilisable),
///         "(Q, A)" (an unobservable mode on the imaginary axis) or "(A, B, Q, R)" (no
///         stabilising solution to working accuracy; see the file comment)
template <class DA, class DB, class DQ, class DR>
Eigen::MatrixXd care(const Eigen::MatrixBase<DA>& A_, const Eigen::MatrixBase<DB>& B_,
                     const Eigen::MatrixBase<DQ>& Q_, const Eigen::MatrixBase<DR>& R_,
                     int refinement_steps = 4) {
  return detail::care_solve(Eigen::MatrixXd(A_), Eigen::MatrixXd(B_), Eigen::MatrixXd(Q_),
                            Eigen::MatrixXd(R_), refinement_steps);
}

}  // namespace design
}  // namespace dobc
