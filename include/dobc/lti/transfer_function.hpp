#pragma once
/// @file
/// SISO transfer functions with an optional input/output delay,
/// @f[ G(s) = \frac{b_0 s^m + b_1 s^{m-1} + \dots + b_m}{a_0 s^n + a_1 s^{n-1} + \dots + a_n}
///     \, e^{-\theta s}, @f]
/// coefficients stored highest power first (MATLAB `tf` order). The polynomial helpers they are
/// built on live in core/polynomial.hpp and are re-exported here (`lti::poly_roots`, ...).
///
/// This is the model of the book's frequency-domain chapters: e.g. the nominal model
/// @f$ G_n(s) = 9.98 e^{-1.8 s}/(11.965 s + 1) @f$ and the Q-filter @f$ Q = 1/(\lambda s+1) @f$
/// of Chapter 10, or @f$ G_n @f$, @f$ Q @f$ of (2.10). Everything here is configuration-time
/// code (it allocates); sampled loops use realize() + c2d_zoh()/c2d_tustin() and DelayLine.
/// tests/test_lti_transfer_function.cpp verifies every formula of this header.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <initializer_list>
#include <limits>

#include "dobc/core/config.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace lti {

// ---- polynomials: the one implementation is core/polynomial.hpp (same functions) ----------
using ::dobc::poly_trim;
using ::dobc::poly_is_zero;
using ::dobc::poly_degree;
using ::dobc::poly_multiply;
using ::dobc::poly_add;
using ::dobc::poly_subtract;
using ::dobc::poly_derivative;
using ::dobc::poly_eval;
using ::dobc::companion_matrix;
using ::dobc::poly_roots;
using ::dobc::poly_from_roots;
using ::dobc::characteristic_polynomial;
using ::dobc::is_hurwitz_polynomial;

// ---- transfer functions -------------------------------------------------------------------

/// A SISO transfer function num(s)/den(s) * exp(-delay s). `num` and `den` hold coefficients
/// highest power first (MATLAB order). The validating constructor requires finite coefficients,
/// a nonzero leading coefficient of `den`, and a finite delay >= 0; exact leading zeros of
/// `num` are removed (so `num = [0 0 1]` becomes `[1]`), `den` is stored as given.
struct TransferFunction {
  Eigen::VectorXd num;  ///< numerator coefficients, highest power first
  Eigen::VectorXd den;  ///< denominator coefficients, highest power first (den(0) != 0)
  double delay = 0.0;   ///< input/output dead time theta >= 0 (seconds)

  /// The unit gain G(s) = 1. Never throws (beyond std::bad_alloc).
  TransferFunction() : num(Eigen::VectorXd::Ones(1)), den(Eigen::VectorXd::Ones(1)) {}

  /// Validating constructor.
  /// @param numerator   numerator coefficients, highest power first (leading zeros removed)
  /// @param denominator denominator coefficients, highest power first, leading one nonzero
  /// @param dead_time   delay theta >= 0 (seconds, or the model's time unit)
  /// @throws dobc::invalid_argument naming "num" (empty, non-finite), "den" (empty,
  ///         non-finite, zero leading coefficient) or "delay" (negative, non-finite)
  TransferFunction(const Eigen::VectorXd& numerator, const Eigen::VectorXd& denominator,
                   double dead_time = 0.0)
      : num(numerator), den(denominator), delay(dead_time) {
    validate::require(num.size() >= 1, "num", "must have at least one coefficient");
    validate::finite(num, "num");
    num = poly_trim(num);
    validate();
  }

  /// Checks the members (what the constructor does, except trimming `num`).
  /// @throws dobc::invalid_argument naming "num", "den" or "delay"
  void validate() const {
    validate::require(num.size() >= 1, "num", "must have at least one coefficient");
    validate::finite(num, "num");
    validate::require(den.size() >= 1, "den", "must have at least one coefficient");
    validate::finite(den, "den");
    validate::require(den(0) != 0.0, "den", "leading coefficient (highest power) must be nonzero");
    validate::nonnegative(delay, "delay");
  }

  /// True if the numerator is the zero polynomial.
  bool is_zero() const { return poly_is_zero(num); }
  /// Degree of the numerator (-1 for the zero numerator).
  int num_degree() const { return poly_degree(num); }
  /// Degree of the denominator, the order n of the (rational part of the) system.
  int den_degree() const { return static_cast<int>(den.size()) - 1; }
  /// Relative degree deg(den) - deg(num); for the zero transfer function deg(den) + 1 (the
  /// zero numerator counts as degree -1, so that it is strictly proper).
  int relative_degree() const { return den_degree() - num_degree(); }
  /// deg(num) <= deg(den).
  bool is_proper() const { return relative_degree() >= 0; }
  /// deg(num) < deg(den).
  bool is_strictly_proper() const { return relative_degree() >= 1; }

  /// The rational part num/den without the delay. Never throws (beyond std::bad_alloc).
  TransferFunction rational_part() const {
    TransferFunction g = *this;
    g.delay = 0.0;
    return g;
  }

