#pragma once
/// @file
/// The deployable control loop: what runs on a target, once per sample,
///
///   measure y_k → controller (which steps its observers with the input applied over the last
///   interval) → actuator limits → remember the applied input u_k → return u_k,
///
/// as one object with `update(t, y, r) -> u` (WPILib's LinearSystemLoop is the anchor). The
/// simulator (sim/runner.hpp) drives this same type; nothing in it knows about simulation.
///
/// Non-finite data: a sample whose time, measurement or reference is not finite, or whose time
/// does not advance, is rejected before it reaches the controller: the loop holds the last
/// applied input, the controller and its observers are untouched, and `status()` /
/// `rejected_samples()` report it. A command that comes out non-finite is not applied either
/// (the last applied input is held).
#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/actuator.hpp"

namespace dobc {

/// Deployable loop over a controller of the concept (controllers/controller.hpp) and actuator
/// limits (loop/actuator.hpp).
template <class Controller, class Limits = NoLimits>
class Loop {
 public:
  using Input = typename Controller::Input;
  using Measurement = typename Controller::Measurement;
  using Reference = typename Controller::Reference;
  using State = typename Controller::State;
  static constexpr int nc = Controller::nc;
  static constexpr int nu = Input::RowsAtCompileTime;

  /// @param controller the controller (configured: observers initialised, gains set)
  /// @param limits     the actuator limits (NoLimits by default)
  /// @throws only what moving the controller and the limits throws
  explicit Loop(Controller controller, Limits limits = Limits())
      : ctrl_(std::move(controller)), lim_(std::move(limits)) {}

  /// Begins operation at t0 with u_prev the input applied before t0 (0 if not given). The
  /// controller keeps its configured state (observer operating points included).
  /// @param t0     start time
  /// @param u_prev input applied before t0
  /// @throws dobc::invalid_argument naming "t0" or "u_prev" when not finite.
  void start(double t0, const Input& u_prev) {
    validate::finite(t0, "t0");
    validate::finite(u_prev, "u_prev");
    u_ = u_prev;
    cmd_ = u_prev;
    ctrl_.start(t0, u_);
    t_last_ = t0;
    started_ = true;
    first_ = true;
    rejected_ = 0;
    samples_ = 0;
    status_ = StepStatus::ok;
  }
  /// @param t0 start time
  /// @throws dobc::invalid_argument naming "t0" when not finite
  /// Begins at t0 with u_prev = 0 (fixed-size inputs; a run-time-sized input needs u_prev).
  void start(double t0) {
    static_assert(nu != Eigen::Dynamic,
                  "dobc::Loop::start(t0): with a run-time-sized Input, call start(t0, u_prev)");
    start(t0, zero_input());
  }

  /// One sample at time t with the measurement y and the reference r: returns the input to
  /// apply now (limited). Never allocates, never throws (see the file comment for rejection).
  /// @param t time of the sample (must advance: a sample at or before the previous one is
  ///          rejected)
  /// @param y measurement
  /// @param r reference
  /// @return the applied input u_k (after the limits; the held one for a rejected sample),
  ///         valid until the next update(); never throws (noexcept)
  const Input& update(double t, const Measurement& y, const Reference& r) noexcept {
    if (!std::isfinite(t)) {  // first: a first use without start() must not start from it
      status_ = StepStatus::rejected_nonfinite;
      ++rejected_;
      return u_;
    }
    if (!started_) {
      // first use without start(): begin here with u_prev = 0 (t is finite: no validation can
      // fail); a run-time-sized input has no known size before start(t0, u_prev): rejected
      if constexpr (nu == Eigen::Dynamic) {
        status_ = StepStatus::rejected_size;
        ++rejected_;
        return u_;
      }
      u_ = zero_input();
      cmd_ = u_;
      ctrl_.start(t, u_);
      t_last_ = t;
      started_ = true;
      first_ = true;
    }
    const double dt = first_ ? 0.0 : t - t_last_;
    if (!(first_ || dt > 0.0) || !validate::all_finite(y) ||
        !finite_reference(r)) {
      status_ = StepStatus::rejected_nonfinite;
      ++rejected_;
      return u_;
    }
    const Input& cmd = ctrl_.update(t, dt, y, r, u_);
    if (!validate::all_finite(cmd)) {
      status_ = StepStatus::rejected_nonfinite;
      ++rejected_;
      t_last_ = t;
      first_ = false;
      return u_;
    }
    cmd_ = cmd;
    lim_.apply(cmd_, u_, dt, u_);
    t_last_ = t;
    first_ = false;
    ++samples_;
    status_ = StepStatus::ok;
    return u_;
  }

