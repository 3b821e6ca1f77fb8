#pragma once
/// @file
/// Finite-time disturbance observer of Chapter 4.4, built on Levant's arbitrary-order robust
/// exact differentiator (book [8]), for
/// @f[ \dot x = f(x, u; t) + w(t),\qquad w = F d \qquad (4.34) @f]
/// with x measured and the l-th derivative of every channel of w bounded by L
/// (@f$|w^{(l)}| \le L@f$, i.e. @f$w^{(l-1)}@f$ has Lipschitz constant L). On every state
/// channel the observer of order l (states @f$z_0,\dots,z_l@f$) is
/// @f[ \dot z_0 = v_0 + f(x,u;t),\quad v_0 = -\lambda_0 L^{\frac{1}{l+1}}
///     |z_0 - x|^{\frac{l}{l+1}} \operatorname{sign}(z_0 - x) + z_1 @f]
/// @f[ \dot z_i = v_i,\quad v_i = -\lambda_i L^{\frac{1}{l+1-i}}
///     |z_i - v_{i-1}|^{\frac{l-i}{l+1-i}} \operatorname{sign}(z_i - v_{i-1}) + z_{i+1}
///     \quad (1 \le i \le l-1) @f]
/// @f[ \dot z_l = -\lambda_l L \operatorname{sign}(z_l - v_{l-1}) \qquad (4.35)\text{-}(4.36) @f]
/// with @f$\hat x = z_0@f$, @f$\hat w = z_1@f$, ..., @f$\hat w^{(l-1)} = z_l@f$. The errors
/// @f$e_0 = z_0 - x@f$, @f$e_i = z_i - w^{(i-1)}@f$ obey (4.37), which is finite-time stable:
/// there is a @f$t_f@f$ with @f$e_i(t) = 0@f$ for @f$t \ge t_f@f$. The disturbance estimate is
/// @f[ \hat d = (F^T F)^{-1} F^T \hat w \qquad (4.38) @f]
/// The gains are indexed as in the book: λ0 multiplies the first (x) equation, λ_l the last;
/// the book's example (4.40) uses l = 3, (λ0, λ1, λ2, λ3) = (8, 3, 1.5, 1.1), L = 5.
///
/// Fractional powers are signed, @f$|e|^a\operatorname{sign}(e)@f$ with sign(0) = 0, so the
/// right-hand side is finite and exactly zero-safe at zero error (no NaN, no division).
///
/// Sampled form and step-size guidance: `step(dt, u, x)` is the explicit discretisation of
/// Livne and Levant ("Proper discretization of homogeneous differentiators", Automatica 2014):
/// with the measurement of the START of the interval (the previous sample),
/// @f[ z_{i,k+1} = z_{i,k} + \tau v_{i,k} + \sum_{j=2}^{l-i} \frac{\tau^j}{j!} z_{i+j,k} @f]
/// (the Taylor terms make the discrete integrator chain exact for polynomials; plain Euler
/// would bias ŵ by τ ẇ/2), and the known part f of the z_0 equation integrated by the
/// trapezoidal rule with the previous and the newest sample, τ (f(x_k, u) + f(x_{k+1}, u))/2
/// (the rectangle rule would bias ŵ by τ ḟ/2). Optionally the interval is split into `substeps` sub-steps with x interpolated
/// linearly; a dt longer than 1/error_rate() (a stall) is split into ceil(dt error_rate())
/// sub-steps (at most dobc::max_substeps, else rejected_sample_time). After convergence the errors stay in a layer: the differentiator's own accuracy
/// is @f$|e_i| \le \mu_i L\,\tau^{\,l+1-i}@f$ (μ_i constants of the gains; for ŵ = z_1 this
/// is ~L τ^l), and the trapezoidal rule adds a bias of about τ² |f̈|/12 to ŵ. With (4.40),
/// l = 3, L = 5, τ = 1e-3 the sampled ŵ is accurate to ~7e-7 (tests/test_finite_time_do.cpp:
/// the error falls like τ³ there, about 700 τ³). Choose τ so that both L τ^l and τ² |f̈|/12 are below the wanted
/// accuracy; large τ does not destabilise the differentiator (it is homogeneous), it only
/// widens the layer. For the continuous form integrated by a fixed-step RK4 (the runner),
/// ŵ is accurate to ~L h^l: below 1e-8 with h = 1e-4 on (4.40).
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"
#include "dobc/observers/detail/sampled_core.hpp"

