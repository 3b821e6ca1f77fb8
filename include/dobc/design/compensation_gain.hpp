#pragma once
/// @file
/// Disturbance compensation gain for mismatched disturbances (book (6.15) for the GESO-based
/// control, (12.26) for the MAGLEV DOBC, (15.22)-(15.23) with output disturbances).
///
/// Plant @f$\dot x = A x + B_u u + B_d d@f$, @f$y = C x@f$, composite law (book convention)
/// @f[ u = K_x x + K_d \hat d . @f]
/// With @f$A + B_u K_x@f$ Hurwitz and @f$C (A + B_u K_x)^{-1} B_u@f$ square and nonsingular, the
/// gain
/// @f[ K_d = -\left[ C (A + B_u K_x)^{-1} B_u \right]^{-1} C (A + B_u K_x)^{-1} B_d @f]
/// removes the steady-state effect of a constant d on y (for @f$\hat d = d@f$):
/// @f$y_\infty = -C (A + B_u K_x)^{-1} (B_u K_d + B_d) d = 0@f$.
/// The nonsingularity of @f$C (A + B_u K_x)^{-1} B_u@f$ is the "singular compensation-gain
/// condition" checked here (it fails when the closed loop has a transmission zero at s = 0).
/// Remark 6.5: if @f$B_u = \lambda B_d@f$ then @f$K_d = -1/\lambda@f$.
///
/// `output_compensation_gains` covers a plant with feedthrough and output disturbances,
/// @f$y = C x + D_u u + D_d d_y@f$ (Chapter 15, u = Kx x + Kdx d_hat_x + Kdy d_hat_y):
/// @f[ M = (C + D_u K_x)(A + B_u K_x)^{-1} B_u - D_u , @f]
/// @f[ K_{dx} = -M^{-1}(C + D_u K_x)(A + B_u K_x)^{-1} B_d , \qquad
///     K_{dy} = M^{-1} D_d , @f]
/// which make the steady-state output zero for constant
/// @f$d_x, d_y@f$. With @f$D_u = 0@f$, @f$D_d = 0@f$ the first reduces to the gain above.
/// (tests/test_design_compensation.cpp.)
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

namespace detail {
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
void require_nonsingular_square(const Eigen::MatrixXd& M, const std::string& param,
                                const std::string& what) {
  if (M.rows() != M.cols()) {
    validate::Message os;
    os << what << " must be square (as many outputs as inputs), got " << M.rows() << "x"
       << M.cols();
    validate::fail(param, os.str());
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  lu.setThreshold(1e-12);
  if (!lu.isInvertible()) {
    validate::Message os;
    os << what << " is singular (the singular compensation-gain condition: the closed loop "
       << "has a transmission zero at s = 0, no compensation gain exists)";
    validate::fail(param, os.str());
  }
}
#else
DOBC_KERNEL
void require_nonsingular_square(const Eigen::MatrixXd& M, const std::string& param,
                                const std::string& what);
#endif

/// compensation_gain()'s kernel (dynamic size for every size; dobc/core/config.hpp), on the
/// validated arguments.
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXd compensation_gain_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                        const Eigen::MatrixXd& C, const Eigen::MatrixXd& Kx,
                                        const Eigen::MatrixXd& Bd) {
  const Eigen::MatrixXd Acl = A + Bu * Kx;
  validate::hurwitz(Acl, "A + Bu*Kx", "the closed loop A + Bu*Kx");
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Acl);
  const Eigen::MatrixXd CAinv = C * lu.inverse();
  const Eigen::MatrixXd M = CAinv * Bu;
  require_nonsingular_square(M, "C*(A + Bu*Kx)^-1*Bu", "C*(A + Bu*Kx)^-1*Bu");
  return -M.fullPivLu().solve(CAinv * Bd);
}
#else
DOBC_KERNEL
Eigen::MatrixXd compensation_gain_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                        const Eigen::MatrixXd& C, const Eigen::MatrixXd& Kx,
                                        const Eigen::MatrixXd& Bd);
#endif
}  // namespace detail

/// Gains for state and output disturbances (Chapter 15): plant
/// x' = A x + Bu u + Bd d_x, y = C x + Du u + Dd d_y, law u = Kx x + Kdx d_hat_x + Kdy d_hat_y.
struct OutputCompensationGains {
  Eigen::MatrixXd Kdx;  ///< m x q_x
  Eigen::MatrixXd Kdy;  ///< m x q_y
};

namespace detail {
/// output_compensation_gains()'s kernel (dynamic size; dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
OutputCompensationGains output_compensation_gains_solve(
    const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu, const Eigen::MatrixXd& Bd,
    const Eigen::MatrixXd& C, const Eigen::MatrixXd& Du, const Eigen::MatrixXd& Dd,
    const Eigen::MatrixXd& Kx) {
  const Eigen::MatrixXd Acl = A + Bu * Kx;
  validate::hurwitz(Acl, "A + Bu*Kx", "the closed loop A + Bu*Kx");
  const Eigen::MatrixXd CK = (C + Du * Kx) * Eigen::PartialPivLU<Eigen::MatrixXd>(Acl).inverse();
  const Eigen::MatrixXd M = CK * Bu - Du;
  require_nonsingular_square(M, "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du",
                             "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du");
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  OutputCompensationGains g;
  g.Kdx = -lu.solve(CK * Bd);
  g.Kdy = lu.solve(Dd);
  return g;
}
#else
DOBC_KERNEL
OutputCompensationGains output_compensation_gains_solve(
    const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu, const Eigen::MatrixXd& Bd,
    const Eigen::MatrixXd& C, const Eigen::MatrixXd& Du, const Eigen::MatrixXd& Dd,
    const Eigen::MatrixXd& Kx);
#endif
}  // namespace detail

