#pragma once
/// @file
/// The frequency-domain disturbance observer of Chapter 2 (Figures 2.1 and 2.4, (2.1)-(2.20))
/// and the DOB for first-order-plus-dead-time models of Chapter 10 (Figure 10.2,
/// (10.15)-(10.27)), which Chapter 11 reuses.
///
/// **Minimum-phase nominal model** (Figure 2.1). For @f$ Y = G_p (U + D) @f$ with nominal
/// model @f$ G_n @f$ and filter @f$ Q @f$ the observer is (2.3)
/// @f[ \hat D = Q G_n^{-1} Y - Q U = Q D_l, \qquad
///     D_l = G_n^{-1} G_p D + (G_n^{-1} G_p - 1) U \;\; (2.2), @f]
/// so the estimation error is @f$ (1 - Q) D_l @f$: its magnitude is @f$ |1 - Q(j\omega)| @f$
/// (Figure 2.2; for @f$ Q = 1/(\lambda s + 1) @f$ (2.11),
/// @f$ |1 - Q(j\omega)| = \lambda\omega/\sqrt{1 + \lambda^2\omega^2} @f$).
/// @f$ Q G_n^{-1} @f$ must be proper: the relative degree of Q must be at least that of
/// @f$ G_n @f$ (the design rule after (2.9)); the constructor rejects any other Q, and also
/// a Q that is not strictly proper, not stable, or whose steady-state gain Q(0) is not 1.
///
/// **Non-minimum-phase and delayed nominal models** (Figure 2.4, (2.12)-(2.20)). The all-pass
/// factorisation (2.15) @f$ G_n = G_{n-} G_{n+} @f$ reflects every right-half-plane zero
/// @f$ z_i @f$ into the left half plane and keeps the delay in the non-invertible part:
/// @f[ G_{n+}(s) = e^{-\tau s}\prod_i \frac{1 - s/z_i}{1 + s/\bar z_i}, \qquad
///     G_{n-} = G_n / G_{n+}, \qquad G_{n+}(0) = 1,\; |G_{n+}(j\omega)| = 1 @f]
/// (for (2.12): @f$ G_{n+} = \frac{-\beta s + 1}{\beta s + 1} e^{-\tau s} @f$). The observer is
/// @f[ \hat D = Q G_{n-}^{-1} Y - Q G_{n+} U , @f]
/// so that with @f$ G_p = G_n @f$, @f$ \hat D = Q G_{n+} D @f$: no steady-state error (both
/// gains are 1) and the all-pass undershoot of @f$ G_{n+} @f$. For a minimum-phase
/// @f$ G_n @f$ without delay, @f$ G_{n+} = 1 @f$ and this is the observer above.
///
/// **FOPDT models** (Figure 10.2). For @f$ G_n = g_n e^{-\theta s} @f$,
/// @f$ g_n = K/(T s + 1) @f$, @f$ Q = 1/(\lambda s + 1) @f$ (10.18), the same construction
/// gives @f$ \hat D_f = Q g_n^{-1} Y - Q e^{-\theta s} U @f$, the input-equivalent estimate
/// that the composite law @f$ U = C - \hat D_f @f$ (10.23) subtracts; see fopdt_dob().
///
/// Realisation: @f$ P_y = Q G_{n-}^{-1} @f$ and the rational part of @f$ P_u = Q G_{n+} @f$ are
/// realised in controllable canonical form (lti::realize), with states @f$ z = [z_y; z_u] @f$:
/// @f[ \dot z_y = A_y z_y + B_y y,\quad \dot z_u = A_u z_u + B_u u(t - \tau),\quad
///     \hat d = C_y z_y + D_y y - C_u z_u . @f]
/// Continuous form: `derivative(t, z, u, y)` takes, when the model has a delay, the DELAYED
/// input @f$ u(t - \tau) @f$ as `u` (the runner keeps no history); use the sampled form for
/// delayed models. Sampled form (sample time Ts a required constructor argument, 0.0 for the
/// continuous form only, or discretize(Ts); step() never re-discretises): `step(dt, u, y)` is
/// exact for a zero-order-held input with any (also fractional) delay (lti::c2d_zoh_delayed,
/// history in an lti::DelayLine) and interpolates y linearly between samples
/// (lti::c2d_hold); it converges to the continuous observer with order 2 in dt.
/// Sample-time rule (core/status.hpp, detail::whole_samples): dt = m Ts with a whole m in
/// [1, max_catch_up_samples] (relative tolerance 1e-6) is accepted as m steps of Ts with u
/// held and the newest y: both filters' discrete updates are applied m times, u is pushed m
/// times into the delay history, and y is interpolated from the previous sample's y to the
/// newest over the first step and held at the newest over the other m - 1 (bit for bit m
/// calls of step(Ts, u, y)); after m - 1 rejected samples the clock does not lag and the
/// delay history stays aligned with time. Any other dt is rejected
/// (StepStatus::rejected_sample_time).
/// tests/test_observers_frequency_dob.cpp verifies each formula above.
#include <cmath>
#include <complex>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/lti/delay_line.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/lti/transfer_function.hpp"
#include "dobc/observers/detail/linear_sampled.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"

