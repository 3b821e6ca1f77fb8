#pragma once
/// @file
/// Design of the generalized ESO of Chapter 6 (observers/geso.hpp): the extended model (6.7)
/// and the observer gain L of (6.12) by pole placement on the extended pair (Ā, C̄_m),
/// @f[ \bar A = \begin{bmatrix} A & B_d \\ 0 & 0 \end{bmatrix},\qquad \bar C_m = [C_m\ \ 0], @f]
/// so that @f$ A_e = \bar A - L \bar C_m @f$ (6.19) has the given eigenvalues. (Ā, C̄_m) must
/// be observable (Assumption 6.1); Remark 6.3: that needs (A, C_m) observable, and for q = 1
/// also @f$ C_m A^{-1} B_d \ne 0 @f$ when A is invertible (a disturbance with no static effect on
/// y_m cannot be seen at s = 0). Single output: Ackermann's formula on (Ā, C̄_m) (its
/// observability matrix must be nonsingular), checked on the characteristic polynomial;
/// several outputs: the PBH test of design/controllability.hpp and the robust placement of
/// place.hpp. Failures are named "(Abar, Cbar)".
/// Kept apart from the run-time header observers/geso.hpp (design numerics: eigenvalues, the
/// placement); tests/test_observers_geso.cpp checks the closed forms of example (6.30).
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Core>

#include "dobc/core/config.hpp"
#include "dobc/core/error.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/ackermann.hpp"
#include "dobc/design/controllability.hpp"
#include "dobc/design/place.hpp"

namespace dobc {
namespace design {

/// The extended model (6.7): Ā ((n+q) x (n+q)), B̄_u ((n+q) x m), C̄_m (r x (n+q)).
struct ExtendedModel {
  Eigen::MatrixXd A, Bu, C;
};

namespace detail {
/// extended_model()'s kernel, in dynamic size (dobc/core/config.hpp): the checks and (6.7).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
ExtendedModel extended_model(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                             const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& C) {
  validate::square(A, "A");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows();
  validate::require(Bu.rows() == n && Bu.cols() >= 1, "Bu",
                    "must have as many rows as A and at least one column");
  validate::finite(Bu, "Bu");
  validate::require(Bd.rows() == n && Bd.cols() >= 1, "Bd",
                    "must have as many rows as A and at least one column");
  validate::finite(Bd, "Bd");
  validate::require(C.cols() == n && C.rows() >= 1, "C",
                    "must have as many columns as A and at least one row");
  validate::finite(C, "C");
  const Eigen::Index q = Bd.cols();
  ExtendedModel m;
  m.A = Eigen::MatrixXd::Zero(n + q, n + q);
  m.A.topLeftCorner(n, n) = A;
  m.A.topRightCorner(n, q) = Bd;
  m.Bu = Eigen::MatrixXd::Zero(n + q, Bu.cols());
  m.Bu.topRows(n) = Bu;
  m.C = Eigen::MatrixXd::Zero(C.rows(), n + q);
  m.C.leftCols(n) = C;
  return m;
}
#else
DOBC_KERNEL
ExtendedModel extended_model(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                             const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& C);
#endif
}  // namespace detail

/// Builds (6.7) from A (n x n), Bu (n x m), Bd (n x q), C (r x n).
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "Bu", "Bd" (not n rows,
///         no column, not finite) or "C" (not n columns, no row, not finite)
template <class DA, class DBu, class DBd, class DC>
ExtendedModel extended_model(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBu>& Bu,
                             const Eigen::MatrixBase<DBd>& Bd, const Eigen::MatrixBase<DC>& C) {
  return detail::extended_model(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd),
                                Eigen::MatrixXd(C));
}

/// Observer gain L ((n+q) x r) of the GESO (6.12) placing the n + q eigenvalues of
/// Ā − L C̄_m at `poles` (real or complex in conjugate pairs, Re < 0; a pole may repeat at
/// most r times when r > 1). Shapes as extended_model (Bu is not needed).
/// @throws dobc::invalid_argument naming "A", "Bd", "C" (see extended_model), "poles" (wrong
///         count, not in the open left half plane, not in conjugate pairs) or "(Abar, Cbar)"
///         (not observable: Assumption 6.1, or the placement failed numerically)
namespace detail {
/// geso_gain()'s checks (shapes, the poles) and the extended pair, in dynamic size: the kernel
/// every geso_gain() calls first (dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
ExtendedModel geso_extended_pair(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bd,
                                 const Eigen::MatrixXd& C, const Eigen::VectorXcd& p) {
  const Eigen::MatrixXd Bu_dummy = Eigen::MatrixXd::Zero(A.rows(), 1);
  ExtendedModel m = detail::extended_model(A, Bu_dummy, Bd, C);
  validate::require(p.size() == m.A.rows(), "poles",
                    "need n + q = " + std::to_string(m.A.rows()) + " poles (got " +
                        std::to_string(p.size()) + ")");
  for (Eigen::Index i = 0; i < p.size(); ++i)
    validate::require(std::isfinite(p(i).real()) && std::isfinite(p(i).imag()) && p(i).real() < 0.0,
                      "poles", "must be finite and in the open left half plane (A_e Hurwitz)");
  (void)detail::real_pole_matrix(p);  // names "poles" unless complex poles come in pairs
  return m;
}
#else
DOBC_KERNEL
ExtendedModel geso_extended_pair(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bd,
                                 const Eigen::MatrixXd& C, const Eigen::VectorXcd& p);
#endif

/// Single-output GESO gain: Ackermann's formula on (Abar, Cbar) (the unique gain; repeated
/// poles, as in bandwidth tuning, are fine), verified on the characteristic polynomial -- an
/// eigenvalue solver is too inaccurate for clustered poles (a triple root moves by
/// ~eps^(1/3)). Throws naming "(Abar, Cbar)" when the pair is not observable or the check fails
/// (without C++ exceptions, DOBC_HAS_EXCEPTIONS 0: Ackermann's own error, naming "(A, C)", goes
/// to the error handler directly).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd geso_gain_single_output(const Eigen::MatrixXd& Abar, const Eigen::MatrixXd& Cbar,
                                        const Eigen::VectorXcd& p) {
  Eigen::VectorXd L;
#if DOBC_HAS_EXCEPTIONS
  try {
    L = ackermann_observer(Abar, Eigen::RowVectorXd(Cbar), p);
  } catch (const dobc::invalid_argument& e) {
    validate::fail("(Abar, Cbar)", std::string("not observable (Assumption 6.1): ") + e.what());
  }
#else
  L = ackermann_observer(Abar, Eigen::RowVectorXd(Cbar), p);
#endif
  const Eigen::MatrixXd Ae = Abar - L * Cbar;
  const double scale = 1.0 + p.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (double s : {-1.0, 0.5, 2.0}) {
    const double z = s * scale;
    std::complex<double> ref(1.0, 0.0);
    for (Eigen::Index i = 0; i < p.size(); ++i) ref *= (z - p(i));
    const double got = (z * Eigen::MatrixXd::Identity(Ae.rows(), Ae.cols()) - Ae).determinant();
    const double e = std::abs(got - ref.real()) / std::max(1e-300, std::abs(ref));
    if (!(e <= worst)) worst = e;  // keeps a NaN
  }
  validate::require(worst < 1e-8, "(Abar, Cbar)",
                    "pole placement on the extended pair failed numerically (relative error " +
                        std::to_string(worst) + ")");
  return L;
}
#else
DOBC_KERNEL
Eigen::MatrixXd geso_gain_single_output(const Eigen::MatrixXd& Abar, const Eigen::MatrixXd& Cbar,
                                        const Eigen::VectorXcd& p);
#endif

/// Several outputs: the PBH test (naming "(Abar, Cbar)") and the robust placement on the
/// extended pair; a placement error other than one naming "poles" is renamed "(Abar, Cbar)"
/// (without C++ exceptions, DOBC_HAS_EXCEPTIONS 0: it goes to the error handler directly, with
/// its own message).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd geso_gain_multi_output(const Eigen::MatrixXd& Abar, const Eigen::MatrixXd& Cbar,
                                       const Eigen::VectorXcd& p) {
  detail::require_pbh(observability_margin(Abar, Cbar), "(Abar, Cbar)",
                      "observable (Assumption 6.1)");
#if DOBC_HAS_EXCEPTIONS
  try {
    return place_observer(Abar, Cbar, p);
  } catch (const dobc::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find("poles") != std::string::npos) throw;
    validate::fail("(Abar, Cbar)", std::string("pole placement on the extended pair failed: ") + what);
  }
  return {};
#else
  return place_observer(Abar, Cbar, p);
#endif
}
#else
DOBC_KERNEL
Eigen::MatrixXd geso_gain_multi_output(const Eigen::MatrixXd& Abar, const Eigen::MatrixXd& Cbar,
                                       const Eigen::VectorXcd& p);
