#pragma once
/// @file
/// Exact discretisations of @f$ \dot x = A x + B u @f$ for the sampled observers of
/// dobc::observers (added by the linear-observers work, next to c2d.hpp's c2d_zoh):
///
/// - **mixed hold** (c2d_hold): inputs split into a zero-order-held group @f$ u @f$
///   (an applied control, constant over the sample) and a first-order-held group @f$ w @f$
///   (a sampled measurement, interpolated linearly between two samples). Over one sample
///   @f$ [t_{k-1}, t_k] @f$ of length T,
///   @f[ x_k = \Phi x_{k-1} + \Gamma_u u_k + \Gamma_w w_{k-1} + \Lambda_w (w_k - w_{k-1}), @f]
///   @f[ \Phi = e^{AT},\; \Gamma = \int_0^T e^{A\sigma}d\sigma\,B,\;
///       \Lambda_w = \tfrac{1}{T}\int_0^T e^{A\sigma}(T-\sigma)\,d\sigma\,B_w , @f]
///   all read off one matrix exponential of the block matrix
///   @f$ \begin{bmatrix} A & B_u & B_w & 0\\ 0&0&0&0\\ 0&0&0&I\\ 0&0&0&0\end{bmatrix} T @f$.
///   The update is exact when u is constant and w is linear over the sample.
/// - **ZOH with an input delay** (c2d_zoh_delayed): for @f$ \dot x = A x + B u(t-\theta) @f$
///   with u held over each sample and @f$ \theta = mT + \theta_f @f$, @f$ 0 \le \theta_f < T @f$,
///   (Åström & Wittenmark, Computer-Controlled Systems, sec. 2.3)
///   @f[ x_k = \Phi x_{k-1} + \Gamma_{\text{early}}\, u_{k-m-1} + \Gamma_{\text{late}}\, u_{k-m},
///   @f]
///   @f[ \Gamma_{\text{late}} = \int_0^{T-\theta_f} e^{A\sigma}d\sigma\,B,\quad
///       \Gamma_{\text{early}} = e^{A(T-\theta_f)}\int_0^{\theta_f} e^{A\sigma}d\sigma\,B, @f]
///   where @f$ u_j @f$ is the input applied over the j-th sample interval. Exact for any
///   fractional delay (e.g. 1.8 min at T = 1/6 min: m = 10, θ_f = 0.133 min).
///
/// Configuration-time code (allocates). tests/test_lti_c2d_hold.cpp checks both against
/// closed forms.
#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace lti {

namespace detail {
/// The matrix exponential of `MT` (a block matrix already multiplied by the sampling period),
/// the one place where every exact discretisation of lti/ takes it. Scaling and squaring loses
/// all accuracy when the 1-norm is huge (Ad = 0 for an integrator at Ts = 1e20, wrong from
/// 1e11; below the bound the relative error is about 2.4e-17 ||MT||_1, measured in
/// tests/test_lti_c2d_hold.cpp), and an unstable A over a long Ts overflows: both throw naming
/// `param`.
/// In dynamic size for every size (one instantiation; a kernel of dobc/core/config.hpp).
/// @param MT    square matrix, finite
/// @param param name of the parameter that made it large (normally "Ts")
/// @return exp(MT), finite
/// @throws dobc::invalid_argument naming `param` when ||MT||_1 > 1e10 or exp(MT) is not finite
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd bounded_exp(const Eigen::MatrixXd& MT, const char* param) {
  const double norm = MT.size() == 0 ? 0.0 : MT.cwiseAbs().colwise().sum().maxCoeff();
  if (!(norm <= 1e10)) {
    validate::Message os;
    os << "gives ||M||_1 * Ts = " << norm << ", too large for an accurate matrix exponential "
       << "(must be <= 1e10)";
    validate::fail(param, os.str());
  }
  Eigen::MatrixXd E = MT.exp();
  if (!validate::all_finite(E)) validate::fail(param, "makes exp(A Ts) overflow (A unstable and Ts too long)");
  return E;
}
#else
DOBC_KERNEL
Eigen::MatrixXd bounded_exp(const Eigen::MatrixXd& MT, const char* param);
#endif
}  // namespace detail

/// Result of c2d_hold(): @f$ x_k = \Phi x_{k-1} + \Gamma_u u_k + \Gamma_w w_{k-1} +
/// \Lambda_w (w_k - w_{k-1}) @f$.
struct HoldDiscretization {
  Eigen::MatrixXd Phi, Gamma_u, Gamma_w, Lambda_w;
  /// The weight of the previous sample in the update written on the two samples of w,
  /// @f$ x_k = \Phi x_{k-1} + \Gamma_u u_k + (\Gamma_w - \Lambda_w) w_{k-1} + \Lambda_w w_k @f$
  /// (the form the sampled observers store).
  /// @return @f$ \Gamma_w - \Lambda_w @f$ (n x nw); never throws (beyond std::bad_alloc)
  Eigen::MatrixXd Gamma_w_previous() const { return Gamma_w - Lambda_w; }
};

