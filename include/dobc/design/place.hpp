#pragma once
/// @file
/// Pole placement for u = -K x (the closed loop is A - B K; the book's u = Kx x has Kx = -K).
///
/// Single input (B = b, n x 1): Ackermann's formula
/// @f[ K = e_n^T\, \mathcal C^{-1}\, \phi(A) , \qquad
///     \mathcal C = [\, b,\ A b,\ \dots,\ A^{n-1} b \,] , \qquad
///     \phi(s) = \prod_{i=1}^n (s - p_i) , @f]
/// the unique gain giving @f$\det(sI - A + bK) = \phi(s)@f$.
///
/// Multi input (m > 1): the Sylvester-equation method. With a real matrix
/// @f$\Lambda@f$ having the requested poles as eigenvalues (real 1x1 and 2x2
/// @f$[\sigma\ \omega; -\omega\ \sigma]@f$ blocks) and a fixed full-rank G (m x n), solve
/// @f[ A X - X \Lambda = B G , \qquad K = G X^{-1} , @f]
/// so that @f$(A - BK) X = X \Lambda@f$. Requires the requested poles to differ from the
/// eigenvalues of A and at most m repetitions of one pole; other choices of G are tried when X
/// is badly conditioned. The gain is not unique for m > 1.
///
/// Controllability (both cases): the controllability matrix must have full rank; the check uses
/// its 2-norm condition number @f$\kappa(\mathcal C) = \sigma_{max}/\sigma_{min}@f$ and
/// rejects @f$\kappa > 10^{12}@f$ naming "(A, B)" and printing the condition number.
/// (tests/test_design_place.cpp.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "dobc/core/validate.hpp"
#include "dobc/design/hurwitz.hpp"
#include "dobc/design/lyapunov.hpp"

