#pragma once
/// @file
/// The generalized extended state observer (GESO) of Chapter 6 ((6.5)-(6.12), (6.16)-(6.19)).
///
/// For the plant (6.5), a general (not integral-chain) linear part with a lumped disturbance
/// that need not enter through the input channel,
/// @f[ \dot x = A x + B_u u + B_d d, \qquad y_m = C_m x, @f]
/// @f$ x \in \mathbb{R}^n,\ u \in \mathbb{R}^m,\ d \in \mathbb{R}^q,\ y_m \in \mathbb{R}^r @f$
/// (d = f(x, w(t), t) lumps external disturbances, unmodelled dynamics and nonlinearities,
/// Remark 6.1), the lumped disturbance is taken as an extra state, @f$ \dot d = h(t) @f$:
/// the extended model (6.7)
/// @f[ \dot{\bar x} = \bar A \bar x + \bar B_u u + E h, \quad y_m = \bar C_m \bar x, @f]
/// @f[ \bar A = \begin{bmatrix} A & B_d \\ 0 & 0 \end{bmatrix}, \quad
///     \bar B_u = \begin{bmatrix} B_u \\ 0 \end{bmatrix}, \quad
///     E = \begin{bmatrix} 0 \\ I_q \end{bmatrix}, \quad \bar C_m = [C_m \;\; 0], @f]
/// and the GESO (6.12) is the Luenberger observer of the extended model,
/// @f[ \dot{\hat{\bar x}} = \bar A \hat{\bar x} + \bar B_u u + L (y_m - \bar C_m \hat{\bar x}),
///     \qquad \hat{\bar x} = [\hat x;\ \hat d], @f]
/// with gain L ((n + q) x r). Its error @f$ e = \hat{\bar x} - \bar x @f$ obeys (6.18)-(6.19)
/// @f[ \dot e = A_e e - E h, \qquad A_e = \bar A - L \bar C_m , @f]
/// bounded for bounded h and exact in steady state for a constant d iff A_e is Hurwitz
/// (Lemma 6.1): the constructor rejects any other L (naming "L"). A Hurwitz A_e also implies
/// that the disturbance modes of (Ā, C̄_m) are observable (Assumption 6.1, Remark 6.3).
/// The ESO (2.29) of LinearEso is the special case of an integrator chain with
/// B_d = B_u = e_n, C_m = e_1^T. Gains by pole placement on (Ā, C̄_m):
/// design::geso_gain (design/geso.hpp). The composite laws (6.13)/(6.14) are dobc::Dobc with
/// this observer and the compensation gain (6.15) of design::compensation_gain.
///
/// Sampled form: `step(dt, u, y)` advances the estimate by the exact discretisation of
/// (6.12) with the applied input held over the sample (zero-order hold) and the measurement
/// interpolated linearly between the previous and the newest sample (first-order hold),
/// lti::c2d_hold() -- the same rule as LinearDo. The discrete error matrix is
/// @f$ e^{A_e T_s} @f$, stable for every sample time; the sampled observer converges to the
/// continuous one with order 2 in dt (order 1 on the very first sample, where y is held). The
/// sample time is configured (constructor or discretize(Ts)); step() accepts dt = m Ts for a
/// whole m in [1, max_catch_up_samples] (relative tolerance 1e-6; detail::whole_samples):
/// after the loop rejected m - 1 samples, the update is applied m times with u held, the
/// first from the previous sample's y to the newest, the other m - 1 with y held at the
/// newest (bit for bit m calls of step(Ts, u, y)); any other dt is rejected
/// (StepStatus::rejected_sample_time). The bookkeeping (state, estimate,
/// measurement hold, clock, set_state) is the shared detail::SampledCore. Sizes fixed or
/// Eigen::Dynamic; step() allocates nothing in either case.
/// Scalar (the fifth template parameter, double by default, or float): the state, signals and
/// sampled matrices of the run-time path; the design (A_e, its check, c2d_hold) stays in double
/// and the sampled matrices are cast once. A float GESO steps the increment form
/// z_k = z_{k-1} + ((Phi - I) z_{k-1} + Gamma_u u + Gamma_y0 y_{k-1} + Lambda_y y_k), with
/// Phi - I computed in double before the cast (docs/precision.md, tests/test_float_observers.cpp).
/// tests/test_observers_geso.cpp verifies each formula above.
#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/QR>

#include "dobc/core/config.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/observers/detail/linear_sampled.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"
#include "dobc/observers/detail/sampled_core.hpp"

