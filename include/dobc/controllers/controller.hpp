#pragma once
/// @file
/// The controller concept of dobc and the adapters every controller family builds on.
///
/// A controller is a small system, like an observer: it may own state c (integral action,
/// sliding-surface integrals, move histories, the observers of a composite law) and has
///
/// - a **sampled form**, what runs on a target, called once per sample by dobc::Loop:
///   @code
///   void  start(double t0, const Input& u_prev);   // begin at t0; u_prev was applied before t0
///   const Input& update(double t, double dt, const Measurement& y, const Reference& r,
///                       const Input& u_applied) noexcept;   // the command, held inside
///   @endcode
///   `dt` is the time since the previous sample (0 on the first sample after start(): nothing
///   has elapsed, no state advances) and `u_applied` the input that was really applied over
///   that interval, after the actuator limits (anti-windup, and what composite controllers
///   feed their observers). update() never allocates and never throws. It accepts the sample
///   whole or rejects it whole (docs/design.md, "The run-time contract"): a rejected sample
///   leaves every state as it was, returns the previous command and says why in
///   `StepStatus status() const noexcept`; `Snapshot` / `snapshot()` / `save()` / `restore()`
///   give a one-level rollback; `check_sample_time(Ts)` checks the components' sample times.
/// - a **continuous form**, integrated by the runner together with the plant:
///   @code
///   static constexpr int nc;  using State = Eigen::Matrix<double, nc, 1>;
///   State state() const;                                        // c now
///   void  set_state(double t, const State& c, const Measurement& y);   // write-back
///   Input output(double t, const State& c, const Measurement& y, const Reference& r) const;
///   void  derivative(double t, const State& c, const Measurement& y, const Reference& r,
///                    const Input& u_applied, State& dc) const;
///   @endcode
///
/// A pure law is the stateless special case: dobc::law() adapts any callable
/// `f(t, y, r)` (and, for SISO loops, `f(t, double y, double r)` returning `double`).
///
/// Multi-rate: dobc::Decimated runs a controller at every n-th sample of the loop; dobc::Cascade
/// feeds an outer controller's output to an inner controller as its reference (Chapters 10, 13).
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// The empty controller state.
using NoState = Eigen::Matrix<double, 0, 1>;

