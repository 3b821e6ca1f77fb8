#pragma once
/// @file
/// The linear extended state observer (ESO) of Chapter 2 (Figure 2.8, (2.25)-(2.29)).
///
/// The uncertain n-th order plant (2.25)-(2.26) with known (nominal) input gain b0,
/// @f$ x_1 = y,\ \dot x_i = x_{i+1}\ (i<n),\ \dot x_n = f(x, d, t) + b_0 u @f$,
/// is extended with the lumped disturbance @f$ x_{n+1} = f @f$, @f$ \dot x_{n+1} = h(t) @f$
/// (2.28). The ESO (2.29) is
/// @f[ \dot z_i = z_{i+1} - \beta_i (z_1 - y)\ (i < n), \quad
///     \dot z_n = z_{n+1} - \beta_n (z_1 - y) + b_0 u, \quad
///     \dot z_{n+1} = -\beta_{n+1} (z_1 - y), @f]
/// i.e. @f$ \dot z = A z + B b_0 u + \beta (y - C z) @f$ with the (n+1)-chain A,
/// @f$ B = e_n @f$, @f$ C = e_1^T @f$. Its estimation error @f$ e = z - x @f$ obeys
/// @f$ \dot e = (A - \beta C) e - b_{n+1} h @f$ (@f$ b_{n+1} @f$ the last unit vector), whose
/// characteristic polynomial is
/// @f[ s^{n+1} + \beta_1 s^n + \dots + \beta_n s + \beta_{n+1} . @f]
/// Bandwidth tuning puts all its roots at @f$ -\omega_o @f$:
/// @f$ s^{n+1} + \dots = (s + \omega_o)^{n+1} @f$, @f$ \beta_i = \binom{n+1}{i}\omega_o^i @f$
/// (design::bandwidth_gains; n = 2, ω_o = 10: β = 30, 300, 1000).
///
/// Sampled form, `EsoDiscretization::exact_zoh` (default): the plant model (A, b0 B) is
/// discretised exactly with the applied input held over the sample,
/// @f$ A_d = e^{AT} @f$, @f$ B_d = \int_0^T e^{A\sigma}d\sigma\, b_0 B @f$ (exact when f is
/// constant over the sample), and the current-estimator form
/// @f[ \bar z_k = A_d z_{k-1} + B_d u_{k-1}, \qquad z_k = \bar z_k + L_c (y_k - C\bar z_k) @f]
/// is used, with @f$ L_c @f$ chosen so that the error matrix @f$ (I - L_c C) A_d @f$ has the
/// eigenvalues @f$ e^{p_i T} @f$ of the continuous error poles @f$ p_i @f$ (for bandwidth
/// tuning, @f$ (z - e^{-\omega_o T})^{n+1} @f$), placed in time-scaled coordinates
/// @f$ S = \mathrm{diag}(1, T, \dots, T^n) @f$, where @f$ S A_d S^{-1} @f$ does not depend on
/// T, so the placement is well conditioned for any T. The poles lie inside the unit circle for
/// every @f$ \omega_o T > 0 @f$, so the sampled ESO is stable at any bandwidth the sampling admits
/// and, for constant f, its error is exactly @f$ ((I - L_c C)A_d)^k e_0 @f$ at the samples.
/// `EsoDiscretization::forward_euler` is the common textbook form
/// @f$ z_k = z_{k-1} + T(A z_{k-1} + B b_0 u_{k-1} + \beta (y_k - C z_{k-1})) @f$; its error
/// matrix is @f$ I + T(A - \beta C) @f$, whose eigenvalues for bandwidth tuning are
/// @f$ 1 - \omega_o T @f$: it diverges for @f$ \omega_o T \ge 2 @f$, and the constructor
/// rejects any configuration whose discrete error matrix has spectral radius >= 1 (naming
/// "Ts"). Both methods use the configured sample time Ts (a required argument of the
/// constructors and of bandwidth(): the loop's Ts, or 0.0 for the continuous form only;
/// discretize(Ts) changes it and validates it). Sample-time rule (core/status.hpp,
/// detail::whole_samples): dt = m Ts with a whole m in [1, max_catch_up_samples] (relative
/// tolerance 1e-6) is accepted as m steps of Ts with u held and the newest y: the discrete
/// update above is applied m times, each with the same u and the same (newest) y (bit for bit
/// m calls of step(Ts, u, y)), so that after m - 1 rejected samples the clock does not lag.
/// Any other dt is rejected (StepStatus::rejected_sample_time). Feed step() the input that
/// was actually applied (after saturation).
/// Run-time scalar (`LinearEso<N, float>`): the design above runs in double, the sampled
/// matrices are cast once. The float exact-ZOH step is an increment form that never rounds
/// the y-sized z_1 into the recursion: with D = (A_d - I) z + B_d u ((A_d - I) computed in
/// double; its first column is zero for the chain), the innovation is
/// ((y_k - y_{k-1}) + eps) - D_1 with eps = y_{k-1} - z_1 (the difference of two close floats
/// is exact), z_{2..n+1} += D + L_c innovation, eps' = (1 - L_c1) innovation, z_1 = y_k - eps'.
/// In the direct form the innovation y - (A_d z + B_d u)_1 cancels two y-sized numbers and
/// its error ulp(y) reaches f_hat amplified by L_c,n+1 ~ T^-n (docs/precision.md: 20-800x
/// smaller f_hat error). Forward Euler in float is z + T dz (already an increment).
/// tests/test_observers_linear_eso.cpp verifies each formula above; tests/test_float_loops.cpp
/// the float forms.
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/entries.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/bandwidth.hpp"
#include "dobc/observers/detail/eso_design.hpp"
#include "dobc/observers/detail/linear_sampled.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"

