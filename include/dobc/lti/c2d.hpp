#pragma once
/// @file
/// Continuous-to-discrete conversion of state-space models with sampling period Ts.
///
/// Zero-order hold (exact for piecewise-constant inputs), through one matrix exponential of
/// the augmented matrix (Van Loan), so that a singular A (integrators) needs no special case:
/// @f[ \exp\left(\begin{bmatrix} A & B \\ 0 & 0 \end{bmatrix} T_s\right)
///     = \begin{bmatrix} A_d & B_d \\ 0 & I \end{bmatrix},\qquad
///     A_d = e^{A T_s},\quad B_d = \int_0^{T_s} e^{A\tau}\,d\tau\, B . @f]
/// C and D are unchanged by the ZOH.
///
/// Tustin (bilinear) substitution @f$ s = \frac{1}{\alpha}\frac{z-1}{z+1} @f$ with
/// @f$ \alpha = T_s/2 @f$ (or @f$ \alpha = \tan(\omega_p T_s/2)/\omega_p @f$ with frequency
/// pre-warping at @f$ \omega_p @f$); with @f$ M = I - \alpha A @f$:
/// @f[ A_d = M^{-1}(I + \alpha A),\quad B_d = 2\alpha M^{-1} B,\quad C_d = C M^{-1},\quad
///     D_d = D + \alpha C M^{-1} B , @f]
/// so that @f$ C_d (zI - A_d)^{-1} B_d + D_d = G\!\left(\frac{1}{\alpha}\frac{z-1}{z+1}\right) @f$
/// exactly.
///
/// Both work for fixed and dynamic sizes; Ts must be finite and > 0 (dobc::invalid_argument
/// naming "Ts"). tests/test_lti_c2d.cpp verifies each formula against closed forms.
#include <Eigen/Core>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/lti/state_space.hpp"

namespace dobc {
namespace lti {

/// The (Ad, Bd) pair of a sampled model x[k+1] = Ad x[k] + Bd u[k].
template <int Nx, int Nu>
struct DiscreteAB {
  Eigen::Matrix<double, Nx, Nx> Ad;
  Eigen::Matrix<double, Nx, Nu> Bd;
};

namespace detail {
constexpr int sum_size(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}

/// exp([A B; 0 0] Ts) (Van Loan) for c2d_zoh: A n x n, B n x m, both finite, n >= 1, Ts > 0
/// (checked by the caller); throws as bounded_exp naming "Ts".
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd zoh_exponential(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * Ts;
  M.topRightCorner(n, m) = B * Ts;
  return bounded_exp(M, "Ts");
}
#else
DOBC_KERNEL
Eigen::MatrixXd zoh_exponential(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts);
#endif

/// The Tustin map of (A, B, C, D) with M = I - alpha A (see the file comment); throws naming
/// "Ts" when M is singular. A n x n with n >= 1.
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
void tustin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
            const Eigen::MatrixXd& D, double alpha, Eigen::MatrixXd& Ad, Eigen::MatrixXd& Bd,
            Eigen::MatrixXd& Cd, Eigen::MatrixXd& Dd) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd M = I - alpha * A;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  const bool zero_pivot = (lu.matrixLU().diagonal().array() == 0.0).any();  // see dc_gain_solve
  validate::require(!zero_pivot && lu.rcond() > 16.0 * Eigen::NumTraits<double>::epsilon(), "Ts",
                    "I - (Ts/2) A is singular (A has the eigenvalue 2/Ts): Tustin is undefined");
  const Eigen::MatrixXd Minv = lu.solve(I);
  Ad.noalias() = Minv * (I + alpha * A);
  Bd.noalias() = (2.0 * alpha) * (Minv * B);
  Cd.noalias() = C * Minv;
  Dd.noalias() = D + alpha * (C * (Minv * B));
}
#else
DOBC_KERNEL
void tustin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
            const Eigen::MatrixXd& D, double alpha, Eigen::MatrixXd& Ad, Eigen::MatrixXd& Bd,
            Eigen::MatrixXd& Cd, Eigen::MatrixXd& Dd);
#endif
}  // namespace detail

