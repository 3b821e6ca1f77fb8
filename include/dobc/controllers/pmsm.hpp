#pragma once
/// @file
/// ESO-based composite speed control of a PMSM (Chapter 13, Figures 13.2-13.3), composed from
/// dobc parts: the linear ESO (observers/linear_eso.hpp, n = 1, double pole), the composite
/// law dobc::Dobc, the integral controller (controllers/setpoint_control.hpp) as the PI, the
/// multi-rate dobc::Cascade / dobc::Decimated and the inverter's voltage limit
/// dobc::MagnitudeLimit in the slot of dobc::Loop. Documentation: docs/controllers/pmsm.md.
///
/// Speed loop (outer, every `speed_divider`-th sample), (13.7)-(13.9): with
/// @f$\dot\omega = b\,i_q^* + a(t)@f$, @f$b = 3 n_p\psi_f/(2J)@f$, the ESO
/// @f[ \dot z_1 = z_2 - 2p(z_1 - \omega) + b\,i_q^*, \qquad \dot z_2 = -p^2 (z_1 - \omega) @f]
/// and the law @f$ i_q^* = k(\omega^* - \omega) - z_2/b @f$, limited to |iq*| <= i_max (the ESO
/// is fed the limited iq*).
///
/// q-axis current loop (inner, every sample), (13.10)-(13.12), "current ESOC": with
/// @f$\dot i_q = a_q(t) + u_q/L@f$, the ESO
/// @f[ \dot z_{11} = z_{12} - 2p_q(z_{11} - i_q) + u_q/L, \qquad
///     \dot z_{12} = -p_q^2 (z_{11} - i_q) @f]
/// and the law @f$ u_q = k_q(i_q^* - i_q) - L z_{12} @f$; "speed ESOC": a PI
/// @f$u_q = k_{p,q}(i_q^* - i_q) + k_{i,q}\int(i_q^* - i_q)@f$ instead.
///
/// d-axis (inner, every sample): a PI with @f$i_d^* = 0@f$,
/// @f$u_d = -k_{p,d}\, i_d + k_{i,d}\,\eta@f$, @f$\dot\eta = -i_d + k_t(u_{d,applied} - u_d)@f$
/// (back-calculation from the applied input, @f$k_t = 1/k_p@f$; the same for the q-axis PI).
///
/// The loop's limit scales (ud, uq) to the magnitude V_dc/sqrt(3) when it is exceeded; the
/// PIs and the current ESO are told the applied (limited) voltages.
///
/// The sampled ESOs are LinearEso's exact ZOH discretisation (poles e^{-p Ts}).
///
/// Run-time scalar: `make_speed_esoc<float>(m, g)` / `make_current_esoc<float>(m, g)` build the
/// same cascade from float parts (LinearEso<1, float>, IntegralControlOf<float>, the float
/// proportional law, the clamp and the voltage limit in float) from the same double design;
/// the `...Of<Scalar>` aliases name their types, the names without `Of` are the double ones.
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/adapters.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/pmsm.hpp"

namespace dobc {

/// The d-q current loop: a d-axis controller (reference i_d* = 0) and a q-axis controller
/// (reference iq*, the outer loop's output) side by side. Measurement [id, iq, ω], input
/// [ud, uq]; each axis reads its own current and is told its own applied voltage.
/// State c = [c_d; c_q].
///
/// Run-time contract (docs/design.md): both axes accept the sample or neither does. An axis
/// that rejects (its status(), or a non-finite command) rejects the sample; the d axis, already
/// updated when the q axis rejects, is restored from a checkpoint saved before the sample
/// (detail::Checkpoint, allocation-free), as is an axis without status() that returned a
/// non-finite command. A rejected sample returns the previous [ud, uq] unchanged; status()
/// says why.
template <class DAxis, class QAxis>
class DqCurrentLoop {
 public:
  using Scalar = typename DAxis::Input::Scalar;  ///< the run-time scalar of both axes
  static_assert(std::is_same<typename QAxis::Input::Scalar, Scalar>::value,
                "dobc::DqCurrentLoop: the d and q axes must have one scalar");
  static constexpr int nc = detail::size_sum(DAxis::nc, QAxis::nc);
  using Input = Eigen::Matrix<Scalar, 2, 1>;
  using Measurement = Eigen::Matrix<Scalar, 3, 1>;
  using Reference = Scalar;
  using State = Eigen::Matrix<Scalar, nc, 1>;
  using V1 = Eigen::Matrix<Scalar, 1, 1>;

