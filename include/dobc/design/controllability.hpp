#pragma once
/// @file
/// Scale-invariant PBH (Popov-Belevitch-Hautus) tests: controllability, stabilisability,
/// observability, detectability. The one implementation used by `care`, `place` and
/// `place_observer` (and by anything else that needs to know whether a mode can be moved).
///
/// A mode s (eigenvalue of A) is controllable iff @f$[A - sI,\ B]@f$ has full row rank. The
/// margin reported here is the smallest singular value of the normalised PBH matrix
/// @f[ \mu(s) = \sigma_{min}\big(\,[\,(\tilde A - sI)/\|\tilde A\|_F,\ \ \tilde B/\|\tilde B\|_F\,]\,\big),
///     \qquad \tilde A = D^{-1} A D,\ \tilde B = D^{-1} B , @f]
/// D the diagonal (power-of-two) balancing of A. The margin is invariant to a common time scale
/// (A, B -> cA, cB), to input units (B -> B T) and, through the balancing, largely to state
/// units; it is a relative distance to the nearest uncontrollable pair at that mode. (The
/// controllability-matrix condition number, `controllability_condition` in place.hpp, grows
/// like @f$\|A\|^{n-1}@f$ and is not used for any decision.)
///
/// The test points are the computed eigenvalues of A and, for every cluster of eigenvalues
/// closer than @f$10^{-3}\|\tilde A\|_F@f$, the cluster mean (a defective eigenvalue of
/// multiplicity k splits by about @f$\epsilon^{1/k}@f$, the mean is accurate to
/// @f$O(\epsilon)@f$). Every reported margin is a true upper bound on the distance to
/// uncontrollability. A mode is declared uncontrollable when @f$\mu(s) \le@f$
/// `pbh_tolerance` = 1e-10.
///
/// Stabilisability / detectability test only the modes with
/// @f$\operatorname{Re} s \ge -10^{-9}|s|@f$ (unstable, or on the imaginary axis to working
/// accuracy); a stable mode, however close to the axis, never makes a pair "not stabilisable".
/// Observability is controllability of @f$(A^T, C^T)@f$.
/// (tests/test_design_controllability.cpp.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

/// A mode is uncontrollable (unobservable) when its normalised PBH margin is at most this.
inline constexpr double pbh_tolerance = 1e-10;

/// Weakest mode found by a PBH test: `mode` (an eigenvalue of A, or a cluster mean) and its
/// normalised margin (+infinity when no mode was tested, e.g. stabilisability of a Hurwitz A).
struct PbhMode {
  std::complex<double> mode{0.0, 0.0};
  double margin = std::numeric_limits<double>::infinity();
  bool tested = false;  ///< false when no eigenvalue passed the filter
};

namespace detail {

/// Diagonal power-of-two balancing of a square matrix (Parlett-Reinsch, as LAPACK gebal
/// without permutations): returns d with D^-1 A D better balanced, D = diag(d).
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
Eigen::VectorXd balancing_scales(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd M = A;
  bool converged = false;
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) {
          c += std::abs(M(j, i));
          r += std::abs(M(i, j));
        }
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0;
      const double s = c + r;
      while (c < r / 2.0) { c *= 2.0; r /= 2.0; f *= 2.0; }
      while (c >= r * 2.0) { c /= 2.0; r *= 2.0; f /= 2.0; }
      if ((c + r) < 0.95 * s) {
        converged = false;
        d(i) *= f;
        M.col(i) *= f;
        M.row(i) /= f;
      }
    }
  }
  return d;
}
#else
DOBC_KERNEL
Eigen::VectorXd balancing_scales(const Eigen::MatrixXd& A);
#endif

/// Normalised PBH margin sigma_min([(A - sI)/a, B/b]) for a single test point s.
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
double pbh_margin_at(const Eigen::MatrixXd& An, const Eigen::MatrixXd& Bn,
                     std::complex<double> s) {
  const Eigen::Index n = An.rows(), m = Bn.cols();
  Eigen::MatrixXcd M(n, n + m);
  M.leftCols(n) = An.cast<std::complex<double>>();
  M.leftCols(n).diagonal().array() -= s;
  M.rightCols(m) = Bn.cast<std::complex<double>>();
  const Eigen::MatrixXcd Mh = M.adjoint();  // (n+m) x n, same singular values
  if (n <= 48) {
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(Mh);
    return svd.singularValues()(n - 1);
  }
  // large n: sigma_min(Mh) = sigma_min(R) of its QR factor, by inverse iteration on R^H R
  // (O(n^2) per step; the estimate ||R v|| is an upper bound that converges quickly when the
  // smallest singular value is separated, i.e. exactly when it is small)
  Eigen::HouseholderQR<Eigen::MatrixXcd> qr(Mh);
  const Eigen::MatrixXcd R = qr.matrixQR().topRows(n).template triangularView<Eigen::Upper>();
  Eigen::VectorXcd v = Eigen::VectorXcd::Ones(n) / std::sqrt(static_cast<double>(n));
  double est = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 50; ++it) {
    Eigen::VectorXcd z = R.adjoint().template triangularView<Eigen::Lower>().solve(v);
    z = R.template triangularView<Eigen::Upper>().solve(z);
    const double nz = z.norm();
    if (!(nz > 0.0) || !std::isfinite(nz)) return 0.0;  // R singular
    v = z / nz;
    const double sv = (R * v).norm();
    const bool done = std::abs(sv - est) <= 1e-8 * sv;
    est = sv;
    if (done) break;
  }
  return est;
}
#else
DOBC_KERNEL
double pbh_margin_at(const Eigen::MatrixXd& An, const Eigen::MatrixXd& Bn,
                     std::complex<double> s);
