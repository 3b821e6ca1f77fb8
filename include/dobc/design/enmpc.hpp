#pragma once
/// @file
/// Design-time part of the explicit nonlinear MPC (ENMPC) of Chapter 14 ((14.10)-(14.46);
/// Chen, Ballance & Gawthrop, Automatica 39, 2003): the horizon-integral matrices T1, T2, T3 of
/// (14.38)-(14.40) and the gain K of (14.44).
///
/// Outputs i = 1..m with relative degrees ρ_i, control order r, horizon T, output weights
/// Q = diag(q_1..q_m). The Taylor prediction (14.13) over 0 <= τ <= T is
/// @f[ \hat y(t+\tau) = T_f(\tau)\,\bar Y(t) + T_s(\tau)\,\tilde Y(t) , @f]
/// with @f$ T_f = \mathrm{blockdiag}(\bar\tau_1, \dots, \bar\tau_m) @f$ (14.32),
/// @f$ \bar\tau_i = [1, \tau, \dots, \tau^{\rho_i-1}/(\rho_i-1)!] @f$ (14.16),
/// @f$ T_s = [\tilde\tau_1 \dots \tilde\tau_{r+1}] @f$ (14.33),
/// @f$ \tilde\tau_j = \mathrm{diag}_i(\tau^{\rho_i+j-1}/(\rho_i+j-1)!) @f$ (14.17);
/// @f$ \bar Y @f$ stacks [y_i, ẏ_i, ..., y_i^{(ρ_i-1)}] channel by channel (14.14) and
/// @f$ \tilde Y @f$ stacks the blocks @f$ \tilde Y_j = [y_1^{(\rho_1+j-1)} \dots y_m^{(\rho_m+j-1)}] @f$
/// (14.15). Then
/// @f[ T_1 = \int_0^T T_f^T Q T_f\,d\tau,\quad T_2 = \int_0^T T_f^T Q T_s\,d\tau,\quad
///     T_3 = \int_0^T T_s^T Q T_s\,d\tau \qquad (14.38)\text{-}(14.40) @f]
/// and K is the first m rows of @f$ T_3^{-1} T_2^T @f$ (m x Σρ_i, (14.44)). In closed form
/// (parameters.md item g) the entries are, for channel i, k = 0..ρ_i−1 and blocks j, j' = 1..r+1,
/// @f[ T_2[(i,k),(j,i)] = q_i \frac{T^{\rho_i+j+k}}{k!\,(\rho_i+j-1)!\,(\rho_i+j+k)},\qquad
///     T_3[(j,i),(j',i)] = q_i \frac{T^{2\rho_i+j+j'-1}}{(\rho_i+j-1)!\,(\rho_i+j'-1)!\,(2\rho_i+j+j'-1)} @f]
/// (zero between different channels), so with a diagonal Q the weights cancel and K is block
/// diagonal: row i holds K_i = [k_{i,0} .. k_{i,ρ_i-1}], multiplying [e_i, ė_i, ...]. The
/// nominal closed loop of channel i is @f$ e^{(\rho_i)} + k_{i,\rho_i-1} e^{(\rho_i-1)} + \dots +
/// k_{i,0} e = 0 @f$, and @f$ k_{i,k}(T) = k_{i,k}(1)/T^{\rho_i-k} @f$.
///
/// `enmpc_horizon_matrices` uses the closed form; `enmpc_horizon_matrices_by_quadrature` builds
/// T_f(τ), T_s(τ) literally from (14.16), (14.17), (14.32), (14.33) and integrates with an
/// n-point Gauss-Legendre rule (exact for n >= max ρ_i + r + 1: the integrands are polynomials
/// of degree <= 2(ρ_i + r)); tests/test_enmpc.cpp checks one against the other and against the
/// table of parameters.md item g.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

/// The horizon-integral matrices of (14.38)-(14.40).
struct EnmpcHorizonMatrices {
  Eigen::MatrixXd T1;  ///< Σρ x Σρ, ∫ T_f^T Q T_f
  Eigen::MatrixXd T2;  ///< Σρ x m(r+1), ∫ T_f^T Q T_s
  Eigen::MatrixXd T3;  ///< m(r+1) x m(r+1), ∫ T_s^T Q T_s
};