namespace detail {
template <class T>
struct dependent_false : std::false_type {};

/// The reference as the type R wants it (a double from a 1-vector, a vector from a double).
template <class R, class T>
R as_reference(const T& r) {
  if constexpr (std::is_arithmetic_v<R>) {
    if constexpr (is_eigen_v<T>) return static_cast<R>(r(0));
    else return static_cast<R>(r);
  } else {
    return to_vector<R>(r);
  }
}

/// Copies a block of a stacked state into a controller's own state type (no allocation for
/// fixed sizes).
template <class S, class Src>
S segment_as(const Src& src, Eigen::Index start, Eigen::Index n) {
  return S(src.segment(start, n));
}

// ---- the run-time contract (docs/design.md, "The run-time contract") --------------------
template <class T, class = void>
struct has_status : std::false_type {};
template <class T>
struct has_status<T, std::void_t<decltype(std::declval<const T&>().status())>> : std::true_type {};

template <class T, class = void>
struct has_snapshot : std::false_type {};
template <class T>
struct has_snapshot<T, std::void_t<typename T::Snapshot,
                                   decltype(std::declval<const T&>().snapshot()),
                                   decltype(std::declval<const T&>().save(
                                       std::declval<typename T::Snapshot&>())),
                                   decltype(std::declval<T&>().restore(
                                       std::declval<const typename T::Snapshot&>()))>>
    : std::true_type {};

template <class T, class = void>
struct has_sample_time : std::false_type {};
template <class T>
struct has_sample_time<T, std::void_t<decltype(std::declval<const T&>().sample_time())>>
    : std::true_type {};

template <class T, class = void>
struct has_check_sample_time : std::false_type {};
template <class T>
struct has_check_sample_time<
    T, std::void_t<decltype(std::declval<const T&>().check_sample_time(0.0))>> : std::true_type {};

/// The status of a controller's newest update(): its status() where it has one, else ok.
/// @param c the controller
/// @return the status; never throws
template <class C>
StepStatus status_of(const C& c) noexcept {
  if constexpr (has_status<C>::value) return c.status();
  else return StepStatus::ok;
}

/// The type that holds a saved run-time state of T: T::Snapshot where T has one, else T
/// itself (a full copy: correct for any copy-assignable component).
template <class T, bool = has_snapshot<T>::value>
struct snapshot_type {
  using type = typename T::Snapshot;
};
template <class T>
struct snapshot_type<T, false> {
  static_assert(std::is_copy_assignable_v<T>,
                "dobc: a stateful component must be copy-assignable or provide Snapshot, "
                "snapshot(), save(Snapshot&) and restore(const Snapshot&)");
  using type = T;
};
template <class T>
using snapshot_t = typename snapshot_type<T>::type;

/// A snapshot of x sized for it (may allocate: construction time).
template <class T>
snapshot_t<T> take_snapshot(const T& x) {
  if constexpr (has_snapshot<T>::value) return x.snapshot();
  else return x;
}
/// Saves x into s (no allocation when s came from take_snapshot()); never throws.
template <class T>
void save_snapshot(const T& x, snapshot_t<T>& s) noexcept {
  if constexpr (has_snapshot<T>::value) x.save(s);
  else s = x;
}
/// Restores x from s; never throws.
template <class T>
void restore_snapshot(T& x, const snapshot_t<T>& s) noexcept {
  if constexpr (has_snapshot<T>::value) x.restore(s);
  else x = s;
}

/// What a composite holds instead of a Checkpoint<T> for a child that it commits only when the
/// sample is good (an observer with propose / commit, a law): nothing to save or restore.
struct NoCheckpoint {
  /// @param obj the child (nothing of it is kept); never throws
  template <class T>
  explicit NoCheckpoint(const T& obj) noexcept {
    (void)obj;
  }
};
/// One-level rollback of a component's run-time state, allocation-free after construction
/// (snapshot_t<T>). Composites hold one per child and restore the children they stepped when
/// the sample is rejected after them.
template <class T>
class Checkpoint {
 public:
  /// @param obj the component whose state is saved (sizes taken from it; may allocate)
  explicit Checkpoint(const T& obj) : s_(take_snapshot(obj)) {}
  /// @param obj saved now (no allocation); never throws
  void save(const T& obj) noexcept { save_snapshot(obj, s_); }
  /// @param obj restored to the last save(); never throws
  void restore(T& obj) const noexcept { restore_snapshot(obj, s_); }
  /// @return the saved state; never throws
  const snapshot_t<T>& saved() const noexcept { return s_; }

 private:
  snapshot_t<T> s_;
};

/// Checks the sample time of a component against the loop's Ts (throws naming "Ts"): a
/// component with check_sample_time(Ts) checks itself (composites: their children); one with
/// sample_time() must have been discretised for exactly Ts; any other has no sample time.
/// @param c    the component
/// @param Ts   the sample time it will be stepped at
/// @param what the component's name in the message
/// @throws dobc::invalid_argument naming "Ts"
template <class C>
void check_sample_time_of(const C& c, double Ts, const char* what) {
  if constexpr (has_check_sample_time<C>::value) {
    c.check_sample_time(Ts);
  } else if constexpr (has_sample_time<C>::value) {
    const double ts = c.sample_time();
    if (!(ts > 0.0)) {
      validate::Message os;
      os << what << " has no sample time (constructed with Ts = 0: continuous-only); "
         << "construct it with the loop's Ts = " << Ts << " or call discretize(" << Ts << ")";
      validate::fail("Ts", os.str());
    }
    if (!(std::abs(ts - Ts) <= sample_time_tolerance * Ts)) {
      validate::Message os;
      os << what << " was discretised for Ts = " << ts << ", but runs at Ts = " << Ts;
      validate::fail("Ts", os.str());
    }
  } else {
    (void)c;
    (void)Ts;
    (void)what;
  }
}
}  // namespace detail

/// A stateless control law `u = f(t, y, r)` in the controller concept. `f` may take and return
/// Eigen vectors, or, when the measurement (and the reference) are single channels, doubles.
template <class Input_, class Measurement_, class Reference_, class F>
class Law {
 public:
  static constexpr int nc = 0;
  using Input = Input_;
  using Measurement = Measurement_;
  using Reference = Reference_;
  using State = NoState;