  /// @param d the d-axis controller (reference i_d* = 0)
  /// @param q the q-axis controller (reference iq*)
  /// @throws only what moving the controllers throws
  DqCurrentLoop(DAxis d, QAxis q) : d_(std::move(d)), q_(std::move(q)), ckd_(d_), ckq_(q_) {}

  /// Starts both axes, each with its share of u_prev.
  /// @param t0     start time
  /// @param u_prev [ud, uq] applied before t0
  /// @throws whatever DAxis::start or QAxis::start throws
  void start(double t0, const Input& u_prev) {
    d_.start(t0, V1(u_prev(0)));
    q_.start(t0, V1(u_prev(1)));
    u_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample of both axes.
  /// @param t         sample time
  /// @param dt        time since the previous sample
  /// @param y         the measurement [id, iq, ω]
  /// @param iq_ref    the q-axis reference iq*
  /// @param u_applied [ud, uq] applied over the last interval
  /// @return [ud, uq], valid until the next update(); the previous [ud, uq] for a rejected
  ///         sample (class comment); never throws (noexcept), allocates nothing
  const Input& update(double t, double dt, const Measurement& y, const Reference& iq_ref,
                      const Input& u_applied) noexcept {
    yd_(0) = y(0);
    yq_(0) = y(1);
    ud_(0) = u_applied(0);
    uq_(0) = u_applied(1);
    ckd_.save(d_);
    ckq_.save(q_);
    const Scalar ud =
        d_.update(t, dt, yd_, detail::as_reference<typename DAxis::Reference>(Scalar(0)), ud_)(0);
    StepStatus st = detail::status_of(d_);
    if (st == StepStatus::ok && !std::isfinite(ud)) {
      ckd_.restore(d_);
      st = StepStatus::rejected_nonfinite;
    }
    if (st != StepStatus::ok) return reject(st);
    const Scalar uq =
        q_.update(t, dt, yq_, detail::as_reference<typename QAxis::Reference>(iq_ref), uq_)(0);
    st = detail::status_of(q_);
    if (st == StepStatus::ok && !std::isfinite(uq)) {
      ckq_.restore(q_);
      st = StepStatus::rejected_nonfinite;
    }
    if (st != StepStatus::ok) {
      ckd_.restore(d_);
      return reject(st);
    }
    u_(0) = ud;
    u_(1) = uq;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update(): ok, or the rejecting axis's status
  ///         (rejected_nonfinite for a non-finite command); ok before the first; never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: both axes' checkpoints, the held [ud, uq] and the status.
  struct Snapshot {
    detail::Checkpoint<DAxis> d;  ///< the d axis's run-time state
    detail::Checkpoint<QAxis> q;  ///< the q axis's run-time state
    Input u;                      ///< the held [ud, uq]
    StepStatus status;            ///< status()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const {
    return Snapshot{detail::Checkpoint<DAxis>(d_), detail::Checkpoint<QAxis>(q_), u_, status_};
  }
  /// @param s receives the run-time state (from snapshot()); never throws
  void save(Snapshot& s) const noexcept {
    s.d.save(d_);
    s.q.save(q_);
    s.u = u_;
    s.status = status_;
  }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    s.d.restore(d_);
    s.q.restore(q_);
    u_ = s.u;
    status_ = s.status;
  }
  /// Checks both axes' sample times against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts" (e.g. the current ESO of the q axis
  ///         discretised for another Ts)
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(d_, Ts, "the d-axis controller of dobc::DqCurrentLoop");
    detail::check_sample_time_of(q_, Ts, "the q-axis controller of dobc::DqCurrentLoop");
  }
  /// @return the stacked state [c_d; c_q]; throws only what the axes' state() throw
  State state() const {
    const auto cd = d_.state();
    const auto cq = q_.state();
    State c(cd.size() + cq.size());
    for (Eigen::Index i = 0; i < cd.size(); ++i) c(i) = cd(i);  // (no comma initialiser:
    for (Eigen::Index i = 0; i < cq.size(); ++i) c(cd.size() + i) = cq(i);  // GCC 12 -Warray-bounds)
    return c;
  }
  /// Writes back both axes' states (continuous form).
  /// @param t time
  /// @param c the stacked state [c_d; c_q]
  /// @param y the measurement [id, iq, ω]
  /// @throws whatever DAxis::set_state or QAxis::set_state throws
  void set_state(double t, const State& c, const Measurement& y) {
    const Eigen::Index n = d_.state().size();
    d_.set_state(t, detail::segment_as<typename DAxis::State>(c, 0, n), V1(y(0)));
    q_.set_state(t, detail::segment_as<typename QAxis::State>(c, n, c.size() - n), V1(y(1)));
  }
  /// Continuous-form output of both axes.
  /// @param t      time
  /// @param c      the stacked state [c_d; c_q]
  /// @param y      the measurement [id, iq, ω]
  /// @param iq_ref the q-axis reference iq*
  /// @return [ud, uq]; throws only what the axes' output() throw
  Input output(double t, const State& c, const Measurement& y, const Reference& iq_ref) const {
    const Eigen::Index n = d_.state().size();
    Input u;
    u(0) = d_.output(t, detail::segment_as<typename DAxis::State>(c, 0, n), V1(y(0)),
                     detail::as_reference<typename DAxis::Reference>(Scalar(0)))(0);
    u(1) = q_.output(t, detail::segment_as<typename QAxis::State>(c, n, c.size() - n), V1(y(1)),
                     detail::as_reference<typename QAxis::Reference>(iq_ref))(0);
    return u;
  }
  /// Continuous-form derivative of both axes, each told its own applied voltage.
  /// @param t      time
  /// @param c      the stacked state [c_d; c_q]
  /// @param y      the measurement [id, iq, ω]
  /// @param iq_ref the q-axis reference iq*
  /// @param u      [ud, uq] applied
  /// @param dc     receives [dc_d; dc_q]; throws only what the axes' derivative() throw
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& iq_ref,
                  const Input& u, DC& dc) const {
    const Eigen::Index n = d_.state().size(), nq = c.size() - n;
    const typename DAxis::State cd = detail::segment_as<typename DAxis::State>(c, 0, n);
    const typename QAxis::State cq = detail::segment_as<typename QAxis::State>(c, n, nq);
    typename DAxis::State dcd = cd;
    typename QAxis::State dcq = cq;
    d_.derivative(t, cd, V1(y(0)), detail::as_reference<typename DAxis::Reference>(Scalar(0)),
                  V1(u(0)), dcd);
    q_.derivative(t, cq, V1(y(1)), detail::as_reference<typename QAxis::Reference>(iq_ref),
                  V1(u(1)), dcq);
    if (n > 0) dc.head(n) = dcd;
    if (nq > 0) dc.tail(nq) = dcq;
  }
  /// @return the d-axis controller; never throws
  DAxis& d_axis() { return d_; }
  /// @return the q-axis controller; never throws
  QAxis& q_axis() { return q_; }
  /// @return the d-axis controller; never throws
  const DAxis& d_axis() const { return d_; }
  /// @return the q-axis controller; never throws
  const QAxis& q_axis() const { return q_; }