namespace dobc {

/// Binomial low-pass Q-filter of order r and time constant lambda,
/// @f[ Q(s) = \frac{1}{(\lambda s + 1)^r} @f]
/// (r = 1 is (2.11)/(2.13)/(10.18)). Relative degree r, Q(0) = 1. Throws naming "order" (not
/// in [1, 50]) or "lambda" (not finite and > 0, or the coefficients overflow).
/// @param order  the order r, in [1, 50]
/// @param lambda the time constant λ > 0
/// @return 1/(λ s + 1)^r, delay 0
/// @throws dobc::invalid_argument naming "order" (not in [1, 50]) or "lambda" (not finite
///         and > 0, or the coefficients overflow)
template <int = 0>
lti::TransferFunction q_binomial(int order, double lambda) {
  validate::require(order >= 1 && order <= 50, "order", "must be in [1, 50]");
  validate::positive(lambda, "lambda");
  Eigen::VectorXd den = Eigen::VectorXd::Ones(1);
  Eigen::VectorXd f(2);
  f << lambda, 1.0;
  for (int i = 0; i < order; ++i) den = lti::poly_multiply(den, f);
  validate::require(validate::all_finite(den), "lambda",
                    "(lambda s + 1)^order has coefficients that overflow");
  return lti::TransferFunction(Eigen::VectorXd::Ones(1), den, 0.0);
}

/// @f$ G_n = G_{n-} G_{n+} @f$ (2.15): `minus` minimum phase and delay-free, `plus` all-pass
/// with the delay and @f$ G_{n+}(0) = 1 @f$.
struct AllpassFactorization {
  lti::TransferFunction minus;
  lti::TransferFunction plus;
  int rhp_zeros = 0;  ///< number of right-half-plane zeros reflected
};

/// All-pass factorisation (2.15) of a nominal model (see the file comment). Zeros on the
/// imaginary axis (|Re z| <= 1e-9 max(1, |z|)) cannot be factorised: throws naming "gn".
/// @param gn the nominal model (nonzero; may have a delay and RHP zeros)
/// @return G_{n-}, G_{n+} and the number of reflected RHP zeros
/// @throws dobc::invalid_argument naming "gn" (zero, or a zero on the imaginary axis), or
///         "num"/"den"/"delay" if gn is not a valid transfer function (gn.validate())
template <int = 0>
AllpassFactorization allpass_factorize(const lti::TransferFunction& gn) {
  gn.validate();
  validate::require(!gn.is_zero(), "gn", "is zero");
  AllpassFactorization f;
  const Eigen::VectorXcd zeros = gn.zeros();
  std::vector<std::complex<double>> lhp, rhp;
  for (Eigen::Index i = 0; i < zeros.size(); ++i) {
    const std::complex<double> z = zeros(i);
    if (!(std::abs(z.real()) > 1e-9 * std::max(1.0, std::abs(z))))
      validate::fail("gn", "has a zero on the imaginary axis (the observer would not be stable)");
    (z.real() > 0.0 ? rhp : lhp).push_back(z);
  }
  f.rhp_zeros = static_cast<int>(rhp.size());
  if (rhp.empty()) {
    f.minus = gn.rational_part();
    f.plus = lti::TransferFunction(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), gn.delay);
    return f;
  }
  // plus = prod (1 - s/z_i)/(1 + s/conj(z_i)) = [prod(-1/z_i) prod(s - z_i)] /
  //        [prod(1/conj z_i) prod(s + conj z_i)]
  Eigen::VectorXcd r(static_cast<Eigen::Index>(rhp.size())), m(static_cast<Eigen::Index>(rhp.size()));
  std::complex<double> cn(1.0, 0.0), cd(1.0, 0.0), kappa(1.0, 0.0);
  for (std::size_t i = 0; i < rhp.size(); ++i) {
    r(static_cast<Eigen::Index>(i)) = rhp[i];
    m(static_cast<Eigen::Index>(i)) = -std::conj(rhp[i]);
    cn *= -1.0 / rhp[i];
    cd *= 1.0 / std::conj(rhp[i]);
    kappa *= -rhp[i] / std::conj(rhp[i]);
  }
  f.plus = lti::TransferFunction(cn.real() * lti::poly_from_roots(r), cd.real() * lti::poly_from_roots(m),
                                 gn.delay);
  // minus = lead * kappa * prod_{LHP}(s - z) * prod(s + conj z_i) / den
  Eigen::VectorXcd all(static_cast<Eigen::Index>(lhp.size() + rhp.size()));
  for (std::size_t i = 0; i < lhp.size(); ++i) all(static_cast<Eigen::Index>(i)) = lhp[i];
  for (std::size_t i = 0; i < rhp.size(); ++i)
    all(static_cast<Eigen::Index>(lhp.size() + i)) = -std::conj(rhp[i]);
  const double lead = gn.num(0);
  f.minus = lti::TransferFunction(lead * kappa.real() * lti::poly_from_roots(all), gn.den, 0.0);
  return f;
}