 private:
  static constexpr bool siso_y =
      Measurement::RowsAtCompileTime == 1 && Measurement::ColsAtCompileTime == 1;
  using RScalar = std::conditional_t<detail::is_eigen_v<Reference>, double, Reference>;
  static constexpr bool vector_form =
      std::is_invocable_v<const F&, double, const Measurement&, const Reference&>;
  static constexpr bool scalar_form =
      siso_y && std::is_invocable_v<const F&, double, double, RScalar>;
  static_assert(vector_form || scalar_form,
                "dobc::law: the law must be callable as f(double t, const Measurement& y, "
                "const Reference& r) (or, for a single measured channel, "
                "f(double t, double y, double r))");
  template <class T>
  static constexpr bool returns_ok() {
    using Rt = std::decay_t<T>;
    if constexpr (detail::is_eigen_v<Rt>)
      return detail::sizes_compatible(Rt::RowsAtCompileTime, Input::RowsAtCompileTime) &&
             Rt::ColsAtCompileTime == 1;
    else
      return std::is_arithmetic_v<Rt> &&
             detail::sizes_compatible(Input::RowsAtCompileTime, 1);
  }
  using Result = std::conditional_t<
      vector_form, std::invoke_result<const F&, double, const Measurement&, const Reference&>,
      std::invoke_result<const F&, double, double, RScalar>>;
  static_assert(returns_ok<typename Result::type>(),
                "dobc::law: the law must return the plant input: an Eigen column vector with "
                "as many rows as the input, or a double for a single input");

 public:
  /// @param f the law, callable as f(t, y, r) (Eigen) or f(t, double y, double r) (SISO)
  /// @throws only what moving `f` throws
  explicit Law(F f) : f_(std::move(f)) {}

  // sampled form
  /// Sampled form: nothing to initialise (the law has no state). Never throws.
  void start(double, const Input&) {}
  /// One sample: u = f(t, y, r), held inside.
  /// @param t         sample time
  /// @param y         measurement
  /// @param r         reference
  /// @return the command u, valid until the next update(); noexcept (f must not throw)
  const Input& update(double t, double, const Measurement& y, const Reference& r,
                      const Input&) noexcept {
    const Input u = eval(t, y, r);
    if (!validate::all_finite(u)) {  // the previous command stays (all or nothing)
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    u_ = u;
    status_ = StepStatus::ok;
    return u_;
  }
  /// update() in two halves, for a composite that commits its parts only when its whole
  /// command is good (dobc::Dobc): propose() is f(t, y, r) and changes nothing; commit(u)
  /// holds u, as update() does with a finite command. Offered for fixed-size inputs (the
  /// command is returned by value).
  static constexpr bool conditional_update = Input::RowsAtCompileTime != Eigen::Dynamic;
  /// @param t sample time
  /// @param y measurement
  /// @param r reference
  /// @return f(t, y, r), not checked (the caller checks what it makes of it); noexcept (f
  ///         must not throw)
  Input propose(double t, const Measurement& y, const Reference& r) const noexcept {
    return eval(t, y, r);
  }
  /// @param u a finite command of propose(): held as update() holds it; never throws
  void commit(const Input& u) noexcept {
    u_ = u;
    status_ = StepStatus::ok;
  }
  /// @return ok, or rejected_nonfinite when the newest command was not finite; never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state of a law: its held command (the law itself has no state).
  struct Snapshot {
    Input u;
    StepStatus status;
  };
  /// @return the held command and status; may allocate (run-time-sized Input)
  Snapshot snapshot() const { return Snapshot{u_, status_}; }
  /// @param s receives the held command and status; never throws
  void save(Snapshot& s) const noexcept {
    s.u = u_;
    s.status = status_;
  }
  /// @param s the saved command and status; never throws
  void restore(const Snapshot& s) noexcept {
    u_ = s.u;
    status_ = s.status;
  }
  // continuous form
  /// @return the empty state; never throws
  State state() const { return State(); }
  /// Continuous form: nothing to write back (no state); never throws.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous form: u = f(t, y, r).
  /// @param t time
  /// @param y measurement
  /// @param r reference
  /// @return the command; throws only what `f` throws
  Input output(double t, const State&, const Measurement& y, const Reference& r) const {
    return eval(t, y, r);
  }
  /// Continuous form: no state, dc is left unchanged; never throws.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}

  /// @return the wrapped callable; never throws
  const F& function() const { return f_; }

 private:
  Input eval(double t, const Measurement& y, const Reference& r) const {
    if constexpr (vector_form)
      return detail::to_vector<Input>(f_(t, y, r));
    else
      return detail::to_vector<Input>(f_(t, static_cast<double>(y(0)),
                                         detail::as_reference<RScalar>(r)));
  }
  F f_;
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  StepStatus status_ = StepStatus::ok;
};

/// @tparam Input       plant input vector type
/// @tparam Measurement measurement vector type
/// @tparam Reference   reference type (vector or double), default Measurement
/// @param f the law, callable as f(t, y, r) (or f(t, double y, double r) for a SISO loop)
/// @return the Law; throws only what moving `f` throws
/// `dobc::law<Input, Measurement, Reference>(f)`: a stateless controller from a callable.
template <class Input, class Measurement, class Reference = Measurement, class F>
Law<Input, Measurement, Reference, F> law(F f) {
  return Law<Input, Measurement, Reference, F>(std::move(f));
}
/// A single-input, single-output law `Scalar f(double t, Scalar y, Scalar r)`
/// (`siso_law(f)`: double; `siso_law<float>(f)`: a float law for a float loop).
/// @tparam Scalar the run-time scalar of u, y and r (double by default)
/// @param f the law, Scalar f(double t, Scalar y, Scalar r)
/// @return the Law with 1x1 input and measurement and a Scalar reference; throws only what
///         moving `f` throws
template <class Scalar = double, class F>
Law<Eigen::Matrix<Scalar, 1, 1>, Eigen::Matrix<Scalar, 1, 1>, Scalar, F> siso_law(F f) {
  return Law<Eigen::Matrix<Scalar, 1, 1>, Eigen::Matrix<Scalar, 1, 1>, Scalar, F>(std::move(f));
}

/// Runs controller C at every n-th sample of the loop (dt = the time since its last run) and
/// holds its output in between. The continuous form is C's own (rates do not exist there).
///
/// C runs on its own grid, every n base samples. Once the loop's sample time is known
/// (`check_sample_time(Ts)`, called by Loop::start(t0, u_prev, Ts) and run_sampled), a dt of
/// m base samples (after m - 1 samples the loop rejected) advances the phase by m; a grid
/// point of C that falls on a rejected sample is skipped, and C runs at its next grid point with
/// dt = 2 n Ts (which a discretised C takes as two of its steps). Without a known Ts (a loop
/// started with start(t0, u_prev) instead of start(t0, u_prev, Ts)) every call counts as one
/// base sample, so after a rejected sample C's next run comes with dt = (n + 1) Ts, which a
/// discretised C rejects: start a loop with its sample time. A sample C rejects is rejected whole (phase, held output and
/// C as they were).
/// Decimated runs in C's scalar (its held output is C's Input; the phase and the elapsed time
/// are double: docs/precision.md).
template <class C>
class Decimated {
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Scalar = typename Input::Scalar;  ///< C's run-time scalar (the clock stays double)
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using State = typename C::State;

