#pragma once
/// @file
/// The sliding-mode family of Chapter 9 for the second-order system with a mismatched
/// disturbance d (and, in (9.26), a matched one d0)
/// @f[ \dot x_1 = x_2 + d,\qquad \dot x_2 = a(x) + b(x)\,u\;(+\,d_0),\qquad y = x_1
///     \qquad (9.1),\ (9.26) @f]
/// regulated to the origin (the reference argument of the controller concept is ignored).
/// `Model` is any type with `double a(const Eigen::Vector2d&) const` and
/// `double b(const Eigen::Vector2d&) const` (the plants plants::Example9_25 / Example9_26 are
/// models). The measurement is the state x = [x1, x2].
///
/// Run-time scalar (issue 29, docs/precision.md): `Smc<Model, Scalar>`, `IntegralSmc<Model,
/// Scalar>` and `Ntsmc<Model, Scalar>` take it as their last template parameter (default
/// double); DobSmc and FtdoNtsmc take their observer's. A float law computes in float (x, the
/// surface, ∫x1, the command); the gains are validated in double and rounded to float once
/// (β/r, 2 - p/q and p/q in double first); the model's a(x), b(x) must then take a float
/// x = Eigen::Matrix<float, 2, 1> (plants::Example9_25 and Example9_26 do). The clock and dt
/// stay double. Double instances compute what they computed before the parameter, bit for bit.
///
/// | type | surface | law | book |
/// |---|---|---|---|
/// | Smc | s = x2 + c x1 | u = -b⁻¹[a + c x2 + k sgn(s)] | (9.2) |
/// | IntegralSmc | s = x2 + c1 x1 + c2 ∫x1 | u = -b⁻¹[a + c1 x2 + c2 x1 + k sgn(s)] | (9.5)-(9.6) |
/// | DobSmc<Obs> | s = x2 + c x1 + d̂ | u = -b⁻¹[a + c (x2 + d̂) + k sgn(s)] | (9.10)-(9.12) |
/// | Ntsmc | s = x1 + β⁻¹ x2^{p/q} | u = -b⁻¹[a + β (q/p) x2^{2-p/q} + k sgn(s)] | (9.27)-(9.28) |
/// | FtdoNtsmc<Obs> | s = x1 + β⁻¹ (x2 + d̂)^{p/q} | u = -b⁻¹[a (+ d̂0) + β (q/p)(x2 + d̂)^{2-p/q} + v1 + k sgn(s)\|s\|^α] | (9.31)-(9.34), (9.43) |
///
/// The conventional SMC on its sliding surface obeys (9.4), x1' = -c x1 + d: a constant
/// mismatched d leaves the offset x1 = d/c (Smc::sliding_offset). DobSmc's sliding motion is
/// x1' = -c x1 + e_d with e_d = d - d̂ (9.21), so the offset vanishes with the estimation
/// error; its reaching condition (Theorem 9.1) is k > (c + l g2) e_d* where e_d* bounds |e_d|,
/// checked at construction when the bound is given (SmcErrorBound). DO-LSMC, the comparison of
/// Figures 9.7-9.8, is DobSmc (a linear surface) with the NDO of Section 9.2.
///
/// Switching: sgn(s) (sgn(0) = 0), or with a boundary layer φ > 0 (off by default) the
/// saturation sat(s/φ). Fractional powers are the real branch of odd-rational powers, evaluated
/// with the one helper dobc::signed_power(x, a) (core/power.hpp) = sgn(x)|x|^a (0 at 0, never pow of a negative base):
/// with p, q odd, x^{p/q} and x^{2-p/q} are odd functions (2q - p is odd), so they are
/// signed_power(x, p/q) and signed_power(x, 2 - p/q). No term with a negative exponent is
/// evaluated, so nothing is infinite at x = 0 (the slope of x^{2-p/q} is, but it is never
/// computed).
///
/// Sampled form (what a target runs, the reference of the book's figures in
/// examples/ch09_sliding_mode.cpp): the law at the sample with the newest measurement and the
/// newest estimate (observers stepped first with the input applied over the last interval);
/// IntegralSmc's ∫x1 by the trapezoidal rule between samples. Continuous form: the observer's
/// state (and ∫x1) integrated by the runner with the plant; with a discontinuous law a
/// fixed-step integrator chatters at its own step size, so its results at h and h/2 agree only
/// to O(h) (tests/test_sliding_mode.cpp measures it).
///
/// Bad gains (c <= 0, k <= 0, β <= 0, p or q not positive odd integers, p/q outside (1, 2),
/// α outside (0, 1), φ < 0, anything non-finite) throw dobc::invalid_argument naming the gain.
/// update() never allocates and never throws.
///
/// Run-time contract (docs/design.md): every controller here accepts a sample whole (states
/// advanced, finite command, status() ok) or rejects it whole (∫x1, the observer and the held
/// command exactly as before; the previous command returned; status() says why): a non-finite
/// x or dt (dt < 0), a rejected observer step, or a command that is not finite (x = DBL_MAX:
/// a(x) overflows) after an accepted observer step, which restores the observer from a
/// checkpoint saved before the step. Each has Snapshot / snapshot() / save() / restore() (the
/// run-time state only), the observer-based ones check_sample_time(Ts).
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/power.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// The switching function: sgn(s) for phi = 0, sat(s / phi) for a boundary layer phi > 0.
/// @param s   the sliding variable
/// @param phi the boundary-layer width (0 or less: sgn)
/// @return sgn(s) or sat(s/phi), in [-1, 1]; never throws (noexcept)
inline double switching(double s, double phi) noexcept {
  if (phi > 0.0) {
    const double r = s / phi;
    return r > 1.0 ? 1.0 : (r < -1.0 ? -1.0 : r);
  }
  return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
}
/// The switching function in float (the run-time scalar of a float DobSmc): as the double one.
/// @param s   the sliding variable
/// @param phi the boundary-layer width (0 or less: sgn)
/// @return sgn(s) or sat(s/phi), in [-1, 1]; never throws (noexcept)
inline float switching(float s, float phi) noexcept {
  if (phi > 0.0f) {
    const float r = s / phi;
    return r > 1.0f ? 1.0f : (r < -1.0f ? -1.0f : r);
  }
  return s > 0.0f ? 1.0f : (s < 0.0f ? -1.0f : 0.0f);
}

