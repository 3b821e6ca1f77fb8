#pragma once
/// @file
/// The composite disturbance-observer-based controller, a template over the observer and the
/// baseline controller (Figure 1.8 and the composite laws (1.16), (2.31), (6.13), (12.20)):
/// @f[ u = u_b(t, y_b, r) + K_d\,\hat d , @f]
/// where @f$ u_b @f$ is any controller of the concept (controllers/controller.hpp) — a pure
/// law, or a stateful one with integral action — and @f$ \hat d @f$ the estimate of any
/// observer of the observer concept (docs/design.md). The baseline reads either the measurement
/// (`feedback::measured`, y_b = y) or the observer's state estimate (`feedback::estimated`,
/// y_b = x̂, e.g. the ESO-based ADRC law of Chapter 2). @f$ K_d @f$ (n_u x n_d) is the
/// disturbance compensation gain: −1 (or −I, or −1/b0 for the ESO) for matched disturbances,
/// design::compensation_gain() for mismatched ones ((6.15), (12.26)).
///
/// The controller owns its observer and feeds it the input that was really applied (after the
/// loop's actuator limits), so the estimate is right when the actuator saturates. The
/// baseline is told its own share of the applied input, @f$ u - K_d \hat d @f$, for its
/// anti-windup.
///
/// Sampled form, at each sample: observer step with (dt, u_{k-1}, y_k) (skipped on the first
/// sample, dt = 0), baseline update, @f$ u_k = u_b + K_d \hat d_k @f$. The sample is accepted
/// whole or rejected whole (docs/design.md, "The run-time contract"): a rejected observer step
/// (non-finite data, wrong sample time, wrong size) rejects the sample before the baseline
/// runs (no command from a stale estimate); a rejected baseline update or a non-finite
/// command restores the observer. A rejected sample returns the previous command, leaves the
/// observer and the baseline as they were, says why in `status()` and is counted in
/// `rejected_samples()`.
/// Continuous form: state @f$ c = [z; c_b] @f$, @f$ \dot z = \phi(t, z, u, y) @f$.
/// Nominal performance recovery: an observer started with `initialize(y0)` has
/// @f$ \hat d(t_0) = 0 @f$, so until a disturbance acts the loop is the baseline loop.
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/entries.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

namespace detail {
/// Whether an observer offers `propose(dt, u, y, candidate)` and `commit(candidate)` (`static
/// constexpr bool conditional_step = true`: LinearEso, LinearDo of fixed sizes): its step is
/// committed only when the composite's command is good, so the composite needs no snapshot of it.
template <class O, class = void>
struct has_conditional_step : std::false_type {};
template <class O>
struct has_conditional_step<O, std::void_t<decltype(O::conditional_step)>>
    : std::bool_constant<O::conditional_step> {};
/// Whether a baseline offers `propose(t, y, r) -> u` (const) and `commit(u)` (`static
/// constexpr bool conditional_update = true`: dobc::Law of a fixed-size input): committed with
/// the observer when the command is good, so the composite needs no snapshot of it either.
template <class B, class = void>
struct has_conditional_update : std::false_type {};
template <class B>
struct has_conditional_update<B, std::void_t<decltype(B::conditional_update)>>
    : std::bool_constant<B::conditional_update> {};
}  // namespace detail

/// What the baseline of a composite controller reads.
namespace feedback {
/// y_b = y, the measurement.
struct measured {};
/// y_b = x̂, the observer's state estimate (observers with `state_estimate()`).
struct estimated {};
}  // namespace feedback