  /// @param c the controller to run at the slower rate
  /// @param n the rate divider (run at every n-th sample), in [1, 1e6]
  /// @throws dobc::invalid_argument naming "n" (n < 1 or n > 1e6)
  Decimated(C c, int n) : c_(std::move(c)), n_(n) {
    validate::require(n >= 1 && n <= 1000000, "n", "the rate divider must be in [1, 1e6]");
  }
  /// Starts C at t0 and holds u_prev until C's first run (at the first sample).
  /// @param t0     start time
  /// @param u_prev input applied before t0
  /// @throws whatever C::start throws
  void start(double t0, const Input& u_prev) {
    c_.start(t0, u_prev);
    held_ = u_prev;
    phase_ = 0;
    elapsed_ = 0.0;
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One loop sample: runs C (with dt = the time since its last run) at every n-th call,
  /// otherwise returns the held output.
  /// @param t         sample time
  /// @param dt        time since the previous loop sample
  /// @param y         measurement
  /// @param r         reference
  /// @param u_applied input applied over the last interval (passed to C when it runs)
  /// @return the held command; never throws (noexcept)
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    long m = 0, phase = 0;  // base samples elapsed; the phase after this sample
    if (!first_) {
      m = 1;
      if (base_ts_ > 0.0) {
        m = detail::whole_samples(dt, base_ts_);
        if (m <= 0) {
          status_ = detail::whole_samples_status(m);
          return held_;
        }
      }
      phase = (phase_ + m) % n_;
    }
    if (phase == 0) {  // C's grid point: run it with the time since its last run
      const Input& u = c_.update(t, elapsed_ + dt, y, r, u_applied);
      const StepStatus st = detail::status_of(c_);
      if (st != StepStatus::ok || !validate::all_finite(u)) {
        status_ = st != StepStatus::ok ? st : StepStatus::rejected_nonfinite;
        return held_;
      }
      held_ = u;
      elapsed_ = 0.0;
    } else {
      elapsed_ += dt;
    }
    phase_ = phase;
    first_ = false;
    status_ = StepStatus::ok;
    return held_;
  }
  /// @return the status of the newest update (C's when C rejected it); never throws
  StepStatus status() const noexcept { return status_; }
  /// Checks C against the rate n Ts (throws naming "Ts") and remembers the loop's sample
  /// time Ts for the phase (see the class comment).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, or C's sample time is not
  ///         n Ts)
  void check_sample_time(double Ts) const {
    validate::positive(Ts, "Ts");
    detail::check_sample_time_of(c_, static_cast<double>(n_) * Ts, "the decimated controller");
    base_ts_ = Ts;
  }
  /// The run-time state: C's and the phase, the time since C's last run, the held output.
  struct Snapshot {
    detail::snapshot_t<C> c;
    long phase;
    double elapsed;
    bool first;
    Input held;
    StepStatus status;
  };
  /// @return the run-time state; may allocate (run-time sizes)
  Snapshot snapshot() const {
    return Snapshot{detail::take_snapshot(c_), phase_, elapsed_, first_, held_, status_};
  }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    detail::save_snapshot(c_, s.c);
    s.phase = phase_;
    s.elapsed = elapsed_;
    s.first = first_;
    s.held = held_;
    s.status = status_;
  }
  /// @param s the saved run-time state; never throws
  void restore(const Snapshot& s) noexcept {
    detail::restore_snapshot(c_, s.c);
    phase_ = s.phase;
    elapsed_ = s.elapsed;
    first_ = s.first;
    held_ = s.held;
    status_ = s.status;
  }
  /// @return C's state; throws what C::state throws
  State state() const { return c_.state(); }
  /// Writes back C's state (continuous form).
  /// @param t time
  /// @param c the state
  /// @param y measurement
  /// @throws whatever C::set_state throws
  void set_state(double t, const State& c, const Measurement& y) { c_.set_state(t, c, y); }
  /// C's continuous-form output.
  /// @param t time
  /// @param c the state
  /// @param y measurement
  /// @param r reference
  /// @return C::output(t, c, y, r); throws only what it throws
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    return c_.output(t, c, y, r);
  }
  /// C's continuous-form derivative.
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
  /// @return the rate divider n; never throws
  int divider() const { return static_cast<int>(n_); }
  /// @return the wrapped controller C; never throws
  C& inner() { return c_; }
  /// @return the wrapped controller C; never throws
  const C& inner() const { return c_; }

 private:
  C c_;
  long n_;
  long phase_ = 0;  // base samples since C's last grid point, in [0, n)
  double elapsed_ = 0.0;
  bool first_ = true;
  mutable double base_ts_ = 0.0;  // the loop's sample time, once check_sample_time() told it
  Input held_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  StepStatus status_ = StepStatus::ok;
};
/// @param c the controller
/// @param n the rate divider, in [1, 1e6]
/// @return Decimated<C>(c, n)
/// @throws dobc::invalid_argument naming "n" (n < 1 or n > 1e6)
template <class C>
Decimated<C> decimated(C c, int n) {
  return Decimated<C>(std::move(c), n);
}

