#pragma once
/// @file
/// The nonlinear disturbance-observer-based controller (NDOBC), the general design procedure of
/// Chapter 5 ((5.1)-(5.18)): take a baseline law that would reject the disturbance if it were
/// measured, @f$ u = \kappa(t, x, r, d) @f$, and replace d by the estimate of a disturbance
/// observer,
/// @f[ u = \kappa(t, y_b, r, \hat d) . @f]
/// It covers the composite laws in which the estimate does not enter through a constant gain:
/// the computed-torque law of Chapter 5 with d̂ subtracted from the torque, the law of (3.8)
/// with the state-dependent gain -1/(1 + sin^2 x1), NDOBRC's @f$ u = \alpha(x) + \beta(x)\hat d @f$
/// (7.19), the arbitrary-relative-degree laws of Chapter 8. (u = u_b + K_d d̂ with a constant
/// K_d and a stateful baseline is dobc::Dobc, controllers/composite.hpp.)
///
/// The law κ is any callable `kappa(double t, const Yb& y_b, const Reference& r,
/// const Disturbance& d_hat)` (or with a last argument `StepStatus& status`, through which a
/// law reports that it has no command: the sample is then rejected with that status and the
/// previous command held) returning the input (an Eigen column, or a double for a single
/// input), with y_b the measurement (`feedback::measured`) or the observer's state estimate
/// (`feedback::estimated`). It must not throw and, for the sampled form to be real-time, must
/// not allocate.
///
/// The controller owns the observer and feeds it the input that was really applied (after the
/// loop's actuator limits). Sampled form, at each sample: observer step with
/// (dt, u_applied, y) (skipped when dt = 0), then u = κ(t, y_b, r, d̂). Continuous
/// form: state z (the observer's), u = κ(t, y_b(z, y), r, d̂(z, y)), ż = φ(t, z, u, y).
///
/// Run-time contract (docs/design.md): a sample is accepted whole or rejected whole. A rejected
/// observer step (non-finite data, wrong sample time, wrong size) rejects the sample: κ is not
/// evaluated on a stale estimate. A command that is not finite after an accepted observer step
/// (y = DBL_MAX: a finite measurement, an infinite law) restores the observer from a checkpoint
/// saved before the step (detail::Checkpoint: the observer's Snapshot, or a copy;
/// allocation-free). A rejected sample returns the
/// previous command unchanged, leaves the observer exactly as it was, is counted in
/// rejected_samples() and named by status().
///
/// The run-time scalar (docs/precision.md) is the observer's (`Ndobc::Scalar`, that of its
/// Input, Measurement and Disturbance; a mix is a compile error): a float observer makes a
/// float controller. κ computes in that scalar: it returns an Eigen column of it (another
/// scalar is a compile error) or an arithmetic value, converted to the scalar once. t and dt
/// stay double.
///
/// Nominal performance recovery (Chapter 5): an observer started with `initialize(y0)` has
/// d̂(t0) = 0, and if κ(t, x, r, 0) is the baseline law the composite loop is the baseline loop
/// until a disturbance acts (tests/test_ndobc.cpp).
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

namespace detail {
/// An observer that states the size of its run-time-sized measurement.
template <class T, class = void>
struct has_measurement_size : std::false_type {};
template <class T>
struct has_measurement_size<T, std::void_t<decltype(std::declval<const T&>().measurement_size())>>
    : std::true_type {};
}  // namespace detail

/// Composite controller u = κ(t, y_b, r, d̂) (file comment).
/// @tparam Observer  a disturbance observer of the observer concept (docs/design.md)
/// @tparam Kappa     the law, callable as kappa(t, y_b, r, d_hat)
/// @tparam Reference the reference type (an Eigen column or double)
/// @tparam Feedback  feedback::measured (y_b = y) or feedback::estimated (y_b = x̂)
template <class Observer, class Kappa, class Reference_ = typename Observer::Input,
          class Feedback = feedback::measured>
class Ndobc {
 public:
  using Input = typename Observer::Input;
  using Measurement = typename Observer::Measurement;
  using Reference = Reference_;
  using Disturbance = typename Observer::Disturbance;
  /// The run-time scalar: the observer's (file comment).
  using Scalar = typename Input::Scalar;
  static_assert(std::is_same_v<Scalar, typename Measurement::Scalar> &&
                    std::is_same_v<Scalar, typename Disturbance::Scalar>,
                "dobc::Ndobc: the observer's input, measurement and disturbance must have one "
                "scalar type");
  static constexpr int nz = Observer::nz;
  static constexpr int nc = Observer::nz;
  using State = typename Observer::State;