namespace detail {
/// Checks ρ (each >= 1), r (>= 0), T (> 0) and q (one per channel, each > 0).
inline void check_enmpc_arguments(const std::vector<int>& rho, int r, double T,
                                  const Eigen::VectorXd& q) {
  validate::require(!rho.empty(), "rho", "needs at least one output channel");
  for (std::size_t i = 0; i < rho.size(); ++i)
    validate::require(rho[i] >= 1 && rho[i] <= 20, "rho",
                      "relative degree of output " + std::to_string(i + 1) +
                          " must be in 1..20 (got " + std::to_string(rho[i]) + ")");
  validate::require(r >= 0 && r <= 10, "r",
                    "control order must be in 0..10 (got " + std::to_string(r) + ")");
  validate::positive(T, "T");
  validate::require(q.size() == static_cast<Eigen::Index>(rho.size()), "q",
                    "needs one weight per output (" + std::to_string(rho.size()) + "), got " +
                        std::to_string(q.size()));
  for (Eigen::Index i = 0; i < q.size(); ++i) validate::positive(q(i), "q");
}
inline double factorial(int n) {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= k;
  return f;
}
/// Offsets of the channels' blocks in Ȳ (the running sums of ρ).
inline std::vector<int> enmpc_offsets(const std::vector<int>& rho) {
  std::vector<int> off(rho.size() + 1, 0);
  for (std::size_t i = 0; i < rho.size(); ++i) off[i + 1] = off[i] + rho[i];
  return off;
}

#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
EnmpcHorizonMatrices enmpc_horizon_closed_form(const std::vector<int>& rho, int r, double T,
                                               const Eigen::VectorXd& q) {
  const int m = static_cast<int>(rho.size());
  const std::vector<int> off = enmpc_offsets(rho);
  const int n = off[m], nb = m * (r + 1);
  EnmpcHorizonMatrices h;
  h.T1 = Eigen::MatrixXd::Zero(n, n);
  h.T2 = Eigen::MatrixXd::Zero(n, nb);
  h.T3 = Eigen::MatrixXd::Zero(nb, nb);
  for (int i = 0; i < m; ++i) {
    const int p = rho[i];
    for (int k = 0; k < p; ++k) {
      for (int k2 = 0; k2 < p; ++k2)
        h.T1(off[i] + k, off[i] + k2) =
            q(i) * std::pow(T, k + k2 + 1) / (factorial(k) * factorial(k2) * (k + k2 + 1));
      for (int j = 1; j <= r + 1; ++j)
        h.T2(off[i] + k, (j - 1) * m + i) =
            q(i) * std::pow(T, p + j + k) / (factorial(k) * factorial(p + j - 1) * (p + j + k));
    }
    for (int j = 1; j <= r + 1; ++j)
      for (int j2 = 1; j2 <= r + 1; ++j2)
        h.T3((j - 1) * m + i, (j2 - 1) * m + i) =
            q(i) * std::pow(T, 2 * p + j + j2 - 1) /
            (factorial(p + j - 1) * factorial(p + j2 - 1) * (2 * p + j + j2 - 1));
  }
  return h;
}

DOBC_KERNEL
EnmpcHorizonMatrices enmpc_horizon_quadrature(const std::vector<int>& rho, int r, double T,
                                              const Eigen::VectorXd& q, int nodes) {
  const int m = static_cast<int>(rho.size());
  const std::vector<int> off = enmpc_offsets(rho);
  const int n = off[m], nb = m * (r + 1);
  // Gauss-Legendre nodes and weights on [-1, 1]: Newton on P_nodes (three-term recurrence)
  const double pi = 3.14159265358979323846;
  std::vector<double> xs(nodes), ws(nodes);
  for (int k = 0; k < nodes; ++k) {
    double x = std::cos(pi * (k + 0.75) / (nodes + 0.5)), dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int l = 2; l <= nodes; ++l) {
        const double p2 = ((2.0 * l - 1.0) * x * p1 - (l - 1.0) * p0) / l;
        p0 = p1;
        p1 = p2;
      }
      const double pn = nodes == 1 ? x : p1, pm = nodes == 1 ? 1.0 : p0;
      dp = nodes * (x * pn - pm) / (x * x - 1.0);
      const double dx = pn / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    xs[k] = x;
    ws[k] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  EnmpcHorizonMatrices h;
  h.T1 = Eigen::MatrixXd::Zero(n, n);
  h.T2 = Eigen::MatrixXd::Zero(n, nb);
  h.T3 = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::MatrixXd Tf(m, n), Ts(m, nb);
  const Eigen::MatrixXd Q = q.asDiagonal();
  for (int k = 0; k < nodes; ++k) {
    const double tau = 0.5 * T * (xs[k] + 1.0), w = 0.5 * T * ws[k];
    Tf.setZero();
    Ts.setZero();
    for (int i = 0; i < m; ++i) {
      for (int l = 0; l < rho[i]; ++l)  // τ̄_i (14.16) in block i of T_f (14.32)
        Tf(i, off[i] + l) = std::pow(tau, l) / factorial(l);
      for (int j = 1; j <= r + 1; ++j)  // τ̃_j (14.17), T_s (14.33)
        Ts(i, (j - 1) * m + i) = std::pow(tau, rho[i] + j - 1) / factorial(rho[i] + j - 1);
    }
    h.T1 += w * (Tf.transpose() * Q * Tf);
    h.T2 += w * (Tf.transpose() * Q * Ts);
    h.T3 += w * (Ts.transpose() * Q * Ts);
  }
  return h;
}

DOBC_KERNEL
Eigen::MatrixXd enmpc_gain_from(const EnmpcHorizonMatrices& h, int m) {
  // T3 is a Hilbert-like Gram matrix (condition about 1e6 for r = 3 after Jacobi scaling):
  // the equilibrated solve runs in long double (x86: 64-bit mantissa), so K keeps about
  // 1e-12 of relative accuracy; the inputs are the double matrices
  using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const LMat T3 = h.T3.cast<long double>();
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> d =
      T3.diagonal().cwiseSqrt().cwiseInverse();
  const LMat T3s = d.asDiagonal() * T3 * d.asDiagonal();
  const Eigen::FullPivLU<LMat> lu(T3s);
  validate::require(h.T3.allFinite() && h.T3.diagonal().minCoeff() > 0.0 && lu.isInvertible(),
                    "T", "T3 (14.40) is singular");
  const LMat rhs = d.asDiagonal() * h.T2.transpose().cast<long double>();
  const Eigen::MatrixXd S = (d.asDiagonal() * lu.solve(rhs)).cast<double>();
  return S.topRows(m);
}
#else
DOBC_KERNEL
EnmpcHorizonMatrices enmpc_horizon_closed_form(const std::vector<int>& rho, int r, double T,
                                               const Eigen::VectorXd& q);
DOBC_KERNEL
EnmpcHorizonMatrices enmpc_horizon_quadrature(const std::vector<int>& rho, int r, double T,
                                              const Eigen::VectorXd& q, int nodes);
DOBC_KERNEL
Eigen::MatrixXd enmpc_gain_from(const EnmpcHorizonMatrices& h, int m);
#endif
}  // namespace detail

