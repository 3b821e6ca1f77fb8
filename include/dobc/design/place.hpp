#pragma once
/// @file
/// Pole placement for u = -K x (the closed loop is A - B K; the book's u = Kx x has Kx = -K),
/// and its dual for observer gains (A - L C).
///
/// Controllability (observability) is decided by the scale-invariant PBH test of
/// controllability.hpp (normalised margin of every mode > `pbh_tolerance`), the one test shared
/// with `care`; the message names the weakest mode and its margin.
///
/// With B = U_0 Z (column-pivoted QR, r = rank B, U = [U_0 U_1] orthogonal):
///  - r = 1: Ackermann's formula (ackermann.hpp, product form) on b = U_0,
///    @f$K_b = e_n^T\, \mathcal C^{-1}\, \prod_i (A - p_i I)@f$, @f$\mathcal C = [b, Ab, \dots, A^{n-1}b]@f$
///    (the unique gain; repeated poles allowed);
///  - r = n: @f$K = Z^{-1} U_0^T (A - \Lambda)@f$, @f$\Lambda@f$ real block diagonal with the poles;
///  - 1 < r < n: the robust eigenstructure assignment of Kautsky, Nichols and Van Dooren
///    ("method 0", extended to complex conjugate pairs as in SciPy's place_poles): for each pole
///    @f$p_j@f$ the admissible eigenvectors span @f$S_j = \ker U_1^T (A - p_j I)@f$ (dimension r);
///    the eigenvector matrix X (unit columns @f$x_j \in S_j@f$, @f$x_{j'} = \bar x_j@f$ for a
///    conjugate pair) is improved column by column, @f$x_j \leftarrow S_j S_j^H y_j@f$ with
///    @f$y_j \perp x_k\ (k \ne j)@f$, which increases |det X| and so decreases the sensitivity
///    of the placed poles; then @f$M = X \,\mathrm{diag}(p)\, X^{-1}@f$ (real) and
///    @f$K = Z^{+} U_0^T (A - M)@f$. Poles equal or close to eigenvalues of A, and a pole
///    repeated up to r times, are fine; a pole repeated more than r times cannot be placed with
///    a diagonalisable closed loop and is refused (naming `poles`).
/// Every gain is then refined by Newton steps in long double on the eigenvalues of A - B K
/// (`detail::refine_placement`, kept only while the worst pole error decreases), which brings the
/// placed poles to the rounding floor of double.
/// The gain is not unique for r > 1. Every result is verified: the eigenvalues of A - B K must
/// match the poles to @f$10^{-6}(1 + |p|)@f$, otherwise "(A, B)" (placement failed) is thrown.
/// (tests/test_design_place.cpp, tests/test_design_scipy_place.cpp: SciPy's TestPlacePoles.)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/ackermann.hpp"
#include "dobc/design/controllability.hpp"
#include "dobc/design/hurwitz.hpp"