  /// @f[ G(s) = \frac{\mathrm{num}(s)}{\mathrm{den}(s)} e^{-\theta s} @f]
  /// at a complex point (a pole gives Inf/NaN, it does not throw).
  /// @param s the point, e.g. {0, omega} for the frequency response at omega
  /// @return G(s), delay included; never throws
  std::complex<double> evaluate(std::complex<double> s) const {
    std::complex<double> g = poly_eval(num, s) / poly_eval(den, s);
    if (delay != 0.0) g *= std::exp(-delay * s);
    return g;
  }

  /// Steady-state gain G(0) = num(0)/den(0) (the delay does not change it). Throws
  /// dobc::invalid_argument naming "den" if den(0) = 0 (a pole at s = 0).
  /// @return num(0)/den(0)
  /// @throws dobc::invalid_argument naming "den" for a pole at s = 0
  double dc_gain() const {
    const double d0 = den(den.size() - 1);
    validate::require(d0 != 0.0, "den", "has a root at s = 0: the DC gain is not finite");
    return num(num.size() - 1) / d0;
  }

  /// Roots of the denominator (poles) and of the numerator (zeros; none for a constant).
  /// Never throw for a valid transfer function (see poly_roots()). (Templates only so that the
  /// eigenvalue solver is compiled where they are called.)
  template <int = 0>
  Eigen::VectorXcd poles() const { return poly_roots(den); }
  template <int = 0>
  Eigen::VectorXcd zeros() const {
    if (is_zero()) return Eigen::VectorXcd(0);
    return poly_roots(num);
  }

  /// The same transfer function with a monic denominator (den(0) = 1). Never throws for a
  /// valid transfer function.
  TransferFunction normalized() const {
    return TransferFunction(num / den(0), den / den(0), delay);
  }

  /// The inverse den(s)/num(s) of the rational part. Throws dobc::invalid_argument naming
  /// "num" if G = 0, and naming "delay" if the delay is nonzero (e^{+theta s} is a prediction,
  /// not causal: invert rational_part() and keep the delay separately, as the book's DOBs do).
  /// The inverse of a strictly proper G is improper: filter it with a Q of high enough
  /// relative degree before realising it.
  /// @return den(s)/num(s), delay 0
  /// @throws dobc::invalid_argument naming "num" (G = 0) or "delay" (delay > 0)
  TransferFunction inverse() const {
    validate::require(!is_zero(), "num", "is zero: the inverse of G = 0 does not exist");
    validate::require(delay == 0.0, "delay",
                      "must be 0 to invert (the inverse of a delay is not causal)");
    return TransferFunction(den, num, 0.0);
  }
};

/// Series connection (product) @f$ G_1 G_2 = \frac{n_1 n_2}{d_1 d_2} e^{-(\theta_1+\theta_2)s} @f$.
/// Common factors are not cancelled.
/// @param a G1
/// @param b G2
/// @return G1 G2; never throws for valid operands
inline TransferFunction operator*(const TransferFunction& a, const TransferFunction& b) {
  return TransferFunction(poly_multiply(a.num, b.num), poly_multiply(a.den, b.den),
                          a.delay + b.delay);
}
/// Scalar gain k G (also `g * k`).
/// @param k the gain
/// @param g the transfer function
/// @return k G
/// @throws dobc::invalid_argument naming "num" if k is not finite
inline TransferFunction operator*(double k, const TransferFunction& g) {
  validate::finite(k, "k");
  return TransferFunction(k * g.num, g.den, g.delay);
}
inline TransferFunction operator*(const TransferFunction& g, double k) { return k * g; }

/// Parallel connection
/// @f$ G_1 + G_2 = \frac{n_1 d_2 + n_2 d_1}{d_1 d_2} e^{-\theta s} @f$; the delays must be
/// equal (otherwise the sum is not a rational function times one delay) or one of the terms
/// must be zero; throws dobc::invalid_argument naming "delay" otherwise. Also `-G` and
/// `G1 - G2` (= G1 + (-G2)).
/// @param a G1
/// @param b G2
/// @return G1 + G2
/// @throws dobc::invalid_argument naming "delay" if the delays differ
inline TransferFunction operator+(const TransferFunction& a, const TransferFunction& b) {
  if (a.is_zero()) return b;
  if (b.is_zero()) return a;
  validate::require(a.delay == b.delay, "delay",
                    "a sum of transfer functions needs equal delays (got different delays)");
  return TransferFunction(poly_add(poly_multiply(a.num, b.den), poly_multiply(b.num, a.den)),
                          poly_multiply(a.den, b.den), a.delay);
}
inline TransferFunction operator-(const TransferFunction& g) {
  return TransferFunction(-g.num, g.den, g.delay);
}
inline TransferFunction operator-(const TransferFunction& a, const TransferFunction& b) {
  return a + (-b);
}
/// G + k and k - G etc. through the constant transfer function k.
/// @param a G
/// @param k the constant
/// @return G + k (and G - k, k + G, k - G for the overloads below)
/// @throws dobc::invalid_argument naming "num" if k is not finite, "delay" if G has a delay
///         and k != 0 (the sum is not a rational function times one delay)
inline TransferFunction operator+(const TransferFunction& a, double k) {
  return a + TransferFunction(Eigen::VectorXd::Constant(1, k), Eigen::VectorXd::Ones(1));
}
inline TransferFunction operator+(double k, const TransferFunction& a) { return a + k; }
inline TransferFunction operator-(const TransferFunction& a, double k) { return a + (-k); }
inline TransferFunction operator-(double k, const TransferFunction& a) { return (-a) + k; }

