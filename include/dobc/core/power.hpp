#pragma once
/// @file
/// The one signed fractional power of dobc, used by the finite-time observers (Levant's
/// differentiator, (4.35)-(4.36)) and the terminal sliding-mode laws ((9.27)-(9.34)).
#include <cmath>

namespace dobc {

/// sgn(x)|x|^a with sgn(0) = 0: the real branch of an odd-rational power x^{m/n} with m and n
/// odd. Exactly 0 at x = 0 (also for a = 0, where it is sgn(x)), never pow() of a negative base
/// (no NaN), finite for finite x and a >= 0 unless |x|^a overflows, continuous for a > 0. (An
/// even-numerator power x^{m/n} is |x|^{m/n} = signed_power(|x|, m/n).) A NaN x gives 0 (it is
/// neither > 0 nor < 0), not NaN.
/// @param x the base
/// @param a the exponent (>= 0 for the guarantees above)
/// @return sgn(x)|x|^a; never throws (noexcept), allocates nothing
inline double signed_power(double x, double a) noexcept {
  if (x > 0.0) return a == 0.0 ? 1.0 : std::pow(x, a);
  if (x < 0.0) return a == 0.0 ? -1.0 : -std::pow(-x, a);
  return 0.0;
}
/// The same in float (std::pow in float: the float observers' run-time path, e.g.
/// FiniteTimeDo<..., float>, computes in single precision).
/// @param x the base
/// @param a the exponent (>= 0 for the guarantees above)
/// @return sgn(x)|x|^a; never throws (noexcept), allocates nothing
inline float signed_power(float x, float a) noexcept {
  if (x > 0.0f) return a == 0.0f ? 1.0f : std::pow(x, a);
  if (x < 0.0f) return a == 0.0f ? -1.0f : -std::pow(-x, a);
  return 0.0f;
}

}  // namespace dobc