namespace dobc {
namespace design {

namespace detail {
/// sigma_1 / sigma_n of W (n >= 1; +infinity when sigma_n = 0): controllability_condition()'s
/// kernel, in dynamic size (dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
double rank_n_condition(const Eigen::MatrixXd& W, Eigen::Index n) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const double smin = svd.singularValues()(n - 1);
  if (!(smin > 0.0)) return std::numeric_limits<double>::infinity();
  return svd.singularValues()(0) / smin;
}
#else
DOBC_KERNEL
double rank_n_condition(const Eigen::MatrixXd& W, Eigen::Index n);
#endif
}  // namespace detail

/// Controllability matrix [B, AB, ..., A^(n-1) B] (n x n m).
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return [B, AB, ..., A^(n-1) B], n x n m
/// @throws dobc::invalid_argument naming "A" (not square) or "B" (wrong number of rows, no
///         column)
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
/// singular value); +infinity when it is rank deficient. Scale dependent (it grows like
/// ||A||^(n-1)): informative only; no decision uses it (see controllability_margin).
/// @param A the state matrix, n x n
/// @param B the input matrix, n x m (m >= 1)
/// @return the condition number (1 for n = 0, +inf when rank deficient)
/// @throws dobc::invalid_argument naming "A" (not square) or "B" (wrong number of rows, no
///         column)
template <class DA, class DB>
double controllability_condition(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  const Eigen::MatrixXd W = controllability_matrix(A, B);
  const Eigen::Index n = A.rows();
  if (n == 0) return 1.0;
  return detail::rank_n_condition(W, n);
}

namespace detail {
/// Real block-diagonal matrix with the given eigenvalues (conjugate pairs -> 2x2 blocks).
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd real_pole_matrix(const Eigen::VectorXcd& p) {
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
#else
DOBC_KERNEL
Eigen::MatrixXd real_pole_matrix(const Eigen::VectorXcd& p);
#endif

/// Converts the poles argument (real or complex Eigen column) to complex.
template <class DP>
Eigen::VectorXcd poles_as_complex(const Eigen::MatrixBase<DP>& poles_) {
  static_assert(DP::ColsAtCompileTime == 1 || DP::ColsAtCompileTime == Eigen::Dynamic,
                "dobc::design::place: poles must be a column vector (real or complex)");
  if constexpr (Eigen::NumTraits<typename DP::Scalar>::IsComplex) {
    return Eigen::VectorXcd(poles_);
  } else {
    return Eigen::VectorXcd(poles_.template cast<std::complex<double>>());
  }
}

/// Poles ordered as the eigenvector iteration needs them: conjugate pairs adjacent (Im > 0
/// first), exact conjugates enforced. Returns the partner index of each entry (itself if real).
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
std::vector<Eigen::Index> pair_poles(Eigen::VectorXcd& p) {
  const Eigen::Index n = p.size();
  const double scale = std::max(1.0, p.cwiseAbs().maxCoeff());
  std::vector<std::complex<double>> out;
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (used[static_cast<std::size_t>(i)]) continue;
    used[static_cast<std::size_t>(i)] = true;
    if (std::abs(p(i).imag()) <= 1e-12 * scale) {
      out.emplace_back(p(i).real(), 0.0);
      continue;
    }
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (!used[static_cast<std::size_t>(j)] && std::abs(p(j) - std::conj(p(i))) <= 1e-10 * scale) {
        used[static_cast<std::size_t>(j)] = true;
        break;
      }
    const std::complex<double> z(p(i).real(), std::abs(p(i).imag()));
    out.push_back(z);
    out.push_back(std::conj(z));
  }
  std::vector<Eigen::Index> partner(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    p(i) = out[static_cast<std::size_t>(i)];
    partner[static_cast<std::size_t>(i)] = i;
  }
  for (Eigen::Index i = 0; i + 1 < n; ++i)
    if (p(i).imag() > 0.0) {
      partner[static_cast<std::size_t>(i)] = i + 1;
      partner[static_cast<std::size_t>(i + 1)] = i;
      ++i;
    }
  return partner;
}
#else
DOBC_KERNEL
std::vector<Eigen::Index> pair_poles(Eigen::VectorXcd& p);
#endif

/// Real orthonormal basis (n x 1 for a real pole j, n x 2 for a complex pair) of the
/// complement of the span of the eigenvector columns other than j and its conjugate partner
/// (that span is closed under conjugation, so its complement has a real basis): the real
/// representation of the other columns (Re, Im of one member of each pair), then a real QR.
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd complement_of_others(const Eigen::MatrixXcd& X, const Eigen::VectorXcd& p,
                                     Eigen::Index j, Eigen::Index pj) {
  const Eigen::Index n = X.rows();
  const Eigen::Index d = (pj == j) ? 1 : 2;
  Eigen::MatrixXd Y(n, n - d);
  Eigen::Index c = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k == j || k == pj) continue;
    if (p(k).imag() == 0.0) {
      Y.col(c++) = X.col(k).real();
    } else if (p(k).imag() > 0.0) {
      Y.col(c++) = X.col(k).real();
      Y.col(c++) = X.col(k).imag();
    }
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(Y);
  const Eigen::MatrixXd Qf = qr.householderQ();
  return Qf.rightCols(d);
}
#else
DOBC_KERNEL
Eigen::MatrixXd complement_of_others(const Eigen::MatrixXcd& X, const Eigen::VectorXcd& p,
                                     Eigen::Index j, Eigen::Index pj);
#endif

/// The placement itself, after validation and the controllability test. `pair` names the
/// pair in errors ("(A, B)" or "(A, C)").
/// Newton refinement of a placed gain in long double (design time only). With
/// @f$A - BK = V \mathrm{diag}(\lambda) V^{-1}@f$ and @f$W = V^{-1}@f$, a change @f$\delta K@f$
/// moves @f$\lambda_j@f$ by @f$-(W B\, \delta K\, V)_{jj}@f$ to first order; the minimum-norm
/// real @f$\delta K@f$ that moves every @f$\lambda_j@f$ onto its pole @f$p_j@f$ (greedy
/// matching) is the least-squares solution of those n complex equations. A step is kept only while
/// it reduces the worst relative pole error (evaluated in long double), so the result is never
/// worse than the input; it takes the gain to the rounding floor of double
/// (tests/test_design_scipy_place.cpp grades it on SciPy's own cases).
// (templates only so that the heavy Eigen instantiations are paid by translation units that
// call `place`, not by every one that includes this header)
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd refine_placement(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        const Eigen::MatrixXd& K0, const Eigen::VectorXcd& p) {
  using L = long double;
  using CL = std::complex<L>;
  using ML = Eigen::Matrix<L, Eigen::Dynamic, Eigen::Dynamic>;
  using MCL = Eigen::Matrix<CL, Eigen::Dynamic, Eigen::Dynamic>;
  using VL = Eigen::Matrix<L, Eigen::Dynamic, 1>;
  const Eigen::Index n = A.rows(), m = B.cols();
  const ML Bl = B.cast<L>();
  // worst relative pole error of A - B K as a user forms it (in double), its eigenvalues in long
  // double; V and lam: eigenvectors and eigenvalues in the order of p
  auto assess = [&](const Eigen::MatrixXd& K, MCL& V, Eigen::Matrix<CL, Eigen::Dynamic, 1>& lam) {
    const Eigen::EigenSolver<ML> es(ML(Eigen::MatrixXd(A - B * K).cast<L>()), true);
    if (es.info() != Eigen::Success) return std::numeric_limits<L>::infinity();
    std::vector<bool> used(static_cast<std::size_t>(n), false);
    V.resize(n, n);
    lam.resize(n);
    L worst = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const CL pj(static_cast<L>(p(j).real()), static_cast<L>(p(j).imag()));
      L best = std::numeric_limits<L>::infinity();
      Eigen::Index bi = 0;
      for (Eigen::Index i = 0; i < n; ++i)
        if (!used[static_cast<std::size_t>(i)] && std::abs(es.eigenvalues()(i) - pj) < best) {
          best = std::abs(es.eigenvalues()(i) - pj);
          bi = i;
        }
      used[static_cast<std::size_t>(bi)] = true;
      V.col(j) = es.eigenvectors().col(bi);
      lam(j) = es.eigenvalues()(bi);
      worst = std::max(worst, best / (1 + std::abs(pj)));
    }
    return worst;
  };
  Eigen::MatrixXd K = K0;
  MCL V;
  Eigen::Matrix<CL, Eigen::Dynamic, 1> lam;
  L err = assess(K, V, lam);
  for (int it = 0; it < 3 && err > 0 && err < 1; ++it) {
    const Eigen::PartialPivLU<MCL> vf(V);
    const MCL WB = vf.inverse() * Bl.cast<CL>();
    // a repeated pole p_i = p_j (semisimple, r > 1): the whole block (W (A - BK) V)_ij of the
    // cluster must become p_j I, so its off-diagonal entries get an equation too
    const double ps = std::max(1.0, p.cwiseAbs().maxCoeff());
    std::vector<std::pair<Eigen::Index, Eigen::Index>> eqs;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i)
        if (i == j || std::abs(p(i) - p(j)) <= 1e-12 * ps) eqs.emplace_back(i, j);
    const Eigen::Index ne = static_cast<Eigen::Index>(eqs.size());
    ML G(2 * ne, m * n);  // dK(a, b) is unknown a * n + b
    VL rhs(2 * ne);
    for (Eigen::Index e = 0; e < ne; ++e) {
      const Eigen::Index i = eqs[static_cast<std::size_t>(e)].first, j = eqs[static_cast<std::size_t>(e)].second;
      const CL d = i == j ? CL(static_cast<L>(p(j).real()), static_cast<L>(p(j).imag())) - lam(j) : CL(0);
      for (Eigen::Index a = 0; a < m; ++a)
        for (Eigen::Index b = 0; b < n; ++b) {
          const CL g = -WB(i, a) * V(b, j);
          G(2 * e, a * n + b) = g.real();
          G(2 * e + 1, a * n + b) = g.imag();
        }
      rhs(2 * e) = d.real();
      rhs(2 * e + 1) = d.imag();
    }
    const VL dk = Eigen::CompleteOrthogonalDecomposition<ML>(G).solve(rhs);
    Eigen::MatrixXd Kn = K;
    for (Eigen::Index a = 0; a < m; ++a)
      for (Eigen::Index b = 0; b < n; ++b)
        Kn(a, b) = static_cast<double>(static_cast<L>(K(a, b)) + dk(a * n + b));
    if (!Kn.allFinite()) break;
    MCL Vn;
    Eigen::Matrix<CL, Eigen::Dynamic, 1> ln;
    const L en = assess(Kn, Vn, ln);
    if (!(en < err)) break;
    K = Kn;
    V = Vn;
    lam = ln;
    err = en;
  }
  return K;
}
#else
DOBC_KERNEL
Eigen::MatrixXd refine_placement(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        const Eigen::MatrixXd& K0, const Eigen::VectorXcd& p);
#endif