  static constexpr bool estimated = std::is_same_v<Feedback, feedback::estimated>;
  static_assert(std::is_same_v<Feedback, feedback::measured> || estimated,
                "dobc::Ndobc: Feedback must be dobc::feedback::measured or "
                "dobc::feedback::estimated");
  static_assert(!estimated || detail::has_state_estimate<Observer>::value,
                "dobc::Ndobc: feedback::estimated needs an observer with state_estimate()");

 private:
  template <class O, bool E>
  struct BaseMeasurementOf {
    using type = typename O::Measurement;
  };
  template <class O>
  struct BaseMeasurementOf<O, true> {
    using type = typename O::StateEstimate;
  };

 public:
  /// What κ reads: the measurement or the observer's state estimate.
  using BaselineMeasurement = typename BaseMeasurementOf<Observer, estimated>::type;
  /// A law that reports why it has no command: kappa(t, y_b, r, d_hat, StepStatus& status)
  /// (the explicit NMPC of Chapter 14: rejected_singular for a singular A(x, d̂)); a status
  /// other than ok rejects the sample as a non-finite command does.
  static constexpr bool kappa_reports_status =
      std::is_invocable_v<const Kappa&, double, const BaselineMeasurement&, const Reference&,
                          const Disturbance&, StepStatus&>;
  static_assert(kappa_reports_status ||
                    std::is_invocable_v<const Kappa&, double, const BaselineMeasurement&,
                                        const Reference&, const Disturbance&>,
                "dobc::Ndobc: the law must be callable as kappa(double t, const Yb& y_b, "
                "const Reference& r, const Disturbance& d_hat) (or with a last StepStatus& "
                "argument), y_b the measurement (feedback::measured) or the state estimate "
                "(feedback::estimated)");

  /// @param observer the disturbance observer (configure and initialise it first: the
  ///        controller keeps its state, operating point and clock as they are)
  /// @param kappa    the law κ(t, y_b, r, d̂)
  /// @throws only what copying the observer and moving κ throw
  Ndobc(Observer observer, Kappa kappa)
      : obs_(std::move(observer)), kappa_(std::move(kappa)), ckpt_(obs_) {
    u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
    cand_ = u_;
    if constexpr (Measurement::RowsAtCompileTime == Eigen::Dynamic)
      if constexpr (detail::has_measurement_size<Observer>::value)
        ny_ = static_cast<Eigen::Index>(obs_.measurement_size());
  }