/// Frequency-domain DOB of Figures 2.1/2.4/10.2 (file comment). `Nzy` and `Nzu` are the
/// orders of @f$ Q G_{n-}^{-1} @f$ and @f$ Q G_{n+} @f$ (deg q.den + deg gn.num, and
/// deg q.den + number of RHP zeros), fixed or `Eigen::Dynamic`.
/// `Scalar_` is the scalar of the run-time path (double by default, or float): the state, the
/// signals, the input history and the sampled matrices. The factorisation, realisation and
/// discretisation are always computed in double and the sampled matrices cast to Scalar once.
/// A float DOB steps the increment form z_k = z_{k-1} + ((Phi - I) z_{k-1} + G w), with
/// Phi - I computed in double before the cast: a Q-filter pole near z = 1 (lambda >> Ts) keeps
/// its distance from 1 to float precision of its own size (docs/precision.md); the double DOB
/// keeps the direct form, bit for bit as before.
template <int Nzy = Eigen::Dynamic, int Nzu = Eigen::Dynamic, class Scalar_ = double>
class FrequencyDob {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::FrequencyDob<Nzy, Nzu, Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  /// true for the double observer (the direct form); false: the increment form (class comment)
  static constexpr bool direct_form = std::is_same<Scalar, double>::value;
  static constexpr int nz = (Nzy == Eigen::Dynamic || Nzu == Eigen::Dynamic) ? Eigen::Dynamic : Nzy + Nzu;
  static constexpr int nd = 1;
  using State = Eigen::Matrix<Scalar, nz, 1>;  ///< z = [z_y; z_u]
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 1, 1>;
  using Disturbance = Eigen::Matrix<Scalar, 1, 1>;  ///< d_hat (input-equivalent)

  /// @param gn nominal model (may have a delay and right-half-plane zeros)
  /// @param q  filter: strictly proper, stable, Q(0) = 1, no delay, relative degree >= that
  ///           of gn
  /// @param Ts sample time of step() (required: the loop's Ts; 0.0 for the continuous form
  ///           only, then step() returns StepStatus::rejected_sample_time until
  ///           discretize(Ts) is called)
  /// @throws dobc::invalid_argument naming "gn" (zero, a zero on the imaginary axis, or a
  ///         filter order other than the template's Nzy/Nzu), "q" (delayed, not strictly
  ///         proper, zero, unstable, Q(0) != 1, or relative degree below that of gn), "Ts"
  ///         (negative, or the discretisation fails: see discretize()), or "num"/"den"/"delay"
  ///         if gn or q is not a valid transfer function.
  FrequencyDob(const lti::TransferFunction& gn, const lti::TransferFunction& q, double Ts) {
    gn.validate();
    q.validate();
    validate::require(q.delay == 0.0, "q", "must have no delay");
    validate::require(q.is_strictly_proper(), "q", "must be strictly proper (a low-pass filter)");
    validate::require(!q.is_zero(), "q", "is zero");
    validate::require(validate::spectral_abscissa(companion_matrix(q.den)) < 0.0, "q", "must be stable");
    const double q0 = q.dc_gain();
    if (!(std::abs(q0 - 1.0) <= 1e-9)) {
      validate::Message os;
      os << "steady-state gain Q(0) must be 1 (got " << q0 << ")";
      validate::fail("q", os.str());
    }
    if (q.relative_degree() < gn.relative_degree()) {
      validate::Message os;
      os << "relative degree of Q (" << q.relative_degree() << ") is below that of Gn ("
         << gn.relative_degree() << "): Q*Gn^-1 would be improper (not realisable)";
      validate::fail("q", os.str());
    }
    detail::check_sample_time_argument(Ts);
    factors_ = allpass_factorize(gn);
    py_tf_ = q * factors_.minus.inverse();
    pu_tf_ = q * factors_.plus.rational_part();
    delay_ = gn.delay;
    const lti::StateSpaceXd sy = lti::realize(py_tf_), su = lti::realize(pu_tf_);
    check_order(sy.nx(), Nzy, "Q*Gn-^-1");
    check_order(su.nx(), Nzu, "Q*Gn+");
    ny_ = sy.nx();
    nu_ = su.nx();
    Ay_ = sy.A;
    By_ = sy.B.col(0);
    Cy_ = sy.C.row(0);
    Dy_ = sy.D(0, 0);
    Au_ = su.A;
    Bu_ = su.B.col(0);
    Cu_ = su.C.row(0);
    Cys_ = Cy_.template cast<Scalar>();
    Dys_ = static_cast<Scalar>(Dy_);
    Cus_ = Cu_.template cast<Scalar>();
    sy_ = sy;
    su_ = su;
    z_ = State::Zero(ny_ + nu_);
    ty_ = SVecY::Zero(ny_);
    tu_ = SVecU::Zero(nu_);
    zc_ = State::Zero(ny_ + nu_);
    est_.setZero();
    if (Ts > 0.0) discretize(Ts);
  }