#endif

/// The one PBH implementation: the weakest mode of (A, B) among the eigenvalues s of A with
/// keep(s) true (and the means of their clusters).
#if DOBC_DESIGN_DEFINITIONS_ANY  // used by the kernels only (a template: in every part)
template <class Keep>
PbhMode pbh_weakest(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Keep keep) {
  const Eigen::Index n = A.rows();
  PbhMode out;
  if (n == 0) return out;
  const Eigen::VectorXd d = balancing_scales(A);
  Eigen::MatrixXd Ab = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
  Eigen::MatrixXd Bb = d.cwiseInverse().asDiagonal() * B;
  const double a = Ab.norm() > 0.0 ? Ab.norm() : 1.0;
  const double b = Bb.norm() > 0.0 ? Bb.norm() : 1.0;
  Ab /= a;
  Bb /= b;
  Eigen::EigenSolver<Eigen::MatrixXd> es(Ab, false);
  if (es.info() != Eigen::Success) validate::fail("A", "eigenvalue computation did not converge");
  std::vector<std::complex<double>> lam;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> s = es.eigenvalues()(k);
    if (keep(s * a)) lam.push_back(s);
  }
  if (lam.empty()) return out;
  // test points: each eigenvalue (one of a conjugate pair suffices) and cluster means
  std::vector<std::complex<double>> pts;
  std::vector<bool> done(lam.size(), false);
  const double rad = 1e-3;  // of ||Ab||_F = 1
  for (std::size_t i = 0; i < lam.size(); ++i) {
    if (lam[i].imag() >= 0.0) pts.push_back(lam[i]);
    if (done[i]) continue;
    std::vector<std::size_t> cl{i};
    done[i] = true;
    for (std::size_t q = 0; q < cl.size(); ++q)
      for (std::size_t j = 0; j < lam.size(); ++j)
        if (!done[j] && std::abs(lam[j] - lam[cl[q]]) <= rad) {
          done[j] = true;
          cl.push_back(j);
        }
    if (cl.size() > 1) {
      std::complex<double> mean(0.0, 0.0);
      for (std::size_t j : cl) mean += lam[j];
      mean /= static_cast<double>(cl.size());
      if (mean.imag() >= -1e-14) pts.push_back(mean);
    }
  }
  if (pts.empty()) pts.push_back(lam[0]);
  for (const std::complex<double>& s : pts) {
    const double mu = pbh_margin_at(Ab, Bb, s);
    if (!out.tested || mu < out.margin) {
      out.margin = mu;
      out.mode = s * a;
      out.tested = true;
    }
  }
  return out;
}
#endif

/// Filters: every mode; modes with Re s >= -1e-9 |s| (unstable or on the axis).
struct AllModes {
  bool operator()(std::complex<double>) const { return true; }
};
struct UnstableOrAxisModes {
  bool operator()(std::complex<double> s) const { return s.real() >= -1e-9 * std::abs(s); }
};

/// pbh_weakest over every mode, or over the unstable and axis modes only (UnstableOrAxisModes):
/// the entry points' kernel, in dynamic size (dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
PbhMode pbh_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, bool unstable_or_axis_only) {
  return unstable_or_axis_only ? pbh_weakest(A, B, UnstableOrAxisModes{})
                               : pbh_weakest(A, B, AllModes{});
}
#else
DOBC_KERNEL
PbhMode pbh_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, bool unstable_or_axis_only);
#endif

inline std::string format_mode(std::complex<double> s) {
  validate::Message os;
  os << s.real() << (s.imag() >= 0 ? " + " : " - ") << std::abs(s.imag()) << "i";
  return os.str();
}

