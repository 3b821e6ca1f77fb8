#pragma once
/// @file
/// The time-domain linear disturbance observer of Chapter 2 (Figure 2.6, (2.21)-(2.24); the
/// same observer is (1.26) of Figure 1.9 and the DO of Chapters 12 and 15).
///
/// For the plant (2.21)
/// @f[ \dot x = A x + B_u u + B_d d, \qquad x \in \mathbb{R}^{n_x},\; u \in \mathbb{R}^{n_u},
///     \; d \in \mathbb{R}^{n_d}, @f]
/// with the whole state x measured, the observer (2.22) is
/// @f[ \dot z = -L B_d z - L\,(B_d L x + A x + B_u u), \qquad \hat d = z + L x, @f]
/// with gain @f$ L \in \mathbb{R}^{n_d \times n_x} @f$. The estimation error
/// @f$ e_d = \hat d - d @f$ (2.23) obeys (2.24)
/// @f[ \dot e_d = -L B_d\, e_d - \dot d , @f]
/// so the observer is BIBO stable, and exact in steady state for constant disturbances, iff
/// @f$ -L B_d @f$ is Hurwitz: the constructor rejects any other L. Multi-input disturbances
/// (n_d > 1) are handled as they stand.
///
/// Sampled form: `step(dt, u, x)` advances z by the exact discretisation of (2.22) with the
/// applied input u held over the sample (zero-order hold, as a ZOH actuator applies it) and
/// the measured state interpolated linearly between the previous and the newest sample
/// (first-order hold), lti::c2d_hold(). The sample time Ts is configured (a required
/// constructor argument, 0.0 for the continuous form only, or discretize(Ts)); step() never
/// re-discretises or allocates. The discrete observer is therefore stable for every
/// sample time, and converges to the continuous one with order 2 in dt (order 1 on the very
/// first sample, where no previous x exists and x is held).
/// Sample-time rule (core/status.hpp, detail::whole_samples): dt = m Ts with a whole m in
/// [1, max_catch_up_samples] (relative tolerance 1e-6) is accepted as m steps of Ts with u
/// held and the newest x: the discrete update is applied m times, the first from the previous
/// sample's x to the newest, the other m - 1 with x held at the newest (bit for bit m calls of
/// step(Ts, u, x)); after m - 1 rejected samples the clock therefore does not lag. Any other
/// dt is rejected (StepStatus::rejected_sample_time).
/// LinearDoHold::zoh_model (a constructor argument) replaces the first-order hold of x by the
/// exact sampled model of the plant under a ZOH input (the enum's comment): same update form,
/// other matrices, and no disturbance estimate on the nominal sampled plant.
/// tests/test_observers_linear_do.cpp verifies each formula above.
#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#if DOBC_DESIGN_DEFINITIONS_ANY
#include <Eigen/QR>
#endif

#include "dobc/core/entries.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/observers/detail/linear_sampled.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"

namespace dobc {

/// How the sampled LinearDo reconstructs the plant between two samples (LinearDo's constructor,
/// discretize()).
enum class LinearDoHold {
  /// The default: x interpolated linearly between the samples (first-order hold) in the exact
  /// discretisation of (2.22); converges to the continuous observer with order 2 in Ts. Under a
  /// ZOH input the nominal plant's x is not linear over a sample, so without a disturbance the
  /// estimate is O(Ts^2), not 0.
  first_order,
  /// Consistent with a ZOH input: the disturbance over the last sample, read off the exact
  /// sampled model x_k = A_d x_{k-1} + G_u u_{k-1} + G_d d (u and d held) as
  /// d_k = G_d^+ (x_k - A_d x_{k-1} - G_u u_{k-1}), filtered by the observer's own error
  /// dynamics: d̂_k = Φ d̂_{k-1} + (I - Φ) d_k, Φ = e^{-L B_d T_s}. Without a disturbance, on the
  /// nominal sampled plant, d̂ = 0 to rounding (a DOBC then equals its baseline; Chapter 15);
  /// a constant disturbance is estimated exactly once e_k = Φ e_{k-1} has decayed. G_d must have
  /// full column rank (else "Bd" is named).
  zoh_model
};

namespace detail {
/// The sampled LinearDo in its update form z_k = Φ z_{k-1} + Γ_u u + Γ_x0 x_{k-1} + Λ_x x_k
/// (z = d̂ - L x), all in double.
struct LinearDoSampled {
  Eigen::MatrixXd Phi, Gamma_u, Gamma_x0, Lambda_x;
};
/// LinearDoHold::zoh_model's matrices: with [A_d | G_u G_d] = c2d_zoh(A, [B_u B_d], T_s) and
/// Ψ = I - Φ: Γ_u = -Ψ G_d^+ G_u, Γ_x0 = Φ L - Ψ G_d^+ A_d, Λ_x = Ψ G_d^+ - L (Φ unchanged).
/// @throws dobc::invalid_argument naming "Bd" (G_d rank deficient at this Ts) or "Ts" (a
///         result not finite)
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LinearDoSampled linear_do_zoh_model(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                    const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& L,
                                    const Eigen::MatrixXd& Phi, double Ts) {
  const Eigen::Index n = A.rows(), nu = Bu.cols(), nd = Bd.cols();
  Eigen::MatrixXd B(n, nu + nd);
  B << Bu, Bd;
  const auto p = lti::c2d_zoh(A, B, Ts);
  const Eigen::MatrixXd Gu = p.Bd.leftCols(nu), Gd = p.Bd.rightCols(nd);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Gd);
  // rank relative to the largest pivot, and that pivot against the scale Ts |Bd| of G_d (a G_d
  // that vanishes as a whole, e.g. a full period of an undamped mode, has only round-off pivots)
  const double scale = Ts * Bd.cwiseAbs().maxCoeff();
  if (qr.rank() < nd || !(qr.maxPivot() > 1e-10 * scale))
    validate::fail("Bd", "the sampled disturbance matrix G_d = int_0^Ts e^{A s} ds Bd is rank "
                         "deficient (LinearDoHold::zoh_model needs full column rank)");
  const Eigen::MatrixXd Gdp = qr.solve(Eigen::MatrixXd::Identity(n, n));  // the left inverse
  Eigen::MatrixXd Psi = -Phi;
  Psi.diagonal().array() += 1.0;
  LinearDoSampled r;
  r.Phi = Phi;
  r.Gamma_u = -(Psi * Gdp * Gu);
  r.Gamma_x0 = Phi * L - Psi * Gdp * p.Ad;
  r.Lambda_x = Psi * Gdp - L;
  if (!validate::all_finite(r.Gamma_u) || !validate::all_finite(r.Gamma_x0) ||
      !validate::all_finite(r.Lambda_x))
    validate::fail("Ts", "the ZOH-model sampled observer is not finite at this sample time");
  return r;
}
#else
DOBC_KERNEL
LinearDoSampled linear_do_zoh_model(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                    const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& L,
                                    const Eigen::MatrixXd& Phi, double Ts);
#endif
}  // namespace detail