  /// Continuous form: @f$ \dot z_y = A_y z_y + B_y y @f$, @f$ \dot z_u = A_u z_u + B_u u @f$,
  /// where `u` must be the delayed input u(t - delay()) when the model has a delay.
  /// @param t the time (unused: the filters are time-invariant)
  /// @param z the state [z_y; z_u]
  /// @param u the input (the delayed input u(t - delay()) for a delayed model)
  /// @param y the measurement
  /// @return dz/dt; never throws (beyond std::bad_alloc for dynamic sizes)
  template <class DZ, class DU, class DY>
  State derivative(double t, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                   const Eigen::MatrixBase<DY>& y) const {
    State dz(ny_ + nu_);
    derivative(t, z, u, y, dz);
    return dz;
  }
  /// In-place continuous form (allocation-free for dynamic sizes too; a float observer with
  /// run-time sizes casts its design matrices into temporaries here: the continuous form of a
  /// float observer is a check, not the run-time path).
  /// @param z      the state [z_y; z_u]
  /// @param u      the input (delayed, see above)
  /// @param y      the measurement
  /// @param dz_out receives dz/dt (not resized); never throws
  template <class DZ, class DU, class DY, class DD>
  void derivative(double /*t*/, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                  const Eigen::MatrixBase<DY>& y, const Eigen::MatrixBase<DD>& dz_out) const {
    Eigen::MatrixBase<DD>& dz = const_cast<Eigen::MatrixBase<DD>&>(dz_out);
    // (float: the design matrices cast per call; for double the casts are the matrices)
    dz.head(ny_).noalias() = Ay_.template cast<Scalar>() * z.head(ny_);
    dz.head(ny_) += By_.template cast<Scalar>() * y(0);
    dz.segment(ny_, nu_).noalias() = Au_.template cast<Scalar>() * z.segment(ny_, nu_);
    dz.segment(ny_, nu_) += Bu_.template cast<Scalar>() * u(0);
  }
  /// @f$ \hat d = C_y z_y + D_y y - C_u z_u @f$.
  /// @param z the state [z_y; z_u]
  /// @param y the measurement
  /// @return d_hat; never throws
  template <class DZ, class DY>
  Disturbance disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& y) const {
    Disturbance e;
    e(0) = Cys_.dot(z.head(ny_)) + Dys_ * y(0) - Cus_.dot(z.segment(ny_, nu_));
    return e;
  }
  /// In-place d_hat (z and d_out may be blocks of pre-sized vectors, as a continuous runner
  /// passes them).
  /// @param z     the state [z_y; z_u]
  /// @param y     the measurement
  /// @param d_out receives d_hat (1 entry); never throws
  template <class DZ, class DY, class DE>
  void disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& y,
                          const Eigen::MatrixBase<DE>& d_out) const {
    const_cast<Eigen::MatrixBase<DE>&>(d_out).coeffRef(0) =
        Cys_.dot(z.head(ny_)) + Dys_ * y(0) - Cus_.dot(z.segment(ny_, nu_));
  }

  /// One sample: `u` the input APPLIED over the last interval (after saturation), `y` the
  /// newest measurement; dt = m Ts (m in [1, max_catch_up_samples]) is m samples with u held
  /// (file comment). Allocation-free for fixed and dynamic orders. Rejected, with z, the
  /// input history, the held y, the estimate and the clock untouched: u or y not 1-vectors at
  /// run time (StepStatus::rejected_size; fixed sizes other than 1 do not compile), dt not a
  /// whole number of the configured Ts in [1, max_catch_up_samples] (within 1e-6 relative)
  /// or no Ts configured (rejected_sample_time; a timer jitter therefore never clears the
  /// delay history), non-finite dt, u or y, or a non-finite result of any of the m samples
  /// (rejected_nonfinite).
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the last interval
  /// @param y  the newest measurement
  /// @return StepStatus::ok, rejected_size, rejected_sample_time or rejected_nonfinite; never
  ///         throws (noexcept)
  template <class DU, class DY>
  StepStatus step(double dt, const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DY>& y) noexcept {
    static_assert(detail::size_fits<1, DU>(), "dobc::FrequencyDob::step: u must be a 1-vector");
    static_assert(detail::size_fits<1, DY>(), "dobc::FrequencyDob::step: y must be a 1-vector");
    if (!detail::has_size(u, 1) || !detail::has_size(y, 1)) return StepStatus::rejected_size;
    return step(dt, static_cast<Scalar>(u.coeff(0)), static_cast<Scalar>(y.coeff(0)));
  }
  /// Scalar convenience form of step().
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the last interval
  /// @param y  the newest measurement
  /// @return StepStatus::ok, rejected_sample_time or rejected_nonfinite; never throws
  ///         (noexcept), allocates nothing
  StepStatus step(double dt, Scalar u, Scalar y) noexcept {
    const long m = detail::sample_count(dt, ts_);
    if (m != 1) {
      if (m < 1) return detail::whole_samples_status(m);
      return catch_up(m, dt, u, y);  // dt = m Ts after m - 1 rejected samples (below)
    }
    if (!std::isfinite(u) || !std::isfinite(y)) return StepStatus::rejected_nonfinite;
    const Scalar yp = have_prev_ ? y_prev_ : y;
    const Scalar u_late = line_.delay_samples() == 0 ? u : line_.next_output();  // u_{k-m}
    if constexpr (nz == Eigen::Dynamic && direct_form) {
      // run-time sizes: [z_y; z_u; d_hat] of the next sample in one pass of the packed update
      // (pack_runtime) over ([y_prev, y, u_early, u_late], z), stored only if finite
      const double w[4] = {yp, y, u_early_, u_late};
      const double* in[2] = {w, z_.data()};
      if (!upd_.apply(in, z_.data(), ny_ + nu_, est_.data())) return StepStatus::rejected_nonfinite;
    } else {
      sample(z_, yp, y, u_early_, u_late);
      const Scalar e = Cys_.dot(ty_) + Dys_ * y - Cus_.dot(tu_);
      if (!std::isfinite(e) || !validate::all_finite(ty_) || !validate::all_finite(tu_))
        return StepStatus::rejected_nonfinite;
      z_.head(ny_) = ty_;
      z_.segment(ny_, nu_) = tu_;
      est_(0) = e;
    }
    line_.push(u);
    u_early_ = u_late;
    y_prev_ = y;
    have_prev_ = true;
    t_ += dt;
    return StepStatus::ok;
  }

  /// The run-time state of the observer (not its filters): z, d_hat, the input history
  /// (delay line and the early input of a fractional delay), the held y and the clock, for a
  /// one-level rollback (docs/design.md, the run-time contract, item 3; detail::Checkpoint).
  struct Snapshot {
    State z;
    Disturbance est;
    lti::DelayLine<Eigen::Dynamic, Scalar> line{0.0, 1.0};
    Scalar u_early = 0, y_prev = 0;
    bool have_prev = false;
    double t = 0.0;
  };
  /// A snapshot of the run-time state, sized for this observer (allocates: the delay
  /// history; take it at construction time).
  /// @return the snapshot; never throws (beyond std::bad_alloc)
  Snapshot snapshot() const { return Snapshot{z_, est_, line_, u_early_, y_prev_, have_prev_, t_}; }
  /// Saves the run-time state into s (a snapshot() of this observer, taken since the last
  /// discretize(): no allocation).
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    s.z = z_;
    s.est = est_;
    s.line = line_;  // the same number of samples: copied into s's storage
    s.u_early = u_early_;
    s.y_prev = y_prev_;
    s.have_prev = have_prev_;
    s.t = t_;
  }
  /// Restores the run-time state saved in s (a snapshot of this observer, taken since the
  /// last discretize(): no allocation): every accessor returns what it returned at save(s),
  /// and the next step() continues from there.
  /// @param s the snapshot; never throws
  void restore(const Snapshot& s) noexcept {
    z_ = s.z;
    est_ = s.est;
    line_ = s.line;
    u_early_ = s.u_early;
    y_prev_ = s.y_prev;
    have_prev_ = s.have_prev;
    t_ = s.t;
  }

  /// d_hat at the newest sample.
  /// @return d_hat; never throws
  const Disturbance& disturbance_estimate() const { return est_; }
  /// @return the state z = [z_y; z_u]; never throws
  const State& state() const { return z_; }
  /// Observer clock: t0 of the last reset/set_state/set_time plus the accepted dt.
  /// @return the clock; never throws
  double time() const { return t_; }
  /// Sets the clock (throws naming "t" unless finite).
  /// @param t the time
  /// @throws dobc::invalid_argument naming "t" if not finite
  void set_time(double t) {
    validate::finite(t, "t");
    t_ = t;
  }
  /// Sets z = z0 (zero by default) and the clock to t0, the input history to 0 and clears
  /// the measurement hold; the estimate becomes disturbance_output(z0, 0) until the next
  /// step(). Throws naming "z0" or "t0". (There is no `initialize(y0)`: a d_hat(t0) = 0 start
  /// from one measurement needs the input that held y0, y0/Gn(0), which is not defined for
  /// every model (Gn(0) = 0 or an integrator); use set_operating_point(u0, y0).)
  /// @param z0 the state [z_y; z_u]
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" (wrong size, not finite) or "t0" (not finite)
  void reset(const State& z0, double t0 = 0.0) {
    check_state(z0, "z0");
    validate::finite(t0, "t0");
    z_ = z0;
    line_.reset(Scalar(0));
    u_early_ = 0;
    have_prev_ = false;
    t_ = t0;
    est_(0) = Cys_.dot(z_.head(ny_)) - Cus_.dot(z_.segment(ny_, nu_));
  }
  /// z = 0, clock 0 (see above). Never throws (beyond std::bad_alloc).
  void reset() { reset(State::Zero(ny_ + nu_)); }
  /// Starts at an operating point where the input u0 and the output y0 have been constant
  /// for ever (e.g. a process at its nominal level and flow): both filters at their steady
  /// states @f$ z_y = -A_y^{-1} B_y y_0 @f$, @f$ z_u = -A_u^{-1} B_u u_0 @f$, the input history
  /// and the measurement hold at u0 and y0, and the estimate
  /// @f$ \hat d = P_y(0) y_0 - P_u(0) u_0 = y_0/G_n(0) - u_0 @f$ (0 when y0 = Gn(0) u0).
  /// The clock is left as it is. Throws naming "u0" or "y0".
  /// @param u0 the constant input
  /// @param y0 the constant output
  /// @throws dobc::invalid_argument naming "u0" or "y0" if not finite
  void set_operating_point(double u0, double y0) {
    validate::finite(u0, "u0");
    validate::finite(y0, "y0");
    // (the steady states in double, stored in Scalar)
    z_.head(ny_) = (-(Eigen::MatrixXd(Ay_).partialPivLu().solve(Eigen::VectorXd(By_))) * y0).template cast<Scalar>();
    z_.segment(ny_, nu_) =
        (-(Eigen::MatrixXd(Au_).partialPivLu().solve(Eigen::VectorXd(Bu_))) * u0).template cast<Scalar>();
    line_.reset(static_cast<Scalar>(u0));
    u_early_ = static_cast<Scalar>(u0);
    y_prev_ = static_cast<Scalar>(y0);
    have_prev_ = true;
    est_(0) = Cys_.dot(z_.head(ny_)) + Dys_ * y_prev_ - Cus_.dot(z_.segment(ny_, nu_));
  }
  /// Write-back from a continuous runner: z, the clock t, and y as the previous sample
  /// (measurement hold); the estimate becomes disturbance_output(z, y). The input history is
  /// not touched. Throws naming "t", "z" or "y".
  /// @param t the time
  /// @param z the state [z_y; z_u]
  /// @param y the measurement
  /// @throws dobc::invalid_argument naming "t" (not finite), "z" (wrong size, not finite) or
  ///         "y" (not finite)
  void set_state(double t, const State& z, const Measurement& y) {
    validate::finite(t, "t");
    check_state(z, "z");
    validate::finite(y, "y");
    z_ = z;
    y_prev_ = y(0);
    have_prev_ = true;
    t_ = t;
    est_(0) = Cys_.dot(z_.head(ny_)) + Dys_ * y(0) - Cus_.dot(z_.segment(ny_, nu_));
  }

  /// (Re-)discretises for sample time Ts: step() then accepts dt = m Ts (configuration;
  /// allocates; clears the input history to 0). Throws naming "Ts" (also for
  /// a delay of more than 1e7 samples or a non-finite discretisation); on a throw the
  /// observer is unchanged.
  /// @param Ts the sample time, > 0
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, the sampled observer not
  ///         finite, or a delay of more than 1e7 samples)
  void discretize(double Ts) {
    validate::positive(Ts, "Ts");
    const Eigen::MatrixXd Ay = Ay_, By = By_, Au = Au_, Bu = Bu_;
    // everything that can throw first, so that a failed call leaves the observer unchanged
    // (both results are finite, or the calls throw naming "Ts")
    const lti::HoldDiscretization hy = lti::c2d_hold(Ay, Eigen::MatrixXd(ny_, 0), By, Ts);
    const lti::DelayedZohDiscretization du = lti::c2d_zoh_delayed(Au, Bu, Ts, delay_);
    validate::require(du.m <= 10000000L, "Ts", "the delay is more than 1e7 samples");
    lti::DelayLine<Eigen::Dynamic, Scalar> line(static_cast<double>(du.m) * Ts, Ts, 0.0);
    if constexpr (direct_form) {
      Phi_y_ = hy.Phi;
      Phi_u_ = du.Phi;
    } else {  // the increment form: Phi - I in double, then cast
      Phi_y_ = (hy.Phi - Eigen::MatrixXd::Identity(ny_, ny_)).template cast<Scalar>();
      Phi_u_ = (du.Phi - Eigen::MatrixXd::Identity(nu_, nu_)).template cast<Scalar>();
    }
    G_y0_ = hy.Gamma_w_previous().col(0).template cast<Scalar>();
    L_y_ = hy.Lambda_w.col(0).template cast<Scalar>();
    G_early_ = du.Gamma_early.col(0).template cast<Scalar>();
    G_late_ = du.Gamma_late.col(0).template cast<Scalar>();
    line_ = std::move(line);
    u_early_ = 0;
    ts_ = Ts;
    if constexpr (nz == Eigen::Dynamic && direct_form) pack_runtime();
  }

  /// @f$ Q G_{n-}^{-1} @f$ (y path) and @f$ Q G_{n+} @f$ without its delay (u path).
  /// @return the transfer function; never throws
  const lti::TransferFunction& y_path() const { return py_tf_; }
  /// @return the transfer function; never throws
  const lti::TransferFunction& u_path() const { return pu_tf_; }
  /// Their realisations (A_y, B_y, C_y, D_y) and (A_u, B_u, C_u, 0).
  /// @return the state-space realisation; never throws
  const lti::StateSpaceXd& y_filter() const { return sy_; }
  /// @return the state-space realisation; never throws
  const lti::StateSpaceXd& u_filter() const { return su_; }
  /// @return the all-pass factorisation of gn; never throws
  const AllpassFactorization& factorization() const { return factors_; }
  /// The delay of the nominal model, applied to u.
  /// @return the delay (>= 0); never throws
  double delay() const { return delay_; }
  /// The sampled transition matrices in the run-time scalar: Phi (double) or Phi - I (float,
  /// the increment form).
  /// @return the y-path matrix; never throws
  const Eigen::Matrix<Scalar, Nzy, Nzy>& sampled_y_transition() const noexcept { return Phi_y_; }
  /// @return the u-path matrix; never throws
  const Eigen::Matrix<Scalar, Nzu, Nzu>& sampled_u_transition() const noexcept { return Phi_u_; }
  /// @return Ts (0: continuous form only, not discretised); never throws
  double sample_time() const noexcept { return ts_; }
  /// Whole samples of delay in the sampled form.
  /// @return the number of whole samples; never throws
  long delay_samples() const { return line_.delay_samples(); }

 private:
  using VecY = Eigen::Matrix<double, Nzy, 1>;
  using VecU = Eigen::Matrix<double, Nzu, 1>;
  using SVecY = Eigen::Matrix<Scalar, Nzy, 1>;
  using SVecU = Eigen::Matrix<Scalar, Nzu, 1>;

  // One sample of both filters from zin into ty_, tu_ (fixed sizes, and float with run-time
  // sizes). Double: the direct form t = Phi z + G w (the operations of before the scalar
  // parameter, bit for bit); float: t = z + ((Phi - I) z + G w).
  template <class Z>
  DOBC_ALWAYS_INLINE void sample(const Z& zin, Scalar yp, Scalar y, Scalar u_early, Scalar u_late) noexcept {
    detail::matvec<false>(tu_, Phi_u_, zin.segment(ny_, nu_));
    tu_ += G_early_ * u_early;
    tu_ += G_late_ * u_late;
    if constexpr (!direct_form) tu_ += zin.segment(ny_, nu_);
    detail::matvec<false>(ty_, Phi_y_, zin.head(ny_));
    ty_ += G_y0_ * yp;
    ty_ += L_y_ * y;
    if constexpr (!direct_form) ty_ += zin.head(ny_);
  }

  template <class V>
  void check_state(const V& v, const char* param) const {
    if (v.size() != ny_ + nu_)
      validate::fail(param, "must have " + std::to_string(ny_ + nu_) + " entries (got " +
                                std::to_string(v.size()) + ")");
    validate::finite(v, param);
  }
  static void check_order(Eigen::Index got, int want, const char* what) {
    if (want != Eigen::Dynamic && got != want) {
      validate::Message os;
      os << what << " has order " << got << " but the FrequencyDob template expects " << want;
      validate::fail("gn", os.str());
    }
  }

  // dt = m Ts, m > 1: m samples with u held (the same operations as m calls of step(Ts, u, y)):
  // sample j reads the delay history as it would be after j pushes of u
  // (DelayLine::output_after), y interpolated from the held y over the first and held at y
  // over the others; computed into zc_ (run-time sizes) or ty_/tu_ and zc_ (fixed), and
  // committed (z, d_hat, u pushed m times, y held) only if every sample is finite. Out of
  // line: the one-sample path stays as it was.
  DOBC_DETAIL_COLD StepStatus catch_up(long m, double dt, Scalar u, Scalar y) noexcept {
    if (!std::isfinite(u) || !std::isfinite(y)) return StepStatus::rejected_nonfinite;
    const bool delayed = line_.delay_samples() != 0;
    Scalar yp = have_prev_ ? y_prev_ : y;
    Scalar u_early = u_early_, u_late = u;
    Disturbance e = est_;
    zc_ = z_;
    for (long j = 0; j < m; ++j) {
      u_late = delayed ? line_.output_after(j, u) : u;
      if constexpr (nz == Eigen::Dynamic && direct_form) {
        const double w[4] = {yp, y, u_early, u_late};
        const double* in[2] = {w, zc_.data()};
        if (!upd_.apply(in, zc_.data(), ny_ + nu_, e.data())) return StepStatus::rejected_nonfinite;
      } else {
        sample(zc_, yp, y, u_early, u_late);
        e(0) = Cys_.dot(ty_) + Dys_ * y - Cus_.dot(tu_);
        if (!std::isfinite(e(0)) || !validate::all_finite(ty_) || !validate::all_finite(tu_))
          return StepStatus::rejected_nonfinite;
        zc_.head(ny_) = ty_;
        zc_.segment(ny_, nu_) = tu_;
      }
      u_early = u_late;
      yp = y;
    }
    z_ = zc_;
    est_ = e;
    for (long j = 0; j < m; ++j) line_.push(u);
    u_early_ = u_late;
    y_prev_ = y;
    have_prev_ = true;
    t_ += dt;
    return StepStatus::ok;
  }

  // Run-time sizes: the sampled update with the estimate folded in,
  //   [t_y; t_u; d_hat] = M1 [y_prev, y, u_early, u_late]^T + M2 [z_y; z_u], with
  //   M1 = [G_y0 L_y 0 0; 0 0 G_early G_late; Cy G_y0, Cy L_y + Dy, -Cu G_early, -Cu G_late],
  //   M2 = [Phi_y 0; 0 Phi_u; Cy Phi_y, -Cu Phi_u] (d_hat = Cy t_y + Dy y - Cu t_u).
  void pack_runtime() {
    const Eigen::Index m = ny_ + nu_;
    Eigen::MatrixXd M1 = Eigen::MatrixXd::Zero(m + 1, 4), M2 = Eigen::MatrixXd::Zero(m + 1, m);
    M1.block(0, 0, ny_, 1) = G_y0_;
    M1.block(0, 1, ny_, 1) = L_y_;
    M1.block(ny_, 2, nu_, 1) = G_early_;
    M1.block(ny_, 3, nu_, 1) = G_late_;
    M1(m, 0) = Cy_.dot(G_y0_);
    M1(m, 1) = Cy_.dot(L_y_) + Dy_;
    M1(m, 2) = -Cu_.dot(G_early_);
    M1(m, 3) = -Cu_.dot(G_late_);
    M2.block(0, 0, ny_, ny_) = Phi_y_;
    M2.block(ny_, ny_, nu_, nu_) = Phi_u_;
    M2.block(m, 0, 1, ny_) = Cy_ * Phi_y_;
    M2.block(m, ny_, 1, nu_) = -Cu_ * Phi_u_;
    upd_.pack(M1, M2);
  }

  AllpassFactorization factors_;
  lti::TransferFunction py_tf_, pu_tf_;
  lti::StateSpaceXd sy_, su_;
  double delay_ = 0.0;
  Eigen::Index ny_ = 0, nu_ = 0;
  // design (double): the realisations
  Eigen::Matrix<double, Nzy, Nzy> Ay_;
  VecY By_;
  Eigen::Matrix<double, 1, Nzy> Cy_;
  double Dy_ = 0.0;
  Eigen::Matrix<double, Nzu, Nzu> Au_;
  VecU Bu_;
  Eigen::Matrix<double, 1, Nzu> Cu_;
  // run time (Scalar): the sampled filters (Phi, or Phi - I in float) and the output map
  Eigen::Matrix<Scalar, Nzy, Nzy> Phi_y_;
  SVecY G_y0_, L_y_;
  Eigen::Matrix<Scalar, Nzu, Nzu> Phi_u_;
  SVecU G_early_, G_late_;
  Eigen::Matrix<Scalar, 1, Nzy> Cys_;
  Scalar Dys_ = 0;
  Eigen::Matrix<Scalar, 1, Nzu> Cus_;
  double ts_ = 0.0;
  double t_ = 0.0;
  lti::DelayLine<Eigen::Dynamic, Scalar> line_{0.0, 1.0};
  Scalar u_early_ = 0, y_prev_ = 0;
  bool have_prev_ = false;
  State z_, zc_;  // zc_: the candidate of a catch-up step (not run-time state)
  SVecY ty_;
  SVecU tu_;
  Disturbance est_;
  detail::PackedProduct upd_;  // run-time sizes, double: pack_runtime()
};