/// Throws naming `pair` ("(A, B)" or "(A, C)") when the weakest mode has margin <= pbh_tolerance.
/// `what` is "controllable", "stabilisable", "observable" or "detectable".
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
void require_pbh(const PbhMode& w, const std::string& pair, const std::string& what) {
  if (!w.tested || w.margin > pbh_tolerance) return;
  const bool dual = (what == "observable" || what == "detectable");
  validate::Message os;
  os << "not " << what << ": the mode at s = " << format_mode(w.mode)
     << (what == "stabilisable" || what == "detectable" ? " (Re s >= 0 to working accuracy)" : "")
     << " is " << (dual ? "unobservable" : "uncontrollable") << " (PBH margin "
     << (dual ? "sigma_min([(A - sI); C] normalised)" : "sigma_min([A - sI, B] normalised)")
     << " = " << w.margin << " <= " << pbh_tolerance << ")";
  validate::fail(pair, os.str());
}
#else
DOBC_KERNEL
void require_pbh(const PbhMode& w, const std::string& pair, const std::string& what);
#endif

}  // namespace detail

/// Weakest mode over all eigenvalues of A: (A, B) is controllable iff margin > pbh_tolerance.
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return the weakest mode and its normalised margin (not tested for n = 0)
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "B" (wrong number of rows, no column)
template <class DA, class DB>
PbhMode controllability_margin(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  validate::square(A, "A");
  validate::require(B.rows() == A.rows() && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  return detail::pbh_modes(Eigen::MatrixXd(A), Eigen::MatrixXd(B), false);
}

/// Weakest mode among the unstable / imaginary-axis eigenvalues of A (Re s >= -1e-9 |s|):
/// (A, B) is stabilisable iff margin > pbh_tolerance (margin = +inf for a Hurwitz A).
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return the weakest unstable / axis mode and its margin (+inf, not tested, if none)
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "B" (wrong number of rows, no column)
template <class DA, class DB>
PbhMode stabilisability_margin(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  validate::square(A, "A");
  validate::require(B.rows() == A.rows() && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  return detail::pbh_modes(Eigen::MatrixXd(A), Eigen::MatrixXd(B), true);
}

/// Observability margin of (A, C): controllability margin of (A^T, C^T).
/// @param A the state matrix, n x n
/// @param C the output matrix, p x n (p >= 1)
/// @return the weakest mode and its normalised margin
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "C" (wrong number of columns, no row)
template <class DA, class DC>
PbhMode observability_margin(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  validate::square(A, "A");
  validate::require(C.cols() == A.rows() && C.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  return detail::pbh_modes(Eigen::MatrixXd(A.transpose()), Eigen::MatrixXd(C.transpose()),
                             false);
}

/// Detectability margin of (A, C): stabilisability margin of (A^T, C^T).
/// @param A the state matrix, n x n
/// @param C the output matrix, p x n (p >= 1)
/// @return the weakest unstable / axis mode and its margin (+inf, not tested, if none)
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "C" (wrong number of columns, no row)
template <class DA, class DC>
PbhMode detectability_margin(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  validate::square(A, "A");
  validate::require(C.cols() == A.rows() && C.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  return detail::pbh_modes(Eigen::MatrixXd(A.transpose()), Eigen::MatrixXd(C.transpose()),
                             true);
}

/// True when every mode of (A, B) has PBH margin > pbh_tolerance.
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return true if (A, B) is controllable
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "B" (wrong number of rows, no column)
template <class DA, class DB>
bool is_controllable(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  return !(controllability_margin(A, B).margin <= pbh_tolerance);
}
/// True when every unstable / axis mode of (A, B) has PBH margin > pbh_tolerance.
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return true if (A, B) is stabilisable
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "B" (wrong number of rows, no column)
template <class DA, class DB>
bool is_stabilisable(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  return !(stabilisability_margin(A, B).margin <= pbh_tolerance);
}
/// True when every mode of (A, C) has PBH margin > pbh_tolerance.
/// @param A the state matrix, n x n
/// @param C the output matrix, p x n (p >= 1)
/// @return true if (A, C) is observable
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "C" (wrong number of columns, no row)
template <class DA, class DC>
bool is_observable(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  return !(observability_margin(A, C).margin <= pbh_tolerance);
}
/// True when every unstable / axis mode of (A, C) has PBH margin > pbh_tolerance.
/// @param A the state matrix, n x n
/// @param C the output matrix, p x n (p >= 1)
/// @return true if (A, C) is detectable
/// @throws dobc::invalid_argument naming "A" (not square, or its eigenvalue computation did
///         not converge) or "C" (wrong number of columns, no row)
template <class DA, class DC>
bool is_detectable(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  return !(detectability_margin(A, C).margin <= pbh_tolerance);
}

}  // namespace design
}  // namespace dobc
