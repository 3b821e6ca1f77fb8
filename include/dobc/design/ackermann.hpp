#pragma once
/// @file
/// Ackermann's formula for single-input pole placement and its dual for single-output observers,
/// with the desired polynomial applied in product form:
/// @f[ k^T = e_n^T\, \mathcal{C}^{-1} \prod_i (A - r_i I), \qquad
///     \mathcal{C} = [b, Ab, \dots, A^{n-1} b], \qquad \det(sI - (A - b k^T)) = \prod_i (s - r_i), @f]
/// @f[ l = \prod_i (A - r_i I)\, \mathcal{O}^{-1} e_n, \qquad
///     \mathcal{O} = [c; cA; \dots; cA^{n-1}], \qquad \det(sI - (A - l c)) = \prod_i (s - r_i). @f]
/// The product form does not lose accuracy to cancellation when the roots cluster (e.g. the
/// sampled ESO's poles e^{-omega_o Ts} near z = 1), which the expanded coefficients do. The one
/// Ackermann implementation of dobc: `design::place` (rank B = 1) and `LinearEso` (its sampled
/// gain) use it. Light on purpose (no eigen solver): observers include it at construction time.
/// (tests/test_design_place.cpp, tests/test_observers_linear_eso.cpp.)
#include <complex>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

namespace detail {
// k^T = e_n^T W^-1 prod (A - r_i I), W = [b, Ab, ...]; `pair` and `fault` name a singular W.
// (These three are templates only so that the LU and complex products are compiled by the
// translation units that call them, not by every one that includes an observer header.)
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::RowVectorXd ackermann_product(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                     const Eigen::VectorXcd& roots, const char* pair,
                                     const char* fault) {
  const Eigen::Index n = A.rows();
  validate::require(roots.size() == n, "roots", "must have as many entries as A has rows");
  validate::require(validate::all_finite(roots.real()) && validate::all_finite(roots.imag()),
                    "roots", "must be finite (contains NaN or Inf)");
  Eigen::MatrixXd W(n, n);
  Eigen::VectorXd v = b;
  for (Eigen::Index i = 0; i < n; ++i) {
    W.col(i) = v;
    v = A * v;
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(W);
  validate::require(lu.isInvertible(), pair, fault);
  Eigen::MatrixXcd phi = Eigen::MatrixXcd::Identity(n, n);
  const Eigen::MatrixXcd Ac = A.cast<std::complex<double>>();
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::MatrixXcd f = Ac;
    f.diagonal().array() -= roots(i);
    phi = (phi * f).eval();
  }
  Eigen::VectorXd en = Eigen::VectorXd::Zero(n);
  en(n - 1) = 1.0;
  const Eigen::VectorXd w = lu.transpose().solve(en);  // w^T = e_n^T W^-1
  return (w.transpose() * phi.real()).eval();
}
#else
DOBC_KERNEL
Eigen::RowVectorXd ackermann_product(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                     const Eigen::VectorXcd& roots, const char* pair,
                                     const char* fault);
#endif
}  // namespace detail

/// Gain row k (1 x n) with eig(A - b k) = roots, roots complex in conjugate pairs (the result is
/// the real part of the complex product; exact for conjugate pairs).
/// @param A square n x n matrix
/// @param b input column (n x 1)
/// @param roots the n desired closed-loop poles
/// @return k as a row vector
/// @throws dobc::invalid_argument naming "A" (not square), "b" (wrong size), "roots" (wrong
///         size, non-finite) or "(A, b)" (the controllability matrix is singular)
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::RowVectorXd ackermann(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                             const Eigen::VectorXcd& roots) {
  validate::square(A, "A");
  validate::require(b.size() == A.rows(), "b", "must have as many entries as A has rows");
  return detail::ackermann_product(A, b, roots, "(A, b)",
                                   "not controllable: the controllability matrix [b, Ab, ...] is singular");
}
#else
DOBC_KERNEL
Eigen::RowVectorXd ackermann(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                             const Eigen::VectorXcd& roots);
#endif

/// Observer gain l (n x 1) with eig(A - l c) = roots (the dual of `ackermann`).
/// @param A square n x n matrix
/// @param c output row (1 x n)
/// @param roots the n desired observer poles
/// @return l as a column vector
/// @throws as `ackermann`, naming "c" (wrong size) and "(A, c)" (not observable)
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::VectorXd ackermann_observer(const Eigen::MatrixXd& A, const Eigen::RowVectorXd& c,
                                   const Eigen::VectorXcd& roots) {
  validate::square(A, "A");
  validate::require(c.size() == A.rows(), "c", "must have as many entries as A has rows");
  return detail::ackermann_product(Eigen::MatrixXd(A.transpose()), Eigen::VectorXd(c.transpose()), roots,
                                   "(A, c)", "not observable: the observability matrix [c; cA; ...] is singular")
      .transpose();
}
#else
DOBC_KERNEL
Eigen::VectorXd ackermann_observer(const Eigen::MatrixXd& A, const Eigen::RowVectorXd& c,
                                   const Eigen::VectorXcd& roots);
#endif

}  // namespace design
}  // namespace dobc