namespace dobc {

namespace detail {
constexpr int geso_nz(int nx, int nd) {
  return (nx == Eigen::Dynamic || nd == Eigen::Dynamic) ? Eigen::Dynamic : nx + nd;
}

/// The constructor's design-time part in dynamic size (dobc/core/config.hpp): the extended
/// model (6.7) Abar, Bbar, Cbar, the error matrix A_e = Abar - L Cbar (6.19), checked Hurwitz
/// (naming "L"), and C^+ (the Moore-Penrose pseudo-inverse by Eigen's complete orthogonal
/// decomposition, for initialize()), so that a fixed-size GESO does not instantiate the
/// eigenvalue check and the decomposition for its own sizes (part 2 of dobc_compiled, beside
/// the other QR / SVD based kernels). Inputs already checked (shapes, finite).
struct GesoDesign {
  Eigen::MatrixXd Abar, Bbar, Cbar, Ae, Cpinv;
};
#if DOBC_DESIGN_DEFINITIONS_OF(2)  // part 2 of dobc_compiled
DOBC_KERNEL
GesoDesign geso_design(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                       const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& C,
                       const Eigen::MatrixXd& L) {
  const Eigen::Index n = A.rows(), q = Bd.cols(), m = Bu.cols(), r = C.rows();
  GesoDesign g;
  g.Abar = Eigen::MatrixXd::Zero(n + q, n + q);
  g.Abar.topLeftCorner(n, n) = A;
  g.Abar.topRightCorner(n, q) = Bd;
  g.Bbar = Eigen::MatrixXd::Zero(n + q, m);
  g.Bbar.topRows(n) = Bu;
  g.Cbar = Eigen::MatrixXd::Zero(r, n + q);
  g.Cbar.leftCols(n) = C;
  g.Ae = g.Abar;
  g.Ae.noalias() -= L * g.Cbar;
  validate::hurwitz(g.Ae, "L", "Abar - L*Cbar (the GESO error dynamics (6.18)-(6.19))");
  g.Cpinv = C.completeOrthogonalDecomposition().pseudoInverse();
  return g;
}
#else
DOBC_KERNEL
GesoDesign geso_design(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                       const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& C,
                       const Eigen::MatrixXd& L);
#endif
}  // namespace detail

/// Generalized ESO (6.12). @tparam Nx plant states n, @tparam Nu inputs m, @tparam Nd lumped
/// disturbances q, @tparam Ny measured outputs r (each fixed or Eigen::Dynamic).
template <int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic, int Nd = Eigen::Dynamic,
          int Ny = Eigen::Dynamic, class Scalar_ = double>
class GeneralizedEso
    : public detail::SampledCore<GeneralizedEso<Nx, Nu, Nd, Ny, Scalar_>,
                                 Eigen::Matrix<Scalar_, detail::geso_nz(Nx, Nd), 1>,
                                 Eigen::Matrix<Scalar_, Ny, 1>, Eigen::Matrix<Scalar_, Nd, 1>> {
  using Core = detail::SampledCore<GeneralizedEso<Nx, Nu, Nd, Ny, Scalar_>,
                                   Eigen::Matrix<Scalar_, detail::geso_nz(Nx, Nd), 1>,
                                   Eigen::Matrix<Scalar_, Ny, 1>, Eigen::Matrix<Scalar_, Nd, 1>>;
  friend Core;
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::GeneralizedEso<Nx, Nu, Nd, Ny, Scalar>: Scalar must be double or float");

 public:
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  /// true for the double observer (the direct form z = Phi z + ...); false: the increment form
  /// z = z + ((Phi - I) z + ...) with Phi - I computed in double before the cast
  static constexpr bool direct_form = std::is_same<Scalar, double>::value;
  static constexpr int nz = detail::geso_nz(Nx, Nd);  ///< n + q (Eigen::Dynamic allowed)
  static constexpr int nd = Nd;                        ///< q, size of the estimate d̂
  using State = Eigen::Matrix<Scalar, nz, 1>;          ///< z = [x̂; d̂]
  using Input = Eigen::Matrix<Scalar, Nu, 1>;          ///< applied input u
  using Measurement = Eigen::Matrix<Scalar, Ny, 1>;    ///< y_m = C_m x
  using Disturbance = Eigen::Matrix<Scalar, Nd, 1>;    ///< d̂ = x̂_{n+1..n+q}
  using StateEstimate = Eigen::Matrix<Scalar, Nx, 1>;  ///< x̂
  using MatrixA = Eigen::Matrix<double, Nx, Nx>;
  using MatrixBu = Eigen::Matrix<double, Nx, Nu>;
  using MatrixBd = Eigen::Matrix<double, Nx, Nd>;
  using MatrixC = Eigen::Matrix<double, Ny, Nx>;
  using MatrixL = Eigen::Matrix<double, nz, Ny>;
  using MatrixZ = Eigen::Matrix<double, nz, nz>;
  using MatrixZu = Eigen::Matrix<double, nz, Nu>;
  using SampledZ = Eigen::Matrix<Scalar, nz, nz>;  ///< Phi (double) or Phi - I (float)

  /// @param A  n x n, @param Bu n x m, @param Bd n x q, @param C r x n (C_m), @param L
  ///           (n + q) x r, the observer gain of (6.12).
  /// @param Ts sample time for step(), required (no silent default: 0.0 asks for the
  ///           continuous form only, and step() then returns StepStatus::rejected_sample_time
  ///           until discretize(Ts) is called; a loop started at a sample time names "Ts").
  /// @throws dobc::invalid_argument naming "A" (not square, wrong fixed size, not finite),
  ///         "Bu", "Bd" (not n rows, no column, wrong fixed size, not finite), "C" (not n
  ///         columns, no row, wrong fixed size, not finite), "L" (not (n + q) x r, not finite,
  ///         or Abar - L*Cbar not Hurwitz) or "Ts" (negative or not finite; for Ts > 0 also as
  ///         discretize(Ts)).
  template <class DA, class DBu, class DBd, class DC, class DL>
  GeneralizedEso(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DBu>& Bu,
                 const Eigen::MatrixBase<DBd>& Bd, const Eigen::MatrixBase<DC>& C,
                 const Eigen::MatrixBase<DL>& L, double Ts) {
    static_assert(fits<DA>(Nx, Nx), "dobc::GeneralizedEso: A must be Nx x Nx");
    static_assert(fits<DBu>(Nx, Nu), "dobc::GeneralizedEso: Bu must be Nx x Nu");
    static_assert(fits<DBd>(Nx, Nd), "dobc::GeneralizedEso: Bd must be Nx x Nd");
    static_assert(fits<DC>(Ny, Nx), "dobc::GeneralizedEso: C must be Ny x Nx");
    static_assert(fits<DL>(nz, Ny), "dobc::GeneralizedEso: L must be (Nx + Nd) x Ny");
    validate::square(A, "A");
    const Eigen::Index n = A.rows();
    if (Nx != Eigen::Dynamic) validate::shape(A, Nx, Nx, "A");
    require_cols(Bu, n, Nu, "Bu");
    require_cols(Bd, n, Nd, "Bd");
    validate::require(C.cols() == n && C.rows() >= 1 && (Ny == Eigen::Dynamic || C.rows() == Ny),
                      "C", "must be " + dim(Ny, "r") + "x" + std::to_string(n) + " (got " +
                               std::to_string(C.rows()) + "x" + std::to_string(C.cols()) + ")");
    const Eigen::Index m = Bu.cols(), q = Bd.cols(), r = C.rows();
    validate::shape(L, n + q, r, "L");
    validate::finite(A, "A");
    validate::finite(Bu, "Bu");
    validate::finite(Bd, "Bd");
    validate::finite(C, "C");
    validate::finite(L, "L");
    validate::nonnegative(Ts, "Ts");
    n_ = n;
    q_ = q;
    A_ = A;
    Bu_ = Bu;
    Bd_ = Bd;
    C_ = C;
    L_ = L;
    {  // (6.7), A_e (checked Hurwitz, naming "L") and C^+: one dynamic-size kernel
      const detail::GesoDesign g = detail::geso_design(
          Eigen::MatrixXd(A_), Eigen::MatrixXd(Bu_), Eigen::MatrixXd(Bd_), Eigen::MatrixXd(C_),
          Eigen::MatrixXd(L_));
      Abar_ = g.Abar;
      Bbar_ = g.Bbar;
      Cbar_ = g.Cbar;
      Ae_ = g.Ae;
      Cpinv_ = g.Cpinv;
    }
    this->size_core(n + q, q, r);
    zt_ = State::Zero(n + q);
    zc_ = State::Zero(n + q);
    et_ = Disturbance::Zero(q);
    yk_ = Measurement::Zero(r);
    xhat_ = StateEstimate::Zero(n);
    Phi_ = SampledZ::Zero(n + q, n + q);
    Gam_u_ = Eigen::Matrix<Scalar, nz, Nu>::Zero(n + q, m);
    Gam_y0_ = Eigen::Matrix<Scalar, nz, Ny>::Zero(n + q, r);
    Lam_y_ = Eigen::Matrix<Scalar, nz, Ny>::Zero(n + q, r);
    if (Ts > 0.0) discretize(Ts);
  }

  /// Right-hand side of (6.12) (continuous form, for the runner): Ae z + Bbar u + L y.
  /// The time (unnamed) is not used; sizes are not checked.
  /// @return dz/dt; never throws (beyond std::bad_alloc for dynamic sizes: the result is
  ///         allocated; the in-place overload allocates nothing)
  template <class DZ, class DU, class DY>
  State derivative(double t, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                   const Eigen::MatrixBase<DY>& y) const {
    State dz(n_ + q_);
    derivative(t, z, u, y, dz);
    return dz;
  }
  /// In-place right-hand side (allocation-free for dynamic sizes too; dz_out must not alias z).
  /// @param z the state [x̂; d̂], @param u the applied input, @param y the measurement,
  /// @param dz_out receives dz/dt (n + q entries, not resized); never throws
  template <class DZ, class DU, class DY, class DD>
  void derivative(double /*t*/, const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DU>& u,
                  const Eigen::MatrixBase<DY>& y, const Eigen::MatrixBase<DD>& dz_out) const {
    // (float: the design matrices cast per call; for double the casts are the matrices)
    detail::matvec<false>(dz_out, Ae_.template cast<Scalar>(), z);
    detail::matvec<true>(dz_out, Bbar_.template cast<Scalar>(), u);
    detail::matvec<true>(dz_out, L_.template cast<Scalar>(), y);
  }
  /// d̂ = the last q entries of z. Sizes are not checked.
  /// @return d̂; never throws (beyond std::bad_alloc for dynamic sizes)
  template <class DZ, class DY>
  Disturbance disturbance_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>&) const {
    return z.tail(q_);
  }
  /// x̂ = the first n entries of z. Sizes are not checked.
  /// @return x̂; never throws (beyond std::bad_alloc for dynamic sizes)
  template <class DZ, class DY>
  StateEstimate state_output(const Eigen::MatrixBase<DZ>& z, const Eigen::MatrixBase<DY>&) const {
    return z.head(n_);
  }