/// Closed loop of G with feedback H, sign -1 (negative feedback, default) or +1:
/// @f[ T = \frac{G}{1 - \sigma G H} = \frac{n_G d_H}{d_G d_H - \sigma n_G n_H} . @f]
/// Both delays must be 0 (throws naming "delay"); sigma must be +1 or -1 (throws naming
/// "sign"); a singular loop (closed-loop denominator identically zero, e.g. 1 + G = 0) throws
/// naming "den". Leading coefficients that cancel are dropped (the result may be improper).
/// @param g    forward path G
/// @param h    feedback path H
/// @param sign -1 (negative feedback, default) or +1
/// @return the closed loop G/(1 - sign G H), delay 0
/// @throws dobc::invalid_argument naming "sign", "delay" or "den"
inline TransferFunction feedback(const TransferFunction& g, const TransferFunction& h,
                                 int sign = -1) {
  validate::require(sign == 1 || sign == -1, "sign", "must be +1 or -1");
  validate::require(g.delay == 0.0 && h.delay == 0.0, "delay",
                    "feedback() of delayed transfer functions is not rational (use a sampled "
                    "loop with a DelayLine)");
  const Eigen::VectorXd num = poly_multiply(g.num, h.den);
  const Eigen::VectorXd den = poly_subtract(poly_multiply(g.den, h.den),
                                            static_cast<double>(sign) * poly_multiply(g.num, h.num));
  validate::require(!poly_is_zero(den), "den", "closed-loop denominator is identically zero");
  return TransferFunction(num, poly_trim(den), 0.0);
}

/// Padé approximation of order n of a dead time (a rational all-pass of degree n):
/// @f[ e^{-\theta s} \approx \frac{\sum_{k=0}^n c_k (-\theta s)^k}{\sum_{k=0}^n c_k (\theta s)^k},
///     \qquad c_k = \frac{(2n-k)!\, n!}{(2n)!\, k!\, (n-k)!} , @f]
/// e.g. n = 1: (1 - θs/2)/(1 + θs/2); n = 2: (1 - θs/2 + θ²s²/12)/(1 + θs/2 + θ²s²/12).
/// It matches e^{-θs} to order s^{2n} (phase error O((θω)^{2n+1}) at low frequency) and has
/// |G(jω)| = 1 exactly. θ = 0 gives G = 1. The result has delay 0. Throws
/// dobc::invalid_argument naming "theta" (negative or not finite) or "order" (not in 1..10).
/// @param theta the dead time, >= 0
/// @param order n, 1..10
/// @return the all-pass approximation, delay 0
/// @throws dobc::invalid_argument naming "theta" or "order"
inline TransferFunction pade(double theta, int order) {
  validate::nonnegative(theta, "theta");
  validate::require(order >= 1 && order <= 10, "order", "must be in 1..10");
  if (theta == 0.0) return TransferFunction();
  const int n = order;
  Eigen::VectorXd num(n + 1), den(n + 1);
  double c = 1.0, tk = 1.0;  // c_k and theta^k
  for (int k = 0; k <= n; ++k) {
    if (k > 0) {
      c *= static_cast<double>(n - k + 1) / (static_cast<double>(2 * n - k + 1) * k);
      tk *= theta;
    }
    den(n - k) = c * tk;
    num(n - k) = (k % 2 == 0 ? 1.0 : -1.0) * c * tk;
  }
  return TransferFunction(num, den, 0.0);
}

/// Convenience: `make_tf({9.98}, {11.965, 1}, 1.8)` is 9.98 e^{-1.8 s}/(11.965 s + 1).
/// @param num   numerator coefficients, highest power first
/// @param den   denominator coefficients, highest power first
/// @param delay dead time >= 0
/// @return the validated transfer function
/// @throws dobc::invalid_argument naming "num", "den" or "delay" (see the constructor)
inline TransferFunction make_tf(std::initializer_list<double> num, std::initializer_list<double> den,
                                double delay = 0.0) {
  Eigen::VectorXd n(static_cast<Eigen::Index>(num.size()));
  Eigen::VectorXd d(static_cast<Eigen::Index>(den.size()));
  Eigen::Index i = 0;
  for (double v : num) n(i++) = v;
  i = 0;
  for (double v : den) d(i++) = v;
  return TransferFunction(n, d, delay);
}

}  // namespace lti
}  // namespace dobc