#endif
}  // namespace detail

template <class DA, class DBd, class DC, class DP>
Eigen::MatrixXd geso_gain(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBd>& Bd,
                          const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DP>& poles) {
  const Eigen::VectorXcd p = detail::poles_as_complex(poles);
  const ExtendedModel m =
      detail::geso_extended_pair(Eigen::MatrixXd(A), Eigen::MatrixXd(Bd), Eigen::MatrixXd(C), p);
  // a C with one row at compile time never instantiates the multi-output placement (compile
  // time of the single-output users, header-only mode)
  if constexpr (DC::RowsAtCompileTime == 1) {
    return detail::geso_gain_single_output(m.A, m.C, p);
  } else {
    if (m.C.rows() == 1) return detail::geso_gain_single_output(m.A, m.C, p);
    return detail::geso_gain_multi_output(m.A, m.C, p);
  }
}

/// Bandwidth tuning: all n + q eigenvalues of A_e at −omega_o (single-output plants; with
/// r > 1 outputs a pole may repeat at most r times, so give distinct poles to geso_gain).
/// For example (6.30) (n = 2, q = 1) the characteristic polynomial of A_e is
/// s^3 + (1 + l1) s^2 + (l1 + l2 + l3 + 2) s + l3, so l1 = 3ω − 1, l2 = 3ω² − 3ω − 1 − ω³,
/// l3 = ω³ (ω = 5: L = [14, −66, 125]).
/// @throws dobc::invalid_argument naming "omega_o" (not finite and > 0) or as geso_gain
template <class DA, class DBd, class DC>
Eigen::MatrixXd geso_bandwidth_gain(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBd>& Bd,
                                    const Eigen::MatrixBase<DC>& C, double omega_o) {
  validate::positive(omega_o, "omega_o");
  const Eigen::VectorXd p = Eigen::VectorXd::Constant(A.rows() + Bd.cols(), -omega_o);
  return geso_gain(A, Bd, C, p);
}

}  // namespace design
}  // namespace dobc
