#pragma once
/// @file
/// "Bandwidth" (binomial) tuning: all n poles placed at -omega, i.e. the characteristic
/// polynomial
/// @f[ (s + \omega)^n = \sum_{i=0}^{n} \binom{n}{i} \omega^i s^{n-i} . @f]
/// For an observer of a chain of n integrators (e.g. the ESO of an (n-1)-th order plant,
/// @f$\dot{\hat x}_i = \hat x_{i+1} + \beta_i (y - \hat x_1)@f$) the error matrix is a companion
/// matrix with characteristic polynomial @f$s^n + \beta_1 s^{n-1} + \dots + \beta_n@f$, so
/// @f[ \beta_i = \binom{n}{i} \omega^i , \qquad i = 1, \dots, n @f]
/// (for n = 3, omega = 10: beta = 30, 300, 1000). (tests/test_design_bandwidth.cpp.)
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace design {

/// Binomial coefficient C(n, k) as a double (exact for the sizes used here).
/// @param n the upper index
/// @param k the lower index
/// @return C(n, k) (0 if k < 0 or k > n); never throws
inline double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * static_cast<double>(n - k + i) / static_cast<double>(i);
  return std::round(c);
}

/// Largest order accepted by the bandwidth helpers (C(n, n/2) overflows a double from
/// n = 1030; such orders have no numerical meaning for a pole placement anyway).
constexpr int max_bandwidth_order = 1000;

/// Coefficients of (s + omega)^n in descending powers (size n+1, leading 1).
/// Throws naming `n` (not in [0, 1000]) or `omega` (not finite and > 0, or omega^n overflows).
/// @param n     the order, in [0, 1000]
/// @param omega the root modulus ω > 0
/// @return the n + 1 coefficients, highest power first (leading 1)
/// @throws dobc::invalid_argument naming "n" (not in [0, 1000]) or "omega" (not finite and
///         > 0, or the coefficients overflow)
inline Eigen::VectorXd binomial_polynomial(int n, double omega) {
  validate::require(n >= 0 && n <= max_bandwidth_order, "n", "must be in [0, 1000]");
  validate::positive(omega, "omega");
  Eigen::VectorXd c(n + 1);
  for (int i = 0; i <= n; ++i) c(i) = binomial(n, i) * std::pow(omega, i);
  validate::require(validate::all_finite(c), "omega",
                    "the coefficients of (s + omega)^n overflow (omega too large for this n)");
  return c;
}

/// Gains beta_i = C(n, i) omega^i, i = 1..n (size n): all n observer poles at -omega.
/// Throws naming `n` (not in [1, 1000]) or `omega` (also when the gains overflow).
/// @param n     the number of gains, in [1, 1000]
/// @param omega the pole modulus ω > 0
/// @return (β_1, ..., β_n)
/// @throws dobc::invalid_argument naming "n" (not in [1, 1000]) or "omega" (not finite and
///         > 0, or the gains overflow)
inline Eigen::VectorXd bandwidth_gains(int n, double omega) {
  validate::require(n >= 1 && n <= max_bandwidth_order, "n", "must be in [1, 1000]");
  return binomial_polynomial(n, omega).tail(n);
}

/// Fixed-size variant: `bandwidth_gains<3>(10.0)` = (30, 300, 1000).
/// @tparam N the number of gains, >= 1 (compile-time)
/// @param omega the pole modulus ω > 0
/// @return (β_1, ..., β_N)
/// @throws dobc::invalid_argument naming "omega" (not finite and > 0, or the gains overflow)
template <int N>
Eigen::Matrix<double, N, 1> bandwidth_gains(double omega) {
  static_assert(N >= 1, "dobc::design::bandwidth_gains<N>: N must be >= 1");
  validate::positive(omega, "omega");
  Eigen::Matrix<double, N, 1> b;
  for (int i = 1; i <= N; ++i) b(i - 1) = binomial(N, i) * std::pow(omega, i);
  validate::require(validate::all_finite(b), "omega", "the gains overflow (omega too large for this N)");
  return b;
}

}  // namespace design
}  // namespace dobc