  /// One sample: `u` is the input APPLIED over the last interval (after saturation), `y` the
  /// newest measurement. Exact mixed ZOH/FOH update of (6.12) (file comment). dt = m Ts (m in
  /// [1, max_catch_up_samples]) is m such updates, u held, y held at the newest after the
  /// first (file comment). Allocation-free for fixed and dynamic sizes. Rejected, with z, the
  /// estimates, the held y and the clock untouched: wrong run-time sizes
  /// (StepStatus::rejected_size), dt not a whole number of the configured Ts in
  /// [1, max_catch_up_samples] (within 1e-6 relative) or no Ts configured
  /// (rejected_sample_time), non-finite or non-positive dt, non-finite u or y, or a non-finite
  /// result of any of the m updates (rejected_nonfinite).
  /// @return the status; never throws (noexcept), allocates nothing
  template <class DU, class DY>
  StepStatus step(double dt, const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DY>& y) noexcept {
    static_assert(detail::size_fits<Nu, DU>(), "dobc::GeneralizedEso::step: u must be an Nu-vector");
    static_assert(detail::size_fits<Ny, DY>(), "dobc::GeneralizedEso::step: y must be an Ny-vector");
    if (!detail::has_size(u, Bbar_.cols()) || !detail::has_size(y, C_.rows()))
      return StepStatus::rejected_size;
    const long m = detail::sample_count(dt, ts_);
    if (m < 1) return detail::whole_samples_status(m);
    if (!validate::all_finite(u) || !validate::all_finite(y)) return StepStatus::rejected_nonfinite;
    yk_ = y;
    const Measurement& y0 = this->have_prev_ ? this->y_prev_ : yk_;
    detail::matvec<false>(zt_, Phi_, this->z_);
    detail::matvec<true>(zt_, Gam_u_, u);
    detail::matvec<true>(zt_, Gam_y0_, y0);
    detail::matvec<true>(zt_, Lam_y_, yk_);
    if constexpr (!direct_form) zt_ += this->z_;  // the increment form
    if (m > 1 && !catch_up(m, u)) return StepStatus::rejected_nonfinite;
    et_ = zt_.tail(q_);
    return this->commit(zt_, et_, dt, yk_);
  }

