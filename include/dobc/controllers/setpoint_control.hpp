#pragma once
/// @file
/// The three set-point regulators of Chapter 1 for system (1.1), x' = -a x + u + d, y = x,
/// with tracking error e_y = r - y (1.2) (r = y_r, the set-point):
///  - high-gain (proportional) control (1.3): @f[ u = k e_y + a r @f]
///    whose constant-disturbance offset is (1.9) @f[ e_y(\infty) = -\frac{d_c}{a + k} @f]
///  - integral control (1.4): @f[ u = k_1 e_y + k_0 \int_0^t e_y\,d\tau + a r @f]
///    with error dynamics (1.11)-(1.12), Hurwitz iff k0 > 0 and a + k1 > 0; the integral is
///    the controller's state (optionally with back-calculation anti-windup,
///    @f$ \dot\eta = e_y + k_t (u_{applied} - u) @f$);
///  - basic DOBC (1.16): @f[ u = k e_y - \hat d + a r @f]
///    = the composite controller dobc::Dobc over the high-gain baseline with K_d = -1
///    (basic_dobc()).
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// High-gain (proportional) control law (1.3), u = k (r - y) + a r, for dobc::siso_law().
/// `HighGainControl` is `HighGainControlOf<double>`; `HighGainControlOf<float>` evaluates the
/// law in float (k and a validated in double, then rounded to float once).
template <class Scalar_ = double>
struct HighGainControlOf {
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::HighGainControlOf<Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar
  Scalar k, a;             ///< the gain k and the plant parameter a, in the run-time scalar
  /// @param k_ the proportional gain k
  /// @param a_ the plant parameter a of (1.1)
  /// @throws dobc::invalid_argument naming "k" (not finite, or a + k <= 0) or "a" (not finite);
  ///         either also when the run-time scalar cannot hold it (validate::representable)
  HighGainControlOf(double k_, double a_) : k(static_cast<Scalar>(k_)), a(static_cast<Scalar>(a_)) {
    validate::finite(k_, "k");
    validate::finite(a_, "a");
    validate::require(a_ + k_ > 0.0, "k", "a + k must be > 0 for a stable loop");
    validate::representable<Scalar>(k_, "k");
    validate::finite(a, "a");  // (beyond the float range; a tiny a may round to 0)
  }
  /// The law (1.3).
  /// @param y the measurement
  /// @param r the set-point
  /// @return k (r - y) + a r; never throws
  Scalar operator()(double /*t*/, Scalar y, Scalar r) const noexcept { return k * (r - y) + a * r; }
  /// Steady-state tracking error (1.9) under a constant disturbance d_c.
  /// @param dc the constant disturbance d_c
  /// @return -d_c/(a + k); never throws
  Scalar offset(Scalar dc) const noexcept { return -dc / (a + k); }
};
/// The double high-gain law (1.3) (the name of before the scalar parameter).
using HighGainControl = HighGainControlOf<double>;
/// The high-gain law (1.3) as a controller in the scalar `Scalar` (double or float).
template <class Scalar = double>
using HighGainLawOf = Law<Eigen::Matrix<Scalar, 1, 1>, Eigen::Matrix<Scalar, 1, 1>, Scalar,
                          HighGainControlOf<Scalar>>;

/// The high-gain law (1.3) as a controller (`high_gain_control<float>(k, a)`: in float).
/// @param k the proportional gain
/// @param a the plant parameter a of (1.1)
/// @return the SISO Law
/// @throws dobc::invalid_argument naming "k" (not finite, or a + k <= 0) or "a" (not finite)
template <class Scalar = double>
HighGainLawOf<Scalar> high_gain_control(double k, double a) {
  return HighGainLawOf<Scalar>(HighGainControlOf<Scalar>(k, a));
}

/// Integral control (1.4), a controller with state η = ∫ e_y (SISO).
///
/// Sampled form (update(), docs/controllers/setpoint_control.md): at the sample t_k, with
/// e_k = r_k − y_k, dt = t_k − t_{k−1} and u^a_k the input the loop applied over
/// [t_{k−1}, t_k] (after its limits),
/// @f[ \eta_k = \eta_{k-1} + dt\,\Big[\tfrac12\big(e_{k-1} + e_k\big)
///     + k_t\,\big(u^a_k - u_{k-1}\big)\Big], \qquad u_k = k_1 e_k + k_0 \eta_k + a\,r_k @f]
/// with e_{k−1} = r_{k−1} − y_{k−1}, the error of the previous sample with the reference of that
/// sample (the trapezoidal rule applied to e_y), and u_{k−1} the previous command. The
/// anti-windup term is the exact integral of k_t (u_applied − u) over the interval: both the
/// applied input and the command are held (zero-order hold) between samples. The first
/// sample after start() (or dt = 0) does not integrate.
///
/// Run-time contract (docs/design.md): update() commits only when the new η and the command
/// are finite; otherwise (a non-finite y, r, u_applied or dt, or a finite but huge y that
/// would overflow them) every state is kept, the previous command is returned and status()
/// says rejected_nonfinite.
///
/// `IntegralControl` is `IntegralControlOf<double>`; `IntegralControlOf<float>` runs the same
/// update in float (gains given in double, cast once; the clock and dt stay double).
template <class Scalar_ = double>
class IntegralControlOf {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::IntegralControlOf<Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar
  static constexpr int nc = 1;
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 1, 1>;
  using Reference = Scalar;
  using State = Eigen::Matrix<Scalar, 1, 1>;