namespace dobc {

/// How LinearEso::step() discretises (2.29); see the file comment.
enum class EsoDiscretization { exact_zoh, forward_euler };


/// Linear ESO (2.29) of an n-th order integrator chain. `N` is the plant order n (fixed, or
/// `Eigen::Dynamic` with n given at construction); the observer has n + 1 states.
/// `Scalar_` is the scalar of the run-time path (double by default, or float): the state, the
/// signals and the sampled matrices. The design (gains, discretisation, placement, the checks)
/// is always computed in double and the sampled matrices are cast to Scalar once. A float ESO
/// stores the increment form: Ad - I (computed in double before the cast), B_d, L_c, and steps
/// z_k = z_{k-1} + (D + L_c (y_k - z_{k-1,1} - D_1)), D = (A_d - I) z_{k-1} + B_d u, which keeps
/// the innovation accurate to float precision of its own size (docs/precision.md); the double
/// ESO keeps the direct form above, bit for bit as before.
template <int N = Eigen::Dynamic, class Scalar_ = double>
class LinearEso {
 public:
  static_assert(N == Eigen::Dynamic || N >= 1, "dobc::LinearEso<N>: the plant order N must be >= 1");
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::LinearEso<N, Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  /// true for the double observer (the direct form); false: the increment form (class comment)
  static constexpr bool direct_form = std::is_same<Scalar, double>::value;
  static constexpr int nz = (N == Eigen::Dynamic) ? Eigen::Dynamic : N + 1;
  using State = Eigen::Matrix<Scalar, nz, 1>;        ///< z = [x1_hat .. xn_hat, f_hat]
  using Input = Eigen::Matrix<Scalar, 1, 1>;         ///< applied input u
  using Measurement = Eigen::Matrix<Scalar, 1, 1>;   ///< y = x1
  static constexpr int nd = 1;                       ///< f_hat, the lumped disturbance
  using Disturbance = Eigen::Matrix<Scalar, 1, 1>;   ///< f_hat = z_{n+1}
  using StateEstimate = Eigen::Matrix<Scalar, N, 1>; ///< x_hat = [z_1 .. z_n]
  using Gains = Eigen::Matrix<double, nz, 1>;        ///< design-time gains (double)
  using Matrix = Eigen::Matrix<double, nz, nz>;      ///< design-time matrices (double)
  using SampledMatrix = Eigen::Matrix<Scalar, nz, nz>;  ///< A_d (double) or A_d - I (float)
  using SampledVector = Eigen::Matrix<Scalar, nz, 1>;   ///< B_d, L_c in the run-time scalar

  /// Explicit gains @f$ \beta_1..\beta_{n+1} @f$ (n = beta.size() - 1), nominal gain b0.
  /// @param beta   the gains β1..β_{n+1} (n + 1 >= 2 entries; n + 1 = N + 1 for fixed N)
  /// @param b0     the nominal input gain, finite and nonzero
  /// @param Ts     sample time of step() (required: the loop's Ts; 0.0 for the continuous
  ///               form only, then step() returns StepStatus::rejected_sample_time until
  ///               discretize(Ts) is called).
  /// @param method how step() discretises (2.29) (exact_zoh by default)
  /// @throws dobc::invalid_argument naming "beta" (size, non-finite, or A - beta C not
  ///         Hurwitz), "b0" (zero or non-finite), "Ts" (negative, or the discrete error
  ///         matrix has spectral radius >= 1).
  LinearEso(const Eigen::Ref<const Eigen::VectorXd>& beta, double b0, double Ts,
            EsoDiscretization method = EsoDiscretization::exact_zoh)
      : method_(method) {
    validate::require(beta.size() >= 2 && (N == Eigen::Dynamic || beta.size() == N + 1), "beta",
                      beta_size_msg(beta.size()));
    validate::finite(beta, "beta");
    validate::require(std::isfinite(b0) && b0 != 0.0, "b0", "must be finite and nonzero");
    detail::check_sample_time_argument(Ts);
    n1_ = beta.size();
    beta_ = beta;
    b0_ = b0;
    if constexpr (!direct_form) beta_s_ = beta_.template cast<Scalar>();
    b0_s_ = static_cast<Scalar>(b0);
    A_ = Matrix::Zero(n1_, n1_);
    for (Eigen::Index i = 0; i + 1 < n1_; ++i) A_(i, i + 1) = 1.0;
    Matrix E = A_;
    E.col(0) -= beta_;
    validate::hurwitz(E, "beta", "A - beta*C (the ESO error dynamics)");
    z_ = State::Zero(n1_);
    xhat_ = StateEstimate::Zero(n1_ - 1);
    fhat_.setZero();
    zp_ = State::Zero(n1_);
    zc_ = State::Zero(n1_);
    dz_ = State::Zero(n1_);
    if (Ts > 0.0) discretize(Ts);
  }