  /// x̂ at the newest sample.
  /// @return x̂; never throws
  const StateEstimate& state_estimate() const { return xhat_; }
  // disturbance_estimate(), state(), time(), set_time(): detail::SampledCore

  /// Sets z = z0 and the clock to t0; the estimates become the outputs of z0; no previous
  /// sample (the first step holds its y).
  /// @throws dobc::invalid_argument naming "z0" (wrong size, not finite) or "t0" (not finite);
  ///         on a throw nothing is changed
  void reset(const State& z0, double t0 = 0.0) {
    check_vector(z0, n_ + q_, "z0");
    validate::finite(t0, "t0");
    this->restart(z0, Disturbance(z0.tail(q_)), t0);
  }
  /// z = 0, clock 0. Never throws (beyond std::bad_alloc for dynamic sizes).
  void reset() { reset(State::Zero(n_ + q_)); }
  /// Starts from the first measurement y0 with d̂(t0) = 0 (nominal performance recovery) and
  /// x̂(t0) = C^+ y0 (the least-squares state consistent with y0; exact when C = [I 0] or the
  /// unmeasured states start at 0), y0 held as the previous sample, clock t0.
  /// @throws dobc::invalid_argument naming "y0" (wrong size, not finite) or "t0"
  void initialize(const Measurement& y0, double t0 = 0.0) {
    check_vector(y0, C_.rows(), "y0");
    if constexpr (direct_form) {
      initialize(y0, t0, StateEstimate(Cpinv_ * y0));
    } else {  // C^+ y0 in double, then cast (a float product of the cast expression makes
              // GCC 12 report a false -Warray-bounds on its vectorised load)
      const Eigen::Matrix<double, Nx, 1> x0 = Cpinv_ * y0.template cast<double>();
      initialize(y0, t0, StateEstimate(x0.template cast<Scalar>()));
    }
  }
  /// The same with a known initial state estimate x_hat0 (d̂(t0) = 0).
  /// @throws dobc::invalid_argument naming "y0", "t0" or "x_hat0" (wrong size, not finite);
  ///         on a throw nothing is changed
  void initialize(const Measurement& y0, double t0, const StateEstimate& x_hat0) {
    check_vector(y0, C_.rows(), "y0");
    validate::finite(t0, "t0");
    check_vector(x_hat0, n_, "x_hat0");
    State z = State::Zero(n_ + q_);
    if constexpr (Nx != Eigen::Dynamic) z.template head<Nx>() = x_hat0;  // (fixed: no false
    else z.head(n_) = x_hat0;                                            // -Warray-bounds)
    this->restart(z, Disturbance::Zero(q_), t0);
    this->hold(y0);
  }
  /// Write-back from a continuous runner: z, the clock t, and y as the previous sample.
  /// @throws dobc::invalid_argument naming "t", "z" (wrong size, not finite) or "y" (wrong
  ///         size, not finite); on a throw nothing is changed
  void set_state(double t, const State& z, const Measurement& y) {
    validate::finite(t, "t");
    check_vector(z, n_ + q_, "z");
    check_vector(y, C_.rows(), "y");
    Core::set_state(t, z, y);
  }

