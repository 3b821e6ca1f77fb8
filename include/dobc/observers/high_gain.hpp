#pragma once
/// @file
/// Extended high-gain observer of Chapter 4.3 (Freidovich and Khalil's design, book [7]) for
/// the integrator chain (4.23)
/// @f[ \dot x = A x + B\,[\,b(x,z) + a(x,z)\,u + d\,],\qquad y = C x @f]
/// (A the n x n shift matrix, B = e_n, C = e_1^T) with only y = x1 measured. The lumped term
/// @f$ \sigma = b(x,z) - \hat b(x) + (a(x,z) - \hat a(x))u + d @f$ is the extended state
/// @f$ x_{n+1} @f$:
/// @f[ \dot{\hat x} = A\hat x + B\,[\hat b(\hat x) + \hat a(\hat x) u + \hat x_{n+1}]
///       + H(\varepsilon)(y - C\hat x),\qquad
///     \dot{\hat x}_{n+1} = \frac{\alpha_{n+1}}{\varepsilon^{n+1}}(y - C\hat x) \qquad (4.29) @f]
/// @f[ H(\varepsilon) = [\alpha_1/\varepsilon,\ \alpha_2/\varepsilon^2,\ \dots,
///     \ \alpha_n/\varepsilon^n]^T @f]
/// with @f$ s^{n+1} + \alpha_1 s^n + \dots + \alpha_{n+1} @f$ Hurwitz. With exact nominal
/// functions the estimate of the lumped disturbance is @f$\hat\sigma = G(\varepsilon s)\,\sigma@f$,
/// @f[ G(s) = \frac{\alpha_{n+1}}{s^{n+1} + \alpha_1 s^n + \dots + \alpha_{n+1}} , @f]
/// so the error shrinks as ε decreases (tests/test_high_gain_observer.cpp checks the steady
/// sinusoidal response against |G(jεω)|, arg G(jεω)).
///
/// The output-feedback law (4.30) and its saturated form (4.31), which removes the peaking
/// of the observer transient from the plant input:
/// @f[ \psi(\hat x, \hat x_{n+1}) = \frac{-\hat x_{n+1} - \hat b(\hat x) + \phi(\hat x)}
///     {\hat a(\hat x)} \quad (4.30),\qquad u = M\,\mathrm{sat}\!\left(\frac{\psi}{M}\right)
///     \quad (4.31) @f]
/// are `SaturatedHighGainLaw`.
///
/// Sampled form: `step(dt, u, y)` is classic RK4 with u held and y interpolated linearly
/// between samples. The observer is stiff: its eigenvalues are the roots of the α-polynomial
/// divided by ε, so the step splits dt into the fewest equal sub-steps h = dt/m with
/// h ρ/ε <= 1 (ρ the largest root modulus; `error_rate()` = ρ/ε; the nominal b̂, â are not in
/// the bound): one RK4 step over dt whenever dt ρ/ε <= 1, else m sub-steps with y
/// interpolated linearly over the whole interval; more than dobc::max_substeps sub-steps ->
/// rejected_sample_time. `max_stable_step()` gives RK4's real-axis limit 2.78 ε/ρ.
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"
#include "dobc/observers/detail/sampled_core.hpp"