  // ---- sampled form --------------------------------------------------------------------
  /// Begins at t0: the observer's clock is set to t0 (its state is kept).
  /// @param t0     start time
  /// @param u_prev input applied before t0 (held as the command until the first update)
  /// @throws dobc::invalid_argument only if u_prev cannot be copied into Input (never for
  ///         fixed sizes)
  void start(double t0, const Input& u_prev) {
    if constexpr (detail::has_set_time<Observer>::value) obs_.set_time(t0);
    u_ = u_prev;
    cand_ = u_prev;
    rejected_ = 0;
    last_status_ = StepStatus::ok;
    status_ = StepStatus::ok;
  }
  /// One sample (file comment): observer step (skipped when dt = 0), u = κ(t, y_b, r, d̂).
  /// Accepted: the observer advanced, the finite command stored, status() ok. Rejected (the
  /// previous command returned unchanged, the observer as before the call, counted in
  /// rejected_samples()): the observer's step status (rejected_nonfinite,
  /// rejected_sample_time, rejected_size); rejected_nonfinite for dt not finite or < 0, a
  /// non-finite y on the first sample (dt = 0: no observer step checks it) or a non-finite
  /// command; rejected_size for a run-time-sized y or u_applied of the wrong size.
  /// @param t         sample time
  /// @param dt        time since the previous sample (0 on the first sample after start())
  /// @param y         measurement
  /// @param r         reference
  /// @param u_applied input really applied over the last interval (after the actuator limits)
  /// @return the command u, valid until the next update(); never throws (noexcept), allocates
  ///         nothing (run-time sizes: after start())
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    if (!sizes_ok(y, u_applied)) return reject(StepStatus::rejected_size);
    if (!(dt >= 0.0 && dt <= std::numeric_limits<double>::max()))
      return reject(StepStatus::rejected_nonfinite);
    const bool stepped = dt > 0.0;
    if (stepped) {
      ckpt_.save(obs_);
      last_status_ = obs_.step(dt, u_applied, y);
      if (last_status_ != StepStatus::ok) return reject(last_status_);
      if constexpr (Measurement::RowsAtCompileTime == Eigen::Dynamic) ny_ = y.size();
    } else if (!validate::all_finite(y)) {
      return reject(StepStatus::rejected_nonfinite);
    }
    StepStatus law_status = StepStatus::ok;
    if constexpr (kappa_reports_status)
      assign(kappa_(t, baseline_measurement(y), r, obs_.disturbance_estimate(), law_status));
    else
      assign(kappa_(t, baseline_measurement(y), r, obs_.disturbance_estimate()));
    if (law_status != StepStatus::ok || !validate::all_finite(cand_)) {
      if (stepped) ckpt_.restore(obs_);
      return reject(law_status != StepStatus::ok ? law_status : StepStatus::rejected_nonfinite);
    }
    u_ = cand_;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }

  // ---- run-time contract: rollback and sample time -------------------------------------
  /// The run-time state (contract item 3): the observer's checkpoint, the held command, the
  /// status and the count (no gains, no law).
  struct Snapshot {
    detail::Checkpoint<Observer> observer;  ///< the observer's run-time state
    Input u;                                ///< the held command
    StepStatus status, observer_status;     ///< status() and last_observer_status()
    long rejected;                          ///< rejected_samples()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const {
    return Snapshot{detail::Checkpoint<Observer>(obs_), u_, status_, last_status_,
                    rejected_};
  }
  /// Saves the run-time state into `s` (from snapshot(); no allocation at the same sizes).
  /// @param s the snapshot; never throws
  void save(Snapshot& s) const noexcept {
    s.observer.save(obs_);
    s.u = u_;
    s.status = status_;
    s.observer_status = last_status_;
    s.rejected = rejected_;
  }
  /// Restores the run-time state saved in `s`.
  /// @param s the snapshot; never throws
  void restore(const Snapshot& s) noexcept {
    s.observer.restore(obs_);
    u_ = s.u;
    status_ = s.status;
    last_status_ = s.observer_status;
    rejected_ = s.rejected;
  }
  /// Checks the observer's sample time against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts" (the observer has no or another sample time)
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(obs_, Ts, "the observer of dobc::Ndobc");
  }

  // ---- continuous form -----------------------------------------------------------------
  /// @return the observer's state z; throws only what the observer's state() throws
  State state() const { return obs_.state(); }
  /// Writes back the observer's state (continuous form).
  /// @param t time
  /// @param z the observer's state
  /// @param y measurement
  /// @throws whatever the observer's set_state() throws (dobc's observers name "t", "z" or "y"
  ///         for non-finite data)
  void set_state(double t, const State& z, const Measurement& y) { obs_.set_state(t, z, y); }
  /// Continuous-form output u = κ(t, y_b(z, y), r, d̂(z, y)).
  /// @param t time
  /// @param z the observer's state
  /// @param y measurement
  /// @param r reference
  /// @return the command; throws only what the observer's continuous-form functions throw
  Input output(double t, const State& z, const Measurement& y, const Reference& r) const {
    const Disturbance d_hat = obs_.disturbance_output(z, y);
    if constexpr (kappa_reports_status) {
      StepStatus st = StepStatus::ok;  // the continuous form has no held command to report
      if constexpr (estimated)
        return detail::to_vector<Input>(
            kappa_(t, BaselineMeasurement(obs_.state_output(z, y)), r, d_hat, st));
      else
        return detail::to_vector<Input>(kappa_(t, y, r, d_hat, st));
    } else if constexpr (estimated) {
      return detail::to_vector<Input>(
          kappa_(t, BaselineMeasurement(obs_.state_output(z, y)), r, d_hat));
    } else {
      return detail::to_vector<Input>(kappa_(t, y, r, d_hat));
    }
  }
  /// Continuous-form derivative dz = φ(t, z, u, y).
  /// @param t  time
  /// @param z  the observer's state
  /// @param y  measurement
  /// @param u  input applied
  /// @param dz receives ż; throws only what the observer's derivative() throws
  template <class DZ>
  void derivative(double t, const State& z, const Measurement& y, const Reference&,
                  const Input& u, DZ& dz) const {
    dz = obs_.derivative(t, z, u, y);
  }

  // ---- access --------------------------------------------------------------------------
  /// @return the observer; never throws
  Observer& observer() { return obs_; }
  /// @return the observer; never throws
  const Observer& observer() const { return obs_; }
  /// @return the law κ; never throws
  const Kappa& law() const { return kappa_; }
  /// d̂ at the newest sample (or at the last write-back of the continuous runner).
  /// @return d̂; never throws
  const Disturbance& disturbance_estimate() const { return obs_.disturbance_estimate(); }
  /// Samples rejected since start() (a rejected observer step, a non-finite command, a wrong
  /// size: update()).
  /// @return the count; never throws
  long rejected_samples() const { return rejected_; }
  /// @return the status of the newest observer step (ok before the first one); never throws
  StepStatus last_observer_status() const { return last_status_; }

 private:
  const Input& reject(StepStatus st) noexcept {
    status_ = st;
    ++rejected_;
    return u_;
  }
  bool sizes_ok(const Measurement& y, const Input& u_applied) const noexcept {
    if constexpr (Measurement::RowsAtCompileTime == Eigen::Dynamic)
      if (ny_ >= 0 && y.size() != ny_) return false;
    if constexpr (Input::RowsAtCompileTime == Eigen::Dynamic)
      if (u_applied.size() != u_.size()) return false;
    (void)y;
    (void)u_applied;
    return true;
  }
  // cand_ = v without a temporary (v: an Eigen column of the input size, or a double)
  template <class V>
  void assign(const V& v) noexcept {
    if constexpr (detail::is_eigen_v<V>) {
      static_assert(std::is_same_v<typename V::Scalar, Scalar>,
                    "dobc::Ndobc: the law must return a column of the observer's scalar "
                    "(Ndobc::Scalar; docs/precision.md)");
      cand_ = v;
    } else {
      static_assert(std::is_arithmetic_v<V>,
                    "dobc::Ndobc: the law must return an Eigen column of the input size or a "
                    "double for a single input");
      static_assert(Input::RowsAtCompileTime == 1 || Input::RowsAtCompileTime == Eigen::Dynamic,
                    "dobc::Ndobc: the law returned a double, but the input has more than one "
                    "channel");
      if constexpr (Input::RowsAtCompileTime == Eigen::Dynamic)
        if (cand_.size() != 1) cand_.resize(1);
      cand_(0) = static_cast<Scalar>(v);
    }
  }
  decltype(auto) baseline_measurement(const Measurement& y) const {
    if constexpr (estimated) return obs_.state_estimate();
    else return (y);
  }

  Observer obs_;
  Kappa kappa_;
  detail::Checkpoint<Observer> ckpt_;  // the observer before the newest step
  Input u_, cand_;                     // the held command; the candidate of update()
  Eigen::Index ny_ = Measurement::RowsAtCompileTime;  // expected y size (-1: not known yet)
  long rejected_ = 0;
  StepStatus last_status_ = StepStatus::ok;
  StepStatus status_ = StepStatus::ok;
};