  /// (Re-)discretises for the sample time Ts (configuration; allocates): step() then accepts
  /// dt = m Ts, m in [1, max_catch_up_samples], within 1e-6 relative. On a throw the observer
  /// is unchanged.
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, or the sampled observer
  ///         not finite at this Ts)
  void discretize(double Ts) {
    validate::positive(Ts, "Ts");
    const lti::HoldDiscretization h = lti::c2d_hold(Eigen::MatrixXd(Ae_), Eigen::MatrixXd(Bbar_),
                                                    Eigen::MatrixXd(L_), Ts);  // finite
    if constexpr (direct_form) Phi_ = h.Phi;
    else Phi_ = (h.Phi - Eigen::MatrixXd::Identity(n_ + q_, n_ + q_)).template cast<Scalar>();
    Gam_u_ = h.Gamma_u.template cast<Scalar>();
    Gam_y0_ = h.Gamma_w_previous().template cast<Scalar>();
    Lam_y_ = h.Lambda_w.template cast<Scalar>();
    ts_ = Ts;
  }

  /// @return A_e = Abar - L Cbar, the error matrix (6.19) (Hurwitz by construction)
  const MatrixZ& error_matrix() const { return Ae_; }
  /// @return Abar of (6.7)
  const MatrixZ& extended_A() const { return Abar_; }
  /// @return Bbar_u of (6.7)
  const MatrixZu& extended_Bu() const { return Bbar_; }
  /// @return Cbar_m = [C_m 0] of (6.7)
  const Eigen::Matrix<double, Ny, nz>& extended_C() const { return Cbar_; }
  /// @return the gain L ((n + q) x r)
  const MatrixL& gain() const { return L_; }
  /// @return the discrete error transition e^{A_e Ts} (meaningful once a Ts is configured),
  ///         in the run-time scalar; for float e^{A_e Ts} - I (the increment form)
  const SampledZ& transition() const { return Phi_; }
  /// @return Ts of the current discretisation (0 before the first one: continuous-only);
  ///         never throws
  double sample_time() const noexcept { return ts_; }
  /// @return n, the plant order
  Eigen::Index order() const { return n_; }

