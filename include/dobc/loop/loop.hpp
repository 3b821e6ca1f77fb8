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
/// Rejected samples (docs/design.md, "The run-time contract"): a sample whose time, measurement
/// or reference is not finite, or whose time does not advance by a finite dt > 0 (two finite
/// times whose difference overflows included), is rejected before it reaches the controller. A
/// sample the controller rejects (an observer's wrong sample time, wrong sizes, a non-finite
/// command: `status()` of the controller) is rejected too. In every case the loop holds the
/// last applied input, every state of the controller and its observers is as it was, the
/// loop's clock (the time of the last accepted sample) does not move, and `status()` /
/// `rejected_samples()` report it. The next good sample then brings dt = m Ts, which the
/// discretised components take as m steps (core/status.hpp).
///
/// Sample time: `start(t0, u_prev, Ts)` checks every component's sample time against Ts
/// (throws naming "Ts": an observer constructed with Ts = 0 or for another Ts), as
/// sim::Simulation::run_sampled does.
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/actuator.hpp"

namespace dobc {

namespace detail {
/// Whether a controller offers update_inlined(t, dt, y, r, u) (dobc::Dobc: its update(),
/// always inlined; the loop calls it).
template <class C, class = void>
struct has_update_inlined : std::false_type {};
template <class C>
struct has_update_inlined<
    C, std::void_t<decltype(std::declval<C&>().update_inlined(
           0.0, 0.0, std::declval<const typename C::Measurement&>(),
           std::declval<const typename C::Reference&>(),
           std::declval<const typename C::Input&>()))>> : std::true_type {};
/// Whether a controller promises a finite command whenever its status() is ok (`static
/// constexpr bool finite_command = true`: dobc::Dobc checks its command before it accepts a
/// sample); the loop then does not check it again.
template <class C, class = void>
struct has_finite_command : std::false_type {};
template <class C>
struct has_finite_command<C, std::void_t<decltype(C::finite_command)>>
    : std::bool_constant<C::finite_command> {};
}  // namespace detail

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
    t0_ = t0;
    started_ = true;
    first_ = true;
    indexed_ = false;
    k_last_ = 0;
    ts_ = 0.0;
    rejected_ = 0;
    samples_ = 0;
    status_ = StepStatus::ok;
  }
  /// Begins operation at t0 at the sample time Ts: first checks that every component of the
  /// controller runs at Ts (detail::check_sample_time_of: an observer discretised for another
  /// Ts, or constructed with Ts = 0, is a named error), then start(t0, u_prev).
  /// @param t0     start time
  /// @param u_prev input applied before t0
  /// @param Ts     the sample time the loop will be updated at
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, or a component's sample
  ///         time is not Ts), "t0" or "u_prev" (not finite)
  void start(double t0, const Input& u_prev, double Ts) {
    validate::positive(Ts, "Ts");
    detail::check_sample_time_of(ctrl_, Ts, "the controller");
    start(t0, u_prev);
    ts_ = Ts;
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
    // first: a first use without start() must not start from a non-finite time
    if (DOBC_UNLIKELY(!std::isfinite(t))) return reject(StepStatus::rejected_nonfinite);
    if (DOBC_UNLIKELY(!started_)) {
      // first use without start(): begin here with u_prev = 0 (t is finite: no validation can
      // fail); a run-time-sized input has no known size before start(t0, u_prev): rejected
      if constexpr (nu == Eigen::Dynamic) return reject(StepStatus::rejected_size);
      u_ = zero_input();
      cmd_ = u_;
      ctrl_.start(t, u_);
      t_last_ = t;
      t0_ = t;
      started_ = true;
      first_ = true;
      indexed_ = false;
      ts_ = 0.0;
    }
    if (DOBC_UNLIKELY(indexed_)) {  // after update_sample(): the clock is t0 + k Ts (formed here, once)
      t_last_ = time();
      indexed_ = false;
    }
    const double dt = first_ ? 0.0 : t - t_last_;
    // dt finite and > 0 (two finite times can differ by +Inf), finite data
    if (DOBC_UNLIKELY(!(first_ || (std::isfinite(dt) && dt > 0.0)) ||
                      !validate::all_finite(y) || !finite_reference(r)))
      return reject(StepStatus::rejected_nonfinite);
    if (DOBC_UNLIKELY(!run_sample(t, dt, y, r))) return u_;
    t_last_ = t;
    return u_;
  }

  /// Sample number k of a loop started with start(t0, u_prev, Ts): the sample at
  /// t = t0 + k Ts, with the measurement y and the reference r. What update(t, y, r) does at
  /// that t, with the loop's clock kept as the sample number: dt = (k - k_prev) Ts (exactly Ts
  /// for consecutive samples, k_prev the last accepted one), and t formed only where it is
  /// used (a controller that ignores t, as the ADRC law does, costs no time arithmetic). A
  /// float loop then does no double arithmetic per sample (docs/embedded.md: on a Cortex-M4F
  /// with its single-precision FPU, double arithmetic is emulated). Rejected like update():
  /// `rejected_sample_time` when the loop was not started with a Ts, `rejected_nonfinite` when
  /// k does not advance (k <= k_prev, or k < 0 on the first sample) or y or r is not finite.
  /// After a rejected sample the next good one brings dt = m Ts (the catch-up rule). Drive a
  /// loop with update_sample() or with update() between two start()s; update(t, ...) after
  /// update_sample() continues from t0 + k_prev Ts.
  /// @param k sample number since start() (t = t0 + k Ts)
  /// @param y measurement
  /// @param r reference
  /// @return the applied input u_k (after the limits; the held one for a rejected sample),
  ///         valid until the next update; never throws (noexcept)
  const Input& update_sample(long k, const Measurement& y, const Reference& r) noexcept {
    // (Ts > 0 tested on its bits: no double compare)
    if (DOBC_UNLIKELY(!started_ || !detail::positive_bits(ts_) || (!first_ && !indexed_)))
      return reject(StepStatus::rejected_sample_time);
    const long m = first_ ? 0 : k - k_last_;
    if (DOBC_UNLIKELY(!(first_ ? k >= 0 : m > 0) || !validate::all_finite(y) ||
                      !finite_reference(r)))
      return reject(StepStatus::rejected_nonfinite);
    // dt: 0 (first), Ts (the next sample: no arithmetic) or m Ts (after rejected samples)
    const double dt = first_ ? 0.0 : (m == 1 ? ts_ : static_cast<double>(m) * ts_);
    if (DOBC_UNLIKELY(!run_sample(t0_ + static_cast<double>(k) * ts_, dt, y, r))) return u_;
    k_last_ = k;
    indexed_ = true;
    return u_;
  }
  /// The time of the newest accepted sample (the loop's clock; t0 before the first): the t of
  /// the last accepted update(), or t0 + k Ts of the last accepted update_sample() (formed
  /// here, on request).
  /// @return the clock; never throws
  double time() const noexcept {
    return indexed_ ? t0_ + static_cast<double>(k_last_) * ts_ : t_last_;
  }
  /// @return the Ts given to start(t0, u_prev, Ts) (0: started without one); never throws
  double sample_time() const noexcept { return ts_; }

  /// The controller's command at the newest sample (before the limits).
  /// @return the unlimited command; never throws
  const Input& command() const { return cmd_; }
  /// The input applied at the newest sample (after the limits).
  /// @return the applied input; never throws
  const Input& applied() const { return u_; }
  /// Status of the newest sample; `rejected_samples()` counts the rejected ones since start.
  /// @return StepStatus::ok, or why the newest sample was rejected (rejected_nonfinite,
  ///         rejected_sample_time, rejected_size: the loop's own checks or the controller's
  ///         status()); never throws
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
  /// @param applied receives the saturated command (of the command's size); throws only what
  ///                the controller's output() throws
  /// With run-time sizes the controller's in-place output(t, c, y, r, cmd) is used where it
  /// has one (detail::has_control_output_into: Dobc, StateFeedback): no allocation when cmd
  /// and applied are pre-sized.
  void output(double t, const State& c, const Measurement& y, const Reference& r, Input& cmd,
              Input& applied) const {
    if constexpr (detail::has_control_output_into<Controller>::value &&
                  detail::any_runtime_sized<Input, State, Measurement, Reference>())
      ctrl_.output(t, c, y, r, cmd);
    else
      cmd = ctrl_.output(t, c, y, r);
    if constexpr (nu == Eigen::Dynamic)
      if (applied.size() != cmd.size()) applied.resize(cmd.size());  // limits write entries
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
  /// The run-time state of the loop: the controller's, the applied input and command, the
  /// clock and the counters (one-level rollback, allocation-free into a snapshot from
  /// snapshot(); sim::Simulation starts every run from the one taken at its first run).
  struct Snapshot {
    detail::snapshot_t<Controller> ctrl;
    Input u, cmd;
    double t_last, t0, ts;
    long k_last;
    bool indexed;
    bool started, first;
    long rejected, samples;
    StepStatus status;
  };
  /// @return the run-time state; may allocate (run-time sizes)
  Snapshot snapshot() const {
    return Snapshot{detail::take_snapshot(ctrl_), u_, cmd_, t_last_, t0_, ts_, k_last_,
                    indexed_, started_, first_, rejected_, samples_, status_};
  }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    detail::save_snapshot(ctrl_, s.ctrl);
    s.u = u_;
    s.cmd = cmd_;
    s.t_last = t_last_;
    s.t0 = t0_;
    s.ts = ts_;
    s.k_last = k_last_;
    s.indexed = indexed_;
    s.started = started_;
    s.first = first_;
    s.rejected = rejected_;
    s.samples = samples_;
    s.status = status_;
  }
  /// @param s the saved run-time state; never throws
  void restore(const Snapshot& s) noexcept {
    detail::restore_snapshot(ctrl_, s.ctrl);
    u_ = s.u;
    cmd_ = s.cmd;
    t_last_ = s.t_last;
    t0_ = s.t0;
    ts_ = s.ts;
    k_last_ = s.k_last;
    indexed_ = s.indexed;
    started_ = s.started;
    first_ = s.first;
    rejected_ = s.rejected;
    samples_ = s.samples;
    status_ = s.status;
  }

  /// @return true when the limits have a finite rate limit on some channel (always false for
  ///         limits without rate limits); never throws
  bool rate_limited() const {
    if constexpr (Limits::has_rate_limit) return lim_.rate_limited();
    else return false;
  }

 private:
  const Input& reject(StepStatus st) noexcept {
    status_ = st;
    ++rejected_;
    return u_;
  }
  // The controller, the checks of its command and the limits of one sample whose time, dt
  // and data the caller checked (update(), update_sample()): true when accepted (u_ is the
  // new applied input); false when rejected (reject() called, every state as it was). The
  // caller then moves its clock.
  // The controller's update_inlined() where it has one (dobc::Dobc): its command is then
  // used from registers, not read back from memory (docs/benchmarks.md, issue 29 (a)); and
  // for update_sample() the clock arithmetic that the law does not use (t = t0 + k Ts for the
  // ADRC law) disappears.
  DOBC_ALWAYS_INLINE bool run_sample(double t, double dt, const Measurement& y,
                                     const Reference& r) noexcept {
    const Input* cmd_p;  // (no lambda here: GCC at -Os need not inline it)
    if constexpr (detail::has_update_inlined<Controller>::value)
      cmd_p = &ctrl_.update_inlined(t, dt, y, r, u_);
    else
      cmd_p = &ctrl_.update(t, dt, y, r, u_);
    const Input& cmd = *cmd_p;
    // the controller rejected the sample (its states as they were), or, for a controller
    // without status(), a non-finite command (one that promises a finite command with its
    // status ok is not checked again: detail::has_finite_command)
    const StepStatus st = detail::status_of(ctrl_);
    if (DOBC_UNLIKELY(st != StepStatus::ok)) {
      reject(st);
      return false;
    }
    if constexpr (!detail::has_finite_command<Controller>::value) {
      if (!validate::all_finite(cmd)) {
        reject(StepStatus::rejected_nonfinite);
        return false;
      }
    }
    cmd_ = cmd;
    lim_.apply(cmd_, u_, dt, u_);
    first_ = false;
    ++samples_;
    status_ = StepStatus::ok;
    return true;
  }
  static bool finite_reference(const Reference& r) {
    if constexpr (detail::is_eigen_v<Reference>) return validate::all_finite(r);
    else if constexpr (std::is_floating_point_v<Reference>) return std::isfinite(r);  // (no cast)
    else return std::isfinite(static_cast<double>(r));
  }
  Input zero_input() const { return Input::Zero(nu == Eigen::Dynamic ? u_.size() : nu); }

  Controller ctrl_;
  Limits lim_;
  Input u_ = Input::Zero(nu == Eigen::Dynamic ? 0 : nu);
  Input cmd_ = Input::Zero(nu == Eigen::Dynamic ? 0 : nu);
  double t_last_ = 0.0;
  double t0_ = 0.0, ts_ = 0.0;  // start()'s t0 and Ts (update_sample: t = t0 + k Ts)
  long k_last_ = 0;             // the last accepted sample number of update_sample()
  bool indexed_ = false;        // the clock is t0 + k_last_ Ts (update_sample), not t_last_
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