 private:
  const Input& reject(StepStatus st) noexcept {
    status_ = st;
    return u_;
  }
  DAxis d_;
  QAxis q_;
  detail::Checkpoint<DAxis> ckd_;  // the d axis before the newest sample
  detail::Checkpoint<QAxis> ckq_;  // the q axis before the newest sample
  V1 yd_ = V1::Zero(), yq_ = V1::Zero(), ud_ = V1::Zero(), uq_ = V1::Zero();
  Input u_ = Input::Zero();
  StepStatus status_ = StepStatus::ok;
};

/// Gains and rates of the two ESO-based composite controllers of Chapter 13.
struct PmsmEsocGains {
  double k = 1.2;        ///< speed-loop proportional gain of (13.9) [A s/rad] (FOUND, l.4962)
  double p = 330.0;      ///< speed ESO double pole (13.8) [rad/s] (FOUND, l.4963)
  double kq = 25.0;      ///< q-axis proportional gain of (13.12) [V/A] (FOUND, l.4962)
  double pq = 870.0;     ///< q-axis ESO double pole (13.11) [rad/s] (FOUND, l.4962)
  double kp_d = 25.0;    ///< d-axis PI proportional gain [V/A] (PROPOSED)
  double ki_d = 5000.0;  ///< d-axis PI integral gain [V/(A s)] (PROPOSED)
  /// q-axis PI of the speed ESOC [V/A], [V/(A s)] (PROPOSED: the book prints no PI gains).
  /// kp_q = 15, ki_q = 3000 (zero at ki/kp = 200 rad/s, as the d axis) reproduce the book's
  /// ordering at 1000 rpm: the current ESOC's load dip and overshoot are the smaller, with the
  /// speed inside Fig. 13.5(a)'s axis (<= 1010 rpm). Sensitivity (docs/chapters/ch13.md): with
  /// kp = 25, ki = 5000 the dips agree within 3 %; with kp = 10, ki = 2000 the ordering holds
  /// but the speed ESOC overshoots Fig. 13.5(a)'s axis (1011.7 rpm).
  double kp_q = 15.0;
  double ki_q = 3000.0;  ///< (the integral gain of the q-axis PI above, PROPOSED)
  double Ts = 5e-5;      ///< current-loop sample time [s] (PROPOSED: 20 kHz)
  int speed_divider = 2; ///< speed loop every n-th current sample (PROPOSED: 10 kHz)
};