#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd place_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       Eigen::VectorXcd p, const std::string& pair) {
  using C = std::complex<double>;
  const Eigen::Index n = A.rows();
  const std::vector<Eigen::Index> partner = pair_poles(p);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qrb(B);
  qrb.setThreshold(1e-12);
  const Eigen::Index r = qrb.rank();
  const Eigen::MatrixXd U = qrb.householderQ();
  const Eigen::MatrixXd U0 = U.leftCols(r), U1 = U.rightCols(n - r);
  // Z (r x m) with B = U0 Z
  const Eigen::MatrixXd Z = Eigen::MatrixXd(qrb.matrixR().topRows(r).template triangularView<Eigen::Upper>()) *
                            qrb.colsPermutation().transpose();
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> zf(Z);
  Eigen::MatrixXd K;
  if (r == 1) {
    // Ackermann (product form, ackermann.hpp) on b = U0: K_b, then K = Z^+ K_b
    K = zf.solve(Eigen::MatrixXd(ackermann(A, Eigen::VectorXd(U0.col(0)), p)));
  } else if (r == n) {
    K = zf.solve(Eigen::MatrixXd(U0.transpose() * (A - real_pole_matrix(p))));
  } else {
    // a pole repeated more than r times cannot be given r independent eigenvectors
    const double ps = std::max(1.0, p.cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index k = 0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (std::abs(p(j) - p(i)) <= 1e-12 * ps) ++k;
      if (k > r) {
        validate::Message os;
        os << "the pole " << format_mode(p(i)) << " is repeated " << k
           << " times, more than rank(B) = " << r
           << " (a diagonalisable closed loop cannot have it; perturb the repeated poles)";
        validate::fail("poles", os.str());
      }
    }
    // admissible eigenvector spaces S_j = ker U1^T (A - p_j I), orthonormal bases (n x r)
    std::vector<Eigen::MatrixXcd> S(static_cast<std::size_t>(n));
    const Eigen::MatrixXcd U1tA = (U1.transpose() * A).cast<C>();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (p(j).imag() < 0.0) {
        S[static_cast<std::size_t>(j)] = S[static_cast<std::size_t>(j - 1)].conjugate();
        continue;
      }
      if (p(j).imag() == 0.0) {  // real pole: real basis
        const Eigen::MatrixXd Mj = U1.transpose() * A - p(j).real() * U1.transpose();
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd(Mj.transpose()));
        const Eigen::MatrixXd Qf = qr.householderQ();
        S[static_cast<std::size_t>(j)] = Qf.rightCols(r).cast<C>();
        continue;
      }
      const Eigen::MatrixXcd Mj = U1tA - p(j) * U1.transpose().cast<C>();
      Eigen::HouseholderQR<Eigen::MatrixXcd> qr(Eigen::MatrixXcd(Mj.adjoint()));
      const Eigen::MatrixXcd Qf = qr.householderQ();
      S[static_cast<std::size_t>(j)] = Qf.rightCols(r);
    }
    // KNV from a few deterministic starts (the iteration finds a local optimum): for the k-th
    // repetition of a pole, start (a) from the k-th basis vector of S_j, (b) from the
    // (r-1-k)-th, (c) from an alternating-sign sum; keep the gain whose closed loop has the
    // smallest worst eigenvalue condition times |A - B K|_F (the first-order pole error).
    Eigen::MatrixXcd X(n, n);
    double best_metric = std::numeric_limits<double>::infinity();
    for (int start = 0; start < 3; ++start) {
      for (Eigen::Index j = 0; j < n; ++j) {
        if (p(j).imag() < 0.0) continue;
        Eigen::Index rep = 0;
        for (Eigen::Index i = 0; i < j; ++i)
          if (std::abs(p(i) - p(j)) <= 1e-12 * ps) ++rep;
        const Eigen::MatrixXcd& Sj = S[static_cast<std::size_t>(j)];
        Eigen::VectorXcd x;
        if (start == 0) {
          x = Sj.col(rep % r);
        } else if (start == 1) {
          x = Sj.col(r - 1 - (rep % r));
        } else {
          x = Eigen::VectorXcd::Zero(n);
          for (Eigen::Index k = 0; k < r; ++k) x += ((k + rep) % 2 == 0 ? 1.0 : -1.0) * Sj.col(k);
          x.normalize();
        }
        X.col(j) = x;
        const Eigen::Index pj = partner[static_cast<std::size_t>(j)];
        if (pj != j) X.col(pj) = x.conjugate();
      }
      // KNV method 0 sweeps. Real pole: x_j = S_j S_j^T r, r spanning the complement of the other
      // columns. Complex pair (x_j, conj x_j): the complement is a real plane (r1, r2) and
      // y = r1 + i r2 is orthogonal to conj(y); x_j = S_j S_j^H y (or with conj(y), whichever
      // projects better), so the pair itself is kept well conditioned.
      double detx = std::abs(X.partialPivLu().determinant());
      for (int sweep = 0; sweep < 100; ++sweep) {
        for (Eigen::Index j = 0; j < n; ++j) {
          if (p(j).imag() < 0.0) continue;
          const Eigen::MatrixXcd& Sj = S[static_cast<std::size_t>(j)];
          const Eigen::Index pj = partner[static_cast<std::size_t>(j)];
          const Eigen::MatrixXd Rc = complement_of_others(X, p, j, pj);
          Eigen::VectorXcd y;
          if (pj == j) {
            y = Rc.col(0).cast<C>();
          } else {
            y = Rc.col(0).cast<C>() + C(0.0, 1.0) * Rc.col(1).cast<C>();
            if ((Sj.adjoint() * y.conjugate()).norm() > (Sj.adjoint() * y).norm()) y = y.conjugate().eval();
          }
          Eigen::VectorXcd x = Sj * (Sj.adjoint() * y);
          if (pj == j) x = x.real().cast<C>();
          const double nx = x.norm();
          if (!(nx > 1e-300)) continue;  // S_j orthogonal to the complement: keep the column
          x /= nx;
          X.col(j) = x;
          if (pj != j) X.col(pj) = x.conjugate();
        }
        const double dn = std::abs(X.partialPivLu().determinant());
        const bool done = std::abs(dn - detx) <= 1e-10 * std::max(dn, detx);
        detx = dn;
        if (done) break;
      }
      // M = X diag(p) X^-1 (real up to rounding): X^T M^T = (X diag(p))^T
      const Eigen::MatrixXcd XL = X * p.asDiagonal();
      const Eigen::FullPivLU<Eigen::MatrixXcd> xf(X.transpose());
      if (!xf.isInvertible()) continue;
      const Eigen::MatrixXcd Mt = xf.solve(XL.transpose());
      const Eigen::MatrixXd M = Mt.transpose().real();
      const Eigen::MatrixXd Kc = zf.solve(Eigen::MatrixXd(U0.transpose() * (A - M)));
      // eigenvalue condition numbers of A - B Kc: rows of X^-1 (unit columns of X)
      const Eigen::MatrixXcd Xi = X.partialPivLu().inverse();
      const double kmax = Xi.rowwise().norm().maxCoeff();
      const double metric = kmax * Eigen::MatrixXd(A - B * Kc).norm();
      if (Kc.allFinite() && metric < best_metric) {
        best_metric = metric;
        K = Kc;
      }
    }
  }
  if (K.rows() != B.cols() || K.cols() != n)
    validate::fail(pair, "pole placement failed: no nonsingular eigenvector matrix was found");
  K = refine_placement(A, B, K, p);
  // verification
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(A - B * K), false);
  double worst = es.info() == Eigen::Success ? 0.0 : std::numeric_limits<double>::infinity();
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (Eigen::Index j = 0; j < n && std::isfinite(worst); ++j) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index bi = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!used[static_cast<std::size_t>(i)] && std::abs(es.eigenvalues()(i) - p(j)) < best) {
        best = std::abs(es.eigenvalues()(i) - p(j));
        bi = i;
      }
    used[static_cast<std::size_t>(bi)] = true;
    worst = std::max(worst, best / (1.0 + std::abs(p(j))));
  }
  // a defective repeated pole (r = 1) splits by ~eps^(1/k): allow it
  const double allowed = r == 1 ? 1e-6 * std::pow(2.0, static_cast<double>(n)) : 1e-6;
  if (!(worst <= allowed) || !K.allFinite()) {
    validate::Message os;
    os << "pole placement failed: the eigenvalues of the closed loop differ from the requested "
          "poles by "
       << worst << " (relative to 1 + |p|) (the poles are too sensitive for this system)";
    validate::fail(pair, os.str());
  }
  return K;
}
#else
DOBC_KERNEL
Eigen::MatrixXd place_unchecked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       Eigen::VectorXcd p, const std::string& pair);
#endif