namespace detail {
/// The double form of a reference type: a double vector of its size, or double.
template <class R, bool = is_eigen_v<R>>
struct DoubleReferenceOf {
  using type = double;
};
template <class R>
struct DoubleReferenceOf<R, true> {
  using type = Eigen::Matrix<double, R::RowsAtCompileTime, 1>;
};
}  // namespace detail

/// A loop of another run-time scalar (a float Loop) seen from double: update(t, y, r) rounds
/// y and r to the loop's scalar, runs the loop, and returns its applied input in double (what
/// a target's ADC and PWM boundary does). The simulator, which is double, drives a float loop
/// through it (sampled mode only): `sim::simulate(plant, double_boundary(loop), d, r)`;
/// `inner()` is the float loop. The sampled-mode interface of dobc::Loop; allocation-free
/// for fixed sizes; update() never throws.
template <class InnerLoop>
class DoubleBoundary {
 public:
  using Inner = InnerLoop;
  using Scalar = typename Inner::Input::Scalar;  ///< the loop's run-time scalar
  using Input = Eigen::Matrix<double, Inner::Input::RowsAtCompileTime, 1>;
  using Measurement = Eigen::Matrix<double, Inner::Measurement::RowsAtCompileTime, 1>;
  using Reference = typename detail::DoubleReferenceOf<typename Inner::Reference>::type;
  using State = Eigen::Matrix<double, 0, 1>;  ///< (no continuous form)
  static constexpr int nc = 0;