/// Time-domain linear disturbance observer (2.22). Sizes may be fixed or `Eigen::Dynamic`.
/// @tparam Nx plant states (all measured), @tparam Nu inputs, @tparam Nd disturbances.
/// @tparam Scalar_ the scalar of the run-time path (double by default, or float): z, the
///         signals and the sampled matrices. The design (A, Bu, Bd, L, the discretisation) is
///         always double; a float observer stores the sampled matrices cast once and recurses
///         on the estimate itself, in increments (z = d̂ - L x is large where L x is, and
///         d̂ = z + L x cancels): d̂_k = d̂_{k-1} + ((Φ - I) d̂_{k-1} + Γ_u u + G x_{k-1}
///         + H (x_k - x_{k-1})) with Φ - I, H = Λ_x + L and G = Γ_x0 + Λ_x + (I - Φ) L
///         computed in double before the cast; z = d̂ - L x is computed for state() only
///         (docs/precision.md). The double observer keeps the direct form, bit for bit.
template <int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic, int Nd = Eigen::Dynamic,
          class Scalar_ = double>
class LinearDo {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::LinearDo<Nx, Nu, Nd, Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  /// true for the double observer (the direct form); false: the increment form (class comment)
  static constexpr bool direct_form = std::is_same<Scalar, double>::value;
  static constexpr int nz = Nd;  ///< internal state size (Eigen::Dynamic allowed)
  static constexpr int nd = Nd;  ///< size of the disturbance estimate
  using State = Eigen::Matrix<Scalar, Nd, 1>;        ///< internal variable z
  using Input = Eigen::Matrix<Scalar, Nu, 1>;        ///< applied input u
  using Measurement = Eigen::Matrix<Scalar, Nx, 1>;  ///< measured plant state x
  using Disturbance = Eigen::Matrix<Scalar, Nd, 1>;  ///< disturbance estimate d_hat
  using MatrixA = Eigen::Matrix<double, Nx, Nx>;
  using MatrixBu = Eigen::Matrix<double, Nx, Nu>;
  using MatrixBd = Eigen::Matrix<double, Nx, Nd>;
  using MatrixL = Eigen::Matrix<double, Nd, Nx>;
  using MatrixF = Eigen::Matrix<double, Nd, Nd>;
  using SampledF = Eigen::Matrix<Scalar, Nd, Nd>;  ///< Φ (double) or Φ - I (float)

  /// @param A  n_x x n_x,  @param Bu n_x x n_u,  @param Bd n_x x n_d,  @param L n_d x n_x.
  /// @param Ts sample time of step() (required: the loop's Ts; 0.0 for the continuous form
  ///           only, then step() returns StepStatus::rejected_sample_time until
  ///           discretize(Ts) is called).
  /// @param hold how the sampled form reconstructs the plant between samples (LinearDoHold:
  ///           first_order by default, or zoh_model)
  /// @throws dobc::invalid_argument naming "A" (not square, wrong fixed size, not finite),
  ///         "Bu" or "Bd" (not n_x rows, no column, wrong fixed size, not finite), "L" (not
  ///         n_d x n_x, not finite, or -L*Bd not Hurwitz) or "Ts" (negative or not finite; for
  ///         Ts > 0 also as discretize(Ts), including its "Bu" / "Bw" overflow case).
  template <class DA, class DBu, class DBd, class DL>
  LinearDo(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBu>& Bu,
           const Eigen::MatrixBase<DBd>& Bd, const Eigen::MatrixBase<DL>& L, double Ts,
           LinearDoHold hold = LinearDoHold::first_order)
      : hold_(hold) {
    static_assert(fits<DA>(Nx, Nx), "dobc::LinearDo: A must be Nx x Nx");
    static_assert(fits<DBu>(Nx, Nu), "dobc::LinearDo: Bu must be Nx x Nu");
    static_assert(fits<DBd>(Nx, Nd), "dobc::LinearDo: Bd must be Nx x Nd");
    static_assert(fits<DL>(Nd, Nx), "dobc::LinearDo: L must be Nd x Nx");
    validate::square(A, "A");
    const Eigen::Index n = A.rows();
    if (Nx != Eigen::Dynamic) validate::shape(A, Nx, Nx, "A");
    validate::require(Bu.rows() == n && Bu.cols() >= 1 && (Nu == Eigen::Dynamic || Bu.cols() == Nu),
                      "Bu", shape_msg(n, Nu, Bu.rows(), Bu.cols()));
    validate::require(Bd.rows() == n && Bd.cols() >= 1 && (Nd == Eigen::Dynamic || Bd.cols() == Nd),
                      "Bd", shape_msg(n, Nd, Bd.rows(), Bd.cols()));
    validate::shape(L, Bd.cols(), n, "L");
    validate::finite(A, "A");
    validate::finite(Bu, "Bu");
    validate::finite(Bd, "Bd");
    validate::finite(L, "L");
    detail::check_sample_time_argument(Ts);
    A_ = A;
    Bu_ = Bu;
    Bd_ = Bd;
    L_ = L;
    if constexpr (!direct_form) Ls_ = L_.template cast<Scalar>();
    F_ = -(L_ * Bd_);
    validate::hurwitz(F_, "L", "-L*Bd (the error dynamics (2.24) of the observer)");
    Gx_ = -(L_ * (Bd_ * L_ + A_));
    Gu_ = -(L_ * Bu_);
    const Eigen::Index nd = Bd_.cols();
    z_ = State::Zero(nd);
    est_ = Disturbance::Zero(nd);
    tmp_ = State::Zero(nd);
    zc_ = State::Zero(nd);
    etmp_ = Disturbance::Zero(nd);
    x_prev_ = Measurement::Zero(n);
    xk_ = Measurement::Zero(n);
    uk_ = Input::Zero(Bu_.cols());
    // discretize() sets the sampled matrices; a continuous-only observer (Ts = 0) keeps the
    // fixed-size ones zero, so that copying it reads no uninitialised storage
    zero_if_fixed(Phi_);
    zero_if_fixed(Gam_u_);
    zero_if_fixed(Gam_x0_);
    zero_if_fixed(Lam_x_);
    if (Ts > 0.0) discretize(Ts);
  }

