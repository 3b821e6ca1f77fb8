#pragma once
/// @file
/// The simulator's optional check for a discontinuity between breakpoints
/// (`sim::Simulation::check_discontinuities(true)`, docs/runner.md): a jump of the right-hand
/// side inside an integration step that no signal declared (a raw callable wrapped in
/// `signals::smooth`, a plant or sensor that jumps without `next_breakpoint`).
///
/// Per RK4 step (stages k1 at t, k2 and k3 at t + h/2, k4 at t + h) the second difference of
/// the stages, c = k1 − k2 − k3 + k4, is a cheap local error estimate: for a smooth
/// right-hand side it is h²/4 times the second time derivative of f (for x' = λx, (hλ)²/4 f),
/// for a jump ΔF of f between two stages it is of the size of ΔF. Relative to the stages'
/// size a = |k1| + |k2| + |k3| + |k4| (per component), ρ = max_i |c_i| / a_i is about
/// (hλ)²/16 for a smooth step and 1/4 to 1 for a step that contains a jump. A step is
/// reported when its ρ exceeds `rho_min` (0.01) and `ratio` (100) times the previous step's:
/// the local error estimate jumping by orders of magnitude from one step to the next. The first
/// such step's start time and the number of such steps are reported in the RunResult
/// (`t_suspected_discontinuity`, `suspected_discontinuities`). Declared breakpoints are not
/// reported: the runner ends a step there and evaluates its last stage with the left limit.
/// Not every kink is found (a slope jump gives ρ of order h, not 1), and a right-hand side that
/// is legitimately discontinuous in the state (a sign function of a sliding mode in continuous
/// mode, a saturation switching) is reported too: the check says "suspected".
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

/// The runner's probe (a second RK4 step for the monitor) is out of line and cold, so that the
/// stepping loop with the check off is the loop without it.
#if defined(__GNUC__) || defined(__clang__)
#define DOBC_COLD_NOINLINE __attribute__((noinline, cold))
#else
#define DOBC_COLD_NOINLINE
#endif

namespace dobc {
namespace detail {

/// Fed every right-hand-side evaluation of an RK4 integration, four per step in order;
/// allocation-free after construction (dynamic sizes: sized once from `like`).
template <class V>
class DiscontinuityMonitor {
 public:
  static constexpr double rho_min = 0.01;  ///< smallest reported ρ
  static constexpr double ratio = 100.0;   ///< jump of ρ from one step to the next

  /// @param like a vector of the state's size; throws only what allocating it throws
  explicit DiscontinuityMonitor(const V& like) : c_(like), a_(like), amax_(like) {
    amax_.setZero();
  }
  /// One stage of the current step.
  /// @param tau the time the stage was evaluated at
  /// @param k   its derivative; never throws
  void record(double tau, const V& k) noexcept {
    if (i_ == 0) {
      t_ = tau;
      c_ = k;
      a_ = k.cwiseAbs();
    } else {
      if (i_ == 3) c_ += k;
      else c_ -= k;
      a_ += k.cwiseAbs();
    }
    if (++i_ == 4) {
      i_ = 0;
      end_step();
    }
  }
  /// @return the start of the first reported step (NaN if none); never throws
  double first() const noexcept { return first_; }
  /// @return the number of reported steps; never throws
  long count() const noexcept { return count_; }

 private:
  void end_step() noexcept {
    double rho = 0.0;
    for (Eigen::Index i = 0; i < c_.size(); ++i) {
      amax_.coeffRef(i) = std::max(amax_.coeff(i), a_.coeff(i));
      const double den = a_.coeff(i) + 1e-10 * amax_.coeff(i) + std::numeric_limits<double>::min();
      rho = std::max(rho, std::abs(c_.coeff(i)) / den);
    }
    if (steps_ > 0 && rho > rho_min && rho > ratio * prev_) {
      if (count_ == 0) first_ = t_;
      ++count_;
    }
    prev_ = rho;
    ++steps_;
  }

  V c_, a_, amax_;
  int i_ = 0;
  double t_ = 0.0, prev_ = 0.0;
  double first_ = std::numeric_limits<double>::quiet_NaN();
  long steps_ = 0, count_ = 0;
};

}  // namespace detail
}  // namespace dobc