 private:
  void published() noexcept {
    if constexpr (Nx != Eigen::Dynamic) xhat_ = this->z_.template head<Nx>();
    else xhat_ = this->z_.head(n_);
  }

  // dt = m Ts, m > 1: zt_ holds the first update (from the held y to the newest); the other
  // m - 1 updates with y held at the newest, the operations of step(Ts, u, y) in their order
  // (bit for bit m calls); false (nothing committed) if an update is not finite. Out of line:
  // the one-sample step stays what it was.
  template <class DU>
  DOBC_DETAIL_COLD bool catch_up(long m, const Eigen::MatrixBase<DU>& u) noexcept {
    for (long k = 1; k < m; ++k) {
      if (!validate::all_finite(zt_)) return false;
      zc_ = zt_;
      detail::matvec<false>(zt_, Phi_, zc_);
      detail::matvec<true>(zt_, Gam_u_, u);
      detail::matvec<true>(zt_, Gam_y0_, yk_);
      detail::matvec<true>(zt_, Lam_y_, yk_);
      if constexpr (!direct_form) zt_ += zc_;
    }
    return true;
  }

  template <class D>
  static constexpr bool fits(int rows, int cols) {
    constexpr int r = D::RowsAtCompileTime, c = D::ColsAtCompileTime;
    return (r == Eigen::Dynamic || rows == Eigen::Dynamic || r == rows) &&
           (c == Eigen::Dynamic || cols == Eigen::Dynamic || c == cols);
  }
  static std::string dim(int fixed, const char* sym) {
    return fixed == Eigen::Dynamic ? std::string(sym) : std::to_string(fixed);
  }
  template <class D>
  static void require_cols(const Eigen::MatrixBase<D>& M, Eigen::Index n, int cols, const char* param) {
    validate::require(M.rows() == n && M.cols() >= 1 && (cols == Eigen::Dynamic || M.cols() == cols),
                      param, "must be " + std::to_string(n) + "x" +
                                 (cols == Eigen::Dynamic ? std::string("k (k >= 1)")
                                                         : std::to_string(cols)) +
                                 " (got " + std::to_string(M.rows()) + "x" +
                                 std::to_string(M.cols()) + ")");
  }
  template <class V>
  static void check_vector(const V& v, Eigen::Index n, const char* param) {
    if (v.size() != n)
      validate::fail(param, "must have " + std::to_string(n) + " entries (got " +
                                std::to_string(v.size()) + ")");
    validate::finite(v, param);
  }

  Eigen::Index n_ = 0, q_ = 0;
  MatrixA A_;
  MatrixBu Bu_;
  MatrixBd Bd_;
  MatrixC C_;
  MatrixL L_;
  MatrixZ Abar_, Ae_;
  MatrixZu Bbar_;
  Eigen::Matrix<double, Ny, nz> Cbar_;
  // run time (Scalar): Phi (double) or Phi - I (float), the input and measurement gains
  SampledZ Phi_;
  Eigen::Matrix<Scalar, nz, Nu> Gam_u_;
  Eigen::Matrix<Scalar, nz, Ny> Gam_y0_, Lam_y_;
  Eigen::Matrix<double, Nx, Ny> Cpinv_;
  double ts_ = 0.0;
  State zt_, zc_;  // the candidate state; the previous one during a catch-up
  Disturbance et_;
  Measurement yk_;
  StateEstimate xhat_;
};

}  // namespace dobc