/// T1, T2, T3 of (14.38)-(14.40) in closed form (file comment).
/// @param rho the relative degrees ρ_i (each in 1..20)
/// @param r   the control order (0..10)
/// @param T   the prediction horizon [s], > 0
/// @param q   the output weights q_i (diagonal Q), each > 0 (default: Q = I)
/// @return the matrices
/// @throws dobc::invalid_argument naming "rho", "r", "T" or "q"
DOBC_LAZY
EnmpcHorizonMatrices enmpc_horizon_matrices(const std::vector<int>& rho, int r, double T,
                                            Eigen::VectorXd q = Eigen::VectorXd()) {
  if (q.size() == 0) q = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(rho.size()));
  detail::check_enmpc_arguments(rho, r, T, q);
  return detail::enmpc_horizon_closed_form(rho, r, T, q);
}

/// T1, T2, T3 of (14.38)-(14.40) by Gauss-Legendre quadrature of T_f(τ), T_s(τ) (file
/// comment).
/// @param rho   the relative degrees ρ_i
/// @param r     the control order
/// @param T     the prediction horizon [s], > 0
/// @param q     the output weights (empty: Q = I)
/// @param nodes the number of Gauss-Legendre nodes, 1..64 (0: max ρ_i + r + 2, exact)
/// @return the matrices
/// @throws dobc::invalid_argument naming "rho", "r", "T", "q" or "nodes"
DOBC_LAZY
EnmpcHorizonMatrices enmpc_horizon_matrices_by_quadrature(
    const std::vector<int>& rho, int r, double T, Eigen::VectorXd q = Eigen::VectorXd(),
    int nodes = 0) {
  if (q.size() == 0) q = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(rho.size()));
  detail::check_enmpc_arguments(rho, r, T, q);
  if (nodes == 0) {
    int pmax = 0;
    for (int p : rho) pmax = p > pmax ? p : pmax;
    nodes = pmax + r + 2;
  }
  validate::require(nodes >= 1 && nodes <= 64, "nodes",
                    "must be in 1..64 (got " + std::to_string(nodes) + ")");
  return detail::enmpc_horizon_quadrature(rho, r, T, q, nodes);
}

/// The ENMPC gain K of (14.44): the first m rows of T3^{-1} T2^T (m x Σρ_i).
/// @param h the horizon matrices (from either function above)
/// @param m the number of outputs
/// @return K; row i multiplies the stacked errors Ȳ − W̄ (block diagonal for a diagonal Q)
/// @throws dobc::invalid_argument naming "m" (sizes) or "T" (T3 singular)
DOBC_LAZY
Eigen::MatrixXd enmpc_gain(const EnmpcHorizonMatrices& h, int m) {
  validate::require(m >= 1 && h.T3.rows() % m == 0 && h.T3.rows() == h.T3.cols() &&
                        h.T2.cols() == h.T3.rows(),
                    "m", "does not match the sizes of T2 and T3");
  return detail::enmpc_gain_from(h, m);
}

/// The ENMPC gain K (m x Σρ_i) for relative degrees ρ, control order r, horizon T (closed
/// form; Q = diag(q), which cancels).
/// @param rho the relative degrees
/// @param r   the control order
/// @param T   the horizon [s]
/// @param q   the output weights (empty: Q = I)
/// @return K
/// @throws dobc::invalid_argument naming "rho", "r", "T" or "q"
DOBC_LAZY
Eigen::MatrixXd enmpc_gain(const std::vector<int>& rho, int r, double T,
                           Eigen::VectorXd q = Eigen::VectorXd()) {
  return enmpc_gain(enmpc_horizon_matrices(rho, r, T, std::move(q)),
                    static_cast<int>(rho.size()));
}

}  // namespace design
}  // namespace dobc
