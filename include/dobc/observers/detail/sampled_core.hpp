#pragma once
/// @file
/// Internal: the sampled-observer core shared by the nonlinear observers (ndo.hpp,
/// high_order.hpp, high_gain.hpp, finite_time.hpp) and the generalized ESO (geso.hpp) -- one
/// implementation of the observer concept's bookkeeping: the state z, the stored disturbance
/// estimate, the measurement hold, the clock, the commit of an accepted step (finiteness of the
/// new state and estimate checked first, nothing touched otherwise), reset/initialize's
/// restart, set_time and set_state. `Derived` provides
/// `Disturbance disturbance_output(const State&, const Measurement&) const` and may provide
/// `void published() noexcept` to update further stored estimates whenever z changes (the
/// EHGO's x_hat and sigma_hat).
/// The sampled RK4 step (rk4_step) needs a bound ρ on the rate of the error dynamics for its
/// sub-step rule (detail::substep_count): `double error_rate_at(const Point&) const noexcept`
/// for an observer with a point model, else `double error_rate() const noexcept`.
/// Snapshot (docs/design.md, the run-time contract, item 3): z, d̂, the held measurement, the
/// clock; restore() calls `published()`, so that what a derived class stores from z (x_hat)
/// is restored with it, bit for bit.
/// Run-time sizes (Eigen::Dynamic; the linear GESO of observers/geso.hpp): the derived class
/// calls `size_core(nz, nd, ny)` in its constructor and commits with the overload that takes
/// the new estimate computed into its own buffer, so that an accepted step allocates nothing.
#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"

namespace dobc {
namespace detail {

/// Zero for a fixed-size vector, empty for a run-time-sized one (sized later by size_core).
template <class V>
V zero_or_empty() {
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic) return V();
  else return V::Zero();
}

template <class Derived, class StateT, class MeasT, class DistT>
class SampledCore {
 public:
  /// d̂ at the newest sample.
  const DistT& disturbance_estimate() const { return est_; }
  /// The internal state z.
  const StateT& state() const { return z_; }
  /// Observer clock: t0 of the last reset/initialize/set_state/set_time plus the accepted dt.
  double time() const { return t_; }
  /// Sets the clock (throws naming "t" unless finite).
  void set_time(double t) {
    validate::finite(t, "t");
    t_ = t;
  }
  /// Write-back from a continuous runner: z, the clock t, and y as the previous sample
  /// (measurement hold); the stored estimates become the outputs of (z, y). Throws naming
  /// "t", "z" or "y" (and then changes nothing).
  void set_state(double t, const StateT& z, const MeasT& y) {
    validate::finite(t, "t");
    validate::finite(z, "z");
    validate::finite(y, "y");
    restart(z, self().disturbance_output(z, y), t);
    hold(y);
  }

  /// The run-time state of the observer (not its gains, models or configuration): z, d̂, the
  /// held measurement and the clock, for a one-level rollback (docs/design.md, the run-time
  /// contract, item 3; detail::Checkpoint). Further estimates stored from z (x̂ of the EHGO
  /// and the GESO) are recomputed from z by restore(), bit for bit.
  struct Snapshot {
    StateT z;
    DistT est;
    MeasT y_prev;
    double t = 0.0;
    bool have_prev = false;
  };
  /// A snapshot of the run-time state, sized for this observer (allocates for run-time sizes:
  /// take it at construction time).
  /// @return the snapshot; never throws (beyond std::bad_alloc)
  Snapshot snapshot() const { return Snapshot{z_, est_, y_prev_, t_, have_prev_}; }
  /// Saves the run-time state into s (a snapshot() of this observer: no allocation).
  /// @param s receives z, d̂, the held measurement and the clock; never throws
  void save(Snapshot& s) const noexcept {
    s.z = z_;
    s.est = est_;
    s.y_prev = y_prev_;
    s.t = t_;
    s.have_prev = have_prev_;
  }
  /// Restores the run-time state saved in s (no allocation): every accessor returns what it
  /// returned at save(s), and the next step() continues from there.
  /// @param s a snapshot of this observer (same sizes); never throws
  void restore(const Snapshot& s) noexcept {
    z_ = s.z;
    est_ = s.est;
    y_prev_ = s.y_prev;
    t_ = s.t;
    have_prev_ = s.have_prev;
    self().published();
  }

 protected:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
  Derived& self() { return static_cast<Derived&>(*this); }

  /// z = z0, stored estimate e, clock t0, no previous sample (reset / initialize).
  void restart(const StateT& z0, const DistT& e, double t0) {
    z_ = z0;
    est_ = e;
    have_prev_ = false;
    t_ = t0;
    self().published();
  }
  /// y becomes the previous sample (initialize / set_state).
  void hold(const MeasT& y) {
    y_prev_ = y;
    have_prev_ = true;
  }
  /// Commits a candidate state of an accepted step of length dt with the newest measurement
  /// y, or rejects it (nothing touched) when the state or its estimate is not finite.
  StepStatus commit(const StateT& z, double dt, const MeasT& y) noexcept {
    const DistT e = self().disturbance_output(z, y);
    return commit(z, e, dt, y);
  }
  /// The sampled RK4 step (detail::sampled_rk4_step: u held, y interpolated linearly from the
  /// previous sample; with a point model, sampled_rk4_step_at: the model at three points and the
  /// new estimate from the last; both in as many sub-steps as the rate bound needs,
  /// detail::substep_count) followed by commit().
  template <class InputT>
  StepStatus rk4_step(double dt, const InputT& u, const MeasT& y) noexcept {
    StateT z = z_;
    if constexpr (has_point_model<Derived>::value) {
      DistT e;
      const StepStatus st = sampled_rk4_step_at(self(), t_, dt, u, y_prev_, have_prev_, y, z, e);
      if (st != StepStatus::ok) return st;
      return commit(z, e, dt, y);
    } else {
      const StepStatus st =
          sampled_rk4_step(self(), t_, dt, self().error_rate(), u, y_prev_, have_prev_, y, z);
      if (st != StepStatus::ok) return st;
      return commit(z, dt, y);
    }
  }
  /// The same with the new estimate e already computed (by the derived class, into its own
  /// buffer): allocation-free for run-time sizes too (z and e must have the configured sizes).
  StepStatus commit(const StateT& z, const DistT& e, double dt, const MeasT& y) noexcept {
    if (!validate::all_finite(z) || !validate::all_finite(e)) return StepStatus::rejected_nonfinite;
    z_ = z;
    est_ = e;
    y_prev_ = y;
    have_prev_ = true;
    t_ += dt;
    self().published();
    return StepStatus::ok;
  }
  /// Sizes the stored vectors (zero) for run-time sizes: z (nz), d̂ (nd), the held y (ny).
  void size_core(Eigen::Index nz, Eigen::Index nd, Eigen::Index ny) {
    z_ = StateT::Zero(nz);
    est_ = DistT::Zero(nd);
    y_prev_ = MeasT::Zero(ny);
  }
  /// Default hook: nothing else is stored.
  void published() noexcept {}

  StateT z_ = zero_or_empty<StateT>();
  DistT est_ = zero_or_empty<DistT>();
  MeasT y_prev_ = zero_or_empty<MeasT>();
  bool have_prev_ = false;
  double t_ = 0.0;
};

}  // namespace detail
}  // namespace dobc