#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
void validate_place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                    const Eigen::VectorXcd& poles, const std::string& bname) {
  validate::square(A, "A");
  validate::require(A.rows() >= 1, "A", "must have at least one row");
  validate::finite(A, "A");
  validate::finite(B, bname);
  validate::require(poles.size() == A.rows(), "poles", "must have as many entries as A has rows");
  poly_from_roots(poles);  // validates conjugate pairs and finiteness (names `roots`)
}
#else
DOBC_KERNEL
void validate_place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                    const Eigen::VectorXcd& poles, const std::string& bname);
#endif
}  // namespace detail

/// Gain K (m x n) such that the eigenvalues of A - B K are `poles` (u = -K x; book: Kx = -K).
/// `poles` (size n): any real or complex Eigen column vector; complex poles in conjugate pairs.
/// Method: see the file comment. Throws naming `A`, `B`, `poles` (wrong size, a pole repeated
/// more than rank(B) times), `roots` (a pole not finite, or an unpaired complex pole), or
/// "(A, B)" (not controllable: the PBH mode and margin; or the verified placement failed).
/// @param A_     the state matrix, n x n (n >= 1), finite
/// @param B_     the input matrix, n x m (m >= 1), finite
/// @param poles_ the n desired closed-loop poles (real or complex column)
/// @return K, m x n
/// @throws dobc::invalid_argument naming "A" (not square, empty, not finite), "B" (wrong
///         rows, no column, not finite), "poles" (not n entries, a pole repeated more than
///         rank(B) times, or a complex pole whose partner is conjugate only to within 1e-9),
///         "roots" (a pole not finite, or complex poles not in conjugate pairs: checked by
///         poly_from_roots) or "(A, B)" (not controllable, or the verified placement failed)
template <class DA, class DB, class DP>
Eigen::MatrixXd place(const Eigen::MatrixBase<DA>& A_, const Eigen::MatrixBase<DB>& B_,
                      const Eigen::MatrixBase<DP>& poles_) {
  const Eigen::VectorXcd poles = detail::poles_as_complex(poles_);
  validate::square(A_, "A");
  validate::require(B_.rows() == A_.rows() && B_.cols() >= 1, "B",
                    "must have as many rows as A and at least one column");
  const Eigen::MatrixXd A = A_, B = B_;
  detail::validate_place(A, B, poles, "B");
  detail::require_pbh(controllability_margin(A, B), "(A, B)", "controllable");
  return detail::place_unchecked(A, B, poles, "(A, B)");
}