/// Composite controller u = u_b + K_d d̂ (file comment).
template <class Observer, class Baseline, class Feedback = feedback::measured>
class Dobc {
 public:
  using Input = typename Baseline::Input;
  using Measurement = typename Observer::Measurement;
  using Reference = typename Baseline::Reference;
  using Disturbance = typename Observer::Disturbance;
  static constexpr int nu = Input::RowsAtCompileTime;
  static constexpr int nd = Disturbance::RowsAtCompileTime;
  static constexpr int nz = Observer::nz;
  static constexpr int nc = detail::size_sum(Observer::nz, Baseline::nc);
  /// The run-time scalar, the baseline's and the observer's (double, or float for
  /// LinearEso<N, float>, LinearDo<..., float>, StateFeedback<..., float>, ...).
  using Scalar = typename Input::Scalar;
  static_assert(std::is_same_v<Scalar, typename Measurement::Scalar> &&
                    std::is_same_v<Scalar, typename Disturbance::Scalar>,
                "dobc::Dobc: the observer and the baseline must have the same scalar (both "
                "double or both float)");
  using State = Eigen::Matrix<Scalar, nc, 1>;
  using GainMatrix = Eigen::Matrix<Scalar, nu, nd>;

  static constexpr bool estimated = std::is_same_v<Feedback, feedback::estimated>;
  static_assert(std::is_same_v<Feedback, feedback::measured> || estimated,
                "dobc::Dobc: Feedback must be dobc::feedback::measured or dobc::feedback::estimated");
  static_assert(!estimated || detail::has_state_estimate<Observer>::value,
                "dobc::Dobc: feedback::estimated needs an observer with state_estimate() "
                "(e.g. LinearEso, ExtendedHighGainObserver)");
  static_assert(detail::sizes_compatible(Observer::Input::RowsAtCompileTime, nu),
                "dobc::Dobc: the observer's Input must have as many channels as the baseline's");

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
  using BaselineMeasurement = typename BaseMeasurementOf<Observer, estimated>::type;
  static_assert(detail::sizes_compatible(BaselineMeasurement::RowsAtCompileTime,
                                         Baseline::Measurement::RowsAtCompileTime),
                "dobc::Dobc: the baseline reads a Measurement of another size than the "
                "observer's Measurement (feedback::measured) or StateEstimate "
                "(feedback::estimated)");

  /// @param observer the disturbance observer (configure and initialise it first: the
  ///        controller keeps its state, operating point and clock as they are)
  /// @param baseline the baseline controller
  /// @param Kd compensation gain, n_u x n_d
  /// @throws dobc::invalid_argument naming "Kd" (wrong size or not finite)
  template <class DK>
  Dobc(Observer observer, Baseline baseline, const Eigen::MatrixBase<DK>& Kd)
      : obs_(std::move(observer)), base_(std::move(baseline)) {
    validate::finite(Kd, "Kd");
    const Eigen::Index nd_rt = obs_.disturbance_estimate().size();
    const Eigen::Index nu_rt = nu == Eigen::Dynamic ? Kd.rows() : nu;
    validate::shape(Kd, nu_rt, nd_rt, "Kd");
    Kd_ = Kd.template cast<Scalar>();  // a double design, cast once (nothing for double)
    if constexpr (!std::is_same_v<Scalar, typename DK::Scalar>) validate::finite(Kd_, "Kd");
    comp_.noalias() = Kd_ * obs_.disturbance_estimate();
    u_ = Input::Zero(nu_rt);
    base_share_ = u_;
    cand_ = u_;
    comp_cand_ = comp_;
    if constexpr (runtime_sized) size_scratch();
  }
  /// A scalar compensation gain for a single input and a single disturbance (−1 in (1.16)).
  /// @param observer the disturbance observer (configured and initialised)
  /// @param baseline the baseline controller
  /// @param kd       the compensation gain
  /// @throws dobc::invalid_argument naming "Kd" (kd not finite, or the input or the
  ///         disturbance has more than one channel)
  Dobc(Observer observer, Baseline baseline, double kd)
      : Dobc(std::move(observer), std::move(baseline), Eigen::Matrix<double, 1, 1>(kd)) {}