  /// Bandwidth tuning: all n + 1 error poles at -omega_o,
  /// @f$ \beta_i = \binom{n+1}{i}\omega_o^i @f$. `n` is needed only for N = Dynamic.
  /// @throws as the gain constructor, and naming "omega_o" or "n".
  /// @param omega_o the observer bandwidth, > 0
  /// @param b0      the nominal input gain, finite and nonzero
  /// @param Ts      sample time of step() (required: the loop's Ts; 0.0 for the continuous
  ///                form only)
  /// @param method  how step() discretises (2.29)
  /// @param n       the plant order (needed only for N = Dynamic; 1..50)
  /// @return the tuned observer
  /// @throws dobc::invalid_argument naming "omega_o" (not finite and > 0), "n" (not in 1..50,
  ///         or != N), "omega" (the gains overflow), "b0" or "Ts" (as the gain constructor)
  static LinearEso bandwidth(double omega_o, double b0, double Ts,
                             EsoDiscretization method = EsoDiscretization::exact_zoh, int n = N) {
    validate::positive(omega_o, "omega_o");
    validate::require(n >= 1, "n",
                      "the plant order must be >= 1 (got " +
                          (n == Eigen::Dynamic ? std::string("none: give n for LinearEso<>")
                                               : std::to_string(n)) +
                          ")");
    validate::require(n <= 50, "n", "the plant order must be <= 50 (got " + std::to_string(n) + ")");
    validate::require(N == Eigen::Dynamic || n == N, "n",
                      "must equal the template order N = " + std::to_string(N) + " (got " +
                          std::to_string(n) + ")");
    LinearEso e(design::bandwidth_gains(n + 1, omega_o), b0, 0.0, method);
    e.omega_o_ = omega_o;
    detail::check_sample_time_argument(Ts);
    if (Ts > 0.0) e.discretize(Ts);  // discrete poles at the exact e^{-omega_o Ts}
    return e;
  }