namespace dobc {

/// Extended high-gain observer (4.29) of an n-th order chain (N = n). `Bn` is b̂(x̂) and `An`
/// is â(x̂), callables taking the N-vector x̂ (of Scalar) and returning a number (converted to
/// Scalar). `Scalar_` is the scalar of the run-time path (double by default, or float): the
/// state, the signals and the injection gains α_i/ε^i; ε and α are given (and checked) in
/// double, the gains computed in double and cast once (docs/precision.md).
template <int N, class Bn, class An, class Scalar_ = double>
class ExtendedHighGainObserver
    : public detail::SampledCore<ExtendedHighGainObserver<N, Bn, An, Scalar_>,
                                 Eigen::Matrix<Scalar_, N + 1, 1>, Eigen::Matrix<Scalar_, 1, 1>,
                                 Eigen::Matrix<Scalar_, 1, 1>> {
  using Core = detail::SampledCore<ExtendedHighGainObserver<N, Bn, An, Scalar_>,
                                   Eigen::Matrix<Scalar_, N + 1, 1>, Eigen::Matrix<Scalar_, 1, 1>,
                                   Eigen::Matrix<Scalar_, 1, 1>>;
  friend Core;
  static_assert(N >= 1, "dobc::ExtendedHighGainObserver: the chain order N must be >= 1");
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::ExtendedHighGainObserver: Scalar must be double or float");

 public:
  static constexpr int n = N, nz = N + 1, nu = 1, ny = 1;
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  using State = Eigen::Matrix<Scalar, N + 1, 1>;  ///< [x̂; x̂_{n+1}]
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = Eigen::Matrix<Scalar, 1, 1>;
  static constexpr int nd = 1;
  using Disturbance = Eigen::Matrix<Scalar, 1, 1>;  ///< σ̂ = x̂_{n+1}
  using StateEstimate = Eigen::Matrix<Scalar, N, 1>; ///< x̂
  using ChainState = Eigen::Matrix<Scalar, N, 1>;
  using Alphas = Eigen::Matrix<double, N + 1, 1>;   ///< α (design, double)
  using Gains = Eigen::Matrix<Scalar, N + 1, 1>;    ///< α_i/ε^i in the run-time scalar

  /// ε > 0 and α = (α1, ..., α_{n+1}) with s^{n+1} + α1 s^n + ... + α_{n+1} Hurwitz. Throws
  /// naming `epsilon` or `alpha`.
  /// @param epsilon the small parameter ε > 0
  /// @param alpha   (α1, ..., α_{n+1}), s^{n+1} + α1 s^n + ... + α_{n+1} Hurwitz
  /// @param b_hat   the nominal b̂(x̂), callable on the N-vector x̂, returning double
  /// @param a_hat   the nominal â(x̂), callable on the N-vector x̂, returning double
  /// @throws dobc::invalid_argument naming "epsilon" (not finite and > 0, or so small that
  ///         α_i/ε^i overflows) or "alpha" (not finite, or the polynomial not Hurwitz)
  ExtendedHighGainObserver(double epsilon, const Alphas& alpha, Bn b_hat, An a_hat)
      : eps_(epsilon), alpha_(alpha), b_(std::move(b_hat)), a_(std::move(a_hat)) {
    validate::positive(epsilon, "epsilon");
    validate::finite(alpha, "alpha");
    Eigen::VectorXd c(N + 2);
    c(0) = 1.0;
    for (int i = 0; i <= N; ++i) c(i + 1) = alpha(i);
    validate::require(is_hurwitz_polynomial(c), "alpha",
                      "s^(n+1) + alpha1 s^n + ... + alpha_(n+1) must be Hurwitz");
    Alphas h;
    for (int i = 0; i <= N; ++i) h(i) = alpha_(i) / std::pow(eps_, i + 1);
    validate::finite(h, "epsilon");
    h_ = h.template cast<Scalar>();
    validate::finite(h_, "epsilon");  // float: α_i/ε^i beyond FLT_MAX
    // largest root modulus of the α-polynomial (eigenvalues of its companion matrix)
    rho_ = companion_matrix(c).eigenvalues().cwiseAbs().maxCoeff();
    reset();
  }

  /// Continuous form (4.29).
  /// @param s the state [x̂; x̂_{n+1}]
  /// @param u the input
  /// @param y the measurement y = x1
  /// @return ds/dt; throws only what b̂ and â throw
  State derivative(double /*t*/, const State& s, const Input& u, const Measurement& y) const {
    const Scalar e = y(0) - s(0);
    const ChainState xh = s.template head<N>();
    State ds;
    for (int i = 0; i + 1 < N; ++i) ds(i) = s(i + 1) + h_(i) * e;
    ds(N - 1) = static_cast<Scalar>(b_(xh)) + static_cast<Scalar>(a_(xh)) * u(0) + s(N) +
                h_(N - 1) * e;
    ds(N) = h_(N) * e;
    return ds;
  }
  /// σ̂ = x̂_{n+1}, the lumped disturbance estimate.
  /// @param s the state [x̂; x̂_{n+1}]
  /// @return σ̂ = s(n); never throws
  Disturbance disturbance_output(const State& s, const Measurement&) const { return Disturbance(s(N)); }
  /// x̂ = the first n entries of the state.
  /// @param s the state [x̂; x̂_{n+1}]
  /// @return x̂; never throws
  StateEstimate state_output(const State& s, const Measurement&) const { return s.template head<N>(); }

  /// RK4 over dt (u held, y interpolated linearly from the previous sample) in the fewest
  /// sub-steps h = dt/m with h error_rate() <= 1 (one step over dt in the common case).
  /// @param dt the time since the previous sample, > 0
  /// @param u  the input held over the interval
  /// @param y  the newest measurement
  /// @return StepStatus::ok, rejected_nonfinite (dt not finite and > 0, u, y or the new state
  ///         not finite) or rejected_sample_time (more than dobc::max_substeps sub-steps
  ///         needed); when rejected the state, the estimates and the clock are unchanged;
  ///         never throws (noexcept), allocates nothing
  StepStatus step(double dt, const Input& u, const Measurement& y) noexcept {
    return this->rk4_step(dt, u, y);
  }

  // disturbance_estimate() (σ̂, a 1-vector), state() ([x̂; σ̂]), time(), set_time(),
  // set_state(): detail::SampledCore
  /// x̂ at the newest sample.
  /// @return x̂; never throws
  const StateEstimate& state_estimate() const { return xhat_; }
  /// @return ε; never throws
  double epsilon() const { return eps_; }
  /// @return α; never throws
  const Alphas& alpha() const { return alpha_; }
  /// The injection gains [α1/ε, ..., α_{n+1}/ε^{n+1}].
  /// @return the gains; never throws
  const Gains& injection_gains() const { return h_; }
  /// RK4's stability limit on the real axis for the observer's fastest mode, 2.78 ε/ρ.
  /// @return 2.785 ε/ρ; never throws
  double max_stable_step() const { return 2.785 * eps_ / rho_; }
  /// The rate bound of the sub-step rule: ρ/ε, the largest modulus of the observer's
  /// eigenvalues (the roots of s^{n+1} + α1 s^n + ... + α_{n+1}, divided by ε).
  /// @return ρ/ε; never throws
  double error_rate() const noexcept { return rho_ / eps_; }

  /// State z0, clock t0, no previous sample. Throws naming "z0" or "t0".
  /// @param z0 the state [x̂; x̂_{n+1}] (zero by default)
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" or "t0" if not finite
  void reset(const State& z0 = State::Zero(), double t0 = 0.0) {
    validate::finite(z0, "z0");
    validate::finite(t0, "t0");
    this->restart(z0, Disturbance(z0(N)), t0);
  }
  /// Starts from the first measurement: x̂1 = y0, the other states and σ̂ zero, y0 held as the
  /// previous sample, clock t0. Throws naming "y0" or "t0".
  /// @param y0 the first measurement
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "y0" or "t0" if not finite
  void initialize(const Measurement& y0, double t0 = 0.0) {
    validate::finite(y0, "y0");
    validate::finite(t0, "t0");
    State s = State::Zero();
    s(0) = y0(0);
    this->restart(s, Disturbance::Zero(), t0);
    this->hold(y0);
  }

 private:
  // SampledCore hook: x̂ follows z (σ̂ is the core's stored disturbance estimate)
  void published() noexcept { xhat_ = this->z_.template head<N>(); }
  double eps_;
  Alphas alpha_;
  Gains h_;
  Bn b_;
  An a_;
  double rho_ = 1.0;
  StateEstimate xhat_ = StateEstimate::Zero();
};

/// @param epsilon the small parameter ε > 0
/// @param alpha   (α1, ..., α_{n+1}), the polynomial Hurwitz
/// @param b_hat   the nominal b̂(x̂)
/// @param a_hat   the nominal â(x̂)
/// @return the observer
/// @throws dobc::invalid_argument naming "epsilon" or "alpha" (see the constructor)
template <int N, class Scalar = double, class Bn, class An>
ExtendedHighGainObserver<N, Bn, An, Scalar> make_extended_high_gain_observer(
    double epsilon, const Eigen::Matrix<double, N + 1, 1>& alpha, Bn b_hat, An a_hat) {
  return ExtendedHighGainObserver<N, Bn, An, Scalar>(epsilon, alpha, std::move(b_hat),
                                                     std::move(a_hat));
}

/// Saturated output-feedback law (4.30)-(4.31): u = M sat(ψ/M) with
/// ψ = (-x̂_{n+1} - b̂(x̂) + φ(x̂))/â(x̂). `Phi` is the target-system feedback φ(x̂).
/// `Scalar_` (double by default, or float) is the scalar of the estimate and the command; M is
/// given in double and cast once.
template <int N, class Bn, class An, class Phi, class Scalar_ = double>
class SaturatedHighGainLaw {
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::SaturatedHighGainLaw: Scalar must be double or float");