  /// Right-hand side of (2.22) (continuous form, for the runner).
  /// The time argument (unnamed) is not used; sizes are not checked.
  /// @param z the state, n_d entries
  /// @param u the applied input, n_u entries
  /// @param x the measured state, n_x entries
  /// @return dz/dt; never throws (beyond std::bad_alloc for dynamic sizes: the result is
  ///         allocated; the in-place overload allocates nothing)
  template <class DZ, class DU, class DY>
  State derivative(double /*t*/, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                   const Eigen::MatrixBase<DY>& x) const {
    State dz(F_.rows());
    derivative(0.0, z, u, x, dz);
    return dz;
  }
  /// In-place right-hand side (allocation-free for dynamic sizes too).
  /// The time argument (unnamed) is not used; sizes are not checked.
  /// @param z      the state, n_d entries
  /// @param u      the applied input, n_u entries
  /// @param x      the measured state, n_x entries
  /// @param dz_out receives dz/dt (n_d entries); never throws
  template <class DZ, class DU, class DY, class DD>
  void derivative(double /*t*/, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                  const Eigen::MatrixBase<DY>& x, const Eigen::MatrixBase<DD>& dz_out) const {
    Eigen::MatrixBase<DD>& dz = const_cast<Eigen::MatrixBase<DD>&>(dz_out);
    if constexpr (direct_form) {
      dz.noalias() = F_ * z;
      dz.noalias() += Gx_ * x;
      dz.noalias() += Gu_ * u;
    } else {
      dz.noalias() = F_.template cast<Scalar>() * z;
      dz.noalias() += Gx_.template cast<Scalar>() * x;
      dz.noalias() += Gu_.template cast<Scalar>() * u;
    }
  }
  /// @f$ \hat d = z + L x @f$.
  /// Sizes are not checked.
  /// @param z the state, n_d entries
  /// @param x the measured state, n_x entries
  /// @return d̂; never throws (beyond std::bad_alloc for dynamic sizes)
  template <class DZ, class DY>
  Disturbance disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& x) const {
    Disturbance e = z;
    e.noalias() += run_gain() * x;
    return e;
  }
  /// In-place @f$ \hat d = z + L x @f$ (allocation-free for dynamic sizes too: z, x and d_out
  /// may be blocks of pre-sized vectors, as a continuous runner passes them).
  /// Sizes are not checked.
  /// @param z     the state, n_d entries
  /// @param x     the measured state, n_x entries
  /// @param d_out receives d̂ (n_d entries, not resized; must not alias z or x); never throws
  template <class DZ, class DY, class DE>
  void disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>& x,
                          const Eigen::MatrixBase<DE>& d_out) const {
    Eigen::MatrixBase<DE>& e = const_cast<Eigen::MatrixBase<DE>&>(d_out);
    e = z;
    e.noalias() += run_gain() * x;
  }

  /// One sample: `u` is the input that was APPLIED over the last interval (after saturation),
  /// `x` the newest measured state. Exact mixed ZOH/FOH update (file comment), then
  /// @f$ \hat d_k = z_k + L x_k @f$; the clock advances by dt. dt = m Ts (m in
  /// [1, max_catch_up_samples]) is m such updates, u held, x held at the newest after the
  /// first (file comment). Allocation-free for fixed and dynamic sizes. Rejected, with z, the
  /// estimate, the held x and the clock untouched: wrong run-time sizes
  /// (StepStatus::rejected_size; wrong fixed sizes do not compile), dt not a whole number of
  /// the configured Ts in [1, max_catch_up_samples] (within 1e-6 relative), or no Ts configured
  /// (rejected_sample_time; call discretize(Ts) to change it), non-finite dt, u or x, or a
  /// non-finite result of any of the m updates (rejected_nonfinite).
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the interval (held)
  /// @param x  the newest measured state
  /// @return StepStatus::ok, rejected_size, rejected_sample_time or rejected_nonfinite (see
  ///         above); never throws (noexcept), allocates nothing
  // Always inlined: left to GCC, whether this step and its 3 x 3 products became calls
  // depended on the rest of the translation unit (bench_loop's MAGLEV update, one call per
  // sample: 25 ns with the products out of line, 14.8 ns inlined).
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE StepStatus step(double dt, const Eigen::MatrixBase<DU>& u,
                                     const Eigen::MatrixBase<DY>& x) noexcept {
    static_assert(detail::size_fits<Nu, DU>(), "dobc::LinearDo::step: u must be an Nu-vector");
    static_assert(detail::size_fits<Nx, DY>(), "dobc::LinearDo::step: x must be an Nx-vector");
    if (!detail::has_size(u, Gu_.cols()) || !detail::has_size(x, A_.rows()))
      return StepStatus::rejected_size;
    // float: dt == Ts decided on the bits and such a sample counted by the clock (time()), so
    // that the step does no double arithmetic (no soft-double calls per sample on an M4F)
    if constexpr (conditional_step) {  // fixed sizes: the two halves below
      Candidate c;
      const StepStatus st = propose(dt, u, x, c);
      if (st == StepStatus::ok) commit(c);
      return st;
    } else {
      const bool exact = !direct_form && detail::is_one_sample_bits(dt, ts_);
      const long m = exact ? 1 : detail::sample_count(dt, ts_);
      if (m != 1) {
        if (m < 1) return detail::whole_samples_status(m);
        return catch_up(m, dt, u, x);  // dt = m Ts after m - 1 rejected samples (below)
      }
      if constexpr (direct_form) return step_runtime(dt, u, x);  // one packed pass (below)
      else return step_increment(1, dt, u, x, exact);  // float (class comment)
    }
  }

  /// Whether propose() / commit() are offered (fixed sizes): a composite (dobc::Dobc) then
  /// commits the observer only once the command of the sample is known to be good, instead of
  /// saving a snapshot before step() and restoring it after a rejected command.
  static constexpr bool conditional_step =
      Nx != Eigen::Dynamic && Nu != Eigen::Dynamic && Nd != Eigen::Dynamic;
  /// A step proposed and not yet committed (propose(), commit()).
  /// (Zero-initialised: propose() writes every member when it returns ok, and the compiler
  /// removes the zeros where it sees that; without them GCC 12 warned of maybe-uninitialised
  /// members after a rejected propose() in callers' code.)
  struct Candidate {
    State z = State::Zero();                    ///< z of the step
    Disturbance est = Disturbance::Zero();      ///< d̂ of the step
    Measurement x = Measurement::Zero();        ///< the newest measured state (held next)
    double dt = 0.0;                            ///< the accepted dt (the clock advances by it)
    bool one_sample = false;  ///< float: dt is exactly Ts (the clock counts it: time())
    /// @return d̂ of the candidate; never throws
    const Disturbance& disturbance_estimate() const noexcept { return est; }
  };
  /// step() in two halves: the candidate of step(dt, u, x) into c, the observer unchanged
  /// (const). commit(c) then makes it the observer's state: propose + commit is bit for bit
  /// step() (step() of fixed sizes is exactly that); not committing leaves the observer as it
  /// was, as a rejected step() does. Fixed sizes only (conditional_step).
  /// @param dt the time since the previous accepted sample (m Ts)
  /// @param u  the input applied over the interval (held)
  /// @param x  the newest measured state
  /// @param c  receives the candidate (meaningful when ok is returned)
  /// @return what step() would return; never throws (noexcept)
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE StepStatus propose(double dt, const Eigen::MatrixBase<DU>& u,
                                        const Eigen::MatrixBase<DY>& x,
                                        Candidate& c) const noexcept {
    static_assert(conditional_step, "dobc::LinearDo::propose: fixed sizes only");
    static_assert(detail::size_fits<Nu, DU>(), "dobc::LinearDo::propose: u must be an Nu-vector");
    static_assert(detail::size_fits<Nx, DY>(), "dobc::LinearDo::propose: x must be an Nx-vector");
    if (!detail::has_size(u, Nu) || !detail::has_size(x, Nx)) return StepStatus::rejected_size;
    // float: dt == Ts decided on the bits and such a sample counted by the clock (time()), so
    // that the step does no double arithmetic (no soft-double calls per sample on an M4F)
    const bool exact = !direct_form && detail::is_one_sample_bits(dt, ts_);
    const long m = exact ? 1 : detail::sample_count(dt, ts_);
    if (DOBC_UNLIKELY(m != 1)) {
      if (m < 1) return detail::whole_samples_status(m);
      // dt = m Ts after m - 1 rejected samples: out of line (the one-sample path stays short),
      // into a candidate of its own (c is not passed to a call: it can stay in registers)
      Candidate cc;
      if (!catch_up_candidate(m, u, x, cc)) return StepStatus::rejected_nonfinite;
      detail::for_entries<Nd>([&](int i) DOBC_ALWAYS_INLINE {
        c.z.coeffRef(i) = cc.z.coeff(i);
        c.est.coeffRef(i) = cc.est.coeff(i);
      });
    } else if (!candidate_into(1, u, x, c)) {
      return StepStatus::rejected_nonfinite;
    }
    detail::for_entries<Nx>([&](int j) DOBC_ALWAYS_INLINE { c.x.coeffRef(j) = x.coeff(j); });
    c.dt = dt;
    c.one_sample = exact;
    return StepStatus::ok;
  }
  /// Makes a candidate of propose() the observer's state (z, d̂, the held x, the clock), as
  /// step() would have. Only a candidate for which propose() returned ok, proposed from the
  /// current state (no other step, reset or set_state in between).
  /// @param c the candidate; never throws
  DOBC_ALWAYS_INLINE void commit(const Candidate& c) noexcept {
    static_assert(conditional_step, "dobc::LinearDo::commit: fixed sizes only");
    // entry by entry, as the step reads them (detail::small_product: core/entries.hpp)
    detail::for_entries<Nd>([&](int i) DOBC_ALWAYS_INLINE {
      z_.coeffRef(i) = c.z.coeff(i);
      est_.coeffRef(i) = c.est.coeff(i);
    });
    detail::for_entries<Nx>([&](int j) DOBC_ALWAYS_INLINE { x_prev_.coeffRef(j) = c.x.coeff(j); });
    have_prev_ = true;
    if constexpr (direct_form) {
      t_ += c.dt;
    } else {  // float: a sample of exactly Ts is counted, time() forms t_ + n Ts
      if (c.one_sample) ++n_;
      else t_ += c.dt;  // (another dt: time() = t0 + the other dt + n Ts)
    }
  }

  /// The run-time state of the observer (not its gains or matrices): z, d̂, the held
  /// measurement and the clock, for a one-level rollback (docs/design.md, the run-time
  /// contract, item 3; detail::Checkpoint).
  struct Snapshot {
    State z;
    Disturbance est;
    Measurement x_prev;
    double t = 0.0;
    bool have_prev = false;
    long n = 0;  // float: samples of exactly Ts counted since t (time() = t + n Ts)
  };
  /// A snapshot of the run-time state, sized for this observer (allocates for run-time sizes:
  /// take it at construction time).
  /// @return the snapshot; never throws (beyond std::bad_alloc)
  Snapshot snapshot() const { return Snapshot{z_, est_, x_prev_, t_, have_prev_, n_}; }
  /// Saves the run-time state into s (a snapshot() of this observer: no allocation).
  /// @param s receives z, d̂, the held x and the clock; never throws
  void save(Snapshot& s) const noexcept {
    s.z = z_;
    s.est = est_;
    s.x_prev = x_prev_;
    s.t = t_;
    s.have_prev = have_prev_;
    s.n = n_;
  }
  /// Restores the run-time state saved in s (no allocation): every accessor returns what it
  /// returned at save(s), and the next step() continues from there.
  /// @param s a snapshot of this observer (same sizes); never throws
  void restore(const Snapshot& s) noexcept {
    z_ = s.z;
    est_ = s.est;
    x_prev_ = s.x_prev;
    t_ = s.t;
    have_prev_ = s.have_prev;
    n_ = s.n;
  }

  /// Estimate @f$ \hat d @f$ at the newest sample.
  /// @return d̂; never throws
  const Disturbance& disturbance_estimate() const { return est_; }
  /// Internal variable z.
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
  /// @param t the clock
  /// @throws dobc::invalid_argument naming "t" if not finite
  void set_time(double t) {
    validate::finite(t, "t");
    t_ = t;
    n_ = 0;
  }
  /// Sets z = z0 (zero by default) and the clock to t0; the estimate becomes z0 (that is,
  /// z0 + L x with x = 0) until the next step(), and the measurement hold is cleared.
  /// Throws naming "z0" (size, non-finite) or "t0".
  /// @param z0 the state, n_d entries
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" (wrong size, not finite) or "t0" (not finite);
  ///         on a throw nothing is changed
  void reset(const State& z0, double t0 = 0.0) {
    check_vector(z0, F_.rows(), "z0");
    validate::finite(t0, "t0");
    z_ = z0;
    est_ = z0;
    have_prev_ = false;
    t_ = t0;
    n_ = 0;
  }
  /// z = 0, clock 0, the estimate 0, the measurement hold cleared.
  /// Never throws (beyond std::bad_alloc for dynamic sizes).
  void reset() { reset(State::Zero(F_.rows())); }
  /// Starts from the first measured state x0 with the estimate d_hat0 (default 0: nominal
  /// performance recovery): z = d_hat0 - L x0, x0 held as the previous sample, clock t0.
  /// Throws naming "x0", "t0" or "d_hat0".
  /// @param x0 the first measured state, n_x entries
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "x0" (wrong size, not finite) or "t0" (not
  ///         finite); on a throw nothing is changed
  void initialize(const Measurement& x0, double t0 = 0.0) {
    initialize(x0, t0, Disturbance::Zero(F_.rows()));
  }
  /// The same with the initial estimate d_hat0: z = d_hat0 - L x0, d̂(t0) = d_hat0.
  /// @param x0     the first measured state, n_x entries
  /// @param t0     the clock
  /// @param d_hat0 the initial disturbance estimate, n_d entries
  /// @throws dobc::invalid_argument naming "x0" (wrong size, not finite), "t0" (not finite) or
  ///         "d_hat0" (wrong size, not finite); on a throw nothing is changed
  void initialize(const Measurement& x0, double t0, const Disturbance& d_hat0) {
    check_vector(x0, A_.rows(), "x0");
    validate::finite(t0, "t0");
    check_vector(d_hat0, F_.rows(), "d_hat0");
    if constexpr (direct_form) {
      z_ = d_hat0;
      z_.noalias() -= L_ * x0;
    } else {  // in double, then the cast
      z_ = (d_hat0.template cast<double>() - L_ * x0.template cast<double>()).template cast<Scalar>();
    }
    est_ = d_hat0;
    x_prev_ = x0;
    have_prev_ = true;
    t_ = t0;
    n_ = 0;
  }
  /// Write-back from a continuous runner: z, the clock t, and x as the previous sample
  /// (measurement hold); the estimate becomes disturbance_output(z, x). Throws naming "t",
  /// "z" or "y".
  /// @param t the clock
  /// @param z the state, n_d entries
  /// @param x the measured state, n_x entries (named "y" in the message, as in the other
  ///          observers)
  /// @throws dobc::invalid_argument naming "t" (not finite), "z" (wrong size, not finite) or
  ///         "y" (x of the wrong size or not finite); on a throw nothing is changed
  void set_state(double t, const State& z, const Measurement& x) {
    validate::finite(t, "t");
    check_vector(z, F_.rows(), "z");
    check_vector(x, A_.rows(), "y");
    z_ = z;
    est_ = z;
    est_.noalias() += run_gain() * x;
    x_prev_ = x;
    have_prev_ = true;
    t_ = t;
    n_ = 0;
  }

  /// (Re-)discretises for the sample time Ts: step() then accepts dt = m Ts (configuration;
  /// allocates). Throws naming "Ts" (also when the discretisation is not
  /// finite); on a throw the observer is unchanged.
  /// @param Ts the sample time, finite and > 0
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, or the sampled observer
  ///         not finite at this Ts), or "Bu" / "Bw" from lti::c2d_hold when L Bu or
  ///         L (Bd L + A) overflows to Inf (gains near the double range)
  void discretize(double Ts) {
    validate::positive(Ts, "Ts");
    Eigen::MatrixXd Gu = Gu_, Gx = Gx_;
    const lti::HoldDiscretization h = lti::c2d_hold(Eigen::MatrixXd(F_), Gu, Gx, Ts);  // finite
    detail::LinearDoSampled m;
    if (hold_ == LinearDoHold::zoh_model) {
      m = detail::linear_do_zoh_model(Eigen::MatrixXd(A_), Eigen::MatrixXd(Bu_),
                                      Eigen::MatrixXd(Bd_), Eigen::MatrixXd(L_), h.Phi, Ts);
    } else {
      m.Phi = h.Phi;
      m.Gamma_u = h.Gamma_u;
      m.Gamma_x0 = h.Gamma_w_previous();
      m.Lambda_x = h.Lambda_w;
    }
    if constexpr (direct_form) {
      Phi_ = m.Phi;
      Gam_u_ = m.Gamma_u;
      Gam_x0_ = m.Gamma_x0;
      Lam_x_ = m.Lambda_x;
    } else {  // the increment form: Φ - I, G and H in double, then the cast
      Eigen::MatrixXd D = m.Phi;
      D.diagonal().array() -= 1.0;
      const Eigen::MatrixXd Ld = L_;
      const Eigen::MatrixXd H = m.Lambda_x + Ld;
      const Eigen::MatrixXd G = m.Gamma_x0 + m.Lambda_x - D * Ld;
      Phi_ = D.cast<Scalar>();
      Gam_u_ = m.Gamma_u.cast<Scalar>();
      Gam_x0_ = G.cast<Scalar>();
      Lam_x_ = H.cast<Scalar>();
    }
    if constexpr (kRuntimeSized && direct_form) {
      const Eigen::Index nd = F_.rows();
      Eigen::MatrixXd gu(2 * nd, Gam_u_.cols()), g0(2 * nd, Gam_x0_.cols()), lx(2 * nd, Lam_x_.cols()),
          ph(2 * nd, nd);
      gu << Gam_u_, Gam_u_;
      g0 << Gam_x0_, Gam_x0_;
      lx << Lam_x_, Lam_x_ + L_;
      ph << Phi_, Phi_;
      upd_.pack(gu, g0, lx, ph);  // the state's own term last: the shortest dependency z_k -> z_k+1
    }
    t_ = time();  // (float: the samples counted with the old Ts folded in first)
    n_ = 0;
    ts_ = Ts;
  }

  /// -L Bd, the error matrix of (2.24) (Hurwitz by construction).
  /// @return -L Bd; never throws
  const MatrixF& error_matrix() const { return F_; }
  /// @return the gain L, n_d x n_x; never throws
  const MatrixL& gain() const { return L_; }
  /// @return how the sampled form reconstructs the plant between samples; never throws
  LinearDoHold hold() const noexcept { return hold_; }
  /// Sample time of the current discretisation (0: continuous form only, not discretised).
  /// @return Ts (0 before the first discretisation); never throws
  double sample_time() const noexcept { return ts_; }
  /// Discrete error transition @f$ e^{-L B_d T_s} @f$ of the sampled observer.
  /// @return Φ = e^{-L B_d T_s} (meaningful only once a Ts is configured): the stored matrix
  ///         (double), or for a float observer its stored Φ - I plus I, in double (a copy);
  ///         never throws (beyond std::bad_alloc)
  decltype(auto) transition() const {
    if constexpr (direct_form) {
      return (Phi_);
    } else {
      MatrixF M = Phi_.template cast<double>();
      M.diagonal().array() += 1.0;
      return M;
    }
  }
  /// @return the matrix step() multiplies z by: Φ (double) or Φ - I (float); never throws
  const SampledF& sampled_matrix() const { return Phi_; }
  /// The continuous form's input matrices: @f$ \dot z = F z + G_u u + G_x x @f$ with
  /// @f$ G_u = -L B_u @f$, @f$ G_x = -L (B_d L + A) @f$ (for analysis/equivalent_controller.hpp).
  /// @return G_u (n_d x n_u); never throws
  const Eigen::Matrix<double, Nd, Nu>& input_gain() const { return Gu_; }
  /// @return G_x (n_d x n_x); never throws
  const Eigen::Matrix<double, Nd, Nx>& measurement_gain() const { return Gx_; }
  /// The sampled form's matrices: @f$ z_k = \Phi z_{k-1} + \Gamma_u u + \Gamma_{x0} x_{k-1}
  /// + \Lambda_x x_k @f$ (meaningful once a Ts is configured).
  /// @return Γ_u; never throws
  const Eigen::Matrix<Scalar, Nd, Nu>& sampled_input_gain() const { return Gam_u_; }
  /// @return Γ_x0, the weight of the previous measurement (for a float observer a double
  ///         copy, G - H + Φ L from its stored increment-form matrices); never throws
  decltype(auto) sampled_previous_gain() const {
    if constexpr (direct_form) {
      return (Gam_x0_);
    } else {
      const MatrixF Phi = transition();
      Eigen::Matrix<double, Nd, Nx> g = Gam_x0_.template cast<double>() - Lam_x_.template cast<double>();
      g.noalias() += Phi * L_;
      return g;
    }
  }
  /// @return Λ_x, the weight of the newest measurement (for a float observer a double copy,
  ///         H - L); never throws
  decltype(auto) sampled_measurement_gain() const {
    if constexpr (direct_form) {
      return (Lam_x_);
    } else {
      Eigen::Matrix<double, Nd, Nx> l = Lam_x_.template cast<double>() - L_;
      return l;
    }
  }

 private:
  static constexpr bool kRuntimeSized = Nx == Eigen::Dynamic || Nu == Eigen::Dynamic || Nd == Eigen::Dynamic;

  // One update of the fixed-size step: out = Phi z + Gam_u u + Gam_x0 xp + Lam_x x (out must
  // not alias z). The double observer's (float: step_increment).
  template <class DU, class DP, class DY>
  DOBC_ALWAYS_INLINE void advance(State& out, const State& z, const Eigen::MatrixBase<DU>& u,
                                  const Eigen::MatrixBase<DP>& xp,
                                  const Eigen::MatrixBase<DY>& x) const noexcept {
    detail::matvec<false>(out, Phi_, z);
    detail::matvec<true>(out, Gam_u_, u);
    detail::matvec<true>(out, Gam_x0_, xp);
    detail::matvec<true>(out, Lam_x_, x);
  }
  // float: m updates of the increment form (class comment), the first from the held x to the
  // newest, the others with x held at the newest (m calls of step(Ts, u, x)); candidates in
  // etmp_ / tmp_ / zc_, committed only if every update and z = d̂ - L x are finite. Plain loops
  // (fixed sizes unrolled; run-time sizes without allocation).
  // one_sample: dt is Ts bit for bit (the clock counts it instead of adding dt)
  // The float increment form's m updates into e (d̂), t (scratch) and zc (z): false when u,
  // x or any update is not finite. The observer is not changed (const); e, t, zc are the
  // members etmp_, tmp_, zc_ (run-time sizes) or a candidate's and locals (fixed sizes).
  template <class DU, class DY, class E, class T, class Z>
  DOBC_ALWAYS_INLINE bool increment_into(long m, const Eigen::MatrixBase<DU>& u,
                                         const Eigen::MatrixBase<DY>& x, E& e, T& t,
                                         Z& zc) const noexcept {
    if (!validate::all_finite(u) || !validate::all_finite(x)) return false;
    const Eigen::Index n = A_.rows(), nd = F_.rows(), nu = Gu_.cols();
    // the estimate at the previous sample: est_ (= z + L x_prev), or z + L x with x held
    for (Eigen::Index i = 0; i < nd; ++i) {
      Scalar ei = have_prev_ ? est_.coeff(i) : z_.coeff(i);
      if (!have_prev_)
        for (Eigen::Index j = 0; j < n; ++j) ei += Ls_.coeff(i, j) * x.coeff(j);
      e.coeffRef(i) = ei;
    }
    for (long k = 0; k < m; ++k) {
      const bool moved = k == 0 && have_prev_;  // x_prev -> x on the first update only
      for (Eigen::Index i = 0; i < nd; ++i) {
        Scalar inc = 0;
        for (Eigen::Index j = 0; j < nd; ++j) inc += Phi_.coeff(i, j) * e.coeff(j);
        for (Eigen::Index j = 0; j < nu; ++j) inc += Gam_u_.coeff(i, j) * u.coeff(j);
        for (Eigen::Index j = 0; j < n; ++j) {
          const Scalar xp = moved ? x_prev_.coeff(j) : x.coeff(j);
          inc += Gam_x0_.coeff(i, j) * xp;
          if (moved) inc += Lam_x_.coeff(i, j) * (x.coeff(j) - xp);
        }
        t.coeffRef(i) = e.coeff(i) + inc;
      }
      if (!validate::all_finite(t)) return false;
      for (Eigen::Index i = 0; i < nd; ++i) e.coeffRef(i) = t.coeff(i);
    }
    for (Eigen::Index i = 0; i < nd; ++i) {  // z = d̂ - L x (published, not recursed on)
      Scalar zi = e.coeff(i);
      for (Eigen::Index j = 0; j < n; ++j) zi -= Ls_.coeff(i, j) * x.coeff(j);
      zc.coeffRef(i) = zi;
    }
    return validate::all_finite(zc);
  }
  // The candidate of m updates (fixed sizes): double, m times advance() (the first from the
  // held x to the newest, the others with x held at the newest), then d̂ = z + L x; float,
  // increment_into(). False when u, x or any update is not finite.
  template <class DU, class DY>
  DOBC_ALWAYS_INLINE bool candidate_into(long m, const Eigen::MatrixBase<DU>& u,
                                         const Eigen::MatrixBase<DY>& x,
                                         Candidate& c) const noexcept {
    if constexpr (!direct_form) {
      State t;
      return increment_into(m, u, x, c.est, t, c.z);
    } else {
      if (!validate::all_finite(u) || !validate::all_finite(x)) return false;
      if (have_prev_) advance(c.z, z_, u, x_prev_, x);
      else advance(c.z, z_, u, x, x);  // first sample: x held
      for (long k = 1; k < m; ++k) {
        if (!validate::all_finite(c.z)) return false;
        const State zk = c.z;
        advance(c.z, zk, u, x, x);
      }
      detail::for_entries<Nd>([&](int i) DOBC_ALWAYS_INLINE { c.est.coeffRef(i) = c.z.coeff(i); });
      detail::matvec<true>(c.est, run_gain(), x);
      bool finite = true;  // (entry by entry: the candidate stays in registers)
      detail::for_entries<Nd>([&](int i) DOBC_ALWAYS_INLINE {
        finite = finite && std::isfinite(c.z.coeff(i)) && std::isfinite(c.est.coeff(i));
      });
      return finite;
    }
  }
  // candidate_into() for dt = m Ts, m > 1 (after rejected samples), out of line
  template <class DU, class DY>
  DOBC_DETAIL_COLD bool catch_up_candidate(long m, const Eigen::MatrixBase<DU>& u,
                                           const Eigen::MatrixBase<DY>& x,
                                           Candidate& c) const noexcept {
    return candidate_into(m, u, x, c);
  }
  // float, run-time sizes: increment_into() on the members, committed when finite
  template <class DU, class DY>
  StepStatus step_increment(long m, double dt, const Eigen::MatrixBase<DU>& u,
                            const Eigen::MatrixBase<DY>& x, bool one_sample) noexcept {
    if (!increment_into(m, u, x, etmp_, tmp_, zc_)) return StepStatus::rejected_nonfinite;
    const Eigen::Index n = A_.rows(), nd = F_.rows();
    for (Eigen::Index i = 0; i < nd; ++i) {
      z_.coeffRef(i) = zc_.coeff(i);
      est_.coeffRef(i) = etmp_.coeff(i);
    }
    for (Eigen::Index j = 0; j < n; ++j) x_prev_.coeffRef(j) = x.coeff(j);
    have_prev_ = true;
    if (one_sample) ++n_;
    else t_ += dt;  // (another dt: time() = t0 + the other dt + n Ts)
    return StepStatus::ok;
  }
  // L in the run-time scalar: the design's L (double) or its float copy
  decltype(auto) run_gain() const {
    if constexpr (direct_form) return (L_);
    else return (Ls_);
  }

  // dt = m Ts, m > 1: m updates with u held, the first from the held x to the newest x, the
  // others with x held at the newest (the same operations as m calls of step(Ts, u, x)),
  // computed into tmp_/zc_ (fixed) or zc_/etmp_ (run-time sizes) and committed only if every
  // update is finite. Out of line: the one-sample path stays as it was.
  template <class DU, class DY>
  DOBC_DETAIL_COLD StepStatus catch_up(long m, double dt, const Eigen::MatrixBase<DU>& u,
                                       const Eigen::MatrixBase<DY>& x) noexcept {
    if constexpr (!direct_form) {
      return step_increment(m, dt, u, x, false);
    } else {  // (run-time sizes: fixed ones take propose())
      const Eigen::Index n = A_.rows(), nd = F_.rows();
      const double* uk = detail::contiguous(u, uk_);
      const double* xk = detail::contiguous(x, xk_);
      const double* in[4] = {uk, have_prev_ ? x_prev_.data() : xk, xk, z_.data()};
      for (long k = 0; k < m; ++k) {
        if (!upd_.apply(in, zc_.data(), nd, etmp_.data())) return StepStatus::rejected_nonfinite;
        in[1] = xk;
        in[3] = zc_.data();
      }
      detail::copy_n(zc_.data(), nd, z_.data());
      detail::copy_n(etmp_.data(), nd, est_.data());
      detail::copy_n(xk, n, x_prev_.data());
      have_prev_ = true;
      t_ += dt;
      return StepStatus::ok;
    }
  }

  // step() for run-time sizes: z_{k+1} and d_hat_{k+1} = z_{k+1} + L x_k in one pass of the
  // packed [Gam_u Gam_x0 Lam_x Phi; Gam_u Gam_x0 Lam_x+L Phi] over (u, x_prev, x, z)
  // (detail::PackedProduct). A non-finite u or x makes every new entry non-finite (a dense
  // product propagates NaN and Inf, 0 * Inf included), so the finiteness check of the result
  // rejects it as the fixed-size path's check of the inputs does.
  template <class DU, class DY>
  StepStatus step_runtime(double dt, const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DY>& x) noexcept {
    const Eigen::Index n = A_.rows(), nd = F_.rows();
    const double* uk = detail::contiguous(u, uk_);
    const double* xk = detail::contiguous(x, xk_);
    const double* in[4] = {uk, have_prev_ ? x_prev_.data() : xk, xk, z_.data()};  // x held first
    if (!upd_.apply(in, z_.data(), nd, est_.data())) return StepStatus::rejected_nonfinite;
    detail::copy_n(xk, n, x_prev_.data());
    have_prev_ = true;
    t_ += dt;
    return StepStatus::ok;
  }

  // A compile-time size that is fixed on both sides must agree.
  template <class D>
  static constexpr bool fits(int rows, int cols) {
    constexpr int r = D::RowsAtCompileTime, c = D::ColsAtCompileTime;
    return (r == Eigen::Dynamic || rows == Eigen::Dynamic || r == rows) &&
           (c == Eigen::Dynamic || cols == Eigen::Dynamic || c == cols);
  }
  template <class V>
  static void check_vector(const V& v, Eigen::Index n, const char* param) {
    if (v.size() != n)
      validate::fail(param, "must have " + std::to_string(n) + " entries (got " +
                                std::to_string(v.size()) + ")");
    validate::finite(v, param);
  }
  static std::string shape_msg(Eigen::Index n, int cols, Eigen::Index r, Eigen::Index c) {
    std::string want = std::to_string(n) + "x" + (cols == Eigen::Dynamic ? std::string("k (k >= 1)")
                                                                          : std::to_string(cols));
    return "must be " + want + " (got " + std::to_string(r) + "x" + std::to_string(c) + ")";
  }

  MatrixA A_;
  MatrixBu Bu_;
  MatrixBd Bd_;
  MatrixL L_;
  MatrixF F_;
  Eigen::Matrix<double, Nd, Nx> Gx_;
  Eigen::Matrix<double, Nd, Nu> Gu_;
  template <class M>
  static void zero_if_fixed(M& m) {
    if constexpr (M::SizeAtCompileTime != Eigen::Dynamic) m.setZero();
  }
  SampledF Phi_;  // Φ (double) or Φ - I (float: the increment form)
  Eigen::Matrix<Scalar, Nd, Nu> Gam_u_;
  Eigen::Matrix<Scalar, Nd, Nx> Gam_x0_, Lam_x_;  // float: G and H of the increment form
  struct NoCopy {};
  std::conditional_t<direct_form, NoCopy, Eigen::Matrix<Scalar, Nd, Nx>> Ls_;  // float: L
  double ts_ = 0.0;
  LinearDoHold hold_ = LinearDoHold::first_order;
  double t_ = 0.0;
  long n_ = 0;  // float: samples of exactly Ts since t_ (time()); 0 in double
  State z_, tmp_, zc_;  // tmp_, zc_: candidates of a step (not run-time state)
  Disturbance est_, etmp_;
  Measurement x_prev_;
  Measurement xk_;                   // run-time sizes: x or u copied when not contiguous
  Input uk_;
  // run-time sizes, double: see step_runtime
  std::conditional_t<kRuntimeSized && direct_form, detail::PackedProduct, NoCopy> upd_;
  bool have_prev_ = false;
};

}  // namespace dobc