/// The estimation-error bound of Theorem 9.1: l g2 (> 0, Lemma 9.1) and e_d* >= sup|d - d̂|.
struct SmcErrorBound {
  double lg2;     ///< the observer gain product l g2 of (9.10) (l for example (9.25))
  double ed_max;  ///< e_d*, the bound of |d - d̂|
};

namespace detail {
// a gain > 0 and a boundary layer >= 0, each held by the run-time scalar S (validate.hpp)
template <class S>
void smc_gain(double v, const char* name) {
  validate::positive(v, name);
  validate::representable<S>(v, name);
}
template <class S>
void smc_layer(double phi) {
  validate::nonnegative(phi, "boundary_layer");
  validate::representable<S>(phi, "boundary_layer");
}
/// The surface gain c, the switching gain k and the boundary layer φ of Smc and DobSmc: the
/// design values (double) checked once (c, k > 0, φ >= 0, each held by S) and rounded to the
/// run-time scalar S once.
template <class S>
struct SmcSurfaceGains {
  double c, k, phi;
  S cs, ks, phis;  // c, k, φ in the run-time scalar (the same values for double)
  /// @throws dobc::invalid_argument naming "c", "k" or "boundary_layer"
  SmcSurfaceGains(double c_, double k_, double phi_)
      : c(c_),
        k(k_),
        phi(phi_),
        cs(static_cast<S>(c_)),
        ks(static_cast<S>(k_)),
        phis(static_cast<S>(phi_)) {
    smc_gain<S>(c_, "c");
    smc_gain<S>(k_, "k");
    smc_layer<S>(phi_);
  }
};
inline void smc_pq(int p, int q) {
  validate::require(p > 0 && p % 2 == 1, "p", "must be a positive odd integer (got " +
                                                   std::to_string(p) + ")");
  validate::require(q > 0 && q % 2 == 1, "q", "must be a positive odd integer (got " +
                                                   std::to_string(q) + ")");
  validate::require(p > q && p < 2 * q, "p/q",
                    "must lie in (1, 2) (got " + std::to_string(p) + "/" + std::to_string(q) + ")");
}
inline void smc_alpha(double alpha) {
  validate::require(std::isfinite(alpha) && alpha > 0.0 && alpha < 1.0, "alpha",
                    "must lie in (0, 1) (got " + std::to_string(alpha) + ")");
}
/// dt of a sample: 0 (the first after start()) or finite and > 0.
inline bool smc_dt_ok(double dt) noexcept {
  return dt >= 0.0 && dt <= std::numeric_limits<double>::max();
}
/// x finite (the measured state of the sliding-mode laws).
template <class V>
bool smc_x_ok(const V& x) noexcept {
  return std::isfinite(x(0)) && std::isfinite(x(1));
}

/// The run-time scalars of the sliding-mode laws.
template <class Scalar>
constexpr void smc_scalar_check() {
  static_assert(std::is_same<Scalar, double>::value || std::is_same<Scalar, float>::value,
                "dobc sliding-mode controllers: Scalar must be double or float");
}

/// The controller-concept members of a stateless sliding-mode law on x = [x1, x2] (Smc, Ntsmc):
/// `Derived` provides `Scalar law(const Measurement& x) const noexcept`, the one place the
/// law is written; the sampled and the continuous forms both call it.
template <class Derived, class Scalar_>
class StatelessSmc {
 public:
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  static constexpr int nc = 0;
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 2, 1>;
  using Reference = Scalar;
  using State = NoState;

