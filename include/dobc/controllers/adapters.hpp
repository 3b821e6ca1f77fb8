#pragma once
/// @file
/// Two small controller adapters of the controller concept (controllers/controller.hpp):
///
/// - dobc::OnChannel<C, I, Measurement, IApplied>: runs a single-measurement controller C on
///   channel I of a wider measurement vector (the speed loop of Chapter 13 reads ω out of
///   [id, iq, ω]), so that it can sit in a dobc::Cascade with an inner controller reading the
///   whole vector. With IApplied >= 0 (a single-input C) C is told that the input applied over
///   the last interval is the measured channel IApplied instead of what it commanded: the outer
///   loop of a cascade whose inner loop's output is measured (the flow of the Chapter 10 tank,
///   which the valve limits, feeds the level DOB and DMC; Figure 10.4 "flow measurement");
/// - dobc::Clamped<C>: limits C's command elementwise to [lo, hi] inside the controller (the
///   current reference limit |iq*| <= i_max of a speed loop). The clamped value is the
///   controller's output, so a dobc::Cascade passes it back as the "applied" input of the outer
///   controller: a composite law's observer is fed the limited reference.
///
/// - dobc::InputCopies<C, J...>: fans C's inputs out to a plant whose input holds one copy per
///   (output, input) pair, entry k = u(J_k) (the ball mill of Chapter 11, whose dead times
///   differ per pair: each copy gets its own dead time through the runner's input_delay; see
///   plants/ball_mill.hpp). C is told the applied input from the first copy of each channel.
///   Sampled form only.
///
/// OnChannel and Clamped have the sampled and the continuous form of C; all three allocate
/// nothing in update() and never throw there. Each runs in C's scalar (`Scalar`: a float C
/// makes a float adapter; OnChannel's Measurement must have that scalar too; docs/precision.md).
///
/// Run-time contract (docs/design.md): the three forward C's status() (detail::status_of),
/// snapshot (Snapshot / snapshot() / save() / restore(): C's checkpoint and the wrapper's held
/// output) and check_sample_time(Ts). A sample C rejects, or whose command is not finite, is
/// rejected by the wrapper: its previous output is returned unchanged and status() says why.
/// (C rolls its own state back when it rejects; a C without status() that returns a
/// non-finite command is not rolled back by the wrapper.) OnChannel with a run-time-sized
/// measurement rejects a y without the channels I (and IApplied) with rejected_size, C not
/// called.
#include <array>
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// Controller C on channel I of the measurement vector `Measurement_` (file comment).
template <class C, int I, class Measurement_, int IApplied = -1>
class OnChannel {
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Measurement = Measurement_;
  using Reference = typename C::Reference;
  using State = typename C::State;
  using InnerMeasurement = typename C::Measurement;
  using Scalar = typename Input::Scalar;  ///< C's run-time scalar (float: a float C)
  static_assert(std::is_same<typename Measurement::Scalar, typename InnerMeasurement::Scalar>::value,
                "dobc::OnChannel: the Measurement must have the scalar of C's measurement");
  static_assert(I >= 0 && (Measurement::RowsAtCompileTime == Eigen::Dynamic ||
                           I < Measurement::RowsAtCompileTime),
                "dobc::OnChannel: the channel index I must be a channel of the Measurement");
  static_assert(InnerMeasurement::RowsAtCompileTime == 1,
                "dobc::OnChannel: C must read a single measured channel");
  static_assert(IApplied < 0 || ((Measurement::RowsAtCompileTime == Eigen::Dynamic ||
                                  IApplied < Measurement::RowsAtCompileTime) &&
                                 Input::RowsAtCompileTime == 1),
                "dobc::OnChannel: IApplied must be a channel of the Measurement, and C must have "
                "a single input");

  /// @param c the single-measurement controller
  /// @throws only what moving `c` throws
  explicit OnChannel(C c) : c_(std::move(c)) {}