 public:
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  using Estimate = Eigen::Matrix<Scalar, N + 1, 1>;
  using ChainState = Eigen::Matrix<Scalar, N, 1>;
  /// M > 0 (throws naming `M`).
  /// @param M     the bound M > 0
  /// @param b_hat the nominal b̂(x̂)
  /// @param a_hat the nominal â(x̂)
  /// @param phi   the target-system feedback φ(x̂)
  /// @throws dobc::invalid_argument naming "M" (not finite and > 0)
  SaturatedHighGainLaw(double M, Bn b_hat, An a_hat, Phi phi)
      : M_(static_cast<Scalar>(M)), b_(std::move(b_hat)), a_(std::move(a_hat)),
        phi_(std::move(phi)) {
    validate::positive(M, "M");
    validate::positive(M_, "M");  // float: M beyond FLT_MAX
  }
  /// ψ of (4.30) (unsaturated).
  /// @param est the estimate [x̂; x̂_{n+1}]
  /// @return ψ (Inf or NaN when â(x̂) = 0; does not throw itself, only what b̂, â, φ throw)
  Scalar psi(const Estimate& est) const {
    const ChainState xh = est.template head<N>();
    return (-est(N) - static_cast<Scalar>(b_(xh)) + static_cast<Scalar>(phi_(xh))) /
           static_cast<Scalar>(a_(xh));
  }
  /// u = M sat(ψ/M) (4.31); a non-finite ψ gives 0.
  /// @param est the estimate [x̂; x̂_{n+1}]
  /// @return u in [-M, M]; never throws (noexcept)
  Scalar operator()(const Estimate& est) const noexcept {
    const Scalar p = psi(est);
    if (!std::isfinite(p)) return Scalar(0);
    return p > M_ ? M_ : (p < -M_ ? -M_ : p);
  }
  /// @return M (in the run-time scalar); never throws
  Scalar bound() const { return M_; }

 private:
  Scalar M_;
  Bn b_;
  An a_;
  Phi phi_;
};

/// @param M     the bound M > 0
/// @param b_hat the nominal b̂(x̂)
/// @param a_hat the nominal â(x̂)
/// @param phi   the target-system feedback φ(x̂)
/// @return the law
/// @throws dobc::invalid_argument naming "M" (not finite and > 0)
template <int N, class Scalar = double, class Bn, class An, class Phi>
SaturatedHighGainLaw<N, Bn, An, Phi, Scalar> make_saturated_high_gain_law(double M, Bn b_hat,
                                                                          An a_hat, Phi phi) {
  return SaturatedHighGainLaw<N, Bn, An, Phi, Scalar>(M, std::move(b_hat), std::move(a_hat),
                                                      std::move(phi));
}

}  // namespace dobc