namespace dobc {

/// Finite-time disturbance observer (4.35)-(4.38) of order l = Lorder on all Nx channels.
/// `Fn` is `f(t, x, u)` -> Nx vector of Scalar (the known part of (4.34)).
/// `Scalar_` is the scalar of the run-time path (double by default, or float): the state, the
/// signals, F^+, the gains λ_i L^(1/(l+1-i)) and the exponents; F, λ and L are given (and
/// checked) in double, the gains computed in double and cast once (docs/precision.md).
template <int Nx, int Nu, int Nd, int Lorder, class Fn, class Scalar_ = double>
class FiniteTimeDo
    : public detail::SampledCore<FiniteTimeDo<Nx, Nu, Nd, Lorder, Fn, Scalar_>,
                                 Eigen::Matrix<Scalar_, Nx*(Lorder + 1), 1>,
                                 Eigen::Matrix<Scalar_, Nx, 1>, Eigen::Matrix<Scalar_, Nd, 1>> {
  static_assert(Nx > 0 && Nu > 0 && Nd > 0, "dobc::FiniteTimeDo: sizes must be fixed and > 0");
  static_assert(Nd <= Nx, "dobc::FiniteTimeDo: F must be tall (Nd <= Nx)");
  static_assert(Lorder >= 1, "dobc::FiniteTimeDo: the differentiator order l must be >= 1");
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::FiniteTimeDo: Scalar must be double or float");

 public:
  static constexpr int nx = Nx, nu = Nu, nd = Nd, l = Lorder, nz = Nx * (Lorder + 1);
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  using State = Eigen::Matrix<Scalar, nz, 1>;  ///< [z_0; z_1; ...; z_l], Nx entries each
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Nx, 1>;
  using Disturbance = Eigen::Matrix<Scalar, Nd, 1>;
  using Channels = Eigen::Matrix<Scalar, Nx, 1>;     ///< one entry per channel (run time)
  using Lipschitz = Eigen::Matrix<double, Nx, 1>;    ///< L per channel (design, double)
  using DistMatrix = Eigen::Matrix<double, Nx, Nd>;  ///< F (design, double)
  using Lambdas = Eigen::Matrix<double, Lorder + 1, 1>;  ///< λ (design, double)
  using PseudoInverse = Eigen::Matrix<Scalar, Nd, Nx>;   ///< F^+ in the run-time scalar

  /// F (Nx x Nd, full column rank), gains λ0..λl (> 0), Lipschitz bound L (> 0, one per
  /// channel) and the known dynamics f. Throws naming `F`, `lambda` or `L`.
  /// @param F      the disturbance matrix, Nx x Nd, full column rank
  /// @param lambda the gains (λ0, ..., λl), each finite and > 0
  /// @param L      the Lipschitz bound of each channel, each finite and > 0
  /// @param f      the known part f(t, x, u) of (4.34), returning an Nx vector
  /// @throws dobc::invalid_argument naming "F" (not finite, or not of full column rank),
  ///         "lambda" (an entry not finite and > 0) or "L" (an entry not finite and > 0)
  FiniteTimeDo(const DistMatrix& F, const Lambdas& lambda, const Lipschitz& L, Fn f)
      : F_(F), Fp_(detail::left_pseudo_inverse<Nx, Nd>(F, "F").template cast<Scalar>()),
        lambda_(lambda), L_(L), f_(std::move(f)) {
    for (int i = 0; i <= Lorder; ++i) validate::positive(lambda(i), "lambda");
    for (int j = 0; j < Nx; ++j) validate::positive(L(j), "L");
    Eigen::Matrix<double, Nx, Lorder + 1> gain;  // design: in double, cast once
    Eigen::Matrix<double, Lorder + 1, 1> expo;
    for (int i = 0; i <= Lorder; ++i) {
      const double m = static_cast<double>(Lorder + 1 - i);
      expo(i) = (m - 1.0) / m;  // l/(l+1), ..., 1/2, 0
      for (int j = 0; j < Nx; ++j) gain(j, i) = lambda(i) * std::pow(L(j), 1.0 / m);
    }
    rate_ = gain.maxCoeff();
    validate::require(std::isfinite(rate_), "L", "the gains lambda_i L^(1/(l+1-i)) overflow");
    gain_ = gain.template cast<Scalar>();
    expo_ = expo.template cast<Scalar>();
    validate::require(validate::all_finite(gain_), "L",
                      "the gains lambda_i L^(1/(l+1-i)) overflow the run-time scalar");
    reset();
  }
  /// The same L on every channel.
  /// @param F      the disturbance matrix, Nx x Nd, full column rank
  /// @param lambda the gains (λ0, ..., λl), each finite and > 0
  /// @param L      the Lipschitz bound of every channel, finite and > 0
  /// @param f      the known part f(t, x, u) of (4.34)
  /// @throws dobc::invalid_argument naming "L" (not finite and > 0; checked first), "F" (not
  ///         finite, or not of full column rank) or "lambda" (an entry not finite and > 0)
  FiniteTimeDo(const DistMatrix& F, const Lambdas& lambda, double L, Fn f)
      : FiniteTimeDo(F, lambda, checked_constant(L), std::move(f)) {}

  /// Continuous form (4.35)-(4.36) at the measured x and applied u.
  /// @param t time (the t of f(t, x, u))
  /// @param z the state [z_0; z_1; ...; z_l]
  /// @param u the applied input
  /// @param x the measured state
  /// @return dz/dt; throws only what f throws
  State derivative(double t, const State& z, const Input& u, const Measurement& x) const {
    State dz = differentiator_rhs(z, x);
    dz.template head<Nx>() += Measurement(f_(t, x, u));
    return dz;
  }
  /// The right-hand side without the known dynamics f (f enters only the z_0 equation).
  /// @param z the state [z_0; z_1; ...; z_l]
  /// @param x the measured state
  /// @return dz/dt without f; never throws, allocates nothing
  State differentiator_rhs(const State& z, const Measurement& x) const {
    State dz;
    for (int j = 0; j < Nx; ++j) {
      Scalar v = -gain_(j, 0) * detail::signed_pow(z(j) - x(j), expo_(0)) + z(Nx + j);
      dz(j) = v;
      for (int i = 1; i < Lorder; ++i) {
        const Scalar zi = z(i * Nx + j);
        const Scalar vi =
            -gain_(j, i) * detail::signed_pow(zi - v, expo_(i)) + z((i + 1) * Nx + j);
        dz(i * Nx + j) = vi;
        v = vi;
      }
      dz(Lorder * Nx + j) =
          -gain_(j, Lorder) * detail::signed_pow(z(Lorder * Nx + j) - v, Scalar(0));
    }
    return dz;
  }
  /// d̂ = F^+ ŵ, ŵ = z_1 (4.38).
  /// The measurement argument (unnamed) is not used.
  /// @param z the state [z_0; z_1; ...; z_l]
  /// @return d̂ = F^+ z_1; never throws
  Disturbance disturbance_output(const State& z, const Measurement&) const {
    return Fp_ * z.template segment<Nx>(Nx);
  }

  /// Sampled form (see the file documentation): m = max(substeps(), ceil(dt error_rate()))
  /// explicit-Euler steps over dt (m = substeps() whenever dt error_rate() <= 1) with x
  /// interpolated linearly from the previous sample to the newest, f by the trapezoidal rule.
  /// @param dt the time since the previous sample, > 0
  /// @param u  the input held over the interval
  /// @param x  the newest measured state
  /// @return StepStatus::ok, rejected_nonfinite (dt not finite and > 0, u, x, the new state
  ///         or its estimate not finite) or rejected_sample_time (more than dobc::max_substeps
  ///         sub-steps needed); when rejected the state, the estimate and the clock are
  ///         unchanged; never throws (noexcept), allocates nothing (unless f does)
  StepStatus step(double dt, const Input& u, const Measurement& x) noexcept {
    if (!(dt > 0.0) || !validate::all_finite(dt) || !validate::all_finite(u) ||
        !validate::all_finite(x))
      return StepStatus::rejected_nonfinite;
    // sub-steps: substeps(), or more where dt error_rate() > 1 (detail::substep_count)
    long m = detail::substep_count(dt, rate_);
    if (m < 1) return detail::whole_samples_status(m);
    if (m < substeps_) m = substeps_;
    const Measurement x0 = this->have_prev_ ? this->y_prev_ : x;
    State z = this->z_;
    const double t0 = this->t_;
    const double h = dt / static_cast<double>(m);
    const Scalar hs = static_cast<Scalar>(h), hh = static_cast<Scalar>(0.5 * h);
    Measurement xa = x0;
    Measurement fa = f_(t0, xa, u);
    for (long k = 0; k < m; ++k) {
      const Scalar w = static_cast<Scalar>(static_cast<double>(k + 1) / static_cast<double>(m));
      const Measurement xb = x0 + w * (x - x0);
      const Measurement fb = f_(t0 + (k + 1) * h, xb, u);
      const State v = differentiator_rhs(z, xa);
      State zn = z + hs * v;
      // Taylor terms of the integrator chain (Livne & Levant 2014): z_i += Σ_{j>=2} h^j/j! z_{i+j}
      for (int i = 0; i + 2 <= Lorder; ++i) {
        Scalar c = hs;
        for (int j = 2; i + j <= Lorder; ++j) {
          c *= hs / static_cast<Scalar>(j);
          zn.template segment<Nx>(i * Nx) += c * z.template segment<Nx>((i + j) * Nx);
        }
      }
      zn.template head<Nx>() += hh * (fa + fb);
      z = zn;
      xa = xb;
      fa = fb;
    }
    return this->commit(z, dt, x);
  }

  // disturbance_estimate() (d̂ = F^+ ŵ at the newest sample), state(), time() (also the t
  // of f(t, x, u)), set_time(), set_state(): detail::SampledCore
  /// ŵ = z_1 (all channels).
  /// @return ŵ = z_1; never throws
  Channels w_estimate() const { return this->z_.template segment<Nx>(Nx); }
  /// ŵ^{(k)} = z_{k+1}, k = 0..l-1 (all channels).
  /// NaN on every channel for k outside 0..l-1.
  /// @param k the derivative order, 0..l-1
  /// @return ŵ^{(k)} = z_{k+1}, or NaN; never throws
  Channels w_derivative_estimate(int k) const {
    if (k < 0 || k >= Lorder) return Channels::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    return this->z_.template segment<Nx>((k + 1) * Nx);
  }
  /// v_i of (4.35)-(4.36) (i = 0..l-1, all channels) at the state z and the measurement x:
  /// the differentiator's estimate of w^{(i)} (v_0 ≈ w, v_1 ≈ ẇ = the rate of ŵ = z_1; the
  /// term v_1 of the FTDO-based laws (9.31)-(9.34)). NaN for i outside 0..l-1.
  /// @param z the state [z_0; z_1; ...; z_l]
  /// @param x the measured state
  /// @param i the index, 0..l-1
  /// @return v_i, or NaN on every channel for i outside 0..l-1; never throws
  Channels v_output(const State& z, const Measurement& x, int i) const {
    if (i < 0 || i >= Lorder) return Channels::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    return differentiator_rhs(z, x).template segment<Nx>(i * Nx);
  }
  /// v_i at the newest sample: the stored z and the measurement the observer holds (the
  /// newest accepted one, or the one given to initialize()/set_state(); reset() does not clear
  /// it, so after a reset() it is the one held before, or 0 if none ever was).
  /// @param i the index, 0..l-1
  /// @return v_i, or NaN on every channel for i outside 0..l-1; never throws
  Channels v_estimate(int i) const { return v_output(this->z_, this->y_prev_, i); }
  /// @return F^+ = (F^T F)^{-1} F^T; never throws
  const PseudoInverse& pseudo_inverse() const { return Fp_; }
  /// @return the gains (λ0, ..., λl); never throws
  const Lambdas& lambda() const { return lambda_; }
  /// @return the Lipschitz bound L of each channel; never throws
  const Lipschitz& lipschitz() const { return L_; }
  /// @return the number of sub-steps per step() (1 by default; more where dt needs them,
  ///         error_rate()); never throws
  int substeps() const { return substeps_; }
  /// The rate bound of the sub-step rule: max over i, j of λ_i L_j^{1/(l+1-i)}, the rate of
  /// the differentiator's equations (4.35)-(4.36) at a unit error (the right-hand side is not
  /// Lipschitz, so there is no linear rate; the homogeneous discretisation is stable for every
  /// step, and a sub-step of at most 1/error_rate() keeps the layer L h^l of its accuracy at
  /// the size of the one it has at that rate). step() takes max(substeps(),
  /// ceil(dt error_rate())) sub-steps.
  /// @return the rate, > 0; never throws
  double error_rate() const noexcept { return rate_; }
  /// Number of explicit-Euler sub-steps per `step()` (>= 1; throws naming `substeps`).
  /// @param n the number of sub-steps, >= 1
  /// @throws dobc::invalid_argument naming "substeps" if n < 1
  void set_substeps(int n) {
    validate::require(n >= 1, "substeps", "must be >= 1");
    substeps_ = n;
  }

  /// z = z0, clock t0, no previous sample; estimate = disturbance_output(z0, 0). Throws
  /// naming "z0" or "t0".
  /// @param z0 the state [z_0; z_1; ...; z_l] (zero by default)
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" or "t0" if not finite
  void reset(const State& z0 = State::Zero(), double t0 = 0.0) {
    validate::finite(z0, "z0");
    validate::finite(t0, "t0");
    this->restart(z0, disturbance_output(z0, Measurement::Zero()), t0);
  }
  /// z_0 = x0, all derivative estimates zero (d̂(t0) = 0, Remark 9.5), x0 held as the
  /// previous sample, clock t0. Throws naming "x0" or "t0".
  /// @param x0 the first measured state
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "x0" or "t0" if not finite
  void initialize(const Measurement& x0, double t0 = 0.0) {
    validate::finite(x0, "x0");
    validate::finite(t0, "t0");
    State z = State::Zero();
    z.template head<Nx>() = x0;
    this->restart(z, Disturbance::Zero(), t0);
    this->hold(x0);
  }

 private:
  static Lipschitz checked_constant(double L) {
    validate::positive(L, "L");
    return Lipschitz::Constant(L);
  }
  DistMatrix F_;
  PseudoInverse Fp_;
  Lambdas lambda_;
  Lipschitz L_;
  Eigen::Matrix<Scalar, Nx, Lorder + 1> gain_;
  Eigen::Matrix<Scalar, Lorder + 1, 1> expo_;
  Fn f_;
  int substeps_ = 1;
  double rate_ = 1.0;  // max λ_i L_j^{1/(l+1-i)}: the sub-step rule's rate (error_rate())
};

/// Builds a FiniteTimeDo<Nx, Nu, Nd, l> with one Lipschitz bound L for all channels.
/// @param F      the disturbance matrix, Nx x Nd, full column rank
/// @param lambda the gains (λ0, ..., λl), each finite and > 0
/// @param L      the Lipschitz bound of every channel, finite and > 0
/// @param f      the known part f(t, x, u) of (4.34)
/// @return the observer
/// @throws dobc::invalid_argument naming "L", "F" or "lambda" (see the constructor)
template <int Nx, int Nu, int Nd, int Lorder, class Scalar = double, class Fn>
FiniteTimeDo<Nx, Nu, Nd, Lorder, Fn, Scalar> make_finite_time_do(
    const Eigen::Matrix<double, Nx, Nd>& F, const Eigen::Matrix<double, Lorder + 1, 1>& lambda,
    double L, Fn f) {
  return FiniteTimeDo<Nx, Nu, Nd, Lorder, Fn, Scalar>(F, lambda, L, std::move(f));
}

}  // namespace dobc