  /// Starts C.
  /// @param t0     start time
  /// @param u_prev input applied before t0
  /// @throws whatever C::start throws
  void start(double t0, const Input& u_prev) {
    c_.start(t0, u_prev);
    u_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample of C with the measurement y(I). Rejected (the previous command returned,
  /// status() says why): C rejected it, C's command is not finite, or a run-time-sized y
  /// lacks channel I or IApplied (rejected_size, C not called).
  /// @param t         sample time
  /// @param dt        time since the previous sample
  /// @param y         the whole measurement (C reads channel I)
  /// @param r         reference
  /// @param u_applied input applied over the last interval (replaced by y(IApplied) when
  ///                  IApplied >= 0)
  /// @return C's command; never throws (noexcept), allocates nothing (run-time sizes: after
  ///         start())
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    if constexpr (Measurement::RowsAtCompileTime == Eigen::Dynamic) {
      if (y.size() <= I || (IApplied >= 0 && y.size() <= IApplied)) {
        status_ = StepStatus::rejected_size;
        return u_;
      }
    }
    yc_(0) = y(I);
    if constexpr (IApplied >= 0) {
      ua_(0) = y(IApplied);
      return commit(c_.update(t, dt, yc_, r, ua_));
    } else {
      return commit(c_.update(t, dt, yc_, r, u_applied));
    }
  }
  /// @return the status of the newest update(): C's, rejected_nonfinite (C's command not
  ///         finite) or rejected_size; ok before the first; never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: C's checkpoint, the held command and the status.
  struct Snapshot {
    detail::Checkpoint<C> inner;  ///< C's run-time state
    Input u;                      ///< the held command
    StepStatus status;            ///< status()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{detail::Checkpoint<C>(c_), u_, status_}; }
  /// @param s receives the run-time state (from snapshot()); never throws
  void save(Snapshot& s) const noexcept {
    s.inner.save(c_);
    s.u = u_;
    s.status = status_;
  }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    s.inner.restore(c_);
    u_ = s.u;
    status_ = s.status;
  }
  /// Checks C's sample time against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts"
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(c_, Ts, "the controller of dobc::OnChannel");
  }
  /// @return C's state; throws only what C::state throws
  State state() const { return c_.state(); }
  /// Writes back C's state (continuous form) with the measurement y(I).
  /// @param t time
  /// @param c the state
  /// @param y the whole measurement
  /// @throws whatever C::set_state throws
  void set_state(double t, const State& c, const Measurement& y) {
    c_.set_state(t, c, pick(y));
  }
  /// C's continuous-form output with the measurement y(I).
  /// @param t time
  /// @param c the state
  /// @param y the whole measurement
  /// @param r reference
  /// @return C::output(t, c, y(I), r); throws only what it throws
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    return c_.output(t, c, pick(y), r);
  }
  /// C's continuous-form derivative with the measurement y(I).
  /// @param t  time
  /// @param c  the state
  /// @param y  the whole measurement
  /// @param r  reference
  /// @param u  input applied
  /// @param dc receives dc/dt; throws only what C::derivative throws
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    if constexpr (IApplied >= 0) c_.derivative(t, c, pick(y), r, Input(y(IApplied)), dc);
    else c_.derivative(t, c, pick(y), r, u, dc);
  }
  /// @return C; never throws
  C& inner() { return c_; }
  /// @return C; never throws
  const C& inner() const { return c_; }

 private:
  static InnerMeasurement pick(const Measurement& y) { return InnerMeasurement(y(I)); }
  const Input& commit(const Input& cmd) noexcept {
    StepStatus st = detail::status_of(c_);
    if (st == StepStatus::ok && !validate::all_finite(cmd)) st = StepStatus::rejected_nonfinite;
    status_ = st;
    if (st == StepStatus::ok) u_ = cmd;
    return u_;
  }
  C c_;
  InnerMeasurement yc_ = InnerMeasurement::Zero();
  Input ua_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 1 : Input::RowsAtCompileTime);
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  StepStatus status_ = StepStatus::ok;
};
/// `dobc::on_channel<I, Measurement>(c)`.
/// @param c the single-measurement controller
/// @return the adapter; throws only what moving `c` throws
template <int I, class Measurement, class C>
OnChannel<C, I, Measurement> on_channel(C c) {
  return OnChannel<C, I, Measurement>(std::move(c));
}
/// `dobc::on_channel_measured_input<I, IApplied, Measurement>(c)`: C reads channel I and is told
/// that the applied input was the measured channel IApplied.
/// @param c the single-measurement, single-input controller
/// @return the adapter; throws only what moving `c` throws
template <int I, int IApplied, class Measurement, class C>
OnChannel<C, I, Measurement, IApplied> on_channel_measured_input(C c) {
  return OnChannel<C, I, Measurement, IApplied>(std::move(c));
}

/// C with its command clamped elementwise to [lo, hi] (file comment).
template <class C>
class Clamped {
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Scalar = typename Input::Scalar;  ///< C's run-time scalar
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using State = typename C::State;