  /// Sampled form: nothing to initialise (stateless); the arguments (unnamed) are not used.
  /// Never throws.
  void start(double, const Input&) { status_ = StepStatus::ok; }
  /// One sample: the law at x. The time, the reference (regulation to the origin) and the
  /// applied input (all unnamed) are not used. Rejected (the previous command returned,
  /// status() rejected_nonfinite): x or dt not finite (or dt < 0), or a non-finite command.
  /// @param dt the time since the previous sample (checked only)
  /// @param x  the measured state [x1, x2]
  /// @return the command u, valid until the next update(); never throws (noexcept), allocates
  ///         nothing
  const Input& update(double, double dt, const Measurement& x, const Reference&,
                      const Input&) noexcept {
    const Scalar u = static_cast<const Derived&>(*this).law(x);
    if (!smc_dt_ok(dt) || !smc_x_ok(x) || !std::isfinite(u)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    u_(0) = u;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: the held command and the status.
  struct Snapshot {
    Input u;            ///< the held command
    StepStatus status;  ///< status()
  };
  /// @return the current run-time state; never throws
  Snapshot snapshot() const { return Snapshot{u_, status_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{u_, status_}; }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    u_ = s.u;
    status_ = s.status;
  }
  /// @return the empty state; never throws
  State state() const { return State(); }
  /// Continuous form: nothing to write back (no state); never throws.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous form: the law at x (the other arguments, unnamed, are not used).
  /// @param x the measured state [x1, x2]
  /// @return the command; never throws
  Input output(double, const State&, const Measurement& x, const Reference&) const {
    return Input(static_cast<const Derived&>(*this).law(x));
  }
  /// Continuous form: no state, dc is left unchanged; never throws.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}

 private:
  Input u_ = Input::Zero();
  StepStatus status_ = StepStatus::ok;
};
}  // namespace detail

/// Conventional SMC (9.2): s = x2 + c x1, u = -b⁻¹[a(x) + c x2 + k sgn(s)]. Stateless.
/// `Scalar` (double or float) is the run-time scalar (file comment).
template <class Model, class Scalar_ = double>
class Smc : public detail::StatelessSmc<Smc<Model, Scalar_>, Scalar_> {
  friend class detail::StatelessSmc<Smc<Model, Scalar_>, Scalar_>;

 public:
  using Scalar = Scalar_;  ///< the run-time scalar
  using Measurement = Eigen::Matrix<Scalar, 2, 1>;

  /// @param model          the model a(x), b(x) of (9.1)
  /// @param c              the surface gain, > 0
  /// @param k              the switching gain, > 0
  /// @param boundary_layer the boundary-layer width φ, >= 0 (0: sgn, the default)
  /// @throws dobc::invalid_argument naming "c", "k" or "boundary_layer".
  Smc(Model model, double c, double k, double boundary_layer = 0.0)
      : m_(std::move(model)), g_(c, k, boundary_layer) {
    detail::smc_scalar_check<Scalar>();
  }
  /// s = x2 + c x1.
  /// @param x the state [x1, x2]
  /// @return s; never throws
  Scalar surface(const Measurement& x) const { return x(1) + g_.cs * x(0); }
  /// The offset of the sliding motion (9.4), x1' = -c x1 + d, under a constant d: x1 = d/c
  /// (and x2 = -d).
  /// @param d the constant mismatched disturbance
  /// @return d/c; never throws
  double sliding_offset(double d) const { return d / g_.c; }
  /// @return c; never throws
  double c() const { return g_.c; }
  /// @return k; never throws
  double k() const { return g_.k; }
  /// @return φ (0: sgn); never throws
  double boundary_layer() const { return g_.phi; }
  /// @return the model; never throws
  const Model& model() const { return m_; }

 private:
  Scalar law(const Measurement& x) const noexcept {
    return -(static_cast<Scalar>(m_.a(x)) + g_.cs * x(1) + g_.ks * switching(surface(x), g_.phis)) /
           static_cast<Scalar>(m_.b(x));
  }
  Model m_;
  detail::SmcSurfaceGains<Scalar> g_;
};

/// Integral SMC (9.5)-(9.6): s = x2 + c1 x1 + c2 η, η = ∫ x1 (controller state),
/// u = -b⁻¹[a(x) + c1 x2 + c2 x1 + k sgn(s)]. On s = 0: x1'' + c1 x1' + c2 x1 = ḋ (9.7).
/// `Scalar` (double or float) is the run-time scalar of η, x and u (file comment).
template <class Model, class Scalar_ = double>
class IntegralSmc {
 public:
  using Scalar = Scalar_;  ///< the run-time scalar
  static constexpr int nc = 1;
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 2, 1>;
  using Reference = Scalar;
  using State = Eigen::Matrix<Scalar, 1, 1>;