/// @f$K_d = -[C (A + B_u K_x)^{-1} B_u]^{-1} C (A + B_u K_x)^{-1} B_d@f$ for u = Kx x + Kd d_hat
/// (book convention; an LQR gain K for u = -K x enters as Kx = -K).
/// Shapes: A n x n, Bu n x m, C m x n (as many outputs as inputs), Kx m x n, Bd n x q;
/// result m x q. Throws dobc::invalid_argument naming the offending argument, "A + Bu*Kx"
/// when it is not Hurwitz and "C*(A + Bu*Kx)^-1*Bu" when it is singular.
/// @param A  state matrix, n x n
/// @param Bu input matrix, n x m
/// @param C  output matrix, m x n
/// @param Kx state-feedback gain, m x n (u = Kx x)
/// @param Bd disturbance matrix, n x q
/// @return K_d, m x q
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "Bu", "C", "Kx" or "Bd"
///         (wrong size, not finite), "A + Bu*Kx" (not Hurwitz) or "C*(A + Bu*Kx)^-1*Bu" (not
///         square, or singular)
template <class DA, class DBu, class DC, class DK, class DBd>
Eigen::MatrixXd compensation_gain(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBu>& Bu,
                                  const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DK>& Kx,
                                  const Eigen::MatrixBase<DBd>& Bd) {
  validate::square(A, "A");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows();
  validate::require(Bu.rows() == n && Bu.cols() >= 1, "Bu",
                    "must have as many rows as A and at least one column");
  validate::finite(Bu, "Bu");
  const Eigen::Index m = Bu.cols();
  validate::require(C.cols() == n && C.rows() >= 1, "C", "must have as many columns as A");
  validate::finite(C, "C");
  validate::shape(Kx, m, n, "Kx");
  validate::finite(Kx, "Kx");
  validate::require(Bd.rows() == n && Bd.cols() >= 1, "Bd",
                    "must have as many rows as A and at least one column");
  validate::finite(Bd, "Bd");
  return detail::compensation_gain_solve(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu),
                                         Eigen::MatrixXd(C), Eigen::MatrixXd(Kx),
                                         Eigen::MatrixXd(Bd));
}

/// @f$M = (C + D_u K_x)(A + B_u K_x)^{-1} B_u - D_u@f$,
/// @f$K_{dx} = -M^{-1}(C + D_u K_x)(A + B_u K_x)^{-1} B_d@f$, @f$K_{dy} = M^{-1} D_d@f$.
/// Throws naming the offending argument, "A + Bu*Kx" (not Hurwitz) or
/// "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du" (singular).
/// @param A  state matrix, n x n
/// @param Bu input matrix, n x m
/// @param Bd state-disturbance matrix, n x q_x
/// @param C  output matrix, p x n
/// @param Du input feedthrough, p x m
/// @param Dd output-disturbance matrix, p x q_y
/// @param Kx state-feedback gain, m x n (u = Kx x + ...)
/// @return K_dx (m x q_x) and K_dy (m x q_y)
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "Bu", "Bd", "C", "Du",
///         "Dd" or "Kx" (wrong size, not finite), "A + Bu*Kx" (not Hurwitz) or
///         "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du" (not square, or singular)
template <class DA, class DBu, class DBd, class DC, class DDu, class DDd, class DK>
OutputCompensationGains output_compensation_gains(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBu>& Bu,
    const Eigen::MatrixBase<DBd>& Bd, const Eigen::MatrixBase<DC>& C,
    const Eigen::MatrixBase<DDu>& Du, const Eigen::MatrixBase<DDd>& Dd,
    const Eigen::MatrixBase<DK>& Kx) {
  validate::square(A, "A");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows();
  validate::require(Bu.rows() == n && Bu.cols() >= 1, "Bu", "must have as many rows as A");
  validate::finite(Bu, "Bu");
  const Eigen::Index m = Bu.cols();
  validate::require(Bd.rows() == n && Bd.cols() >= 1, "Bd", "must have as many rows as A");
  validate::finite(Bd, "Bd");
  validate::require(C.cols() == n && C.rows() >= 1, "C", "must have as many columns as A");
  validate::finite(C, "C");
  const Eigen::Index p = C.rows();
  validate::shape(Du, p, m, "Du");
  validate::finite(Du, "Du");
  validate::require(Dd.rows() == p && Dd.cols() >= 1, "Dd", "must have as many rows as C");
  validate::finite(Dd, "Dd");
  validate::shape(Kx, m, n, "Kx");
  validate::finite(Kx, "Kx");
  return detail::output_compensation_gains_solve(
      Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd), Eigen::MatrixXd(C),
      Eigen::MatrixXd(Du), Eigen::MatrixXd(Dd), Eigen::MatrixXd(Kx));
}

}  // namespace design
}  // namespace dobc
