#pragma once
/// @file
/// Theorem 3.2 gain design for the harmonic (exosystem) nonlinear disturbance observer
/// (3.13) (dobc::HarmonicNdo, observers/ndo.hpp), (3.16)-(3.28): with p(x) = K p0(x) and
/// l(x) g2(x) = K α(x), α(x) >= α0 > 0, the error converges globally exponentially if there is
/// P > 0 with
/// @f[ A^T P + P A - 2\alpha_0 C^T C < 0,\qquad K = P^{-1} C^T \qquad (3.27)\text{-}(3.28) @f]
/// Solved without an LMI solver: with X = P^{-1} the inequality is
/// @f$ A X + X A^T - 2\alpha_0 X C^T C X < 0 @f$, which holds with margin Q > 0 for the
/// stabilising solution of the (dual) Riccati equation
/// @f[ A X + X A^T - 2\alpha_0 X C^T C X + Q = 0 , @f]
/// since then @f$ A^T P + P A - 2\alpha_0 C^T C = -P Q P < 0 @f$; K = X C^T.
/// (Kept out of observers/ndo.hpp so that the observer does not pull in the CARE solver.)
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/error.hpp"
#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/care.hpp"

namespace dobc {
namespace design {

/// Result of `design_harmonic_gain`: K (Ns x Nd), P = X^{-1} > 0 and Ā = A - α0 K C.
struct HarmonicGainDesign {
  Eigen::MatrixXd K, P, A_bar;
};

namespace detail {
/// design_harmonic_gain()'s kernel, in dynamic size (dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
HarmonicGainDesign design_harmonic_gain(const Eigen::MatrixXd& Am, const Eigen::MatrixXd& Cm,
                                        double alpha0, const Eigen::MatrixXd& Qm) {
  validate::square(Am, "A");
  validate::finite(Am, "A");
  validate::finite(Cm, "C");
  validate::require(Cm.cols() == Am.rows(), "C", "must have as many columns as A has rows");
  validate::positive(alpha0, "alpha0");
  validate::shape(Qm, Am.rows(), Am.rows(), "Q");
  validate::finite(Qm, "Q");
  validate::require((Qm - Qm.transpose()).norm() <= 1e-12 * (1.0 + Qm.norm()), "Q",
                    "must be symmetric");
  validate::require(Eigen::LLT<Eigen::MatrixXd>(Qm).info() == Eigen::Success, "Q",
                    "must be positive definite (the margin of (3.27))");
  const Eigen::MatrixXd R =
      Eigen::MatrixXd::Identity(Cm.rows(), Cm.rows()) / (2.0 * alpha0);
  Eigen::MatrixXd X;
#if DOBC_HAS_EXCEPTIONS
  try {
    X = care(Am.transpose(), Cm.transpose(), Qm, R);
  } catch (const ::dobc::invalid_argument& e) {
    validate::fail("(A, C)", std::string("no stabilising solution of the dual Riccati equation "
                                         "(is (A, C) detectable?): ") + e.what());
  }
#else
  // without C++ exceptions the CARE's own error (naming its parameter) goes to the error
  // handler directly
  X = care(Am.transpose(), Cm.transpose(), Qm, R);
#endif
  HarmonicGainDesign d;
  d.K = X * Cm.transpose();
  d.P = X.inverse();
  d.A_bar = Am - alpha0 * d.K * Cm;
  return d;
}
#else
DOBC_KERNEL
HarmonicGainDesign design_harmonic_gain(const Eigen::MatrixXd& Am, const Eigen::MatrixXd& Cm,
                                        double alpha0, const Eigen::MatrixXd& Qm);
#endif
}  // namespace detail

/// Theorem 3.2 gain design (see the file documentation): K = P^{-1} C^T (3.28) with P > 0
/// satisfying A^T P + P A - 2 α0 C^T C = -P Q P < 0 (3.27). Throws naming `A`, `C`, `alpha0`,
/// `Q` (must be symmetric positive definite) or `(A, C)` (not detectable).
/// @param A      the exosystem matrix, Ns x Ns, finite
/// @param C      the exosystem output matrix, Nd x Ns, finite
/// @param alpha0 the lower bound α0 > 0 of α(x)
/// @param Q      the margin of (3.27), Ns x Ns, symmetric positive definite
/// @return K, P and Ā
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "C" (not finite, wrong
///         number of columns), "alpha0" (not finite and > 0), "Q" (wrong size, not finite, not
///         symmetric, not positive definite) or "(A, C)" (no stabilising solution of the dual
///         Riccati equation)
template <class DA, class DC, class DQ>
HarmonicGainDesign design_harmonic_gain(const Eigen::MatrixBase<DA>& A,
                                        const Eigen::MatrixBase<DC>& C, double alpha0,
                                        const Eigen::MatrixBase<DQ>& Q) {
  return detail::design_harmonic_gain(Eigen::MatrixXd(A), Eigen::MatrixXd(C), alpha0,
                                      Eigen::MatrixXd(Q));
}

}  // namespace design
}  // namespace dobc