  /// @param model          the model a(x), b(x) of (9.1)
  /// @param c1             the surface gain of x1, > 0
  /// @param c2             the surface gain of η = ∫x1, > 0
  /// @param k              the switching gain, > 0
  /// @param boundary_layer the boundary-layer width φ, >= 0 (0: sgn, the default)
  /// @throws dobc::invalid_argument naming "c1", "c2", "k" or "boundary_layer".
  IntegralSmc(Model model, double c1, double c2, double k, double boundary_layer = 0.0)
      : m_(std::move(model)),
        c1_(c1),
        c2_(c2),
        k_(k),
        phi_(boundary_layer),
        c1s_(static_cast<Scalar>(c1)),
        c2s_(static_cast<Scalar>(c2)),
        ks_(static_cast<Scalar>(k)),
        phis_(static_cast<Scalar>(boundary_layer)) {
    detail::smc_scalar_check<Scalar>();
    detail::smc_gain<Scalar>(c1, "c1");
    detail::smc_gain<Scalar>(c2, "c2");
    detail::smc_gain<Scalar>(k, "k");
    detail::smc_layer<Scalar>(boundary_layer);
  }
  /// Keeps the configured integral (set_integral, 0 by default).
  /// The trapezoidal rule restarts: the first update() adds nothing to η. The arguments
  /// (unnamed) are not used; never throws.
  void start(double, const Input&) {
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One sample: η += dt (x1_prev + x1)/2 (when dt > 0, not on the first sample after start()), then u of
  /// (9.6). The time, the reference and the applied input (unnamed) are not used. Rejected
  /// (η, the previous sample and the command as before; the previous command returned;
  /// status() rejected_nonfinite): x or dt not finite (or dt < 0), η or u not finite.
  /// @param dt the time since the previous sample
  /// @param x  the measured state [x1, x2]
  /// @return the command u, valid until the next update(); never throws (noexcept)
  const Input& update(double, double dt, const Measurement& x, const Reference&,
                      const Input&) noexcept {
    if (!detail::smc_dt_ok(dt) || !detail::smc_x_ok(x)) return reject();
    Scalar eta = eta_(0);
    if (!first_ && dt > 0.0) eta += static_cast<Scalar>(0.5 * dt) * (x1_prev_ + x(0));
    const Scalar u = law(eta, x);
    if (!std::isfinite(eta) || !std::isfinite(u)) return reject();
    eta_(0) = eta;
    first_ = false;
    x1_prev_ = x(0);
    u_(0) = u;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: η, the previous x1 of the trapezoidal rule, the held command.
  struct Snapshot {
    Scalar eta, x1_prev;  ///< η and the previous sample's x1
    bool first;           ///< no previous sample yet
    Input u;              ///< the held command
    StepStatus status;    ///< status()
  };
  /// @return the current run-time state; never throws
  Snapshot snapshot() const { return Snapshot{eta_(0), x1_prev_, first_, u_, status_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{eta_(0), x1_prev_, first_, u_, status_}; }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    eta_(0) = s.eta;
    x1_prev_ = s.x1_prev;
    first_ = s.first;
    u_ = s.u;
    status_ = s.status;
  }
  /// @return η; never throws
  State state() const { return eta_; }
  /// Write-back (continuous form): η = c, x1 the previous sample of the trapezoidal rule. The
  /// time (unnamed) is not used; nothing is checked.
  /// @param c the state η
  /// @param x the measured state [x1, x2]; never throws
  void set_state(double, const State& c, const Measurement& x) {
    eta_ = c;
    x1_prev_ = x(0);
  }
  /// Continuous form: u of (9.6) with η = c (time and reference, unnamed, are not used).
  /// @param c the state η
  /// @param x the measured state [x1, x2]
  /// @return the command; never throws
  Input output(double, const State& c, const Measurement& x, const Reference&) const {
    return Input(law(c(0), x));
  }
  /// Continuous form: dη/dt = x1 (the other arguments, unnamed, are not used).
  /// @param x  the measured state [x1, x2]
  /// @param dc receives dη/dt; never throws
  template <class DC>
  void derivative(double, const State&, const Measurement& x, const Reference&, const Input&,
                  DC& dc) const {
    dc(0) = x(0);
  }

  /// s = x2 + c1 x1 + c2 η.
  /// @param eta the integral η = ∫x1
  /// @param x   the state [x1, x2]
  /// @return s; never throws
  Scalar surface(Scalar eta, const Measurement& x) const {
    return x(1) + c1s_ * x(0) + c2s_ * eta;
  }
  /// Sets η (kept by start()).
  /// @param eta the integral
  /// @throws dobc::invalid_argument naming "eta" if not finite
  void set_integral(double eta) {
    validate::finite(eta, "eta");
    eta_(0) = static_cast<Scalar>(eta);
  }
  /// @return η; never throws
  Scalar integral() const { return eta_(0); }
  /// @return c1; never throws
  double c1() const { return c1_; }
  /// @return c2; never throws
  double c2() const { return c2_; }
  /// @return k; never throws
  double k() const { return k_; }

 private:
  Scalar law(Scalar eta, const Measurement& x) const noexcept {
    return -(static_cast<Scalar>(m_.a(x)) + c1s_ * x(1) + c2s_ * x(0) +
             ks_ * switching(surface(eta, x), phis_)) /
           static_cast<Scalar>(m_.b(x));
  }
  const Input& reject() noexcept {
    status_ = StepStatus::rejected_nonfinite;
    return u_;
  }
  Model m_;
  double c1_, c2_, k_, phi_;
  Scalar c1s_, c2s_, ks_, phis_;  // the gains in the run-time scalar (the same for double)
  State eta_ = State::Zero();
  Input u_ = Input::Zero();
  Scalar x1_prev_ = 0;
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

/// Shared bookkeeping of the observer-based sliding-mode controllers: the owned observer, fed
/// the input the loop applied; the held command; the all-or-nothing sample (sliding_mode.hpp's
/// file comment); rejected samples counted.
template <class Observer>
class SmcObserverSlot {
 public:
  /// the run-time scalar: the observer's (double or float)
  using Scalar = typename Observer::Input::Scalar;
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 2, 1>;
  static constexpr int nc = Observer::nz;
  using State = typename Observer::State;
  static_assert(Observer::Measurement::RowsAtCompileTime == 2,
                "dobc sliding-mode controllers: the observer must measure the state x = [x1, x2]");
  static_assert(Observer::Input::RowsAtCompileTime == 1,
                "dobc sliding-mode controllers: the observer must take the single input u");

  /// @return the observer; never throws
  Observer& observer() { return obs_; }
  /// @return the observer; never throws
  const Observer& observer() const { return obs_; }
  /// d̂ of the mismatched channel at the newest sample.
  /// @return d̂ (the observer's first estimate); never throws
  Scalar disturbance_estimate() const { return obs_.disturbance_estimate()(0); }
  /// Samples rejected since start() (a rejected observer step, non-finite x or dt, a
  /// non-finite command).
  /// @return the count; never throws
  long rejected_samples() const { return rejected_; }
  /// @return the status of the newest observer step (ok before the first one); never throws
  StepStatus last_observer_status() const { return last_; }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }

  /// The run-time state: the observer's checkpoint, the held command, the statuses, the count.
  struct Snapshot {
    detail::Checkpoint<Observer> observer;  ///< the observer's run-time state
    Input u;                                ///< the held command
    StepStatus status, observer_status;     ///< status() and last_observer_status()
    long rejected;                          ///< rejected_samples()
  };
  /// @return a snapshot of the current run-time state (may allocate: construction time)
  Snapshot snapshot() const {
    return Snapshot{detail::Checkpoint<Observer>(obs_), u_, status_, last_, rejected_};
  }
  /// @param s receives the run-time state (from snapshot()); never throws, allocates nothing
  void save(Snapshot& s) const noexcept {
    s.observer.save(obs_);
    s.u = u_;
    s.status = status_;
    s.observer_status = last_;
    s.rejected = rejected_;
  }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    s.observer.restore(obs_);
    u_ = s.u;
    status_ = s.status;
    last_ = s.observer_status;
    rejected_ = s.rejected;
  }
  /// Checks the observer's sample time against the loop's (detail::check_sample_time_of).
  /// @param Ts the loop's sample time
  /// @throws dobc::invalid_argument naming "Ts" (the observer has no or another sample time)
  void check_sample_time(double Ts) const {
    detail::check_sample_time_of(obs_, Ts, "the observer of the sliding-mode controller");
  }

  /// @return the observer's state z; throws only what the observer's state() throws
  State state() const { return obs_.state(); }
  /// Writes back the observer's state (continuous form).
  /// @param t time
  /// @param c the observer's state z
  /// @param x the measured state [x1, x2]
  /// @throws whatever the observer's set_state() throws (the observers of dobc name "t", "z"
  ///         or "y" for non-finite data)
  void set_state(double t, const State& c, const Measurement& x) { obs_.set_state(t, c, x); }
  /// Continuous form: dc = the observer's dz/dt at (t, c, u, x); the reference (unnamed) is not
  /// used.
  /// @param t  time
  /// @param c  the observer's state z
  /// @param x  the measured state [x1, x2]
  /// @param u  the applied input
  /// @param dc receives dz/dt; throws only what the observer's derivative() throws
  template <class DC>
  void derivative(double t, const State& c, const Measurement& x, const Scalar&,
                  const Input& u, DC& dc) const {
    dc = obs_.derivative(t, c, u, x);
  }

 protected:
  explicit SmcObserverSlot(Observer obs) : obs_(std::move(obs)), ckpt_(obs_) {}
  void start_observer(double t0) {
    if constexpr (detail::has_set_time<Observer>::value) obs_.set_time(t0);
    rejected_ = 0;
    status_ = StepStatus::ok;
  }
  /// The all-or-nothing sample: observer step (dt > 0), then `law()` (the command from the
  /// newest estimate); commits the command, or rejects and restores.
  template <class Law>
  const Input& sample(double dt, const Input& u_applied, const Measurement& x,
                      const Law& law) noexcept {
    if (!detail::smc_dt_ok(dt)) return reject(StepStatus::rejected_nonfinite);
    const bool stepped = dt > 0.0;
    if (stepped) {  // the observer checks x and u_applied
      ckpt_.save(obs_);
      last_ = obs_.step(dt, u_applied, x);
      if (last_ != StepStatus::ok) return reject(last_);
    } else if (!detail::smc_x_ok(x)) {
      return reject(StepStatus::rejected_nonfinite);
    }
    const Scalar u = law();
    if (!std::isfinite(u)) {
      if (stepped) ckpt_.restore(obs_);
      return reject(StepStatus::rejected_nonfinite);
    }
    u_(0) = u;
    status_ = StepStatus::ok;
    return u_;
  }
  const Input& reject(StepStatus st) noexcept {
    status_ = st;
    ++rejected_;
    return u_;
  }
  Observer obs_;
  detail::Checkpoint<Observer> ckpt_;  // the observer before the newest step
  Input u_ = Input::Zero();            // the held command
  long rejected_ = 0;
  StepStatus last_ = StepStatus::ok;
  StepStatus status_ = StepStatus::ok;
};

/// DOB-SMC (9.10)-(9.12), a template over the observer: s = x2 + c x1 + d̂,
/// u = -b⁻¹[a(x) + c (x2 + d̂) + k sgn(s)], d̂ the observer's estimate of the mismatched d
/// (the NDO (9.10) in the book: d̂ = p + l x1, ṗ = -l p - l (x2 + l x1)). Initialise the
/// observer with d̂(0) = 0 (initialize(x0)): until a disturbance acts DOB-SMC is the SMC (9.2)
/// (Remark 9.4). Also DO-LSMC (Figures 9.7-9.8).
template <class Observer, class Model>
class DobSmc : public SmcObserverSlot<Observer> {
  using Slot = SmcObserverSlot<Observer>;