/// The first-order-plus-dead-time model @f$ G_n(s) = K e^{-\theta s}/(T s + 1) @f$.
/// Throws naming "K" (zero / not finite), "T" or "theta".
/// @param K     the gain, finite and nonzero
/// @param T     the time constant, > 0
/// @param theta the dead time, >= 0
/// @return K e^{-θ s}/(T s + 1)
/// @throws dobc::invalid_argument naming "K" (zero, not finite), "T" (not finite and > 0) or
///         "theta" (negative, not finite)
template <int = 0>
lti::TransferFunction fopdt(double K, double T, double theta) {
  validate::require(std::isfinite(K) && K != 0.0, "K", "must be finite and nonzero");
  validate::positive(T, "T");
  validate::nonnegative(theta, "theta");
  Eigen::VectorXd num(1), den(2);
  num << K;
  den << T, 1.0;
  return lti::TransferFunction(num, den, theta);
}

/// The DOB of Figure 10.2 for an FOPDT model (Chapters 10-11):
/// @f$ \hat D_f = Q g_n^{-1} Y - Q e^{-\theta s} U @f$ with @f$ g_n = K/(T s+1) @f$ and
/// @f$ Q = 1/(\lambda s+1) @f$ (10.18); a first-order model and filter, so
/// FrequencyDob<1, 1>. The composite law is @f$ U = C - \hat D_f @f$ (10.23).
/// Example (10.29)-(10.30): `fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0)` (minutes).
/// @param K      the model gain, finite and nonzero
/// @param T      the model time constant, > 0
/// @param theta  the model dead time, >= 0
/// @param lambda the filter time constant λ > 0
/// @param Ts     sample time of step() (required: the loop's Ts; 0.0 for the continuous form
///               only)
/// @return the observer (`fopdt_dob<float>(...)`: the float observer of the same design)
/// @throws dobc::invalid_argument naming "K", "T", "theta", "lambda" or "Ts"
template <class Scalar = double>
FrequencyDob<1, 1, Scalar> fopdt_dob(double K, double T, double theta, double lambda, double Ts) {
  return FrequencyDob<1, 1, Scalar>(fopdt(K, T, theta), q_binomial(1, lambda), Ts);
}
/// Alias for the Chapter 10-11 observer type.
using FopdtDob = FrequencyDob<1, 1>;

}  // namespace dobc