namespace dobc {
namespace design {

/// Controllability matrix [B, AB, ..., A^(n-1) B] (n x n m).
template <class DA, class DB>
Eigen::MatrixXd controllability_matrix(const Eigen::MatrixBase<DA>& A,
                                       const Eigen::MatrixBase<DB>& B) {
  validate::square(A, "A");
  validate::require(B.rows() == A.rows() && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd W(n, n * m);
  if (n == 0) return W;
  W.leftCols(m) = B;
  for (Eigen::Index k = 1; k < n; ++k) W.middleCols(k * m, m) = A * W.middleCols((k - 1) * m, m);
  return W;
}

/// 2-norm condition number sigma_max / sigma_min of the controllability matrix (its n-th
/// singular value); +infinity when it is rank deficient. Scale dependent: balance the state
/// units before reading much into it.
template <class DA, class DB>
double controllability_condition(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  const Eigen::MatrixXd W = controllability_matrix(A, B);
  const Eigen::Index n = A.rows();
  if (n == 0) return 1.0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const double smin = svd.singularValues()(n - 1);
  if (!(smin > 0.0)) return std::numeric_limits<double>::infinity();
  return svd.singularValues()(0) / smin;
}

namespace detail {
inline void require_controllable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const double kappa = controllability_condition(A, B);
  if (!(kappa <= 1e12)) {
    std::ostringstream os;
    os << "not controllable: the controllability matrix [B AB ... A^(n-1)B] has condition "
          "number "
       << kappa << " (> 1e12)";
    validate::fail("(A, B)", os.str());
  }
}

/// Real block-diagonal matrix with the given eigenvalues (conjugate pairs -> 2x2 blocks).
inline Eigen::MatrixXd real_pole_matrix(const Eigen::VectorXcd& p) {
  const Eigen::Index n = p.size();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  Eigen::Index k = 0;
  const double scale = std::max(1.0, p.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < n; ++i) {
    if (used[static_cast<std::size_t>(i)]) continue;
    used[static_cast<std::size_t>(i)] = true;
    if (std::abs(p(i).imag()) <= 1e-12 * scale) {
      L(k, k) = p(i).real();
      ++k;
      continue;
    }
    Eigen::Index partner = -1;
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (!used[static_cast<std::size_t>(j)] && std::abs(p(j) - std::conj(p(i))) <= 1e-10 * scale) {
        partner = j;
        break;
      }
    if (partner < 0) validate::fail("poles", "complex poles must come in conjugate pairs");
    used[static_cast<std::size_t>(partner)] = true;
    const double s = p(i).real(), w = std::abs(p(i).imag());
    L(k, k) = s;
    L(k, k + 1) = w;
    L(k + 1, k) = -w;
    L(k + 1, k + 1) = s;
    k += 2;
  }
  return L;
}
}  // namespace detail

/// Gain K (m x n) such that the eigenvalues of A - B K are `poles` (u = -K x; book: Kx = -K).
/// `poles` (size n): any real or complex Eigen column vector; complex poles in conjugate pairs. Single input: Ackermann; multi input:
/// Sylvester method (see the file comment). Throws naming `A`, `B`, `poles` (wrong size, not
/// finite, unpaired complex pole) or "(A, B)" (not controllable, or the multi-input method
/// failed for these poles).
template <class DA, class DB, class DP>
Eigen::MatrixXd place(const Eigen::MatrixBase<DA>& A_, const Eigen::MatrixBase<DB>& B_,
                      const Eigen::MatrixBase<DP>& poles_) {
  static_assert(DP::ColsAtCompileTime == 1 || DP::ColsAtCompileTime == Eigen::Dynamic,
                "dobc::design::place: poles must be a column vector (real or complex)");
  Eigen::VectorXcd poles;
  if constexpr (Eigen::NumTraits<typename DP::Scalar>::IsComplex) {
    poles = poles_;
  } else {
    poles = poles_.template cast<std::complex<double>>();
  }
  validate::square(A_, "A");
  validate::require(A_.rows() >= 1, "A", "must have at least one row");
  validate::finite(A_, "A");
  const Eigen::MatrixXd A = A_, B = B_;
  const Eigen::Index n = A.rows();
  validate::require(B.rows() == n && B.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  validate::finite(B, "B");
  validate::require(poles.size() == n, "poles", "must have as many entries as A has rows");
  const Eigen::VectorXd phi = polynomial_from_roots(poles);  // validates pairs and finiteness
  detail::require_controllable(A, B);
  const Eigen::Index m = B.cols();
  if (m == 1) {
    // phi(A) by Horner
    Eigen::MatrixXd phiA = Eigen::MatrixXd::Identity(n, n) * phi(0);
    for (Eigen::Index k = 1; k <= n; ++k)
      phiA = (A * phiA + phi(k) * Eigen::MatrixXd::Identity(n, n)).eval();
    const Eigen::MatrixXd W = controllability_matrix(A, B);
    // K = e_n^T W^-1 phi(A): solve W^T w = e_n
    Eigen::VectorXd en = Eigen::VectorXd::Zero(n);
    en(n - 1) = 1.0;
    const Eigen::VectorXd w = W.transpose().fullPivLu().solve(en);
    return w.transpose() * phiA;
  }
  const Eigen::MatrixXd L = detail::real_pole_matrix(poles);
  // deterministic G sequence: [I 0]-like patterns mixed with a fixed pseudo-random one
  Eigen::MatrixXd best;
  double best_cond = std::numeric_limits<double>::infinity();
  unsigned long long seed = 0x9E3779B97F4A7C15ull;
  for (int attempt = 0; attempt < 8; ++attempt) {
    Eigen::MatrixXd G(m, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < m; ++i) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        G(i, j) = static_cast<double>((seed >> 11) & 0xFFFFF) / 1048576.0 - 0.5;
      }
    Eigen::MatrixXd X;
    if (!detail::sylvester_unchecked(A, -L, B * G, X)) continue;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(X);
    const double smin = svd.singularValues()(n - 1);
    const double cond = smin > 0.0 ? svd.singularValues()(0) / smin
                                   : std::numeric_limits<double>::infinity();
    if (cond < best_cond) {
      best_cond = cond;
      best = G * X.inverse();
    }
    if (best_cond < 1e6) break;
  }
  if (!(best_cond < 1e12))
    validate::fail("(A, B)", "pole placement failed: the requested poles coincide with "
                             "eigenvalues of A or are repeated more than rank(B) times");
  return best;
}

/// Observer gain by duality: L (n x p) such that the eigenvalues of A - L C are `poles`,
/// @f$L = \mathrm{place}(A^T, C^T, p)^T@f$. Throws as `place`, naming "(A, C)" when (A, C) is
/// not observable (the observability matrix [C; CA; ...; CA^(n-1)] has condition > 1e12) and
/// `C` for a wrong shape.
template <class DA, class DC, class DP>
Eigen::MatrixXd place_observer(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C,
                               const Eigen::MatrixBase<DP>& poles) {
  validate::square(A, "A");
  validate::require(C.cols() == A.rows() && C.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  validate::finite(C, "C");
  try {
    return place(Eigen::MatrixXd(A.transpose()), Eigen::MatrixXd(C.transpose()), poles)
        .transpose();
  } catch (const ::dobc::invalid_argument& e) {
    const std::string m = e.what();
    const std::string ab = "dobc: (A, B): ";
    if (m.rfind(ab, 0) == 0) {
      std::string rest = m.substr(ab.size());
      const std::string cm = "controllability matrix [B AB ... A^(n-1)B]";
      const std::size_t k = rest.find(cm);
      if (k != std::string::npos)
        rest.replace(k, cm.size(), "observability matrix [C; CA; ...; CA^(n-1)]");
      const std::string nc = "not controllable";
      const std::size_t j = rest.find(nc);
      if (j != std::string::npos) rest.replace(j, nc.size(), "not observable");
      validate::fail("(A, C)", rest);
    }
    throw;
  }
}

}  // namespace design
}  // namespace dobc