  // ---- sampled form --------------------------------------------------------------------
  /// Begins at t0: the observer's clock is set to t0 (its state is kept), the baseline starts.
  /// @param t0     start time
  /// @param u_prev input applied before t0 (the baseline is started with its share
  ///               u_prev - K_d d̂)
  /// @throws whatever the baseline's start() throws (the adapters of dobc do not throw)
  void start(double t0, const Input& u_prev) {
    if constexpr (detail::has_set_time<Observer>::value) obs_.set_time(t0);
    comp_.noalias() = Kd_ * obs_.disturbance_estimate();
    base_share_ = u_prev - comp_;
    base_.start(t0, base_share_);
    u_ = u_prev;
    rejected_ = 0;
    status_ = StepStatus::ok;
    last_status_ = StepStatus::ok;
  }
  /// One sample (file comment): observer step (skipped when dt = 0), baseline update,
  /// u = u_b + K_d d̂.
  /// @param t         sample time
  /// @param dt        time since the previous sample (0 on the first sample after start())
  /// @param y         measurement
  /// @param r         reference
  /// @param u_applied input really applied over the last interval (after the actuator limits)
  /// @return the command u, valid until the next update(); the previous command when the
  ///         sample is rejected (file comment: status() says why, rejected_samples() counts
  ///         it); never throws (noexcept)
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    return update_body(t, dt, y, r, u_applied);
  }
  /// update(), always inlined into its caller: what dobc::Loop calls, so that the loop uses
  /// the command from registers instead of reading it back from memory (docs/benchmarks.md,
  /// issue 29 (a)), and, in Loop::update_sample(), the clock arithmetic that the law does not
  /// use (t = t0 + k Ts for the ADRC law) disappears, which on a Cortex-M4F is emulated double
  /// arithmetic (docs/embedded.md). update() itself is left to the compiler. Both run
  /// update_body(), the one implementation.
  /// @return as update(); never throws (noexcept)
  DOBC_ALWAYS_INLINE const Input& update_inlined(double t, double dt, const Measurement& y,
                                                 const Reference& r,
                                                 const Input& u_applied) noexcept {
    return update_body(t, dt, y, r, u_applied);
  }
  /// @return the status of the newest update: ok, or why it was rejected (the observer's
  ///         status, the baseline's, or rejected_nonfinite for a non-finite command); never
  ///         throws
  StepStatus status() const noexcept { return status_; }
  /// status() ok means a finite command: update() accepts a sample only then (dobc::Loop does
  /// not check it again).
  static constexpr bool finite_command = true;

 private:
  // an observer with propose / commit (LinearEso, LinearDo of fixed sizes): no snapshot of it
  static constexpr bool observer_conditional = detail::has_conditional_step<Observer>::value;
  // and a baseline with propose / commit (a Law): no snapshot of either, and no update_body
  // path that snapshots
  static constexpr bool all_conditional =
      observer_conditional && detail::has_conditional_update<Baseline>::value;

  // x_hat of an observer's candidate (or of the observer) for feedback::estimated; else y
  // (not used: the observer of a measured feedback, LinearDo, need not have a state estimate)
  template <class C>
  static DOBC_ALWAYS_INLINE decltype(auto) candidate_state_estimate(const C& c,
                                                                   const Measurement& y) noexcept {
    if constexpr (estimated) return c.state_estimate();
    else return (y);
  }

  // update() (file comment)
  DOBC_ALWAYS_INLINE const Input& update_body(double t, double dt, const Measurement& y,
                                              const Reference& r,
                                              const Input& u_applied) noexcept {
    // (a float controller decides it on the bits: no soft-double compare on an M4F)
    const bool stepped = std::is_same_v<Scalar, double> ? dt > 0.0 : detail::positive_bits(dt);
    if constexpr (observer_conditional) {
      // the observer's step is proposed, and committed only when the command is good: no
      // snapshot of the observer, its candidate in a local (the same operations as below)
      if (stepped) {
        typename Observer::Candidate c;
        last_status_ = obs_.propose(dt, u_applied, y, c);
        if (DOBC_UNLIKELY(last_status_ != StepStatus::ok)) return reject(last_status_);
        if constexpr (all_conditional) {
          return law_command(t, candidate_state_estimate(c, y), c.disturbance_estimate(), y, r,
                             [&]() DOBC_ALWAYS_INLINE { obs_.commit(c); });
        } else {
          const StepStatus sb = baseline_and_command(t, dt, candidate_state_estimate(c, y),
                                                     c.disturbance_estimate(), y, r, u_applied);
          if (DOBC_UNLIKELY(sb != StepStatus::ok)) return reject(sb);
          obs_.commit(c);
          status_ = StepStatus::ok;
          return u_;
        }
      }
    }
    if constexpr (all_conditional) {  // the first sample: no observer step
      return law_command(t, candidate_state_estimate(obs_, y), obs_.disturbance_estimate(), y, r,
                         []() DOBC_ALWAYS_INLINE {});
    } else {
      if constexpr (!observer_conditional) {
        if (stepped) {
          obs_ck_.save(obs_);
          last_status_ = obs_.step(dt, u_applied, y);
          if (last_status_ != StepStatus::ok) return reject(last_status_);
        }
      }
      base_ck_.save(base_);
      base_share_ = u_applied - comp_;
      const Input& ub = base_.update(t, dt, baseline_measurement(y), r, base_share_);
      const StepStatus sb = detail::status_of(base_);
      if (sb == StepStatus::ok) {
        comp_cand_.noalias() = Kd_ * obs_.disturbance_estimate();
        cand_ = ub + comp_cand_;  // not finite if either part is not
        if (validate::all_finite(cand_)) {
          comp_ = comp_cand_;
          u_ = cand_;
          status_ = StepStatus::ok;
          return u_;
        }
        base_ck_.restore(base_);
      }
      if constexpr (!observer_conditional) {
        if (stepped) obs_ck_.restore(obs_);
      }
      return reject(sb != StepStatus::ok ? sb : StepStatus::rejected_nonfinite);
    }
  }
  // The command of a law baseline (all_conditional) from the estimates x_hat, d_hat (the
  // observer's candidate, or its state on the first sample): the law proposed, u = u_b + K_d
  // d_hat, and, when u is finite, commit_observer(), the law and the command committed; else
  // the sample rejected with nothing changed. The command is stored last and on its own
  // (detail::store_scalar): the caller (dobc::Loop) reads it next.
  template <class XH, class CommitObserver>
  DOBC_ALWAYS_INLINE const Input& law_command(double t, const XH& xh, const Disturbance& dh,
                                              const Measurement& y, const Reference& r,
                                              CommitObserver&& commit_observer) noexcept {
    Input ub;
    if constexpr (estimated) ub = base_.propose(t, xh, r);
    else ub = base_.propose(t, y, r);
    Input comp;
    comp.noalias() = Kd_ * dh;
    const Input cand = ub + comp;  // not finite if either part is not
    if (DOBC_UNLIKELY(!validate::all_finite(cand))) return reject(StepStatus::rejected_nonfinite);
    commit_observer();
    base_.commit(ub);
    status_ = StepStatus::ok;
    detail::for_entries<nu>([&](int i) DOBC_ALWAYS_INLINE {
      detail::store_scalar(comp_.coeffRef(i), comp.coeff(i));
    });
    detail::for_entries<nu>([&](int i) DOBC_ALWAYS_INLINE {
      detail::store_scalar(u_.coeffRef(i), cand.coeff(i));
    });
    return u_;
  }

 public:
  /// Checks the observer's and the baseline's sample times against the loop's Ts.
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts" (an observer discretised for another Ts, or
  ///         not discretised: constructed with Ts = 0)
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(obs_, Ts, "the observer");
    detail::check_sample_time_of(base_, Ts, "the baseline controller");
  }
  /// The run-time state: the observer's and the baseline's, the command and its parts.
  struct Snapshot {
    detail::snapshot_t<Observer> obs;
    detail::snapshot_t<Baseline> base;
    Input comp, u;
    StepStatus status, last;
    long rejected;
  };
  /// @return the run-time state; may allocate (run-time sizes)
  Snapshot snapshot() const {
    return Snapshot{detail::take_snapshot(obs_), detail::take_snapshot(base_), comp_, u_,
                    status_, last_status_, rejected_};
  }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    detail::save_snapshot(obs_, s.obs);
    detail::save_snapshot(base_, s.base);
    s.comp = comp_;
    s.u = u_;
    s.status = status_;
    s.last = last_status_;
    s.rejected = rejected_;
  }
  /// @param s the saved run-time state; never throws
  void restore(const Snapshot& s) noexcept {
    detail::restore_snapshot(obs_, s.obs);
    detail::restore_snapshot(base_, s.base);
    comp_ = s.comp;
    u_ = s.u;
    status_ = s.status;
    last_status_ = s.last;
    rejected_ = s.rejected;
  }

  // ---- continuous form -----------------------------------------------------------------
  /// @return the stacked state c = [z; c_b]; throws only what the observer's and the
  ///         baseline's state() throw
  State state() const {
    const auto cb = base_.state();
    State c(obs_.state().size() + cb.size());
    c << obs_.state(), cb.template cast<Scalar>();  // (NoState is double: cast, empty)
    return c;
  }
  /// Writes back the stacked state (continuous form) and refreshes compensation().
  /// @param t time
  /// @param c the stacked state [z; c_b]
  /// @param y measurement
  /// @throws whatever the observer's and the baseline's set_state() throw (the observers of
  ///         dobc name "t", "z" or "y" for non-finite data)
  void set_state(double t, const State& c, const Measurement& y) {
    const Eigen::Index n = obs_.state().size();
    if constexpr (runtime_sized) {  // through the scratch sized at construction
      w_.z = c.head(n);
      obs_.set_state(t, w_.z, y);
      w_.cb = c.tail(c.size() - n);
      base_.set_state(t, w_.cb, baseline_measurement(y));
    } else {
      obs_.set_state(t, detail::segment_as<typename Observer::State>(c, 0, n), y);
      base_.set_state(t, detail::segment_as<typename Baseline::State>(c, n, c.size() - n),
                      baseline_measurement(y));
    }
    comp_.noalias() = Kd_ * obs_.disturbance_estimate();
  }
  /// Continuous-form output u = u_b(t, c_b, y_b, r) + K_d d̂(z, y).
  /// @param t time
  /// @param c the stacked state [z; c_b]
  /// @param y measurement
  /// @param r reference
  /// @return the command; throws only what the observer's and the baseline's
  ///         continuous-form functions throw
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    const Eigen::Index n = obs_.state().size();
    const typename Observer::State z = detail::segment_as<typename Observer::State>(c, 0, n);
    const typename Baseline::State cb =
        detail::segment_as<typename Baseline::State>(c, n, c.size() - n);
    return Input(base_.output(t, cb, baseline_measurement_of(z, y), r) +
                 Kd_ * obs_.disturbance_output(z, y));
  }
  /// Continuous-form output into u (what dobc::Loop calls). With run-time sizes it works on
  /// scratch sized at construction and the parts' in-place forms where they have them
  /// (detail::has_disturbance_output_into, has_state_output_into, has_control_output_into):
  /// no allocation, the same operations as output(t, c, y, r). With fixed sizes it is
  /// output(t, c, y, r). The scratch makes one object unfit for concurrent evaluation (the
  /// runner and a sweep's runs each own their loop).
  /// @param t time
  /// @param c the stacked state [z; c_b]
  /// @param y measurement
  /// @param r reference
  /// @param u receives the command (pre-sized); throws only what the parts' continuous-form
  ///          functions throw
  void output(double t, const State& c, const Measurement& y, const Reference& r,
              Input& u) const {
    if constexpr (runtime_sized) {
      load_parts(c, y);
      if constexpr (detail::has_control_output_into<Baseline>::value)
        base_.output(t, w_.cb, baseline_measurement_w(y), r, w_.ub);
      else
        w_.ub = base_.output(t, w_.cb, baseline_measurement_w(y), r);
      w_.kd.noalias() = Kd_ * w_.dh;
      u = w_.ub + w_.kd;
    } else {
      u = output(t, c, y, r);
    }
  }
  /// Continuous-form derivative: dz = phi(t, z, u, y) and the baseline's dc_b (fed its share
  /// u - K_d d̂ of the applied input).
  /// @param t  time
  /// @param c  the stacked state [z; c_b]
  /// @param y  measurement
  /// @param r  reference
  /// @param u  input applied
  /// @param dc receives [dz; dc_b]; throws only what the observer's and the baseline's
  ///           derivative() throw
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    const Eigen::Index n = obs_.state().size(), nb = c.size() - n;
    if constexpr (runtime_sized) {  // scratch and in-place forms: no allocation (output())
      load_parts(c, y);
      if constexpr (detail::has_observer_derivative_into<Observer, Input>::value)
        obs_.derivative(t, w_.z, u, y, w_.dz);
      else
        w_.dz = obs_.derivative(t, w_.z, u, y);
      dc.head(n) = w_.dz;
      if constexpr (Baseline::nc != 0) {
        w_.kd.noalias() = Kd_ * w_.dh;
        w_.share = u - w_.kd;
        base_.derivative(t, w_.cb, baseline_measurement_w(y), r, w_.share, w_.dcb);
        dc.tail(nb) = w_.dcb;
      }
    } else {
      const typename Observer::State z = detail::segment_as<typename Observer::State>(c, 0, n);
      const typename Baseline::State cb = detail::segment_as<typename Baseline::State>(c, n, nb);
      dc.head(n) = obs_.derivative(t, z, u, y);
      if constexpr (Baseline::nc != 0) {
        typename Baseline::State dcb = cb;
        const Input share = u - Kd_ * obs_.disturbance_output(z, y);
        base_.derivative(t, cb, baseline_measurement_of(z, y), r, share, dcb);
        dc.tail(nb) = dcb;
      }
    }
  }

  // ---- access --------------------------------------------------------------------------
  /// @return the observer and the baseline controller; never throw
  Observer& observer() { return obs_; }
  /// @return the observer; never throws
  const Observer& observer() const { return obs_; }
  /// @return the baseline controller; never throws
  Baseline& baseline() { return base_; }
  /// @return the baseline controller; never throws
  const Baseline& baseline() const { return base_; }
  /// @return K_d (n_u x n_d); never throws
  const GainMatrix& compensation_gain() const { return Kd_; }
  /// d̂ at the newest sample (or at the last write-back of the continuous runner).
  /// @return d̂; never throws
  const Disturbance& disturbance_estimate() const { return obs_.disturbance_estimate(); }
  /// K_d d̂, the compensation part of the newest command.
  /// @return K_d d̂; never throws
  const Input& compensation() const { return comp_; }
  /// Samples rejected since start() (by the observer, the baseline, or a non-finite command).
  /// @return the count; never throws
  long rejected_samples() const { return rejected_; }
  /// @return the status of the newest observer step (ok before the first one); never throws
  StepStatus last_observer_status() const { return last_status_; }

 private:
  decltype(auto) baseline_measurement(const Measurement& y) const {
    if constexpr (estimated) return obs_.state_estimate();
    else return (y);
  }
  auto baseline_measurement_of(const typename Observer::State& z, const Measurement& y) const {
    if constexpr (estimated) return BaselineMeasurement(obs_.state_output(z, y));
    else return Measurement(y);
  }

  // The baseline and the command of a sample whose observer candidate (x_hat, d_hat) is not
  // committed yet (the propose / commit path of update()): the same operations as update()'s, the
  // baseline restored when the command is not finite. Returns ok (u_ and comp_ hold the new
  // command) or why the sample is rejected.
  template <class XH>
  StepStatus baseline_and_command(double t, double dt, const XH& xh, const Disturbance& dh,
                                  const Measurement& y, const Reference& r,
                                  const Input& u_applied) noexcept {
    base_ck_.save(base_);
    base_share_ = u_applied - comp_;
    const Input* ub_p;  // (no lambda here: GCC at -Os need not inline it)
    if constexpr (estimated) ub_p = &base_.update(t, dt, xh, r, base_share_);
    else ub_p = &base_.update(t, dt, y, r, base_share_);
    const Input& ub = *ub_p;
    const StepStatus sb = detail::status_of(base_);
    if (sb != StepStatus::ok) return sb;
    comp_cand_.noalias() = Kd_ * dh;
    cand_ = ub + comp_cand_;  // not finite if either part is not
    if (!validate::all_finite(cand_)) {
      base_ck_.restore(base_);
      return StepStatus::rejected_nonfinite;
    }
    comp_ = comp_cand_;
    u_ = cand_;
    return StepStatus::ok;
  }

  const Input& reject(StepStatus st) noexcept {
    status_ = st;
    ++rejected_;
    return u_;
  }

  // ---- run-time sizes: the continuous form's scratch (sized at construction) -------------
  static constexpr bool runtime_sized =
      detail::any_runtime_sized<typename Observer::State, typename Baseline::State, Input,
                                Measurement, Disturbance, BaselineMeasurement>();
  struct Scratch {
    typename Observer::State z, dz;
    typename Baseline::State cb, dcb;
    Disturbance dh;
    BaselineMeasurement yb;
    Input ub, kd, share;
  };
  void size_scratch() {
    w_.z = obs_.state();
    w_.dz = w_.z;
    w_.cb = base_.state();
    w_.dcb = w_.cb;
    w_.dh = obs_.disturbance_estimate();
    if constexpr (estimated) w_.yb = obs_.state_estimate();
    w_.ub = u_;
    w_.kd = u_;
    w_.share = u_;
  }
  // z, c_b, d_hat(z, y) and (feedback::estimated) x_hat(z, y) of the stacked state c, into w_
  void load_parts(const State& c, const Measurement& y) const {
    const Eigen::Index n = obs_.state().size();
    w_.z = c.head(n);
    w_.cb = c.tail(c.size() - n);
    if constexpr (detail::has_disturbance_output_into<Observer>::value)
      obs_.disturbance_output(w_.z, y, w_.dh);
    else
      w_.dh = obs_.disturbance_output(w_.z, y);
    if constexpr (estimated) {
      if constexpr (detail::has_state_output_into<Observer>::value)
        obs_.state_output(w_.z, y, w_.yb);
      else
        w_.yb = obs_.state_output(w_.z, y);
    }
  }
  // the baseline's measurement of the continuous form once load_parts() ran
  const BaselineMeasurement& baseline_measurement_w(const Measurement& y) const {
    if constexpr (estimated) return w_.yb;
    else return y;
  }

  Observer obs_;
  Baseline base_;
  // (nothing for a child committed conditionally: see observer_conditional, all_conditional)
  std::conditional_t<observer_conditional, detail::NoCheckpoint, detail::Checkpoint<Observer>>
      obs_ck_{obs_};
  std::conditional_t<all_conditional, detail::NoCheckpoint, detail::Checkpoint<Baseline>>
      base_ck_{base_};
  GainMatrix Kd_;
  Input comp_, u_, base_share_, cand_, comp_cand_;  // cand_: the command before it is committed
  struct NoScratch {};
  mutable std::conditional_t<runtime_sized, Scratch, NoScratch> w_;  // run-time sizes only
  long rejected_ = 0;
  StepStatus status_ = StepStatus::ok;
  StepStatus last_status_ = StepStatus::ok;
};

