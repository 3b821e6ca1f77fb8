#pragma once
/// @file
/// Internal: the sample-time rule of the discretised linear observers (LinearDo, LinearEso,
/// FrequencyDob): detail::whole_samples (core/status.hpp), with the common case dt = Ts
/// decided by the one comparison that decided it before catch-up samples existed, so that a
/// step of one sample costs what it cost then.
#include <cmath>

#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

/// The catch-up path of a step (m > 1 samples in one dt): out of line, so that the common
/// one-sample path is the code it was before catch-up existed.
#if defined(__GNUC__)
#define DOBC_DETAIL_COLD __attribute__((noinline, cold))
#else
#define DOBC_DETAIL_COLD
#endif

namespace dobc {
namespace detail {

/// The number m of sample times in dt: detail::whole_samples(dt, Ts) (1 <= m <=
/// max_catch_up_samples for dt = m Ts within sample_time_tolerance * Ts; 0 for Ts = 0 or dt no
/// such multiple; -1 for dt not finite and > 0), with m = 1 found by one comparison.
/// @param dt the time since the previous accepted sample
/// @param Ts the configured sample time (0: continuous-only)
/// @return m, 0 or -1 (see above); never throws
DOBC_ALWAYS_INLINE inline long sample_count(double dt, double Ts) noexcept {
  // dt > 0 and |dt - Ts| <= tol Ts imply Ts > 0 and dt finite: exactly whole_samples() == 1
  if (dt > 0.0 && std::abs(dt - Ts) <= sample_time_tolerance * Ts) return 1;
  return whole_samples(dt, Ts);
}

/// The constructor argument Ts of a discretised linear observer: finite and >= 0, else a
/// message naming "Ts" that says what it is and what 0 means.
/// @param Ts the sample time given to the constructor or factory
/// @throws dobc::invalid_argument naming "Ts" unless finite and >= 0
inline void check_sample_time_argument(double Ts) {
  if (!(std::isfinite(Ts) && Ts >= 0.0)) {
    validate::Message os;
    os << "must be finite and >= 0 (got " << Ts << "): the sample time step() runs at (the "
       << "loop's Ts), or 0.0 for the continuous form only (step() then rejects every sample "
       << "with rejected_sample_time until discretize(Ts) is called)";
    validate::fail("Ts", os.str());
  }
}

}  // namespace detail
}  // namespace dobc
