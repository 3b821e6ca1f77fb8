#pragma once
/// @file
/// High-order disturbance observer of Chapter 4.2 (constant (4.3), ramp (4.9) and q-th order
/// (4.15)-(4.16) DOs) for
/// @f[ \dot x = f(x, u; t) + F d(t) \qquad (4.1) @f]
/// with x measured, F (Nx x Nd) of full column rank, written in the reduced form
/// @f[ F^+ \dot x = F^+ f(x,u;t) + d(t),\qquad F^+ = (F^T F)^{-1} F^T \qquad (4.2) @f]
/// and a disturbance that is a polynomial of degree q in t,
/// @f$ d(t) = d_0 + d_1 t + \dots + d_q t^q @f$ (4.14). The observer is
/// @f[ \dot z = F^+ f(x,u;t) + \hat d,\qquad
///     \hat d = \sum_{k=0}^{q} \Gamma_k\, g_k(t) \qquad (4.15) @f]
/// @f[ g_0 = F^+ x - z,\qquad g_k(t) = \int_0^t g_{k-1}(\tau)\,d\tau \;(k \ge 1) \qquad (4.16) @f]
/// with diagonal gains @f$ \Gamma_k = \mathrm{diag}(\gamma_{k1},\dots,\gamma_{kr}) @f$. Its
/// error @f$ e_d = \hat d - d @f$ obeys, channel by channel (derived in docs/observers/
/// high_order_do.md; the lossy book text (4.20)-(4.21) loses one order of the indices),
/// @f[ e_{dj}^{(q+1)} + \gamma_{0j} e_{dj}^{(q)} + \dots + \gamma_{qj} e_{dj}
///     = -d_j^{(q+1)} \qquad (4.21) @f]
/// so the error vanishes on q-th order polynomials and decays like the roots of
/// @f$ p_j(s) = s^{q+1} + \gamma_{0j} s^q + \dots + \gamma_{qj} @f$. With z(0) = F^+ x(0) and
/// the integrals zero (`initialize`), @f$\hat d = T(s) d@f$ exactly, with
/// @f$ T(s) = (\gamma_0 s^q + \dots + \gamma_q)/p(s) @f$ (tests/test_high_order_do.cpp).
/// q = 0 is the constant DO (4.3) (error (4.5) @f$\dot e_d = -\Gamma_0 e_d@f$), q = 1 the
/// ramp DO (4.9)-(4.12).
///
/// State layout: [z; g_1; ...; g_q] (Nd (q+1) entries). Sampled form: `step(dt, u, x)` is
/// classic RK4 with the input held and x interpolated linearly between the previous and the
/// newest sample, in the fewest equal sub-steps h = dt/m with h ρ <= 1, ρ = the largest root
/// modulus of the channels' error polynomials p_j(s) (the spectral radius of the linear error
/// dynamics, `error_rate()`; f does not depend on the observer state): one step over dt
/// whenever dt ρ <= 1; more than dobc::max_substeps sub-steps -> rejected_sample_time. The
/// observer keeps its own time for f(x, u; t).
#include <complex>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/bandwidth.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/observers/detail/nonlinear_common.hpp"
#include "dobc/observers/detail/sampled_core.hpp"