  /// The controller's command at the newest sample (before the limits).
  /// @return the unlimited command; never throws
  const Input& command() const { return cmd_; }
  /// The input applied at the newest sample (after the limits).
  /// @return the applied input; never throws
  const Input& applied() const { return u_; }
  /// Status of the newest sample; `rejected_samples()` counts the rejected ones since start.
  /// @return StepStatus::ok, rejected_nonfinite or rejected_size; never throws
  StepStatus status() const { return status_; }
  /// @return the number of rejected samples since start(); never throws
  long rejected_samples() const { return rejected_; }
  /// @return the number of accepted samples since start(); never throws
  long samples() const { return samples_; }
  /// @return the controller; never throws
  Controller& controller() { return ctrl_; }
  /// @return the controller; never throws
  const Controller& controller() const { return ctrl_; }
  /// @return the actuator limits; never throws
  const Limits& limits() const { return lim_; }

  // ---- continuous form (used by the runner's continuous mode) ---------------------------
  /// @return the controller's state (continuous form); throws only what the controller's
  ///         state() throws
  State state() const { return ctrl_.state(); }
  /// Writes back the controller's state (continuous form).
  /// @param t time
  /// @param c the controller state
  /// @param y measurement
  /// @throws whatever the controller's set_state() throws
  void set_state(double t, const State& c, const Measurement& y) { ctrl_.set_state(t, c, y); }
  /// Command and applied input (saturated; rate limits have no continuous form).
  /// @param t       time
  /// @param c       the controller state
  /// @param y       measurement
  /// @param r       reference
  /// @param cmd     receives the controller's command
  /// @param applied receives the saturated command; throws only what the controller's
  ///                output() throws
  void output(double t, const State& c, const Measurement& y, const Reference& r, Input& cmd,
              Input& applied) const {
    cmd = ctrl_.output(t, c, y, r);
    lim_.apply(cmd, cmd, 0.0, applied);
  }
  /// The controller's continuous-form derivative.
  /// @param t       time
  /// @param c       the controller state
  /// @param y       measurement
  /// @param r       reference
  /// @param applied the input applied
  /// @param dc      receives dc/dt; throws only what the controller's derivative() throws
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& applied, DC& dc) const {
    ctrl_.derivative(t, c, y, r, applied, dc);
  }
  /// @return true when the limits have a finite rate limit on some channel (always false for
  ///         limits without rate limits); never throws
  bool rate_limited() const {
    if constexpr (Limits::has_rate_limit) return lim_.rate_limited();
    else return false;
  }

 private:
  static bool finite_reference(const Reference& r) {
    if constexpr (detail::is_eigen_v<Reference>) return validate::all_finite(r);
    else return std::isfinite(static_cast<double>(r));
  }
  Input zero_input() const { return Input::Zero(nu == Eigen::Dynamic ? u_.size() : nu); }

  Controller ctrl_;
  Limits lim_;
  Input u_ = Input::Zero(nu == Eigen::Dynamic ? 0 : nu);
  Input cmd_ = Input::Zero(nu == Eigen::Dynamic ? 0 : nu);
  double t_last_ = 0.0;
  bool started_ = false, first_ = true;
  long rejected_ = 0, samples_ = 0;
  StepStatus status_ = StepStatus::ok;
};

/// `auto loop = dobc::make_loop(controller[, limits]);`
/// @param c the controller
/// @param l the actuator limits (NoLimits by default)
/// @return Loop<Controller, Limits>(c, l); throws only what moving c and l throws
template <class Controller, class Limits = NoLimits>
Loop<Controller, Limits> make_loop(Controller c, Limits l = Limits()) {
  return Loop<Controller, Limits>(std::move(c), std::move(l));
}

}  // namespace dobc