 public:
  using typename Slot::Input;
  using typename Slot::Measurement;
  using typename Slot::State;
  using typename Slot::Scalar;
  using Reference = Scalar;
  static constexpr int nc = Slot::nc;

  /// The run-time scalar is the observer's (a float NDO makes a float DobSmc: the law in
  /// float, the gains rounded to float once; Model::a, Model::b must then take a float x).
  /// @param obs            the disturbance observer of d (configured and initialised)
  /// @param model          the model a(x), b(x) of (9.1)
  /// @param c              the surface gain, > 0
  /// @param k              the switching gain, > 0
  /// @param boundary_layer the boundary-layer width φ, >= 0 (0: sgn, the default)
  /// @param bound the estimation-error bound of Theorem 9.1, if known: then k > (c + l g2) e_d*
  ///        is required.
  /// @throws dobc::invalid_argument naming "c", "k" (also when Theorem 9.1's condition fails),
  ///         "boundary_layer", "lg2" or "ed_max".
  DobSmc(Observer obs, Model model, double c, double k, double boundary_layer = 0.0,
         std::optional<SmcErrorBound> bound = std::nullopt)
      : Slot(std::move(obs)), m_(std::move(model)), g_(c, k, boundary_layer) {
    if (bound) {
      validate::positive(bound->lg2, "lg2");
      validate::nonnegative(bound->ed_max, "ed_max");
      const double need = (c + bound->lg2) * bound->ed_max;
      validate::require(k > need, "k",
                        "Theorem 9.1 needs k > (c + l g2) e_d* = " + std::to_string(need) +
                            " (got " + std::to_string(k) + ")");
    }
  }
  /// Begins at t0: the observer's clock is set to t0 (if it has set_time(); its state is kept)
  /// and the rejected-step count restarts. The previous input (unnamed) is not used.
  /// @param t0 start time
  /// @throws whatever the observer's set_time() throws (the observers of dobc name "t" if not
  ///         finite)
  void start(double t0, const Input&) { this->start_observer(t0); }
  /// One sample: observer step with (dt, u_applied, x) (skipped when dt = 0), then u of (9.12)
  /// with the newest d̂. The time and the reference (unnamed) are not used.
  /// @param dt        the time since the previous sample (0 on the first sample)
  /// @param x         the measured state [x1, x2]
  /// @param u_applied the input applied over the last interval
  /// @return the command u, valid until the next update(); never throws (noexcept); a
  ///         rejected sample (a rejected observer step, non-finite data or command: file
  ///         comment) returns the previous command, the observer as before, counted in
  ///         rejected_samples()
  const Input& update(double, double dt, const Measurement& x, const Reference&,
                      const Input& u_applied) noexcept {
    return this->sample(dt, u_applied, x,
                        [&]() noexcept { return law(x, this->obs_.disturbance_estimate()(0)); });
  }
  /// Continuous form: u of (9.12) with d̂ = the observer's disturbance_output(z, x) (time and
  /// reference, unnamed, are not used).
  /// @param z the observer's state
  /// @param x the measured state [x1, x2]
  /// @return the command; throws only what the observer's disturbance_output() throws
  Input output(double, const State& z, const Measurement& x, const Reference&) const {
    return Input(law(x, this->obs_.disturbance_output(z, x)(0)));
  }