  /// @param k0 integral gain, > 0
  /// @param k1 proportional gain, a + k1 > 0
  /// @param a  the plant parameter a of (1.1)
  /// @param kt back-calculation anti-windup gain (>= 0; 0: none).
  /// @throws dobc::invalid_argument naming "k0" (not finite, or k0 <= 0), "k1" (not finite,
  ///         or a + k1 <= 0: A of (1.12) not Hurwitz), "a" (not finite) or "kt" (negative, not
  ///         finite)
  IntegralControlOf(double k0, double k1, double a, double kt = 0.0)
      : k0_(static_cast<Scalar>(k0)), k1_(static_cast<Scalar>(k1)), a_(static_cast<Scalar>(a)),
        kt_(static_cast<Scalar>(kt)) {
    validate::finite(k0, "k0");
    validate::finite(k1, "k1");
    validate::finite(a, "a");
    validate::nonnegative(kt, "kt");
    validate::require(k0 > 0.0, "k0", "must be > 0 (A of (1.12) Hurwitz)");
    validate::require(a + k1 > 0.0, "k1", "a + k1 must be > 0 (A of (1.12) Hurwitz)");
  }

  // sampled form: trapezoidal integral of e_y between samples
  /// Begins a run: the next update() does not integrate (the integral η is kept); status()
  /// is ok. Never throws.
  void start(double, const Input&) noexcept {
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One sample: the trapezoidal update of η over dt (see the class documentation; skipped on
  /// the first sample after start() and when dt = 0) with the anti-windup
  /// k_t (u_applied − u_{k−1}), then u = k1 e + k0 η + a r. Commits only when η and u are
  /// finite; otherwise nothing changes, the previous command is returned and status() is
  /// rejected_nonfinite.
  /// @param dt        time since the previous sample (ignored on the first sample after start())
  /// @param y         measurement
  /// @param r         set-point
  /// @param u_applied input applied over the last interval (anti-windup)
  /// @return the command, valid until the next update(); never throws (noexcept), allocates
  ///         nothing
  const Input& update(double, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    const bool integrate = !first_ && dt != 0.0;
    if (!std::isfinite(y(0)) || !std::isfinite(r) || !std::isfinite(u_applied(0)) ||
        (!first_ && !(std::isfinite(dt) && dt >= 0.0))) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    const Scalar e = r - y(0);
    Scalar eta = eta_(0);
    if (integrate) {
      // e_{k-1} with the reference of its own sample (after set_state(), which carries no
      // reference: with r_k)
      const Scalar e_prev = (have_r_prev_ ? r_prev_ : r) - y_prev_;
      eta += static_cast<Scalar>(dt) * (Scalar(0.5) * (e_prev + e) + kt_ * (u_applied(0) - u_(0)));
    }
    const Scalar u = law(eta, e, r);
    if (!std::isfinite(eta) || !std::isfinite(u)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    eta_(0) = eta;
    u_(0) = u;
    y_prev_ = y(0);
    r_prev_ = r;
    have_r_prev_ = true;
    first_ = false;
    status_ = StepStatus::ok;
    return u_;
  }
  /// The status of the newest update() (ok before the first and after start()).
  /// @return ok or rejected_nonfinite; never throws
  StepStatus status() const noexcept { return status_; }

  /// The run-time state (not the gains): η, the held command, the previous sample (y, r),
  /// whether the next update() integrates, and the status; a one-level rollback
  /// (docs/design.md, the run-time contract, item 3; detail::Checkpoint).
  struct Snapshot {
    State eta = State::Zero();
    Input u = Input::Zero();
    Scalar y_prev = 0, r_prev = 0;
    bool have_r_prev = false, first = true;
    StepStatus status = StepStatus::ok;
  };
  /// @return a snapshot of the run-time state; never throws
  Snapshot snapshot() const noexcept {
    Snapshot s;
    save(s);
    return s;
  }
  /// Saves the run-time state into s (no allocation).
  /// @param s receives η, the command, the previous sample, the flags and the status; never
  ///          throws
  void save(Snapshot& s) const noexcept {
    s.eta = eta_;
    s.u = u_;
    s.y_prev = y_prev_;
    s.r_prev = r_prev_;
    s.have_r_prev = have_r_prev_;
    s.first = first_;
    s.status = status_;
  }
  /// Restores the run-time state saved in s: every accessor returns what it returned at
  /// save(s), and the next update() continues from there.
  /// @param s a snapshot of an IntegralControl; never throws
  void restore(const Snapshot& s) noexcept {
    eta_ = s.eta;
    u_ = s.u;
    y_prev_ = s.y_prev;
    r_prev_ = s.r_prev;
    have_r_prev_ = s.have_r_prev;
    first_ = s.first;
    status_ = s.status;
  }

  // continuous form
  /// @return the state η; never throws
  State state() const { return eta_; }
  /// Writes back η (continuous form).
  /// @param c the state η
  /// @param y the measurement (kept for the next trapezoid, whose previous error then uses
  ///          the reference of that next sample: set_state() carries none); never throws
  void set_state(double, const State& c, const Measurement& y) {
    eta_ = c;
    y_prev_ = y(0);
    have_r_prev_ = false;
  }
  /// Continuous form: u = k1 (r - y) + k0 η + a r.
  /// @param c the state η
  /// @param y measurement
  /// @param r set-point
  /// @return the command; never throws
  Input output(double, const State& c, const Measurement& y, const Reference& r) const {
    return Input(law(c(0), r - y(0), r));
  }
  /// Continuous form: dη = e_y + k_t (u_applied - u).
  /// @param c         the state η
  /// @param y         measurement
  /// @param r         set-point
  /// @param u_applied input applied
  /// @param dc        receives dη/dt; never throws
  template <class DC>
  void derivative(double, const State& c, const Measurement& y, const Reference& r,
                  const Input& u_applied, DC& dc) const {
    const Scalar e = r - y(0);
    dc(0) = e + kt_ * (u_applied(0) - law(c(0), e, r));
  }

  /// Sets the integral η (e.g. to start at a steady state).
  /// @param eta the integral
  /// @throws dobc::invalid_argument naming "eta" if it is not finite
  void set_integral(double eta) {
    validate::finite(eta, "eta");
    eta_(0) = static_cast<Scalar>(eta);
  }
  /// @return η; never throws
  Scalar integral() const { return eta_(0); }
  /// @return the command of the newest accepted update(); never throws
  const Input& command() const noexcept { return u_; }
  /// @return the integral gain k0; never throws
  Scalar k0() const noexcept { return k0_; }
  /// @return the proportional gain k1; never throws
  Scalar k1() const noexcept { return k1_; }
  /// @return the plant parameter a (the reference feedforward a r); never throws
  Scalar a() const noexcept { return a_; }
  /// @return the back-calculation anti-windup gain k_t; never throws
  Scalar kt() const noexcept { return kt_; }

 private:
  Scalar law(Scalar eta, Scalar e, Scalar r) const noexcept {
    return k1_ * e + k0_ * eta + a_ * r;
  }
  Scalar k0_, k1_, a_, kt_;
  State eta_ = State::Zero();
  Input u_ = Input::Zero();
  Scalar y_prev_ = 0, r_prev_ = 0;
  bool have_r_prev_ = false;
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

/// The double integral controller (1.4) (the name of before the scalar parameter).
using IntegralControl = IntegralControlOf<double>;

/// Basic DOBC (1.16): u = k (r - y) - d̂ + a r, the composite controller over the observer
/// `obs` (e.g. LinearDo<1, 1, 1> for (1.1), the DO (1.26)) and the high-gain baseline, in the
/// observer's scalar (a float LinearDo<1, 1, 1, float> makes a float law).
/// @param k   the proportional gain
/// @param a   the plant parameter a of (1.1)
/// @param obs the disturbance observer (single input, single disturbance)
/// @return the composite controller Dobc with K_d = -1
/// @throws dobc::invalid_argument naming "k" (not finite, or a + k <= 0), "a" (not finite)
///         or "Kd" (the observer's input or disturbance has more than one channel)
template <class Observer>
auto basic_dobc(double k, double a, Observer obs) {
  using Scalar = typename Observer::Input::Scalar;
  return make_dobc(std::move(obs), high_gain_control<Scalar>(k, a), -1.0);
}

}  // namespace dobc