  /// The same bounds on every channel.
  /// @param c  the controller
  /// @param lo the lower bound of every channel (may be -inf)
  /// @param hi the upper bound of every channel (may be +inf), >= lo
  /// @throws dobc::invalid_argument naming "lo" (NaN) or "hi" (NaN, or hi < lo)
  Clamped(C c, double lo, double hi) : c_(std::move(c)), lo_(lo), hi_(hi) {
    validate::require(!std::isnan(lo), "lo", "must not be NaN");
    validate::require(!std::isnan(hi) && hi >= lo, "hi", "must be >= lo");
  }
  /// Starts C and sizes the held command (so that update() allocates nothing at any size).
  /// @param t0     start time
  /// @param u_prev input applied before t0
  /// @throws whatever C::start throws
  void start(double t0, const Input& u_prev) {
    c_.start(t0, u_prev);
    u_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample of C, its command clamped to [lo, hi]. Rejected (the previous clamped
  /// command returned, status() says why): C rejected it, or C's command is not finite.
  /// @param t         sample time
  /// @param dt        time since the previous sample
  /// @param y         measurement
  /// @param r         reference
  /// @param u_applied input applied over the last interval (passed to C as it is)
  /// @return the clamped command, valid until the next update(); never throws (noexcept);
  ///         allocates nothing (the held command was sized by start())
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    const Input& cmd = c_.update(t, dt, y, r, u_applied);
    StepStatus st = detail::status_of(c_);
    if (st == StepStatus::ok && !validate::all_finite(cmd)) st = StepStatus::rejected_nonfinite;
    status_ = st;
    if (st != StepStatus::ok) return u_;
    u_ = cmd;
    clamp(u_);
    return u_;
  }
  /// @return the status of the newest update(): C's, or rejected_nonfinite (C's command not
  ///         finite); ok before the first; never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: C's checkpoint, the held clamped command and the status.
  struct Snapshot {
    detail::Checkpoint<C> inner;  ///< C's run-time state
    Input u;                      ///< the held clamped command
    StepStatus status;            ///< status()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{detail::Checkpoint<C>(c_), u_, status_}; }
  /// @param s receives the run-time state (from snapshot()); never throws
  void save(Snapshot& s) const noexcept {
    s.inner.save(c_);
    s.u = u_;
    s.status = status_;
  }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    s.inner.restore(c_);
    u_ = s.u;
    status_ = s.status;
  }
  /// Checks C's sample time against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts"
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(c_, Ts, "the controller of dobc::Clamped");
  }
  /// @return C's state; throws only what C::state throws
  State state() const { return c_.state(); }
  /// Writes back C's state (continuous form).
  /// @param t time
  /// @param c the state
  /// @param y measurement
  /// @throws whatever C::set_state throws
  void set_state(double t, const State& c, const Measurement& y) { c_.set_state(t, c, y); }
  /// C's continuous-form output, clamped to [lo, hi].
  /// @param t time
  /// @param c the state
  /// @param y measurement
  /// @param r reference
  /// @return the clamped command; throws only what C::output throws
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    Input u = c_.output(t, c, y, r);
    clamp(u);
    return u;
  }
  /// C's continuous-form derivative (u passed to C as it is).
  /// @param t  time
  /// @param c  the state
  /// @param y  measurement
  /// @param r  reference
  /// @param u  input applied
  /// @param dc receives dc/dt; throws only what C::derivative throws
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    c_.derivative(t, c, y, r, u, dc);
  }
  /// @return the lower bound; never throws
  double lo() const { return lo_; }
  /// @return the upper bound; never throws
  double hi() const { return hi_; }
  /// @return C; never throws
  C& inner() { return c_; }
  /// @return C; never throws
  const C& inner() const { return c_; }

 private:
  void clamp(Input& u) const noexcept {
    for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = u(i) < lo_s_ ? lo_s_ : (u(i) > hi_s_ ? hi_s_ : u(i));
  }
  C c_;
  double lo_, hi_;
  // the bounds in the command's scalar (float: rounded once; the clamp compares in float)
  typename Input::Scalar lo_s_ = static_cast<typename Input::Scalar>(lo_),
                         hi_s_ = static_cast<typename Input::Scalar>(hi_);
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  StepStatus status_ = StepStatus::ok;
};
/// `dobc::clamped(c, lo, hi)`.
/// @param c  the controller
/// @param lo the lower bound of every channel (may be -inf)
/// @param hi the upper bound of every channel (may be +inf), >= lo
/// @return the adapter
/// @throws dobc::invalid_argument naming "lo" (NaN) or "hi" (NaN, or hi < lo)
template <class C>
Clamped<C> clamped(C c, double lo, double hi) {
  return Clamped<C>(std::move(c), lo, hi);
}