/// Throws dobc::invalid_argument naming the first bad gain (k, p, kq, pq, kp_d, ki_d, kp_q,
/// ki_q, Ts: finite and > 0; speed_divider >= 1).
/// @param g the gains
/// @throws dobc::invalid_argument naming "k", "p", "kq", "pq", "kp_d", "ki_d", "kp_q",
///         "ki_q", "Ts" (not finite and > 0) or "speed_divider" (< 1)
inline void validate_gains(const PmsmEsocGains& g) {
  validate::positive(g.k, "k");
  validate::positive(g.p, "p");
  validate::positive(g.kq, "kq");
  validate::positive(g.pq, "pq");
  validate::positive(g.kp_d, "kp_d");
  validate::positive(g.ki_d, "ki_d");
  validate::positive(g.kp_q, "kp_q");
  validate::positive(g.ki_q, "ki_q");
  validate::positive(g.Ts, "Ts");
  validate::require(g.speed_divider >= 1, "speed_divider", "must be >= 1");
}

/// u = k (r - y), for dobc::siso_law() (`ProportionalLaw`: double; `ProportionalLawOf<float>`).
template <class Scalar = double>
struct ProportionalLawOf {
  Scalar k;
  /// The time (unnamed) is not used.
  /// @param y the measurement
  /// @param r the reference
  /// @return k (r - y); never throws (noexcept)
  Scalar operator()(double, Scalar y, Scalar r) const noexcept { return k * (r - y); }
};
using ProportionalLaw = ProportionalLawOf<double>;
template <class Scalar>
using ProportionalControlOf =
    Law<Eigen::Matrix<Scalar, 1, 1>, Eigen::Matrix<Scalar, 1, 1>, Scalar, ProportionalLawOf<Scalar>>;