/// `auto c = dobc::make_dobc(observer, baseline, Kd);` (measured feedback).
/// @param observer the disturbance observer
/// @param baseline the baseline controller (reads the measurement)
/// @param Kd       compensation gain, n_u x n_d matrix or a double
/// @return the composite controller
/// @throws dobc::invalid_argument naming "Kd" (wrong size or not finite)
template <class Observer, class Baseline, class K>
Dobc<Observer, Baseline> make_dobc(Observer observer, Baseline baseline, const K& Kd) {
  return Dobc<Observer, Baseline>(std::move(observer), std::move(baseline), Kd);
}
/// The baseline reads the observer's state estimate (ESO-based control, Chapter 2).
/// @param observer the disturbance observer (with state_estimate())
/// @param baseline the baseline controller (reads x̂)
/// @param Kd       compensation gain, n_u x n_d matrix or a double
/// @return the composite controller
/// @throws dobc::invalid_argument naming "Kd" (wrong size or not finite)
template <class Observer, class Baseline, class K>
Dobc<Observer, Baseline, feedback::estimated> make_dobc_estimated(Observer observer,
                                                                  Baseline baseline, const K& Kd) {
  return Dobc<Observer, Baseline, feedback::estimated>(std::move(observer), std::move(baseline), Kd);
}

}  // namespace dobc