/// Exact discretisation with a zero-order hold on the inputs `Bu` and a first-order (linear
/// interpolation) hold on the inputs `Bw`; either may have zero columns. Throws
/// dobc::invalid_argument naming "Ts", "A", "Bu" or "Bw".
/// @param A  state matrix (n x n)
/// @param Bu zero-order-held input matrix (n x nu, nu may be 0)
/// @param Bw first-order-held input matrix (n x nw, nw may be 0)
/// @param Ts sampling period T, finite and > 0
/// @return Phi, Gamma_u, Gamma_w, Lambda_w (see the file comment)
/// @throws dobc::invalid_argument naming "Ts", "A", "Bu" or "Bw" (size, non-finite), or "Ts"
///         when the exponential is out of range (detail::bounded_exp) or a result is not finite
///         (so every returned matrix is finite: the sampled observers rely on it)
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL  // a template so that translation units that never call it do not compile it
HoldDiscretization c2d_hold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                            const Eigen::MatrixXd& Bw, double Ts) {
  validate::positive(Ts, "Ts");
  validate::square(A, "A");
  validate::finite(A, "A");
  const Eigen::Index n = A.rows(), nu = Bu.cols(), nw = Bw.cols();
  if (nu > 0) validate::shape(Bu, n, nu, "Bu");
  if (nw > 0) validate::shape(Bw, n, nw, "Bw");
  validate::finite(Bu, "Bu");
  validate::finite(Bw, "Bw");
  const Eigen::Index N = n + nu + 2 * nw;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N);
  M.topLeftCorner(n, n) = A;
  if (nu > 0) M.block(0, n, n, nu) = Bu;
  if (nw > 0) {
    M.block(0, n + nu, n, nw) = Bw;
    M.block(n + nu, n + nu + nw, nw, nw) = Eigen::MatrixXd::Identity(nw, nw);
  }
  const Eigen::MatrixXd E = detail::bounded_exp(Eigen::MatrixXd(M * Ts), "Ts");
  HoldDiscretization h;
  h.Phi = E.topLeftCorner(n, n);
  h.Gamma_u = E.block(0, n, n, nu);
  h.Gamma_w = E.block(0, n + nu, n, nw);
  h.Lambda_w = E.block(0, n + nu + nw, n, nw) / Ts;
  validate::require(validate::all_finite(h.Lambda_w), "Ts",
                    "gives a first-order-hold weight that is not finite");
  return h;
}
#else
DOBC_KERNEL  // a template so that translation units that never call it do not compile it
HoldDiscretization c2d_hold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                            const Eigen::MatrixXd& Bw, double Ts);
#endif

/// Result of c2d_zoh_delayed(): @f$ x_k = \Phi x_{k-1} + \Gamma_{early} u_{k-m-1} +
/// \Gamma_{late} u_{k-m} @f$, with `m` whole samples of delay and `theta_frac` the rest.
struct DelayedZohDiscretization {
  Eigen::MatrixXd Phi, Gamma_early, Gamma_late;
  int m = 0;
  double theta_frac = 0.0;
};

/// Exact ZOH discretisation of @f$ \dot x = A x + B u(t - \theta) @f$ (see the file comment).
/// A remainder below 1e-9 T is treated as 0 (an integer number of samples). Throws
/// dobc::invalid_argument naming "Ts", "theta", "A" or "B".
/// @param A     state matrix (n x n)
/// @param B     input matrix (n x nu)
/// @param Ts    sampling period T, finite and > 0
/// @param theta input delay, finite and >= 0
/// @return Phi, Gamma_early, Gamma_late, m and theta_frac (see the file comment)
/// @throws dobc::invalid_argument naming "Ts", "theta", "A" or "B" (size, non-finite), or "Ts"
///         when the exponential is out of range (detail::bounded_exp) or a result is not finite
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
DelayedZohDiscretization c2d_zoh_delayed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         double Ts, double theta) {
  validate::positive(Ts, "Ts");
  validate::nonnegative(theta, "theta");
  validate::square(A, "A");
  validate::finite(A, "A");
  validate::shape(B, A.rows(), B.cols(), "B");
  validate::finite(B, "B");
  const double ratio = theta / Ts;
  validate::require(ratio < 1e7, "theta", "is more than 1e7 samples long");
  double mf = std::floor(ratio + 1e-9);
  double frac = theta - mf * Ts;
  if (frac < 1e-9 * Ts) frac = 0.0;
  DelayedZohDiscretization r;
  r.m = static_cast<int>(mf);
  r.theta_frac = frac;
  const Eigen::Index n = A.rows(), nu = B.cols();
  Eigen::MatrixXd empty(n, 0);
  const HoldDiscretization late = c2d_hold(A, B, empty, Ts - frac);
  r.Phi = detail::bounded_exp(Eigen::MatrixXd(A * Ts), "Ts");
  r.Gamma_late = late.Gamma_u;
  if (frac > 0.0) {
    const HoldDiscretization early = c2d_hold(A, B, empty, frac);
    r.Gamma_early = late.Phi * early.Gamma_u;
    validate::require(validate::all_finite(r.Gamma_early), "Ts",
                      "gives a delayed-input weight that is not finite");
  } else {
    r.Gamma_early = Eigen::MatrixXd::Zero(n, nu);
  }
  return r;
}
#else
DOBC_KERNEL
DelayedZohDiscretization c2d_zoh_delayed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         double Ts, double theta);
#endif

}  // namespace lti
}  // namespace dobc