/// C with its inputs fanned out to copies, entry k of the plant input = u(J_k) (file comment).
/// Sampled form only (update()); C must have fixed-size inputs.
template <class C, int... J>
class InputCopies {
 public:
  static constexpr int nc = C::nc;
  using Inner = typename C::Input;
  using Input = Eigen::Matrix<typename Inner::Scalar, static_cast<int>(sizeof...(J)), 1>;
  using Scalar = typename Inner::Scalar;  ///< C's run-time scalar
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using State = typename C::State;
  static constexpr int nu_inner = Inner::RowsAtCompileTime;
  static_assert(nu_inner != Eigen::Dynamic && nu_inner >= 1,
                "dobc::InputCopies: C must have a fixed-size input");
  static_assert(((J >= 0 && J < nu_inner) && ...),
                "dobc::InputCopies: every J must be an input channel of C");

  /// @param c the controller
  /// @throws dobc::invalid_argument naming "J" (an input channel of C without a copy)
  explicit InputCopies(C c) : c_(std::move(c)) {
    first_.fill(-1);
    int k = 0;
    ((first_[J] = first_[J] < 0 ? k : first_[J], ++k), ...);
    for (int j = 0; j < nu_inner; ++j)
      validate::require(first_[j] >= 0, "J", "every input channel of C needs a copy");
  }
  /// Starts C with the first copy of each channel.
  /// @param t0     start time
  /// @param u_prev the copies applied before t0
  /// @throws whatever C::start throws
  void start(double t0, const Input& u_prev) {
    c_.start(t0, pick(u_prev));
    out_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample of C; the applied input it is told is the first copy of each channel.
  /// Rejected (the previous copies returned, status() says why): C rejected it, or C's
  /// command is not finite.
  /// @param t         sample time
  /// @param dt        time since the previous sample
  /// @param y         measurement
  /// @param r         reference
  /// @param u_applied the copies applied over the last interval
  /// @return the copies of C's command; never throws (noexcept), allocates nothing
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    ua_ = pick(u_applied);
    const Inner& cmd = c_.update(t, dt, y, r, ua_);
    StepStatus st = detail::status_of(c_);
    if (st == StepStatus::ok && !validate::all_finite(cmd)) st = StepStatus::rejected_nonfinite;
    status_ = st;
    if (st == StepStatus::ok) fan(cmd);
    return out_;
  }
  /// @return the status of the newest update(): C's, or rejected_nonfinite (C's command not
  ///         finite); ok before the first; never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: C's checkpoint, the held copies and the status.
  struct Snapshot {
    detail::Checkpoint<C> inner;  ///< C's run-time state
    Input out;                    ///< the held copies
    StepStatus status;            ///< status()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{detail::Checkpoint<C>(c_), out_, status_}; }
  /// @param s receives the run-time state (from snapshot()); never throws
  void save(Snapshot& s) const noexcept {
    s.inner.save(c_);
    s.out = out_;
    s.status = status_;
  }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    s.inner.restore(c_);
    out_ = s.out;
    status_ = s.status;
  }
  /// Checks C's sample time against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts"
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(c_, Ts, "the controller of dobc::InputCopies");
  }
  /// @return C's state; throws only what C::state throws
  State state() const { return c_.state(); }
  /// @return C's rejected samples; never throws
  long rejected_samples() const { return c_.rejected_samples(); }
  /// @return C; never throws
  C& inner() { return c_; }
  /// @return C; never throws
  const C& inner() const { return c_; }

 private:
  Inner pick(const Input& u) const {
    Inner v;
    for (int j = 0; j < nu_inner; ++j) v(j) = u(first_[j]);
    return v;
  }
  void fan(const Inner& u) {
    int k = 0;
    ((out_(k++) = u(J)), ...);
  }
  C c_;
  std::array<int, nu_inner> first_{};
  Inner ua_ = Inner::Zero();
  Input out_ = Input::Zero();
  StepStatus status_ = StepStatus::ok;
};
/// `dobc::input_copies<0, 0, 1, 1>(c)`: plant input (u1, u1, u2, u2).
/// @param c the controller
/// @return the adapter; throws only what moving `c` throws
template <int... J, class C>
InputCopies<C, J...> input_copies(C c) {
  return InputCopies<C, J...>(std::move(c));
}

}  // namespace dobc