/// Cascade (Figures 10.4, 13.2): the outer controller's output is the inner controller's
/// reference; both read the same measurement. Put the outer one in dobc::Decimated to run it
/// at a slower rate. State c = [c_outer; c_inner].
template <class Outer, class Inner>
class Cascade {
 public:
  static constexpr int nc = detail::size_sum(Outer::nc, Inner::nc);
  using Input = typename Inner::Input;
  using Measurement = typename Inner::Measurement;
  using Reference = typename Outer::Reference;
  using State = Eigen::Matrix<typename Inner::Input::Scalar, nc, 1>;  // (the parts' scalar)
  using InnerReference = typename Inner::Reference;
  using OuterOutput = typename Outer::Input;
  static_assert(std::is_same_v<typename Outer::Measurement, Measurement>,
                "dobc::Cascade: outer and inner controllers must read the same Measurement type");

  /// @param outer the outer controller (its Input is the inner reference)
  /// @param inner the inner controller (its Input is the plant input)
  /// @throws only what moving the controllers throws
  Cascade(Outer outer, Inner inner)
      : outer_(std::move(outer)), inner_(std::move(inner)), outer_ck_(outer_), inner_ck_(inner_) {}

  /// Starts the outer controller (with the current inner reference as its "previous input")
  /// and the inner one.
  /// @param t0     start time
  /// @param u_prev plant input applied before t0 (for the inner controller)
  /// @throws whatever Outer::start or Inner::start throws
  void start(double t0, const Input& u_prev) {
    outer_.start(t0, r_in_);
    inner_.start(t0, u_prev);
    u_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample: the outer controller computes the inner reference, the inner one the command.
  /// @param t         sample time
  /// @param dt        time since the previous sample
  /// @param y         measurement (read by both)
  /// @param r         outer reference
  /// @param u_applied input applied over the last interval (for the inner controller)
  /// @return the inner controller's command (the previous one when the sample is rejected:
  ///         by either controller, or a non-finite output; both controllers then as they
  ///         were); never throws (noexcept)
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    outer_ck_.save(outer_);
    const OuterOutput& ro = outer_.update(t, dt, y, r, r_in_);
    StepStatus st = detail::status_of(outer_);
    if (st != StepStatus::ok || !validate::all_finite(ro)) {
      if (st == StepStatus::ok) outer_ck_.restore(outer_);
      status_ = st != StepStatus::ok ? st : StepStatus::rejected_nonfinite;
      return u_;
    }
    inner_ck_.save(inner_);
    const Input& ui = inner_.update(t, dt, y, detail::as_reference<InnerReference>(ro), u_applied);
    st = detail::status_of(inner_);
    if (st != StepStatus::ok || !validate::all_finite(ui)) {
      outer_ck_.restore(outer_);
      if (st == StepStatus::ok) inner_ck_.restore(inner_);
      status_ = st != StepStatus::ok ? st : StepStatus::rejected_nonfinite;
      return u_;
    }
    r_in_ = ro;
    u_ = ui;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update (the first controller's that rejected it);
  ///         never throws
  StepStatus status() const noexcept { return status_; }
  /// Checks both controllers' sample times (throws naming "Ts"; dobc::Decimated checks its
  /// slower rate).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts"
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(outer_, Ts, "the outer controller");
    detail::check_sample_time_of(inner_, Ts, "the inner controller");
  }
  /// The run-time state: both controllers', the inner reference, the command.
  struct Snapshot {
    detail::snapshot_t<Outer> outer;
    detail::snapshot_t<Inner> inner;
    OuterOutput r_in;
    Input u;
    StepStatus status;
  };
  /// @return the run-time state; may allocate (run-time sizes)
  Snapshot snapshot() const {
    return Snapshot{detail::take_snapshot(outer_), detail::take_snapshot(inner_), r_in_, u_,
                    status_};
  }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    detail::save_snapshot(outer_, s.outer);
    detail::save_snapshot(inner_, s.inner);
    s.r_in = r_in_;
    s.u = u_;
    s.status = status_;
  }
  /// @param s the saved run-time state; never throws
  void restore(const Snapshot& s) noexcept {
    detail::restore_snapshot(outer_, s.outer);
    detail::restore_snapshot(inner_, s.inner);
    r_in_ = s.r_in;
    u_ = s.u;
    status_ = s.status;
  }
  /// @return the stacked state [c_outer; c_inner]; throws only what the controllers'
  ///         state() throw
  State state() const {
    const auto co = outer_.state();
    const auto ci = inner_.state();
    State c(co.size() + ci.size());
    for (Eigen::Index i = 0; i < co.size(); ++i) c(i) = co(i);  // (no comma initialiser: GCC 12
    for (Eigen::Index i = 0; i < ci.size(); ++i) c(co.size() + i) = ci(i);  // -Warray-bounds)
    return c;
  }
  /// Writes back both states (continuous form).
  /// @param t time
  /// @param c the stacked state [c_outer; c_inner]
  /// @param y measurement
  /// @throws whatever Outer::set_state or Inner::set_state throws
  void set_state(double t, const State& c, const Measurement& y) {
    const Eigen::Index no = outer_.state().size();
    outer_.set_state(t, detail::segment_as<typename Outer::State>(c, 0, no), y);
    inner_.set_state(t, detail::segment_as<typename Inner::State>(c, no, c.size() - no), y);
  }
  /// Continuous-form output: the inner controller's output for the outer one's reference.
  /// @param t time
  /// @param c the stacked state
  /// @param y measurement
  /// @param r outer reference
  /// @return the plant input; throws only what the controllers' output() throw
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    const Eigen::Index no = outer_.state().size();
    const OuterOutput ri =
        outer_.output(t, detail::segment_as<typename Outer::State>(c, 0, no), y, r);
    return inner_.output(t, detail::segment_as<typename Inner::State>(c, no, c.size() - no), y,
                         detail::as_reference<InnerReference>(ri));
  }
  /// Continuous-form derivative of the stacked state.
  /// @param t  time
  /// @param c  the stacked state
  /// @param y  measurement
  /// @param r  outer reference
  /// @param u  plant input applied (for the inner controller)
  /// @param dc receives [dc_outer; dc_inner]; throws only what the controllers'
  ///           output() and derivative() throw
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    const Eigen::Index no = outer_.state().size(), ni = c.size() - no;
    const typename Outer::State co = detail::segment_as<typename Outer::State>(c, 0, no);
    const typename Inner::State ci = detail::segment_as<typename Inner::State>(c, no, ni);
    const OuterOutput ri = outer_.output(t, co, y, r);
    typename Outer::State dco = co;
    typename Inner::State dci = ci;
    outer_.derivative(t, co, y, r, ri, dco);
    inner_.derivative(t, ci, y, detail::as_reference<InnerReference>(ri), u, dci);
    dc.head(no) = dco;
    dc.tail(ni) = dci;
  }
  /// @return the outer and inner controllers; never throw
  Outer& outer() { return outer_; }
  /// @return the inner controller; never throws
  Inner& inner() { return inner_; }
  /// @return the outer controller; never throws
  const Outer& outer() const { return outer_; }
  /// @return the inner controller; never throws
  const Inner& inner() const { return inner_; }
  /// The inner reference (the outer controller's output) at the newest sample.
  /// @return the inner reference; never throws
  const OuterOutput& inner_reference() const { return r_in_; }
  /// Sets the inner reference held before the outer controller's first output (and handed to
  /// the outer controller's start() as its previous output): the operating point of a
  /// cascade started in steady state (the flow set-point of the Chapter 10 tank).
  /// @param r the inner reference
  /// @throws dobc::invalid_argument naming "r" (wrong size or not finite)
  void set_inner_reference(const OuterOutput& r) {
    validate::require(OuterOutput::RowsAtCompileTime == Eigen::Dynamic || r.size() == r_in_.size(),
                      "r", "must have the outer controller's output size");
    validate::finite(r, "r");
    r_in_ = r;
  }

 private:
  Outer outer_;
  Inner inner_;
  detail::Checkpoint<Outer> outer_ck_;
  detail::Checkpoint<Inner> inner_ck_;
  OuterOutput r_in_ = OuterOutput::Zero(
      OuterOutput::RowsAtCompileTime == Eigen::Dynamic ? 0 : OuterOutput::RowsAtCompileTime);
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
  StepStatus status_ = StepStatus::ok;
};
/// @param outer the outer controller
/// @param inner the inner controller
/// @return Cascade<Outer, Inner>(outer, inner); throws only what moving the controllers throws
template <class Outer, class Inner>
Cascade<Outer, Inner> cascade(Outer outer, Inner inner) {
  return Cascade<Outer, Inner>(std::move(outer), std::move(inner));
}

namespace detail {
template <class C, class = void>
struct has_disturbance_estimate : std::false_type {};
template <class C>
struct has_disturbance_estimate<
    C, std::void_t<decltype(std::declval<const C&>().disturbance_estimate())>> : std::true_type {};
}  // namespace detail

/// The disturbance estimate d̂ of a controller that has one (a composite such as Dobc or
/// Ndobc: its `disturbance_estimate()`), as a V; `fallback` for a controller without an
/// observer (a baseline). For logging and comparing loops of different kinds alike.
/// @param c        the controller
/// @param fallback what a controller without an estimate gives (e.g. zero, or NaN)
/// @return d̂ as V, or fallback; never throws beyond what V's construction throws
template <class V, class C>
V disturbance_estimate_or(const C& c, const V& fallback) {
  if constexpr (detail::has_disturbance_estimate<C>::value) return V(c.disturbance_estimate());
  else return fallback;
}

}  // namespace dobc