/// Observer gain by duality: L (n x p) such that the eigenvalues of A - L C are `poles`,
/// @f$L = \mathrm{place}(A^T, C^T, p)^T@f$. Throws as `place`, naming "(A, C)" when (A, C) is
/// not observable (PBH: the unobservable mode and its margin) and `C` for a wrong shape.
/// @param A_     the state matrix, n x n (n >= 1), finite
/// @param C_     the output matrix, p x n (p >= 1), finite
/// @param poles_ the n desired observer poles (real or complex column)
/// @return L, n x p
/// @throws dobc::invalid_argument naming "A" (not square, empty, not finite), "C" (wrong
///         columns, no row, not finite), "poles" or "roots" (as place()) or "(A, C)" (not
///         observable, or the verified placement failed)
template <class DA, class DC, class DP>
Eigen::MatrixXd place_observer(const Eigen::MatrixBase<DA>& A_, const Eigen::MatrixBase<DC>& C_,
                               const Eigen::MatrixBase<DP>& poles_) {
  const Eigen::VectorXcd poles = detail::poles_as_complex(poles_);
  validate::square(A_, "A");
  validate::require(C_.cols() == A_.rows() && C_.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  const Eigen::MatrixXd A = A_, C = C_;
  detail::validate_place(A, C, poles, "C");
  detail::require_pbh(observability_margin(A, C), "(A, C)", "observable");
  return detail::place_unchecked(Eigen::MatrixXd(A.transpose()), Eigen::MatrixXd(C.transpose()),
                                 poles, "(A, C)")
      .transpose();
}

}  // namespace design
}  // namespace dobc