  /// s = x2 + c x1 + d̂ (9.11).
  /// @param x    the state [x1, x2]
  /// @param dhat the estimate d̂
  /// @return s; never throws
  Scalar surface(const Measurement& x, Scalar dhat) const { return x(1) + g_.cs * x(0) + dhat; }
  /// @return c; never throws
  double c() const { return g_.c; }
  /// @return k; never throws
  double k() const { return g_.k; }
  /// @return φ (0: sgn); never throws
  double boundary_layer() const { return g_.phi; }

 private:
  Scalar law(const Measurement& x, Scalar dhat) const noexcept {
    return -(m_.a(x) + g_.cs * (x(1) + dhat) + g_.ks * switching(surface(x, dhat), g_.phis)) / m_.b(x);
  }
  Model m_;
  detail::SmcSurfaceGains<Scalar> g_;
};

/// The NTSMC gains shared by Ntsmc and FtdoNtsmc: β > 0, p, q positive odd with 1 < p/q < 2,
/// k > 0.
struct NtsmcGains {
  double beta = 1.0;
  int p = 5, q = 3;
  double k = 3.0;
};

namespace detail {
template <class S>
void check_ntsmc(const NtsmcGains& g) {
  validate::positive(g.beta, "beta");
  smc_pq(g.p, g.q);
  validate::positive(g.k, "k");
  validate::representable<S>(g.beta, "beta");
  // β/(p/q), which the law multiplies by (NtsmcConstants)
  validate::representable<S>(g.beta * g.q / g.p, "beta");
  validate::representable<S>(g.k, "k");
}
/// The NTSMC constants in the run-time scalar, computed in double and rounded once: p/q,
/// 2 - p/q, β, β/(p/q) (= β q/p as the double law computed it), k, and φ or α.
template <class Scalar>
struct NtsmcConstants {
  Scalar r = 0, r2 = 0, beta = 1, beta_r = 0, k = 0, phi = 0;
  void set(const NtsmcGains& g, double r_, double phi_or_alpha) {
    r = static_cast<Scalar>(r_);
    r2 = static_cast<Scalar>(2.0 - r_);
    beta = static_cast<Scalar>(g.beta);
    beta_r = static_cast<Scalar>(g.beta / r_);
    k = static_cast<Scalar>(g.k);
    phi = static_cast<Scalar>(phi_or_alpha);
  }
};
}  // namespace detail

/// Nonsingular terminal SMC (9.27)-(9.28): s = x1 + β⁻¹ x2^{p/q},
/// u = -b⁻¹[a(x) + β (q/p) x2^{2-p/q} + k sgn(s)]. On s = 0: x1' = -(β x1)^{q/p} + d (9.30).
/// `Scalar` (double or float) is the run-time scalar (file comment).
template <class Model, class Scalar_ = double>
class Ntsmc : public detail::StatelessSmc<Ntsmc<Model, Scalar_>, Scalar_> {
  friend class detail::StatelessSmc<Ntsmc<Model, Scalar_>, Scalar_>;

