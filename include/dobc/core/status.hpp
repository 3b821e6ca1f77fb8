#pragma once
/// @file
/// Run-time status of a sampled `step()`: steps never throw; they report.
namespace dobc {

/// Result of an observer's or controller's `step()`.
///  - `ok`: the state was advanced with the given data.
///  - `rejected_nonfinite`: an input or measurement was NaN/Inf; the internal state and the
///    estimate were left exactly as they were (held), so the estimate is not poisoned. The next
///    step with finite data continues from the held state.
enum class StepStatus { ok, rejected_nonfinite };

}  // namespace dobc