  /// @param loop the loop of another scalar (moved in)
  explicit DoubleBoundary(Inner loop) : loop_(std::move(loop)) {}
  /// Loop::start(t0, u_prev, Ts) of the inner loop with u_prev rounded to its scalar.
  /// @throws as Loop::start (naming "t0", "u_prev" or "Ts")
  void start(double t0, const Input& u_prev, double Ts) {
    validate::finite(u_prev, "u_prev");
    loop_.start(t0, u_prev.template cast<Scalar>().eval(), Ts);
    u_ = u_prev;
    cmd_ = u_prev;
  }
  /// Loop::start(t0, u_prev) of the inner loop.
  /// @throws as Loop::start (naming "t0" or "u_prev")
  void start(double t0, const Input& u_prev) {
    validate::finite(u_prev, "u_prev");
    loop_.start(t0, u_prev.template cast<Scalar>().eval());
    u_ = u_prev;
    cmd_ = u_prev;
  }
  /// Loop::update with y and r rounded to the loop's scalar.
  /// @return the applied input in double; never throws
  const Input& update(double t, const Measurement& y, const Reference& r) noexcept {
    ys_ = y.template cast<Scalar>();
    if constexpr (detail::is_eigen_v<Reference>) rs_ = r.template cast<Scalar>();
    else rs_ = static_cast<Scalar>(r);
    u_ = loop_.update(t, ys_, rs_).template cast<double>();
    cmd_ = loop_.command().template cast<double>();
    return u_;
  }
  /// @return the inner loop's command (before the limits), in double; never throws
  const Input& command() const { return cmd_; }
  /// @return the inner loop's applied input, in double; never throws
  const Input& applied() const { return u_; }
  /// @return the inner loop's status; never throws
  StepStatus status() const { return loop_.status(); }
  /// @return the inner loop's rejected samples; never throws
  long rejected_samples() const { return loop_.rejected_samples(); }
  /// @return the inner loop's samples; never throws
  long samples() const { return loop_.samples(); }
  /// @return whether the inner loop's limits have a rate limit; never throws
  bool rate_limited() const { return loop_.rate_limited(); }
  /// @return the loop of the other scalar; never throws
  Inner& inner() { return loop_; }
  /// @return the loop of the other scalar; never throws
  const Inner& inner() const { return loop_; }
  /// @return the inner loop's controller; never throws
  decltype(auto) controller() const { return loop_.controller(); }
  /// @return the empty state (no continuous form); never throws
  State state() const { return State(); }
  /// The inner loop's snapshot and the double copies of its input (the contract's rollback).
  struct Snapshot {
    detail::snapshot_t<Inner> loop;
    Input u, cmd;
  };
  /// @return a snapshot (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{detail::take_snapshot(loop_), u_, cmd_}; }
  /// @param s receives the state (from snapshot(): no allocation); never throws
  void save(Snapshot& s) const noexcept {
    detail::save_snapshot(loop_, s.loop);
    s.u = u_;
    s.cmd = cmd_;
  }
  /// @param s the state to return to; never throws
  void restore(const Snapshot& s) noexcept {
    detail::restore_snapshot(loop_, s.loop);
    u_ = s.u;
    cmd_ = s.cmd;
  }

 private:
  Inner loop_;
  typename Inner::Measurement ys_ = Inner::Measurement::Zero(
      Inner::Measurement::RowsAtCompileTime == Eigen::Dynamic ? 0 : Inner::Measurement::RowsAtCompileTime);
  typename Inner::Reference rs_{};
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  Input cmd_ = u_;
};

/// A float (or other-scalar) loop behind a double boundary (DoubleBoundary).
/// @param loop the loop
/// @return the wrapped loop; never throws (beyond what moving the loop throws)
template <class InnerLoop>
DoubleBoundary<InnerLoop> double_boundary(InnerLoop loop) {
  return DoubleBoundary<InnerLoop>(std::move(loop));
}

}  // namespace dobc