 public:
  using Scalar = Scalar_;  ///< the run-time scalar
  using Measurement = Eigen::Matrix<Scalar, 2, 1>;

  /// @param model          the model a(x), b(x) of (9.1)
  /// @param g              the gains β, p, q, k
  /// @param boundary_layer the boundary-layer width φ, >= 0 (0: sgn, the default)
  /// @throws dobc::invalid_argument naming "beta", "p", "q", "p/q", "k" or "boundary_layer".
  Ntsmc(Model model, NtsmcGains g, double boundary_layer = 0.0)
      : m_(std::move(model)), g_(g), phi_(boundary_layer) {
    detail::smc_scalar_check<Scalar>();
    detail::check_ntsmc<Scalar>(g);
    detail::smc_layer<Scalar>(boundary_layer);
    r_ = static_cast<double>(g.p) / g.q;
    c_.set(g, r_, boundary_layer);
  }
  /// s = x1 + β⁻¹ x2^{p/q} (9.27).
  /// @param x the state [x1, x2]
  /// @return s; never throws
  Scalar surface(const Measurement& x) const {
    return x(0) + signed_power(x(1), c_.r) / c_.beta;
  }
  /// @return the gains; never throws
  const NtsmcGains& gains() const { return g_; }

 private:
  Scalar law(const Measurement& x) const noexcept {
    return -(static_cast<Scalar>(m_.a(x)) + c_.beta_r * signed_power(x(1), c_.r2) +
             c_.k * switching(surface(x), c_.phi)) /
           static_cast<Scalar>(m_.b(x));
  }
  Model m_;
  NtsmcGains g_;
  double phi_, r_ = 5.0 / 3.0;
  detail::NtsmcConstants<Scalar> c_;
};

/// FTDO-based continuous NTSMC (9.31)-(9.34), a template over a finite-time observer that
/// exposes the derivative estimate v1 (FiniteTimeDo::v_estimate / v_output, channel 0 = the
/// x1 channel): s = x1 + β⁻¹ x̄2^{p/q} with x̄2 = x2 + d̂ (9.33),
/// u = -b⁻¹[a(x) + β (q/p) x̄2^{2-p/q} + v1 + k sgn(s)|s|^α] (9.34), 0 < α < 1.
/// With `matched = true` the law is the extension (9.43) for matched plus mismatched
/// disturbances, u = -b⁻¹[a(x) + d̂0 + ...], with d̂0 the observer's second estimate (an FTDO
/// with F = I2 on example (9.26) estimates [d, d0]). Remark 9.5: started with z0 = x1(0) and
/// zero derivative estimates, d̂ = v1 = 0 until a disturbance acts and the law is NTSMC's
/// with the continuous reaching law.
template <class Observer, class Model>
class FtdoNtsmc : public SmcObserverSlot<Observer> {
  using Slot = SmcObserverSlot<Observer>;
  static_assert(Observer::l >= 2,
                "dobc::FtdoNtsmc: the finite-time observer must be of order l >= 2 so that its "
                "derivative estimate v1 exists");

 public:
  using typename Slot::Input;
  using typename Slot::Measurement;
  using typename Slot::State;
  using typename Slot::Scalar;
  using Reference = Scalar;
  static constexpr int nc = Slot::nc;