using ProportionalControl = ProportionalControlOf<double>;
/// (13.8)-(13.9) (before the current limit) and (13.11)-(13.12): ESO + proportional law.
template <class Scalar>
using EsoProportionalOf = Dobc<LinearEso<1, Scalar>, ProportionalControlOf<Scalar>>;
using EsoProportional = EsoProportionalOf<double>;
/// The speed loop: (13.8)-(13.9) on ω = y(2), |iq*| <= i_max, at its own rate.
template <class Scalar>
using PmsmSpeedLoopOf =
    Decimated<OnChannel<Clamped<EsoProportionalOf<Scalar>>, 2, Eigen::Matrix<Scalar, 3, 1>>>;
using PmsmSpeedLoop = PmsmSpeedLoopOf<double>;
/// Speed loop + current loop with the q-axis controller Q.
template <class Q, class Scalar>
using PmsmCascadeOf = Cascade<PmsmSpeedLoopOf<Scalar>, DqCurrentLoop<IntegralControlOf<Scalar>, Q>>;
template <class Q>
using PmsmCascade = PmsmCascadeOf<Q, double>;
/// "Speed ESOC": ESO on the speed loop, PI current loops.
template <class Scalar>
using PmsmSpeedEsocOf = Loop<PmsmCascadeOf<IntegralControlOf<Scalar>, Scalar>, MagnitudeLimit>;
using PmsmSpeedEsoc = PmsmSpeedEsocOf<double>;
/// "Current ESOC": ESO on the speed loop and on the q-axis current loop.
template <class Scalar>
using PmsmCurrentEsocOf = Loop<PmsmCascadeOf<EsoProportionalOf<Scalar>, Scalar>, MagnitudeLimit>;
using PmsmCurrentEsoc = PmsmCurrentEsocOf<double>;

namespace detail {
template <class Scalar = double>
PmsmSpeedLoopOf<Scalar> pmsm_speed_loop(const plants::Pmsm& m, const PmsmEsocGains& g, double w0) {
  const double Ts_w = g.Ts * g.speed_divider;
  LinearEso<1, Scalar> eso = LinearEso<1, Scalar>::bandwidth(g.p, m.b(), Ts_w);
  eso.initialize(Eigen::Matrix<Scalar, 1, 1>(static_cast<Scalar>(w0)));
  EsoProportionalOf<Scalar> law(std::move(eso),
                                ProportionalControlOf<Scalar>(ProportionalLawOf<Scalar>{static_cast<Scalar>(g.k)}),
                                -1.0 / m.b());
  const double imax = m.params().i_max;
  return PmsmSpeedLoopOf<Scalar>(
      on_channel<2, Eigen::Matrix<Scalar, 3, 1>>(clamped(std::move(law), -imax, imax)), g.speed_divider);
}
template <class Scalar = double>
IntegralControlOf<Scalar> pmsm_pi(double kp, double ki) {
  return IntegralControlOf<Scalar>(ki, kp, 0.0, 1.0 / kp);
}
}  // namespace detail