/// Zero-order-hold discretisation of (A, B): returns {Ad, Bd} (see the file comment).
/// Throws dobc::invalid_argument naming "A" (not square / not finite), "B" (rows differ from
/// A / not finite) or "Ts".
/// @param A  state matrix (nx x nx)
/// @param B  input matrix (nx x nu)
/// @param Ts sampling period, finite and > 0
/// @return {Ad, Bd}
/// @throws dobc::invalid_argument naming "A", "B" or "Ts" (not finite and > 0,
///         ||[A B]||_1 Ts > 1e10, or exp(A Ts) overflows)
template <class DA, class DB>
DiscreteAB<DA::RowsAtCompileTime, DB::ColsAtCompileTime> c2d_zoh(const Eigen::MatrixBase<DA>& A,
                                                                const Eigen::MatrixBase<DB>& B,
                                                                double Ts) {
  constexpr int Nx = DA::RowsAtCompileTime;
  constexpr int Nu = DB::ColsAtCompileTime;
  static_assert(DA::ColsAtCompileTime == Nx || Nx == Eigen::Dynamic ||
                    DA::ColsAtCompileTime == Eigen::Dynamic,
                "dobc::lti::c2d_zoh: A must be square");
  static_assert(DB::RowsAtCompileTime == Nx || Nx == Eigen::Dynamic ||
                    DB::RowsAtCompileTime == Eigen::Dynamic,
                "dobc::lti::c2d_zoh: B must have as many rows as A");
  validate::square(A, "A");
  validate::shape(B, A.rows(), B.cols(), "B");
  validate::finite(A, "A");
  validate::finite(B, "B");
  validate::positive(Ts, "Ts");
  const Eigen::Index n = A.rows(), m = B.cols();
  DiscreteAB<Nx, Nu> out;
  out.Ad.resize(n, n);
  out.Bd.resize(n, m);
  if (n == 0) return out;
  // one dynamic-size exponential for every size (dobc/core/config.hpp)
  const Eigen::MatrixXd E = detail::zoh_exponential(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Ts);
  out.Ad = E.topLeftCorner(n, n);
  out.Bd = E.topRightCorner(n, m);
  return out;
}

/// Zero-order-hold discretisation of a state-space model: (Ad, Bd, C, D).
/// @param ss the continuous-time model
/// @param Ts sampling period, finite and > 0
/// @return the sampled model (C and D unchanged)
/// @throws dobc::invalid_argument naming "Ts", or "A"/"B"/"C"/"D" for an invalid model
template <int Nx, int Nu, int Ny>
StateSpace<Nx, Nu, Ny> c2d_zoh(const StateSpace<Nx, Nu, Ny>& ss, double Ts) {
  ss.validate();
  const auto ab = c2d_zoh(ss.A, ss.B, Ts);
  StateSpace<Nx, Nu, Ny> d = ss;
  d.A = ab.Ad;
  d.B = ab.Bd;
  return d;
}

/// Tustin (bilinear) discretisation of a state-space model (see the file comment). With
/// `prewarp_w > 0` the substitution is pre-warped so that the discrete frequency response
/// matches the continuous one exactly at omega = prewarp_w (rad/s, must be < pi/Ts).
/// Throws dobc::invalid_argument naming "Ts" (not > 0, or A has the eigenvalue 1/alpha so
/// that I - alpha A is singular) or "prewarp_w".
/// @param ss        the continuous-time model
/// @param Ts        sampling period, finite and > 0
/// @param prewarp_w pre-warping frequency in rad/s (0: none; else 0 < prewarp_w < pi/Ts)
/// @return the sampled model (Ad, Bd, Cd, Dd)
/// @throws dobc::invalid_argument naming "Ts", "prewarp_w", or "A"/"B"/"C"/"D" for an
///         invalid model
template <int Nx, int Nu, int Ny>
StateSpace<Nx, Nu, Ny> c2d_tustin(const StateSpace<Nx, Nu, Ny>& ss, double Ts,
                                  double prewarp_w = 0.0) {
  ss.validate();
  validate::positive(Ts, "Ts");
  validate::nonnegative(prewarp_w, "prewarp_w");
  double alpha = 0.5 * Ts;
  if (prewarp_w > 0.0) {
    const double pi = 3.14159265358979323846;
    validate::require(prewarp_w * Ts < pi, "prewarp_w", "must be below the Nyquist frequency pi/Ts");
    alpha = std::tan(0.5 * prewarp_w * Ts) / prewarp_w;
  }
  const Eigen::Index n = ss.nx();
  StateSpace<Nx, Nu, Ny> d = ss;
  if (n == 0) return d;
  Eigen::MatrixXd Ad, Bd, Cd, Dd;  // one dynamic-size kernel for every size
  detail::tustin(Eigen::MatrixXd(ss.A), Eigen::MatrixXd(ss.B), Eigen::MatrixXd(ss.C),
                 Eigen::MatrixXd(ss.D), alpha, Ad, Bd, Cd, Dd);
  d.A = Ad;
  d.B = Bd;
  d.C = Cd;
  d.D = Dd;
  return d;
}

}  // namespace lti
}  // namespace dobc