  /// The run-time scalar is the observer's (a float FiniteTimeDo makes a float law: β, p/q,
  /// 2 - p/q, β q/p, k, α rounded once; Model::a, Model::b must then take a float x).
  /// @param obs     the finite-time observer (order l >= 2; configured and initialised)
  /// @param model   the model a(x), b(x) of (9.1)
  /// @param g       the gains β, p, q, k
  /// @param alpha   the exponent α of the reaching law, in (0, 1)
  /// @param matched true for the law (9.43) with the observer's second estimate d̂0
  /// @throws dobc::invalid_argument naming "beta", "p", "q", "p/q", "k", "alpha" or "matched"
  ///         (the observer estimates no matched disturbance).
  FtdoNtsmc(Observer obs, Model model, NtsmcGains g, double alpha, bool matched = false)
      : Slot(std::move(obs)), m_(std::move(model)), g_(g), alpha_(alpha), matched_(matched) {
    detail::check_ntsmc<Scalar>(g);
    detail::smc_alpha(alpha);
    validate::require(!matched || Observer::nd >= 2, "matched",
                      "(9.43) needs an observer whose second estimate is the matched d0");
    r_ = static_cast<double>(g.p) / g.q;
    c_.set(g, r_, alpha);  // c_.phi holds α
  }
  /// Begins at t0: the observer's clock is set to t0 (if it has set_time(); its state is kept)
  /// and the rejected-step count restarts. The previous input (unnamed) is not used.
  /// @param t0 start time
  /// @throws whatever the observer's set_time() throws (the observers of dobc name "t" if not
  ///         finite)
  void start(double t0, const Input&) { this->start_observer(t0); }
  /// One sample: observer step with (dt, u_applied, x) (skipped when dt = 0), then u of (9.34)
  /// (or (9.43)) with the newest d̂ and v1. The time and the reference (unnamed) are not used.
  /// @param dt        the time since the previous sample (0 on the first sample)
  /// @param x         the measured state [x1, x2]
  /// @param u_applied the input applied over the last interval
  /// @return the command u, valid until the next update(); never throws (noexcept); a
  ///         rejected sample (a rejected observer step, non-finite data or command: file
  ///         comment) returns the previous command, the observer as before, counted in
  ///         rejected_samples()
  const Input& update(double, double dt, const Measurement& x, const Reference&,
                      const Input& u_applied) noexcept {
    return this->sample(dt, u_applied, x, [&]() noexcept {
      const auto& e = this->obs_.disturbance_estimate();
      return law(x, e(0), matched_estimate(e), this->obs_.v_estimate(1)(0));
    });
  }
  /// Continuous form: u of (9.34) (or (9.43)) with d̂ and v1 from the observer's state z (time
  /// and reference, unnamed, are not used).
  /// @param z the observer's state
  /// @param x the measured state [x1, x2]
  /// @return the command; throws only what the observer's disturbance_output() and v_output()
  ///         throw
  Input output(double, const State& z, const Measurement& x, const Reference&) const {
    const auto e = this->obs_.disturbance_output(z, x);
    return Input(law(x, e(0), matched_estimate(e), this->obs_.v_output(z, x, 1)(0)));
  }

  /// s = x1 + β⁻¹ (x2 + d̂)^{p/q} (9.33).
  /// @param x    the state [x1, x2]
  /// @param dhat the estimate d̂
  /// @return s; never throws
  Scalar surface(const Measurement& x, Scalar dhat) const {
    return x(0) + signed_power(x(1) + dhat, c_.r) / c_.beta;
  }
  /// v1 (≈ the rate of d̂) at the newest sample.
  /// @return v1 of the x1 channel; throws only what the observer's v_estimate() throws
  Scalar v1() const { return this->obs_.v_estimate(1)(0); }
  /// @return the gains; never throws
  const NtsmcGains& gains() const { return g_; }
  /// @return α; never throws
  double alpha() const { return alpha_; }
  /// @return true for the law (9.43); never throws
  bool matched() const { return matched_; }

 private:
  template <class E>
  Scalar matched_estimate(const E& e) const noexcept {
    if constexpr (Observer::nd >= 2) return matched_ ? static_cast<Scalar>(e(1)) : Scalar(0);
    else return Scalar(0);
  }
  Scalar law(const Measurement& x, Scalar dhat, Scalar dhat0, Scalar v1) const noexcept {
    const Scalar xb = x(1) + dhat;
    const Scalar s = x(0) + signed_power(xb, c_.r) / c_.beta;
    return -(static_cast<Scalar>(m_.a(x)) + dhat0 + c_.beta_r * signed_power(xb, c_.r2) + v1 +
             c_.k * signed_power(s, c_.phi)) /
           static_cast<Scalar>(m_.b(x));
  }
  Model m_;
  NtsmcGains g_;
  double alpha_;
  bool matched_;
  double r_ = 5.0 / 3.0;
  detail::NtsmcConstants<Scalar> c_;  // c_.phi is α here
};

/// `dobc::make_dob_smc(observer, model, c, k[, boundary_layer[, bound]])`.
/// @param obs            the disturbance observer of d
/// @param model          the model a(x), b(x)
/// @param c              the surface gain, > 0
/// @param k              the switching gain, > 0
/// @param boundary_layer the boundary-layer width φ, >= 0
/// @param bound          the estimation-error bound of Theorem 9.1, if known
/// @return the controller
/// @throws dobc::invalid_argument naming "c", "k", "boundary_layer", "lg2" or "ed_max" (see
///         the constructor)
template <class Observer, class Model>
DobSmc<Observer, Model> make_dob_smc(Observer obs, Model model, double c, double k,
                                     double boundary_layer = 0.0,
                                     std::optional<SmcErrorBound> bound = std::nullopt) {
  return DobSmc<Observer, Model>(std::move(obs), std::move(model), c, k, boundary_layer, bound);
}
/// `dobc::make_ftdo_ntsmc(observer, model, gains, alpha[, matched])`.
/// @param obs     the finite-time observer (order l >= 2)
/// @param model   the model a(x), b(x)
/// @param g       the gains β, p, q, k
/// @param alpha   the exponent α, in (0, 1)
/// @param matched true for the law (9.43)
/// @return the controller
/// @throws dobc::invalid_argument naming "beta", "p", "q", "p/q", "k", "alpha" or "matched"
///         (see the constructor)
template <class Observer, class Model>
FtdoNtsmc<Observer, Model> make_ftdo_ntsmc(Observer obs, Model model, NtsmcGains g,
                                           double alpha, bool matched = false) {
  return FtdoNtsmc<Observer, Model>(std::move(obs), std::move(model), g, alpha, matched);
}

}  // namespace dobc
