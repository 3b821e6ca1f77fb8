#pragma once
/// @file
/// Run-time status of a sampled `step()` / `update()`: steps never throw; they report.
/// The run-time contract every observer and controller follows (docs/design.md, "The
/// run-time contract"): a sample is accepted whole or rejected whole.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace dobc {

/// Result of an observer's `step()`, a controller's `update()` (its `status()`) and the loop's
/// `update()`. In every rejected case every internal state, the clock and the estimates are
/// left exactly as they were (held), nothing is allocated, and the next acceptable step
/// continues from the held state.
///  - `ok`: the state was advanced with the given data.
///  - `rejected_nonfinite`: dt was not finite and > 0, an input or measurement was NaN/Inf, or
///    the new state or the command would not be finite (the step would poison the estimate).
///  - `rejected_sample_time`: dt is not a whole number m of the sample time the component was
///    discretised for, with 1 <= m <= max_catch_up_samples (relative tolerance 1e-6); with
///    Ts = 0 (continuous-only) every dt is rejected until discretize(Ts) is called. For a
///    continuous-form observer stepped by any dt: dt needs more stable sub-steps than it takes.
///  - `rejected_size`: a run-time-sized input, measurement or reference has the wrong number
///    of entries.
///  - `rejected_singular`: the law has no command at this state because a matrix it inverts is
///    singular (the decoupling matrix A(x, d) of the explicit NMPC, Chapter 14: zero thrust);
///    the previous command is held.
enum class StepStatus {
  ok,
  rejected_nonfinite,
  rejected_sample_time,
  rejected_size,
  rejected_singular
};

/// The name of a status, for messages and logs (a string literal: no allocation).
/// @param s the status
/// @return "ok", "rejected_nonfinite", "rejected_sample_time", "rejected_size" or
///         "rejected_singular"; never throws
constexpr const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::ok: return "ok";
    case StepStatus::rejected_nonfinite: return "rejected_nonfinite";
    case StepStatus::rejected_sample_time: return "rejected_sample_time";
    case StepStatus::rejected_size: return "rejected_size";
    case StepStatus::rejected_singular: return "rejected_singular";
  }
  return "unknown";
}

/// The largest whole number of sample times a discretised component catches up in one step:
/// after the loop rejected m - 1 samples (and held its input), the next good sample arrives
/// with dt = m Ts and is taken as m steps of Ts with the input held and the newest
/// measurement, so that a glitch costs one sample and the clock never lags. A longer gap is
/// rejected with `rejected_sample_time` (the bound keeps one step's cost bounded).
inline constexpr long max_catch_up_samples = 1000;

namespace detail {
/// Relative tolerance of the sample-time rule: |dt - m Ts| <= sample_time_tolerance * Ts.
inline constexpr double sample_time_tolerance = 1e-6;

/// The sample-time rule of every discretised component.
/// @param dt the time since the previous accepted sample
/// @param Ts the configured sample time (0: continuous-only)
/// @return m in [1, max_catch_up_samples] when dt = m Ts (within sample_time_tolerance * Ts);
///         0 when Ts is not > 0 or dt is no such multiple; -1 when dt is not finite and > 0.
///         Never throws.
inline long whole_samples(double dt, double Ts) noexcept {
  if (!(std::isfinite(dt) && dt > 0.0)) return -1;
  if (!(Ts > 0.0)) return 0;
  const double q = dt / Ts;
  if (!(q < static_cast<double>(max_catch_up_samples) + 0.5)) return 0;
  const long m = static_cast<long>(std::lround(q));
  if (m < 1 || !(std::abs(dt - static_cast<double>(m) * Ts) <= sample_time_tolerance * Ts))
    return 0;
  return m;
}
/// The bits of a double (an integer copy: two register moves, no floating-point operation).
/// @param x the value
/// @return its IEEE 754 bit pattern; never throws
inline std::uint64_t double_bits(double x) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
/// `x > 0.0` for every double x (+inf included, NaN and -0 excluded), decided on its bits with
/// integer instructions: no soft-double call on a single-precision FPU (a float loop's dt test).
/// @param x the value
/// @return x > 0.0; never throws
inline bool positive_bits(double x) noexcept {
  const std::uint64_t b = double_bits(x);
  return b != 0 && b <= 0x7ff0000000000000ull;  // sign clear, not zero, not NaN
}
/// True when dt is bit for bit the sample time Ts > 0 (then whole_samples(dt, Ts) == 1): the
/// one-sample case of the sample-time rule with integer instructions only.
/// @param dt the time since the previous accepted sample
/// @param Ts the configured sample time (0: continuous-only, never matched)
/// @return dt == Ts && Ts > 0 for Ts >= 0; never throws
inline bool is_one_sample_bits(double dt, double Ts) noexcept {
  const std::uint64_t t = double_bits(Ts);
  return t != 0 && double_bits(dt) == t;
}
/// The StepStatus of whole_samples(): ok for m >= 1.
/// @param m the result of whole_samples()
/// @return ok, rejected_sample_time (m = 0) or rejected_nonfinite (m < 0); never throws
constexpr StepStatus whole_samples_status(long m) noexcept {
  return m > 0 ? StepStatus::ok
               : (m == 0 ? StepStatus::rejected_sample_time : StepStatus::rejected_nonfinite);
}
}  // namespace detail

}  // namespace dobc