  /// Right-hand side of (2.29), continuous form.
  /// @param t the time (unused by the time-invariant ESO)
  /// @param z the state, n + 1 entries
  /// @param u the input
  /// @param y the measurement
  /// @return dz/dt; never throws
  template <class DZ, class DU, class DY>
  State derivative(double t, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                   const Eigen::MatrixBase<DY>& y) const {
    State dz(n1_);
    derivative(t, z, u, y, dz);
    return dz;
  }
  /// In-place right-hand side (allocation-free for dynamic sizes too).
  /// @param z      the state, n + 1 entries
  /// @param u      the input
  /// @param y      the measurement
  /// @param dz_out receives dz/dt (n + 1 entries, not resized); never throws
  template <class DZ, class DU, class DY, class DD>
  void derivative(double /*t*/, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                  const Eigen::MatrixBase<DY>& y, const Eigen::MatrixBase<DD>& dz_out) const {
    Eigen::MatrixBase<DD>& dz = const_cast<Eigen::MatrixBase<DD>&>(dz_out);
    if constexpr (direct_form) {
      const double e = y(0) - z(0);
      for (Eigen::Index i = 0; i + 1 < n1_; ++i) dz(i) = z(i + 1) + beta_(i) * e;
      dz(n1_ - 1) = beta_(n1_ - 1) * e;
      dz(n1_ - 2) += b0_ * u(0);
    } else {  // in the run-time scalar (the gains cast once, at discretize / construction)
      const Scalar e = y(0) - z(0);
      for (Eigen::Index i = 0; i + 1 < n1_; ++i) dz(i) = z(i + 1) + beta_s_(i) * e;
      dz(n1_ - 1) = beta_s_(n1_ - 1) * e;
      dz(n1_ - 2) += b0_s_ * u(0);
    }
  }
  /// The lumped-disturbance estimate f_hat = z_{n+1}.
  /// @param z the state, n + 1 entries
  /// @return f_hat; never throws
  template <class DZ, class DY>
  Disturbance disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& /*y*/) const {
    return Disturbance(z(n1_ - 1));
  }
  /// The state estimate x_hat = [z_1 .. z_n].
  /// @param z the state, n + 1 entries
  /// @return x_hat; never throws
  template <class DZ, class DY>
  StateEstimate state_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& /*y*/) const {
    return z.head(n1_ - 1);
  }
  /// In-place state estimate x_hat = [z_1 .. z_n] (allocation-free for a run-time n too: z
  /// and x_out may be blocks of pre-sized vectors, as a continuous runner passes them).
  /// @param z     the state, n + 1 entries
  /// @param x_out receives x_hat (n entries, not resized); never throws
  template <class DZ, class DY, class DX>
  void state_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& /*y*/,
                    const Eigen::MatrixBase<DX>& x_out) const {
    Eigen::MatrixBase<DX>& x = const_cast<Eigen::MatrixBase<DX>&>(x_out);
    for (Eigen::Index i = 0; i + 1 < n1_; ++i) x.coeffRef(i) = z.coeff(i);
  }
  /// In-place f_hat = z_{n+1} (for symmetry with the other observers' in-place outputs).
  /// @param z     the state, n + 1 entries
  /// @param d_out receives f_hat (1 entry); never throws
  template <class DZ, class DY, class DE>
  void disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& /*y*/,
                          const Eigen::MatrixBase<DE>& d_out) const {
    const_cast<Eigen::MatrixBase<DE>&>(d_out).coeffRef(0) = z.coeff(n1_ - 1);
  }

  /// One sample with the input APPLIED over the last interval (after saturation) and the
  /// newest measurement y_k (file comment); dt = m Ts (m in [1, max_catch_up_samples]) is m
  /// updates with u and y held. Allocation-free for fixed and dynamic N.
  /// Rejected, with z, the estimates and the clock untouched: u or y not 1-vectors at run time
  /// (StepStatus::rejected_size; fixed sizes other than 1 do not compile), dt not a whole
  /// number of the configured Ts in [1, max_catch_up_samples] (within 1e-6 relative) or no Ts
  /// configured (rejected_sample_time; both methods: the forward-Euler stability bound was
  /// validated for that Ts), non-finite dt, u or y, or a non-finite new state after any of the
  /// m updates (rejected_nonfinite).
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the last interval
  /// @param y  the newest measurement y_k
  /// @return StepStatus::ok, rejected_size, rejected_sample_time or rejected_nonfinite; never
  ///         throws (noexcept)
  template <class DU, class DY>
  StepStatus step(double dt, const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DY>& y) noexcept {
    static_assert(detail::size_fits<1, DU>(), "dobc::LinearEso::step: u must be a 1-vector");
    static_assert(detail::size_fits<1, DY>(), "dobc::LinearEso::step: y must be a 1-vector");
    if constexpr (N != Eigen::Dynamic) {
      // fixed n: propose + commit, the candidate in a local, stored once when it is finite
      Candidate c;
      const StepStatus st = propose(dt, u, y, c);
      if (st == StepStatus::ok) commit(c);
      return st;
    }
    if (!detail::has_size(u, 1) || !detail::has_size(y, 1)) return StepStatus::rejected_size;
    const long m = detail::sample_count(dt, ts_);
    if (m != 1) {
      if (m < 1) return detail::whole_samples_status(m);
      return catch_up(m, dt, u, y);  // dt = m Ts after m - 1 rejected samples (below)
    }
    const Scalar u0 = u.coeff(0), y0 = y.coeff(0);
    if (!std::isfinite(u0) || !std::isfinite(y0)) return StepStatus::rejected_nonfinite;
    if constexpr (N == Eigen::Dynamic && direct_form) {
      if (method_ == EsoDiscretization::exact_zoh) return step_runtime(dt, u0, y0);
    }
    update_once(z_, yref_, eps_, u, y, u0, y0);
    if (!validate::all_finite(zp_)) return StepStatus::rejected_nonfinite;
    z_ = zp_;
    if constexpr (!direct_form) commit_error_coordinates(y0);
    t_ += dt;
    publish();
    return StepStatus::ok;
  }

  /// The outcome of a step that is not committed yet (propose(); fixed order N): the new z, the
  /// estimates it gives and what the commit stores besides.
  struct Candidate {
    State z;             ///< the new z
    StateEstimate xhat;  ///< its x_hat: state_estimate() after commit()
    Disturbance fhat;    ///< its f_hat: disturbance_estimate() after commit()
    double dt;        ///< the accepted dt (the clock advances by it)
    bool one_sample;  ///< float: dt is exactly Ts (the clock counts it: time())
    Scalar y, eps;    // float exact ZOH: the new y_ref and eps of the increment form
    // (no initialisers: propose() writes every member when it returns ok; stores of zeros
    // that propose() overwrites cost on the per-sample path)
    /// @return x_hat of the candidate; never throws
    const StateEstimate& state_estimate() const noexcept { return xhat; }
    /// @return f_hat of the candidate; never throws
    const Disturbance& disturbance_estimate() const noexcept { return fhat; }
  };
  /// Whether propose() / commit() are offered (fixed n): a composite (dobc::Dobc) then commits
  /// the observer only after the command of the sample is known to be good, instead of saving
  /// a snapshot before step() and restoring it after a rejected command.
  static constexpr bool conditional_step = N != Eigen::Dynamic;
  /// step() in two halves: the candidate of step(dt, u, y) into c, the observer unchanged
  /// (const). commit(c) then makes it the observer's state: propose + commit is bit for bit
  /// step() (step() of a fixed order is exactly that); not committing leaves the observer as it
  /// was, as a rejected step() does.
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the last interval
  /// @param y  the newest measurement y_k
  /// @param c  receives the candidate (meaningful when ok is returned)
  /// @return what step() would return; never throws (noexcept)
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE StepStatus propose(double dt, const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DY>& y,
                     Candidate& c) const noexcept {
    static_assert(N != Eigen::Dynamic, "dobc::LinearEso::propose: fixed order N only");
    static_assert(detail::size_fits<1, DU>(), "dobc::LinearEso::propose: u must be a 1-vector");
    static_assert(detail::size_fits<1, DY>(), "dobc::LinearEso::propose: y must be a 1-vector");
    if (!detail::has_size(u, 1) || !detail::has_size(y, 1)) return StepStatus::rejected_size;
    // float: dt == Ts decided on the bits (no soft-double arithmetic per sample on an M4F)
    const bool exact = !direct_form && detail::is_one_sample_bits(dt, ts_);
    const long m = exact ? 1 : detail::sample_count(dt, ts_);
    if (m != 1 && m < 1) return detail::whole_samples_status(m);
    const Scalar u0 = u.coeff(0), y0 = y.coeff(0);
    // (a non-finite u or y makes the candidate non-finite: every entry of it takes B_d u and
    // L_c y, and IEEE arithmetic keeps Inf and NaN; it is checked below)
    c.eps = 0;
    if (m == 1) {
      State dz = State::Zero();  // (zeroed: GCC cannot see that derivative() only writes it)
      candidate_into(z_, yref_, eps_, u, y, u0, y0, c.z, dz, c.eps);
      bool finite = true;  // (entry by entry: the candidate stays in registers, core/entries.hpp)
      detail::for_entries<N + 1>([&](int i) DOBC_ALWAYS_INLINE {
        finite = finite && std::isfinite(c.z.coeff(i));
      });
      if (DOBC_UNLIKELY(!finite)) return StepStatus::rejected_nonfinite;
    } else {
      State zc;  // (locals of their own: c never goes to the out-of-line catch-up)
      Scalar ec = 0;
      if (!catch_up_candidate(m, u, y, u0, y0, zc, ec)) return StepStatus::rejected_nonfinite;
      detail::for_entries<N + 1>([&](int i) DOBC_ALWAYS_INLINE { c.z.coeffRef(i) = zc.coeff(i); });
      c.eps = ec;
    }
    detail::for_entries<N>([&](int i) DOBC_ALWAYS_INLINE { c.xhat.coeffRef(i) = c.z.coeff(i); });
    c.fhat(0) = c.z(N);
    c.dt = dt;
    c.one_sample = exact;
    c.y = y0;
    return StepStatus::ok;
  }
  /// Makes a candidate of propose() the observer's state (z, the estimates, the clock), as
  /// step() would have. Only a candidate for which propose() returned ok, proposed from the
  /// current state (no other step, reset or set_state in between).
  /// @param c the candidate; never throws
  DOBC_ALWAYS_INLINE void commit(const Candidate& c) noexcept {
    static_assert(N != Eigen::Dynamic, "dobc::LinearEso::commit: fixed order N only");
    detail::for_entries<N + 1>([&](int i) DOBC_ALWAYS_INLINE { z_.coeffRef(i) = c.z.coeff(i); });
    if constexpr (!direct_form) {
      if (method_ == EsoDiscretization::exact_zoh) {  // (two scalars, loaded one by one)
        detail::store_scalar(yref_, c.y);
        detail::store_scalar(eps_, c.eps);
      } else {
        yref_ = c.z(0);
        eps_ = 0;
      }
    }
    if constexpr (direct_form) {
      t_ += c.dt;
    } else {  // float: a sample of exactly Ts is counted, time() forms t_ + n Ts
      if (c.one_sample) ++n_;
      else t_ += c.dt;  // (another dt: time() = t0 + the other dt + n Ts)
    }
    detail::for_entries<N>([&](int i) DOBC_ALWAYS_INLINE { xhat_.coeffRef(i) = c.xhat.coeff(i); });
    fhat_.coeffRef(0) = c.fhat.coeff(0);
  }

  /// The run-time state of the observer (not its gains or matrices): z, the stored estimates
  /// and the clock, for a one-level rollback (docs/design.md, the run-time contract, item 3;
  /// detail::Checkpoint). The ESO keeps no measurement history.
  struct Snapshot {
    State z;
    StateEstimate xhat;
    Disturbance fhat;
    double t = 0.0;
    long n = 0;  // float: samples of exactly Ts counted since t (time() = t + n Ts)
    Scalar yref = 0, eps = 0;  // float: z_1 = yref - eps (the increment form's coordinates)
  };
  /// A snapshot of the run-time state, sized for this observer (allocates for a run-time n:
  /// take it at construction time).
  /// @return the snapshot; never throws (beyond std::bad_alloc)
  Snapshot snapshot() const { return Snapshot{z_, xhat_, fhat_, t_, n_, yref_, eps_}; }
  /// Saves the run-time state into s (a snapshot() of this observer: no allocation).
  /// @param s receives z, x_hat, f_hat and the clock; never throws
  void save(Snapshot& s) const noexcept {
    s.z = z_;
    s.xhat = xhat_;
    s.fhat = fhat_;
    s.t = t_;
    s.n = n_;
    s.yref = yref_;
    s.eps = eps_;
  }
  /// Restores the run-time state saved in s (no allocation): every accessor returns what it
  /// returned at save(s), and the next step() continues from there.
  /// @param s a snapshot of this observer (same order n); never throws
  void restore(const Snapshot& s) noexcept {
    z_ = s.z;
    xhat_ = s.xhat;
    fhat_ = s.fhat;
    t_ = s.t;
    n_ = s.n;
    yref_ = s.yref;
    eps_ = s.eps;
  }

  /// f_hat = z_{n+1} at the newest sample (a 1-vector).
  /// @return f_hat; never throws
  const Disturbance& disturbance_estimate() const { return fhat_; }
  /// x_hat = [z_1 .. z_n] at the newest sample.
  /// @return x_hat; never throws
  const StateEstimate& state_estimate() const { return xhat_; }
  /// z = [x1_hat, ..., xn_hat, f_hat].
  /// @return z; never throws
  const State& state() const { return z_; }
  /// Observer clock: t0 of the last reset/initialize/set_state/set_time plus the accepted dt.
  /// A float observer counts the samples of exactly Ts and forms t0 + (the other dt) + n Ts
  /// here, on request (its step does no double arithmetic; one rounding instead of n).
  /// @return the clock; never throws
  double time() const {
    if constexpr (direct_form) return t_;
    else return n_ == 0 ? t_ : t_ + static_cast<double>(n_) * ts_;
  }
  /// Sets the clock (throws naming "t" unless finite).
  /// @param t the time
  /// @throws dobc::invalid_argument naming "t" if not finite
  void set_time(double t) {
    validate::finite(t, "t");
    t_ = t;
    n_ = 0;
  }
  /// z = z0 (zero by default), clock t0. Throws naming "z0" (size, non-finite) or "t0".
  /// @param z0 the state, n + 1 entries
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" (wrong size, not finite) or "t0" (not finite)
  void reset(const State& z0, double t0 = 0.0) {
    check_state(z0, "z0");
    validate::finite(t0, "t0");
    z_ = z0;
    t_ = t0;
    n_ = 0;
    sync_error_coordinates();
    publish();
  }
  /// z = 0, clock 0. Never throws (beyond std::bad_alloc).
  void reset() { reset(State::Zero(n1_)); }
  /// Starts from the first measurement: x1_hat = y0, the other states and f_hat 0, clock t0.
  /// Throws naming "y0" or "t0".
  /// @param y0 the first measurement
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "y0" or "t0" if not finite
  void initialize(const Measurement& y0, double t0 = 0.0) {
    validate::finite(y0, "y0");
    validate::finite(t0, "t0");
    z_.setZero(n1_);
    z_(0) = y0(0);
    t_ = t0;
    n_ = 0;
    sync_error_coordinates();
    publish();
  }
  /// Write-back from a continuous runner: z and the clock t (the ESO keeps no measurement
  /// history). Throws naming "t", "z" or "y".
  /// @param t the time
  /// @param z the state, n + 1 entries
  /// @param y the measurement (checked, not stored)
  /// @throws dobc::invalid_argument naming "t" (not finite), "z" (wrong size, not finite) or
  ///         "y" (not finite); nothing is changed then
  void set_state(double t, const State& z, const Measurement& y) {
    validate::finite(t, "t");
    check_state(z, "z");
    validate::finite(y, "y");
    z_ = z;
    t_ = t;
    n_ = 0;
    sync_error_coordinates();
    publish();
  }

  /// (Re-)discretises for sample time Ts and validates the discrete error matrix
  /// (configuration; allocates). Throws naming "Ts"; on a throw the observer is unchanged.
  /// @param Ts the new sample time, > 0
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, the sampled observer not
  ///         finite, its pole placement failed numerically, or (forward_euler) its error matrix
  ///         has spectral radius >= 1)
  void discretize(double Ts) {
    validate::positive(Ts, "Ts");
    // the design and its checks in one dynamic-size kernel (observers/detail/eso_design.hpp),
    // which throws before anything here is changed
    const detail::EsoSampled s = detail::eso_discretize(
        Eigen::VectorXd(beta_), b0_, omega_o_, Ts, method_ == EsoDiscretization::exact_zoh);
    LinearEso trial = *this;
    trial.t_ = time();  // (float: the counted samples of the old Ts folded into t_)
    trial.n_ = 0;
    trial.ts_ = Ts;
    if constexpr (direct_form) {
      trial.Ad_ = s.Ad;
      trial.Bd_ = s.Bd;
      trial.Lc_ = s.Lc;
    } else {  // the increment form: A_d - I in double, then the cast
      Eigen::MatrixXd D = s.Ad;
      D.diagonal().array() -= 1.0;
      trial.Ad_ = D.cast<Scalar>();
      trial.Bd_ = s.Bd.cast<Scalar>();
      trial.Lc_ = s.Lc.cast<Scalar>();
    }
    if constexpr (N == Eigen::Dynamic && direct_form) {
      if (method_ == EsoDiscretization::exact_zoh) trial.upd_.pack(trial.Ad_, trial.Bd_);
    }
    *this = std::move(trial);
  }

  /// Error matrix of the sampled observer: @f$ (I - L_c C) A_d @f$ (exact_zoh) or
  /// @f$ I + T(A - \beta C) @f$ (forward_euler).
  /// @return the (n+1) x (n+1) error matrix (meaningful once a Ts is configured); never throws
  ///         (beyond std::bad_alloc)
  /// For a float observer: the error matrix of the matrices it runs with (cast to double).
  Matrix discrete_error_matrix() const {
    if (method_ == EsoDiscretization::exact_zoh) {
      Matrix M = Ad();
      if constexpr (direct_form) {
        M.noalias() -= Lc_ * Ad_.row(0);
      } else {
        const Eigen::Matrix<double, 1, nz> a0 = M.row(0);
        M.noalias() -= Lc_.template cast<double>() * a0;
      }
      return M;
    }
    Matrix M = A_;
    M.col(0) -= beta_;
    return Matrix::Identity(n1_, n1_) + ts_ * M;
  }

 private:
  // One update from z (z_ or zc_) into zp_ (dz_ the scratch). The double exact ZOH is the
  // direct form A_d z + B_d u + L_c (y - (A_d z + B_d u)_1); the float one the increment form
  // (Ad_ holds A_d - I): D = (A_d - I) z + B_d u, z + (D + L_c ((y - z_1) - D_1)), with
  // z_1 = yref - eps carried as the last measurement and the small eps (eps_c_: the new eps).
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE void update_once(const State& z, Scalar yref, Scalar eps,
                                      const Eigen::MatrixBase<DU>& u,
                                      const Eigen::MatrixBase<DY>& y, Scalar u0,
                                      Scalar y0) noexcept {
    candidate_into(z, yref, eps, u, y, u0, y0, zp_, dz_, eps_c_);
  }
  // The one update formula: from z into p (dz the scratch, ec the new eps of the float form);
  // p, dz may be members (update_once) or locals (the fixed-size step()), never z.
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE void candidate_into(const State& z, Scalar yref, Scalar eps,
                                         const Eigen::MatrixBase<DU>& u,
                                         const Eigen::MatrixBase<DY>& y, Scalar u0, Scalar y0,
                                         State& p, State& dz, Scalar& ec) const noexcept {
    if constexpr (N != Eigen::Dynamic) {
      // fixed n: entry by entry, unrolled at compile time: the same operations in the same
      // order as the Eigen statements below (the same bits), on scalars the compiler keeps in
      // registers (core/entries.hpp: the packets of Eigen's 3-vector, read back entry by
      // entry, cost a store-forwarding stall on the loop's dependency chain)
      constexpr int n1 = N + 1;
      if (method_ == EsoDiscretization::exact_zoh) {
        Scalar q[n1];  // A_d z + B_d u (float: (A_d - I) z + B_d u)
        detail::for_entries<n1>([&](int i) DOBC_ALWAYS_INLINE {
          Scalar a = Ad_.coeff(i, 0) * z.coeff(0);
          for (int j = 1; j < n1; ++j) a += Ad_.coeff(i, j) * z.coeff(j);
          q[i] = a + Bd_.coeff(i) * u0;
        });
        if constexpr (direct_form) {
          const Scalar innovation = y0 - q[0];
          detail::for_entries<n1>([&](int i) DOBC_ALWAYS_INLINE {
            p.coeffRef(i) = q[i] + Lc_.coeff(i) * innovation;
          });
          (void)ec;
          (void)yref;
          (void)eps;
        } else {  // the increment form (below)
          const Scalar innovation = ((y0 - yref) + eps) - q[0];
          detail::for_entries<n1>([&](int i) DOBC_ALWAYS_INLINE {
            p.coeffRef(i) = z.coeff(i) + (q[i] + Lc_.coeff(i) * innovation);
          });
          ec = innovation - Lc_.coeff(0) * innovation;
          p.coeffRef(0) = y0 - ec;
        }
        (void)dz;
      } else {
        derivative(0.0, z, u, y, dz);
        const Scalar h = static_cast<Scalar>(ts_);
        detail::for_entries<n1>([&](int i) DOBC_ALWAYS_INLINE {
          p.coeffRef(i) = z.coeff(i) + h * dz.coeff(i);
        });
      }
      return;
    }
    if (method_ == EsoDiscretization::exact_zoh) {
      if constexpr (direct_form) {
        detail::matvec<false>(p, Ad_, z);
        p += Bd_ * u0;
        const double innovation = y0 - p(0);
        p += Lc_ * innovation;
        (void)dz;
        (void)ec;
        (void)yref;
        (void)eps;
      } else {
        // z_1 = yref - eps is never rounded into the recursion: (A_d - I) has a zero first
        // column, y - z_1 = (y - yref) + eps (y - yref exact for close floats), and the new
        // eps = y - z_1' = (1 - L_c1) innovation
        detail::matvec<false>(dz, Ad_, z);
        dz += Bd_ * u0;
        const Scalar innovation = ((y0 - yref) + eps) - dz(0);
        dz += Lc_ * innovation;
        p = z + dz;
        ec = innovation - Lc_(0) * innovation;
        p(0) = y0 - ec;
      }
    } else {
      derivative(0.0, z, u, y, dz);
      p = z + static_cast<Scalar>(ts_) * dz;
    }
  }
  // propose() of dt = m Ts, m > 1 (cold): m updates with u and y held from z_ into c (the same
  // operations as m calls of step(Ts, u, y)); false when one of them is not finite
  template <class DU, class DY>
  DOBC_DETAIL_COLD bool catch_up_candidate(long m, const Eigen::MatrixBase<DU>& u,
                                           const Eigen::MatrixBase<DY>& y, Scalar u0, Scalar y0,
                                           State& out, Scalar& eps_out) const noexcept {
    State zc = z_, dz = State::Zero();
    Scalar yr = yref_, ep = eps_;
    for (long k = 0; k < m; ++k) {
      candidate_into(zc, yr, ep, u, y, u0, y0, out, dz, eps_out);
      if (!validate::all_finite(out)) return false;
      zc = out;
      yr = y0;
      ep = eps_out;
    }
    return true;
  }

  // dt = m Ts, m > 1: m updates with u and y held (the same operations as m calls of
  // step(Ts, u, y)), into zc_ (zp_ the second buffer of the fixed-size path), committed only
  // if every update is finite. Out of line: the one-sample path stays as it was.
  template <class DU, class DY>
  DOBC_DETAIL_COLD StepStatus catch_up(long m, double dt, const Eigen::MatrixBase<DU>& u,
                                       const Eigen::MatrixBase<DY>& y) noexcept {
    const Scalar u0 = u.coeff(0), y0 = y.coeff(0);
    if (!std::isfinite(u0) || !std::isfinite(y0)) return StepStatus::rejected_nonfinite;
    bool packed = false;
    if constexpr (N == Eigen::Dynamic && direct_form) {  // (only instantiated for a run-time n)
      packed = method_ == EsoDiscretization::exact_zoh;
      if (packed) {  // run-time n, exact ZOH: step_runtime's pass, in place on zc_
        const double* lc = Lc_.data();
        auto inject = [y0, lc](auto& p) {  // p += Lc (y - p_1)
          const double innovation = y0 - p(0);
          for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += lc[i] * innovation;
        };
        const double* in[2] = {z_.data(), &u0};
        for (long k = 0; k < m; ++k) {
          if (!upd_.apply(in, zc_.data(), n1_, nullptr, inject)) return StepStatus::rejected_nonfinite;
          in[0] = zc_.data();
        }
      }
    }
    Scalar yr = yref_, ep = eps_;
    if (!packed) {
      zc_ = z_;
      for (long k = 0; k < m; ++k) {
        update_once(zc_, yr, ep, u, y, u0, y0);
        if (!validate::all_finite(zp_)) return StepStatus::rejected_nonfinite;
        zc_ = zp_;
        yr = y0;
        ep = eps_c_;
      }
    }
    z_ = zc_;
    if constexpr (!direct_form) {
      yref_ = yr;
      eps_ = ep;
      if (method_ != EsoDiscretization::exact_zoh) sync_error_coordinates();
    }
    t_ += dt;
    publish();
    return StepStatus::ok;
  }

  // Exact-ZOH step() for a run-time n: the same two stages as the fixed-size path,
  // p = Ad z_k + Bd u in one pass of the packed [Ad, Bd] over (z, u) (detail::PackedProduct),
  // then z_{k+1} = p + Lc (y - p_1). (Folding Lc into one matrix, (I - Lc C)(Ad z + Bd u) + Lc y,
  // would cancel terms of the size of Lc, which grows like Ts^-n: 3.7e-8 off at n = 8.)
  StepStatus step_runtime(double dt, double u0, double y0) noexcept {
    const double* in[2] = {z_.data(), &u0};
    const double* lc = Lc_.data();
    auto inject = [y0, lc](auto& p) {  // p += Lc (y - p_1)
      const double innovation = y0 - p(0);
      for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += lc[i] * innovation;
    };
    if (!upd_.apply(in, z_.data(), n1_, nullptr, inject)) return StepStatus::rejected_nonfinite;
    t_ += dt;
    publish();
    return StepStatus::ok;
  }

 public:
  /// Continuous error matrix A - beta C.
  /// @return A - beta C; never throws (beyond std::bad_alloc)
  Matrix error_matrix() const {
    Matrix M = A_;
    M.col(0) -= beta_;
    return M;
  }
  /// @return the continuous gains β; never throws
  const Gains& gains() const { return beta_; }
  /// @return the current-estimator gain L_c (exact_zoh; zero for forward_euler), in the
  ///         run-time scalar; never throws
  const SampledVector& discrete_gain() const { return Lc_; }
  /// @return A_d = e^{A T}: the stored matrix (double), or for a float observer the stored
  ///         A_d - I plus I, in double (a copy); never throws (beyond std::bad_alloc)
  decltype(auto) Ad() const {
    if constexpr (direct_form) {
      return (Ad_);
    } else {
      Matrix M = Ad_.template cast<double>();
      M.diagonal().array() += 1.0;
      return M;
    }
  }
  /// @return the matrix step() multiplies z by: A_d (double) or A_d - I (float); never throws
  const SampledMatrix& sampled_matrix() const { return Ad_; }
  /// @return B_d in the run-time scalar; never throws
  const SampledVector& Bd() const { return Bd_; }
  /// @return b0; never throws
  double b0() const { return b0_; }
  /// @return the plant order n; never throws
  int order() const { return static_cast<int>(n1_ - 1); }
  /// @return Ts (0: continuous form only, not discretised); never throws
  double sample_time() const noexcept { return ts_; }
  /// @return the discretisation method; never throws
  EsoDiscretization method() const { return method_; }

 private:
  // the increment form's coordinates after z was set from outside: z_1 = z_1 - 0
  void sync_error_coordinates() noexcept {
    if constexpr (!direct_form) {
      yref_ = z_(0);
      eps_ = 0;
    }
  }
  // ... after an accepted update with the measurement y0 (eps_c_ the new eps)
  void commit_error_coordinates(Scalar y0) noexcept {
    if (method_ == EsoDiscretization::exact_zoh) {
      yref_ = y0;
      eps_ = eps_c_;
    } else {
      sync_error_coordinates();
    }
  }
  // the stored estimates follow z
  void publish() noexcept {
    if constexpr (N == Eigen::Dynamic && direct_form) {
      detail::copy_n(z_.data(), n1_ - 1, xhat_.data());  // sized once
    } else if constexpr (N == Eigen::Dynamic) {
      for (Eigen::Index i = 0; i + 1 < n1_; ++i) xhat_.coeffRef(i) = z_.coeff(i);
    } else {
      xhat_ = z_.head(n1_ - 1);
    }
    fhat_(0) = z_(n1_ - 1);
  }
  template <class V>
  void check_state(const V& v, const char* param) const {
    if (v.size() != n1_)
      validate::fail(param, "must have n + 1 = " + std::to_string(n1_) + " entries (got " +
                                std::to_string(v.size()) + ")");
    validate::finite(v, param);
  }
  // The size message of beta: what was expected and what was got.
  static std::string beta_size_msg(Eigen::Index got) {
    if (N == Eigen::Dynamic)
      return "must have at least 2 entries (n + 1 gains for a plant of order n >= 1), got " +
             std::to_string(got);
    return "must have N + 1 = " + std::to_string(N + 1) + " entries (the gains of LinearEso<" +
           std::to_string(N) + ">, plant order N = " + std::to_string(N) + "), got " +
           std::to_string(got);
  }
  EsoDiscretization method_;
  Eigen::Index n1_ = 0;
  Gains beta_;
  double b0_ = 1.0;
  double omega_o_ = 0.0;
  Matrix A_;
  double ts_ = 0.0;
  struct NoCopy {};
  std::conditional_t<direct_form, NoCopy, SampledVector> beta_s_;  // float: beta in float
  Scalar b0_s_ = 1;  // b0 in the run-time scalar
  SampledMatrix Ad_;  // A_d (double) or A_d - I (float: the increment form)
  SampledVector Bd_, Lc_;
  double t_ = 0.0;
  long n_ = 0;  // float: samples of exactly Ts since t_ (time()); always 0 for double
  State z_, zp_, zc_, dz_;  // zp_, zc_, dz_: candidates of a step (not run-time state)
  // float, exact ZOH: z_1 = yref_ - eps_ (the last measurement and the small difference; the
  // increment form above); eps_c_ the candidate. Unused by the double observer.
  Scalar yref_ = 0, eps_ = 0, eps_c_ = 0;
  StateEstimate xhat_;
  Disturbance fhat_;
  // run-time n, exact ZOH, double: see step_runtime
  std::conditional_t<N == Eigen::Dynamic && direct_form, detail::PackedProduct, NoCopy> upd_;
};

}  // namespace dobc