namespace dobc {

/// Gains (γ0, ..., γq) of one channel from the q+1 roots of the error polynomial (4.21):
/// @f$ \prod_i (s - r_i) = s^{q+1} + \gamma_0 s^q + \dots + \gamma_q @f$. Throws naming
/// `roots` unless the roots are finite, in conjugate pairs and in the open left half plane.
/// @param roots the q+1 roots (complex ones in conjugate pairs), Re < 0
/// @return (γ0, ..., γq), q+1 entries
/// @throws dobc::invalid_argument naming "roots" (empty, not finite, not in conjugate pairs,
///         or Re >= 0)
inline Eigen::VectorXd high_order_do_gains(const Eigen::VectorXcd& roots) {
  validate::require(roots.size() >= 1, "roots", "need q+1 >= 1 roots");
  for (Eigen::Index i = 0; i < roots.size(); ++i)
    validate::require(roots(i).real() < 0.0, "roots", "must lie in the open left half plane");
  const Eigen::VectorXd c = poly_from_roots(roots);
  return c.tail(c.size() - 1);
}
/// Gains with every root at -omega: @f$(s+\omega)^{q+1}@f$, e.g. q = 1, ω = 10 -> (20, 100);
/// q = 2, ω = 10 -> (30, 300, 1000) (the book's Fig. 4.2 and 4.4 legends).
/// Throws naming `q` (not in [0, 50]) or `omega` (not finite and > 0, or the gains overflow).
/// @param q     the polynomial order of the disturbance, in [0, 50]
/// @param omega the common root modulus ω > 0
/// @return (γ0, ..., γq), the coefficients of (s + ω)^{q+1} after the leading 1
/// @throws dobc::invalid_argument naming "q" (not in [0, 50]) or "omega" (not finite and
///         > 0, or the gains overflow)
inline Eigen::VectorXd high_order_do_gains(int q, double omega) {
  validate::require(q >= 0 && q <= 50, "q", "must be in [0, 50]");
  validate::positive(omega, "omega");
  (void)design::binomial_polynomial(q + 1, omega);  // throws naming "omega" if (s+omega)^(q+1) overflows
  const Eigen::VectorXd g =
      high_order_do_gains(Eigen::VectorXcd::Constant(q + 1, std::complex<double>(-omega, 0)));
  validate::require(validate::all_finite(g), "omega", "the gains (s + omega)^(q+1) overflow");
  return g;
}

/// q-th order disturbance observer (4.15)-(4.16); Q = q (0 constant, 1 ramp, ...).
/// `Fn` is `f(t, x, u)` -> Nx vector of Scalar (the known part of (4.1)).
/// `Scalar_` is the scalar of the run-time path (double by default, or float): the state, the
/// signals, F^+ and the gains Γ_k; F and the gains are given (and checked: rank, Hurwitz) in
/// double and cast once (docs/precision.md).
template <int Nx, int Nu, int Nd, int Q, class Fn, class Scalar_ = double>
class HighOrderDo
    : public detail::SampledCore<HighOrderDo<Nx, Nu, Nd, Q, Fn, Scalar_>,
                                 Eigen::Matrix<Scalar_, Nd*(Q + 1), 1>,
                                 Eigen::Matrix<Scalar_, Nx, 1>, Eigen::Matrix<Scalar_, Nd, 1>> {
  static_assert(Nx > 0 && Nu > 0 && Nd > 0, "dobc::HighOrderDo: sizes must be fixed and > 0");
  static_assert(Nd <= Nx, "dobc::HighOrderDo: F must be tall (Nd <= Nx)");
  static_assert(Q >= 0, "dobc::HighOrderDo: the polynomial order Q must be >= 0");
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::HighOrderDo: Scalar must be double or float");

 public:
  static constexpr int nx = Nx, nu = Nu, nd = Nd, q = Q, nz = Nd * (Q + 1);
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  using State = Eigen::Matrix<Scalar, nz, 1>;
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Nx, 1>;
  using Disturbance = Eigen::Matrix<Scalar, Nd, 1>;
  using DistMatrix = Eigen::Matrix<double, Nx, Nd>;  ///< F (design, double)
  /// Column k holds the diagonal of Γ_k (k = 0..q); row j the gains of channel j (design,
  /// double).
  using Gains = Eigen::Matrix<double, Nd, Q + 1>;
  using RunGains = Eigen::Matrix<Scalar, Nd, Q + 1>;  ///< the gains in the run-time scalar
  using PseudoInverse = Eigen::Matrix<Scalar, Nd, Nx>;  ///< F^+ in the run-time scalar

  /// Throws naming `F` (not finite / not full column rank) or `gammas` (not finite, or a
  /// channel's polynomial s^{q+1} + γ0 s^q + ... + γq not Hurwitz).
  /// @param F      the disturbance matrix, Nx x Nd, full column rank
  /// @param gammas the gains, column k the diagonal of Γ_k
  /// @param f      the known part f(t, x, u) of (4.1), returning an Nx vector
  /// @throws dobc::invalid_argument naming "F" (not finite, or not of full column rank) or
  ///         "gammas" (not finite, or a channel's polynomial not Hurwitz)
  HighOrderDo(const DistMatrix& F, const Gains& gammas, Fn f)
      : F_(F), Fp_(detail::left_pseudo_inverse<Nx, Nd>(F, "F").template cast<Scalar>()),
        G_(gammas.template cast<Scalar>()), f_(std::move(f)) {
    validate::finite(gammas, "gammas");
    for (int j = 0; j < Nd; ++j) {
      Eigen::VectorXd c(Q + 2);
      c(0) = 1.0;
      for (int k = 0; k <= Q; ++k) c(k + 1) = gammas(j, k);
      validate::require(is_hurwitz_polynomial(c), "gammas",
                        "error polynomial s^(q+1) + g0 s^q + ... + gq of channel " +
                            std::to_string(j) + " is not Hurwitz");
      const double r = poly_roots(c).cwiseAbs().maxCoeff();
      if (r > rate_) rate_ = r;
    }
    reset();
  }
  /// Same gains for every channel: `gamma` = (γ0, ..., γq).
  /// @param F     the disturbance matrix, Nx x Nd, full column rank
  /// @param gamma (γ0, ..., γq), used on every channel
  /// @param f     the known part f(t, x, u) of (4.1)
  /// @throws dobc::invalid_argument naming "gammas" (not q+1 entries, not finite, or the
  ///         polynomial not Hurwitz) or "F" (not finite, or not of full column rank)
  HighOrderDo(const DistMatrix& F, const Eigen::VectorXd& gamma, Fn f)
      : HighOrderDo(F, broadcast(gamma), std::move(f)) {}

  /// The known part frozen at one (t, x, u): F^+ x and F^+ f(t, x, u), the parts of (4.9)
  /// that do not depend on the observer state. The sampled step evaluates it at the three
  /// points of an RK4 step (detail::has_point_model).
  struct Point {
    Disturbance Fpx;  ///< F^+ x
    Disturbance Fpf;  ///< F^+ f(t, x, u)
  };
  /// The known part at (t, x, u).
  /// @param t time (the t of f(t, x, u))
  /// @param u the input
  /// @param x the measured state
  /// @return F^+ x and F^+ f(t, x, u); throws only what f throws
  DOBC_ALWAYS_INLINE Point at(double t, const Input& u, const Measurement& x) const {
    return Point{Fp_ * x, Fp_ * Measurement(f_(t, x, u))};
  }
  /// d/dt [z; g_1; ...; g_q] at a frozen point: z' = F^+ f + d̂, g_1' = g_0 = F^+ x - z,
  /// g_k' = g_{k-1}.
  /// @param pt the known part at (t, x, u)
  /// @param s  the state [z; g_1; ...; g_q]
  /// @return ds/dt; never throws
  DOBC_ALWAYS_INLINE State derivative_at(const Point& pt, const State& s) const {
    State ds;
    const Disturbance g0 = pt.Fpx - s.template head<Nd>();
    const Disturbance dh = estimate_from(s, g0);
    ds.template head<Nd>() = pt.Fpf + dh;
    if constexpr (Q >= 1) {
      ds.template segment<Nd>(Nd) = g0;
      for (int k = 2; k <= Q; ++k) ds.template segment<Nd>(k * Nd) = s.template segment<Nd>((k - 1) * Nd);
    }
    return ds;
  }
  /// d̂ = Σ Γ_k g_k at a frozen point.
  /// @param pt the known part at x
  /// @param s  the state [z; g_1; ...; g_q]
  /// @return d̂; never throws
  DOBC_ALWAYS_INLINE Disturbance output_at(const Point& pt, const State& s) const {
    return estimate_from(s, Disturbance(pt.Fpx - s.template head<Nd>()));
  }
  /// The rate bound of the sub-step rule: the largest root modulus of the error polynomials
  /// s^{q+1} + γ0 s^q + ... + γq of the channels (e.g. ω for (s + ω)^{q+1}), the spectral
  /// radius of the observer's linear error dynamics (4.21).
  /// @return ρ > 0; never throws
  double error_rate() const noexcept { return rate_; }
  /// The same at a frozen point (the error dynamics do not depend on it; the sub-step rule of
  /// the point model, detail::sampled_rk4_step_at).
  /// @return error_rate(); never throws
  DOBC_ALWAYS_INLINE double error_rate_at(const Point&) const noexcept { return rate_; }

  /// Continuous form: d/dt [z; g_1; ...; g_q] at the measured x and applied u
  /// (derivative_at(at(t, u, x), s)).
  /// @param t time (the t of f(t, x, u))
  /// @param s the state [z; g_1; ...; g_q]
  /// @param u the input
  /// @param x the measured state
  /// @return ds/dt; throws only what f throws
  State derivative(double t, const State& s, const Input& u, const Measurement& x) const {
    return derivative_at(at(t, u, x), s);
  }
  /// d̂ = Σ Γ_k g_k with g_0 = F^+ x - z.
  /// @param s the state [z; g_1; ...; g_q]
  /// @param x the measured state
  /// @return d̂; never throws
  Disturbance disturbance_output(const State& s, const Measurement& x) const {
    return estimate_from(s, Disturbance(Fp_ * x - s.template head<Nd>()));
  }

  /// RK4 over dt (u held, x interpolated linearly from the previous sample) in the fewest
  /// sub-steps h = dt/m with h error_rate() <= 1 (one step over dt in the common case).
  /// @param dt the time since the previous sample, > 0
  /// @param u  the input held over the interval
  /// @param x  the newest measured state
  /// @return StepStatus::ok, rejected_nonfinite (dt not finite and > 0, u, x or the new state
  ///         not finite) or rejected_sample_time (more than dobc::max_substeps sub-steps
  ///         needed); when rejected the state, the estimate and the clock are unchanged; never
  ///         throws (noexcept), allocates nothing
  StepStatus step(double dt, const Input& u, const Measurement& x) noexcept {
    return this->rk4_step(dt, u, x);
  }

  // disturbance_estimate(), state(), time() (also the t of f(t, x, u)), set_time(),
  // set_state(): detail::SampledCore
  /// @return F^+ = (F^T F)^{-1} F^T; never throws
  const PseudoInverse& pseudo_inverse() const { return Fp_; }
  /// @return the gains (column k the diagonal of Γ_k), in the run-time scalar; never throws
  const RunGains& gains() const { return G_; }

  /// State z0 (z and the integrals), no previous sample (the first step holds its x); the
  /// clock restarts at t0; the estimate is disturbance_output(z0, 0) until the first step.
  /// Throws naming "z0" or "t0".
  /// @param z0 the state [z; g_1; ...; g_q] (zero by default)
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "z0" or "t0" if not finite
  void reset(const State& z0 = State::Zero(), double t0 = 0.0) {
    validate::finite(z0, "z0");
    validate::finite(t0, "t0");
    this->restart(z0, disturbance_output(z0, Measurement::Zero()), t0);
  }
  /// Starts from the measured x0 with d̂(t0) = 0: z = F^+ x0, integrals zero, x0 held as the
  /// previous sample. Throws naming "x0" or "t0".
  /// @param x0 the first measured state
  /// @param t0 the clock (0 by default)
  /// @throws dobc::invalid_argument naming "x0" or "t0" if not finite
  void initialize(const Measurement& x0, double t0 = 0.0) {
    validate::finite(x0, "x0");
    validate::finite(t0, "t0");
    State s = State::Zero();
    s.template head<Nd>() = Fp_ * x0;
    this->restart(s, Disturbance::Zero(), t0);
    this->hold(x0);
  }

 private:
  static Gains broadcast(const Eigen::VectorXd& gamma) {
    validate::require(gamma.size() == Q + 1, "gammas", "must have q+1 entries");
    Gains g;
    for (int j = 0; j < Nd; ++j) g.row(j) = gamma.transpose();
    return g;
  }
  Disturbance estimate_from(const State& s, const Disturbance& g0) const {
    Disturbance dh = G_.col(0).cwiseProduct(g0);
    for (int k = 1; k <= Q; ++k) dh += G_.col(k).cwiseProduct(s.template segment<Nd>(k * Nd));
    return dh;
  }

  DistMatrix F_;
  PseudoInverse Fp_;
  RunGains G_;
  Fn f_;
  double rate_ = 0.0;  // the largest root modulus of the error polynomials
};

/// Builds a HighOrderDo<Nx, Nu, Nd, Q> with per-channel gains.
/// @param F      the disturbance matrix, full column rank
/// @param gammas the per-channel gains
/// @param f      the known part f(t, x, u)
/// @return the observer
/// @throws dobc::invalid_argument naming "F" or "gammas" (see the constructor)
template <int Nx, int Nu, int Nd, int Q, class Scalar = double, class Fn>
HighOrderDo<Nx, Nu, Nd, Q, Fn, Scalar> make_high_order_do(
    const Eigen::Matrix<double, Nx, Nd>& F, const Eigen::Matrix<double, Nd, Q + 1>& gammas, Fn f) {
  return HighOrderDo<Nx, Nu, Nd, Q, Fn, Scalar>(F, gammas, std::move(f));
}
/// Builds a HighOrderDo<Nx, Nu, Nd, Q> with the same gains (γ0..γq) on every channel.
/// @param F     the disturbance matrix, full column rank
/// @param gamma (γ0, ..., γq)
/// @param f     the known part f(t, x, u)
/// @return the observer
/// @throws dobc::invalid_argument naming "F" or "gammas" (see the constructor)
template <int Nx, int Nu, int Nd, int Q, class Scalar = double, class Fn>
HighOrderDo<Nx, Nu, Nd, Q, Fn, Scalar> make_high_order_do(const Eigen::Matrix<double, Nx, Nd>& F,
                                                          const Eigen::VectorXd& gamma, Fn f) {
  return HighOrderDo<Nx, Nu, Nd, Q, Fn, Scalar>(F, gamma, std::move(f));
}

}  // namespace dobc