/// `auto c = dobc::make_ndobc<Reference>(observer, kappa);` (measured feedback: κ reads y).
/// @tparam Reference the reference type (default: the observer's Input type)
/// @param observer the disturbance observer (configured and initialised)
/// @param kappa    the law κ(t, y, r, d̂)
/// @return the composite controller; throws only what copying its arguments throws
template <class Reference = void, class Observer, class Kappa>
auto make_ndobc(Observer observer, Kappa kappa) {
  using R = std::conditional_t<std::is_void_v<Reference>, typename Observer::Input, Reference>;
  return Ndobc<Observer, Kappa, R, feedback::measured>(std::move(observer), std::move(kappa));
}
/// κ reads the observer's state estimate x̂ (an observer with state_estimate()).
/// @tparam Reference the reference type (default: the observer's Input type)
/// @param observer the disturbance observer (configured and initialised)
/// @param kappa    the law κ(t, x̂, r, d̂)
/// @return the composite controller; throws only what copying its arguments throws
template <class Reference = void, class Observer, class Kappa>
auto make_ndobc_estimated(Observer observer, Kappa kappa) {
  using R = std::conditional_t<std::is_void_v<Reference>, typename Observer::Input, Reference>;
  return Ndobc<Observer, Kappa, R, feedback::estimated>(std::move(observer), std::move(kappa));
}

}  // namespace dobc