/// The speed ESOC for motor `m` started at x0 = [id, iq, ω] (the ESO from the first
/// measurement, zero disturbance estimates). No motor parameter is named: a plants::Pmsm
/// checks its parameters (plants::validate_params) when it is constructed.
/// @param m  the motor
/// @param g  the gains and rates
/// @param x0 the initial state [id, iq, ω] (zero by default)
/// @return the loop (not started)
/// @throws dobc::invalid_argument naming a gain of validate_gains() or "x0" (not finite);
///         beyond validate_gains(), the parts name "n" (speed_divider > 1e6, dobc::Decimated)
///         and, for gains at the edge of the double range, "omega" (p so large that the ESO
///         gains overflow), "Ts" (Ts * speed_divider overflows) or "kt" (kp_d or kp_q so small
///         that 1/kp overflows)
template <class Scalar = double>
PmsmSpeedEsocOf<Scalar> make_speed_esoc(const plants::Pmsm& m, const PmsmEsocGains& g,
                                        const Eigen::Vector3d& x0 = Eigen::Vector3d::Zero()) {
  validate_gains(g);
  validate::finite(x0, "x0");
  auto cas = cascade(detail::pmsm_speed_loop<Scalar>(m, g, x0(2)),
                     DqCurrentLoop<IntegralControlOf<Scalar>, IntegralControlOf<Scalar>>(
                         detail::pmsm_pi<Scalar>(g.kp_d, g.ki_d), detail::pmsm_pi<Scalar>(g.kp_q, g.ki_q)));
  return PmsmSpeedEsocOf<Scalar>(std::move(cas), magnitude_limit(m.voltage_limit()));
}

/// The current ESOC for motor `m` started at x0 (as make_speed_esoc).
/// @param m  the motor
/// @param g  the gains and rates
/// @param x0 the initial state [id, iq, ω] (zero by default)
/// @return the loop (not started)
/// @throws dobc::invalid_argument as make_speed_esoc() (here "omega" also for pq so large
///         that the current ESO's gains overflow)
template <class Scalar = double>
PmsmCurrentEsocOf<Scalar> make_current_esoc(const plants::Pmsm& m, const PmsmEsocGains& g,
                                            const Eigen::Vector3d& x0 = Eigen::Vector3d::Zero()) {
  validate_gains(g);
  validate::finite(x0, "x0");
  const double L = m.params().L;
  LinearEso<1, Scalar> eso = LinearEso<1, Scalar>::bandwidth(g.pq, 1.0 / L, g.Ts);
  eso.initialize(Eigen::Matrix<Scalar, 1, 1>(static_cast<Scalar>(x0(1))));
  EsoProportionalOf<Scalar> q(std::move(eso),
                              ProportionalControlOf<Scalar>(ProportionalLawOf<Scalar>{static_cast<Scalar>(g.kq)}),
                              -L);
  auto cas = cascade(detail::pmsm_speed_loop<Scalar>(m, g, x0(2)),
                     DqCurrentLoop<IntegralControlOf<Scalar>, EsoProportionalOf<Scalar>>(
                         detail::pmsm_pi<Scalar>(g.kp_d, g.ki_d), std::move(q)));
  return PmsmCurrentEsocOf<Scalar>(std::move(cas), magnitude_limit(m.voltage_limit()));
}

/// The speed ESO (13.8) inside either controller (z = [z1, z2], z2 the estimate of a(t)).
/// @param c the cascade of either controller (`loop.controller()`)
/// @return the speed ESO; never throws
template <class Q, class Scalar>
const LinearEso<1, Scalar>& speed_observer(const PmsmCascadeOf<Q, Scalar>& c) {
  return c.outer().inner().inner().inner().observer();
}
/// The q-axis current ESO (13.11) of the current ESOC (z = [z11, z12], z12 of a_q(t)).
/// @param c the cascade of the current ESOC (`loop.controller()`)
/// @return the q-axis current ESO; never throws
template <class Scalar>
const LinearEso<1, Scalar>& current_observer(const PmsmCascadeOf<EsoProportionalOf<Scalar>, Scalar>& c) {
  return c.inner().q_axis().observer();
}
/// The q-axis reference current iq* (the speed loop's output, limited) at the newest sample.
/// @param c the cascade of either controller (`loop.controller()`)
/// @return iq*; never throws
template <class Q, class Scalar>
Scalar iq_reference(const PmsmCascadeOf<Q, Scalar>& c) {
  return c.inner_reference()(0);
}

}  // namespace dobc
