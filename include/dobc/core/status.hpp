#pragma once
/// @file
/// Run-time status of a sampled `step()`: steps never throw; they report.
namespace dobc {

/// Result of an observer's or controller's `step()`. In every rejected case the internal
/// state, the clock and the estimates are left exactly as they were (held), nothing is
/// allocated, and the next acceptable step continues from the held state.
///  - `ok`: the state was advanced with the given data.
///  - `rejected_nonfinite`: dt was not finite and > 0, an input or measurement was NaN/Inf, or
///    the new state would not be finite (the step would poison the estimate).
///  - `rejected_sample_time`: dt is not the sample time the observer was discretised for
///    (observers with a discretisation accept dt within a relative 1e-6 of their configured
///    Ts; with Ts = 0 they are continuous-only until discretize(Ts) is called).
///  - `rejected_size`: a run-time-sized input or measurement has the wrong number of entries.
enum class StepStatus { ok, rejected_nonfinite, rejected_sample_time, rejected_size };

}  // namespace dobc
