#pragma once
/// @file
/// Airbreathing hypersonic vehicle (AHV) of Chapter 16, the longitudinal model (16.1)-(16.8)
/// (book l.6160-6225; Wang & Stengel, JGCD 2000; Xu, Mirmirani & Ioannou, JGCD 27(5), 2004),
/// state x = [V, γ, h, α, q, β, β̇] (ft/s, rad, ft, rad, rad/s, -, 1/s), input
/// u = [β_c, δ_e] (throttle command, elevator deflection in rad), disturbance w = [w1..w6]:
/// @f[ \dot V = \frac{T\cos\alpha - D}{m} - \frac{\mu\sin\gamma}{r^2} + w_1,\quad
///     \dot\gamma = \frac{L + T\sin\alpha}{mV} - \frac{(\mu - V^2 r)\cos\gamma}{V r^2} + w_2,\quad
///     \dot h = V\sin\gamma + w_3 , @f]
/// @f[ \dot\alpha = q - \dot\gamma_0 + w_4,\quad \dot q = M_{yy}/I_{yy} + w_5,\quad
///     \ddot\beta = -2\zeta\omega_n\dot\beta - \omega_n^2\beta + \omega_n^2\beta_c + w_6 @f]
/// (γ̇_0: the γ̇ equation without w2, so that the disturbance matrix is the selection
/// p = [e1, e2, e3, e4, e5, e7], x̄ = pᵀx = [x1..x5, x7] of the book, l.6232), with
/// L = q̄ S C_L, D = q̄ S C_D, T = q̄ S C_T, M_yy = q̄ S c̄ [C_M(α) + C_M(δe) + C_M(q)],
/// q̄ = ½ρV², r = h + R_E and
/// @f[ C_L = 0.6203\alpha,\quad C_D = 0.6450\alpha^2 + 0.0043378\alpha + 0.003772,\quad
///     C_T = \begin{cases}0.02576\beta & \beta < 1\\ 0.0224 + 0.00336\beta & \beta \ge 1\end{cases} @f]
/// @f[ C_M(\alpha) = -0.035\alpha^2 + 0.036617\alpha + 5.3261\cdot10^{-6},\quad
///     C_M(q) = \frac{\bar c}{2V} q (-6.796\alpha^2 + 0.3015\alpha - 0.2289),\quad
///     C_M(\delta_e) = c_e(\delta_e - \alpha) . @f]
///
/// Labels (parameters.md item e):
/// - FOUND: every aerodynamic and thrust coefficient above; m = 9375 slug, I_yy = 7·10⁶
///   slug ft², S = 3603 ft², c̄ = 80 ft, c_e = 0.0292, ζ = 0.7, ω_n = 5 rad/s (public
///   implementations of the Xu-Mirmirani-Ioannou model; high confidence); ρ = 0.24325·10⁻⁴
///   slug/ft³ (constant, 110,000 ft), μ = 1.39·10¹⁶ ft³/s², R_E = 20,903,500 ft (Xu 2004,
///   medium-high confidence). The engine is second order (book l.6186, equation lost).
/// - VERIFIED: the trim at V = 15,060 ft/s, h = 110,000 ft, γ = q = 0: α0 = 0.031227 rad,
///   β0 = 0.17619, δe0 = −0.006946 rad (HypersonicVehicle::trim, tests/test_ch16.cpp).
/// - PROPOSED: the uncertainty set (16.7) as Xu's parametric form, m, I_yy, S, c̄, ρ, c_e each
///   times (1 + Δ) (`Params::delta`; Case I Δ = +0.25, Case II Δ = −0.25, the book's l.6525).
///
/// The drift f, the input matrix g = [ω_n² e7, (q̄ S c̄ c_e / I_yy) e5], the disturbance
/// matrix p and the outputs h(x) = (V, h) are static generic callables (any scalar type, for
/// the AutoDiff Lie derivatives of controllers/arbitrary_degree.hpp). The plant's output is
/// the whole state (the NDO (16.12) and the law (16.15) need it).
#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/lie.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

namespace detail {
/// The double value of a (possibly nested AutoDiff) scalar.
template <class S>
double ahv_value(const S& s) {
  if constexpr (std::is_arithmetic_v<S>) return static_cast<double>(s);
  else return ahv_value(s.value());
}
}  // namespace detail

/// The AHV model (file comment).
struct HypersonicVehicle {
  static constexpr int nx = 7, nu = 2, nd = 6, ny = 7;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;

  /// Physical constants (labels in the file comment) and the uncertainty Δ of (16.7).
  struct Params {
    double m = 9375.0;          ///< mass [slug] (FOUND)
    double Iyy = 7.0e6;         ///< pitch inertia [slug ft^2] (FOUND)
    double S = 3603.0;          ///< reference area [ft^2] (FOUND)
    double cbar = 80.0;         ///< mean aerodynamic chord [ft] (FOUND)
    double ce = 0.0292;         ///< elevator moment coefficient (FOUND)
    double rho = 0.24325e-4;    ///< air density [slug/ft^3], constant (FOUND, medium-high)
    double mu = 1.39e16;        ///< gravitational constant [ft^3/s^2] (FOUND, medium-high)
    double RE = 20903500.0;     ///< Earth radius [ft] (FOUND, medium-high)
    double zeta = 0.7;          ///< engine damping ratio (FOUND)
    double omega_n = 5.0;       ///< engine natural frequency [rad/s] (FOUND)
    double delta = 0.0;         ///< Δ of (16.7): m, Iyy, S, cbar, rho, ce times (1 + Δ) (PROPOSED)

    /// @throws dobc::invalid_argument naming the first parameter that is not finite and > 0
    ///         ("m", "Iyy", "S", "cbar", "ce", "rho", "mu", "RE", "zeta", "omega_n"), or
    ///         "delta" (not finite, or 1 + Δ <= 0)
    void validate() const {
      validate::positive(m, "m");
      validate::positive(Iyy, "Iyy");
      validate::positive(S, "S");
      validate::positive(cbar, "cbar");
      validate::positive(ce, "ce");
      validate::positive(rho, "rho");
      validate::positive(mu, "mu");
      validate::positive(RE, "RE");
      validate::positive(zeta, "zeta");
      validate::positive(omega_n, "omega_n");
      validate::finite(delta, "delta");
      validate::require(1.0 + delta > 0.0, "delta", "needs 1 + delta > 0");
    }
    /// @return the parameters with Δ applied to m, Iyy, S, cbar, rho, ce (and delta = 0);
    ///         never throws
    Params effective() const {
      Params e = *this;
      const double k = 1.0 + delta;
      e.m *= k;
      e.Iyy *= k;
      e.S *= k;
      e.cbar *= k;
      e.rho *= k;
      e.ce *= k;
      e.delta = 0.0;
      return e;
    }
  };
  Params p;

  HypersonicVehicle() = default;
  /// @param params the constants and Δ
  /// @throws what Params::validate throws
  explicit HypersonicVehicle(const Params& params) : p(params) { p.validate(); }

  /// The drift f(x) (generic in the scalar type), with the parameters Δ applied.
  struct F {
    Params e;  ///< effective parameters (Δ applied)
    /// @param x the state (any scalar type)
    /// @return f(x); never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 7, 1> operator()(const X& x) const {
      using std::cos;
      using std::sin;
      using S = typename X::Scalar;
      // literals enter as S level by level (lie::constant): a nested AutoDiff scalar of
      // depth > 2 has no product with a plain double
      const auto k = [](double v) { return lie::constant<S>(v); };
      const S& V = x(0);
      const S& gam = x(1);
      const S& h = x(2);
      const S& al = x(3);
      const S& q = x(4);
      const S& be = x(5);
      const S& bed = x(6);
      const S qbarS = k(0.5 * e.rho * e.S) * V * V;
      const S CL = k(0.6203) * al;
      const S CD = (k(0.6450) * al + k(0.0043378)) * al + k(0.003772);
      const S CT = detail::ahv_value(be) < 1.0 ? S(k(0.02576) * be)
                                               : S(k(0.0224) + k(0.00336) * be);
      const S CMa = (k(-0.035) * al + k(0.036617)) * al + k(5.3261e-6);
      const S CMq = k(0.5 * e.cbar) * q / V * ((k(-6.796) * al + k(0.3015)) * al - k(0.2289));
      const S CMd = k(-e.ce) * al;  // the δe part ce δe is g(x) u
      const S L = qbarS * CL, D = qbarS * CD, T = qbarS * CT;
      const S r = h + k(e.RE);
      const S sa = sin(al), ca = cos(al), sg = sin(gam), cg = cos(gam);
      const S gdot = (L + T * sa) / (k(e.m) * V) - (k(e.mu) - V * V * r) * cg / (V * r * r);
      Eigen::Matrix<S, 7, 1> f;
      f(0) = (T * ca - D) / k(e.m) - k(e.mu) * sg / (r * r);
      f(1) = gdot;
      f(2) = V * sg;
      f(3) = q - gdot;
      f(4) = qbarS * k(e.cbar / e.Iyy) * (CMa + CMq + CMd);
      f(5) = bed;
      f(6) = k(-2.0 * e.zeta * e.omega_n) * bed - k(e.omega_n * e.omega_n) * be;
      return f;
    }
  };
  /// g(x) = [ω_n² e7, (q̄ S c̄ c_e / I_yy) e5] (7 x 2; columns β_c, δ_e).
  struct G {
    Params e;  ///< effective parameters (Δ applied)
    /// @param x the state (any scalar type)
    /// @return g(x); never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 7, 2> operator()(const X& x) const {
      using S = typename X::Scalar;
      Eigen::Matrix<S, 7, 2> g;
      for (int i = 0; i < 7; ++i) g(i, 0) = g(i, 1) = lie::constant<S>(0.0);
      g(6, 0) = lie::constant<S>(e.omega_n * e.omega_n);
      g(4, 1) = lie::constant<S>(0.5 * e.rho * e.S * e.cbar * e.ce / e.Iyy) * x(0) * x(0);
      return g;
    }
  };
  /// p = [e1, e2, e3, e4, e5, e7] (7 x 6): w1..w5 on V̇..q̇, w6 on β̈ (none on β̇).
  struct P {
    /// @return p; never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 7, 6> operator()(const X&) const {
      using S = typename X::Scalar;
      const Eigen::Matrix<double, 7, 6> s = selection();
      Eigen::Matrix<S, 7, 6> out;
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 6; ++j) out(i, j) = lie::constant<S>(s(i, j));
      return out;
    }
    /// @return the selection matrix p; never throws
    static Eigen::Matrix<double, 7, 6> selection() {
      Eigen::Matrix<double, 7, 6> s = Eigen::Matrix<double, 7, 6>::Zero();
      for (int i = 0; i < 5; ++i) s(i, i) = 1.0;
      s(6, 5) = 1.0;
      return s;
    }
  };
  /// h(x) = (V, h): the controlled outputs.
  struct H {
    /// @return (V, h); never throws
    template <class X>
    Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
      return Eigen::Matrix<typename X::Scalar, 2, 1>(x(0), x(2));
    }
  };
  /// @return the drift with Δ applied; never throws
  F f() const { return F{p.effective()}; }
  /// @return the input matrix with Δ applied; never throws
  G g() const { return G{p.effective()}; }

  /// (16.1)-(16.8) with Δ applied; the time (unnamed) is not used.
  /// @param x the state
  /// @param u the input (β_c, δ_e)
  /// @param w the disturbance (w1..w6)
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& w) const {
    const Params e = p.effective();
    State dx = F{e}(x);
    dx += G{e}(x) * u;
    dx += P::selection() * w;
    return dx;
  }
  /// The whole state is measured (y = x); the time, input and disturbance are not used.
  /// @param x the state
  /// @return x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }

  /// A trim (level flight): α, β (= β_c), δ_e with V̇ = γ̇ = q̇ = 0 at γ = q = β̇ = 0.
  struct Trim {
    double alpha = 0.0;    ///< angle of attack [rad]
    double beta = 0.0;     ///< throttle setting (= β_c)
    double delta_e = 0.0;  ///< elevator deflection [rad]
    State x;               ///< the trim state [V, 0, h, α, 0, β, 0]
    Input u;               ///< the trim input (β, δ_e)
    double residual = 0.0; ///< max |(V̇, γ̇, q̇)| at the trim (scaled as in the solver)
    int iterations = 0;    ///< Newton iterations taken
  };
  /// Solves V̇ = γ̇ = q̇ = 0 (no disturbance, Δ applied) for (α, β, δ_e) by Newton's method
  /// on the residuals scaled to comparable size (V̇ in ft/s², γ̇·V and q̇·I_yy/(q̄ S c̄) so that
  /// each residual is a force or moment per unit, about 1 at unit error), with the Jacobian by
  /// AutoDiff (core/lie.hpp), from α = β = δ_e = 0 (or the guess given).
  /// @param V     airspeed [ft/s], finite and > 0
  /// @param h     altitude [ft], finite and > -R_E
  /// @param tol   stop when every scaled residual is below tol (> 0)
  /// @param guess the start (α, β, δ_e)
  /// @return the trim; throws dobc::invalid_argument naming "V" or "h" (not finite or out of
  ///         range), "tol" (not > 0) or "trim" (Newton did not converge in 50 iterations, or
  ///         its Jacobian is singular)
  /// (A template, compiled only where it is called: it uses Eigen's LU, docs/design.md
  /// "Compile time".)
  template <int = 0>
  Trim trim(double V, double h, double tol = 1e-12,
            const Eigen::Vector3d& guess = Eigen::Vector3d::Zero()) const {
    validate::positive(V, "V");
    validate::finite(h, "h");
    validate::require(h + p.RE > 0.0, "h", "must be above -RE");
    validate::positive(tol, "tol");
    const Params e = p.effective();
    const double qbarScbar = 0.5 * e.rho * V * V * e.S * e.cbar;
    auto residual = [&](const auto& z) {
      using S = typename std::decay_t<decltype(z)>::Scalar;
      Eigen::Matrix<S, 7, 1> x;
      x << S(V), S(0.0), S(h), z(0), S(0.0), z(1), S(0.0);
      Eigen::Matrix<S, 2, 1> u(z(1), z(2));
      const Eigen::Matrix<S, 7, 1> dx = F{e}(x) + G{e}(x) * u;
      return Eigen::Matrix<S, 3, 1>(dx(0), dx(1) * V, dx(4) * e.Iyy / qbarScbar);
    };
    Eigen::Vector3d z = guess;
    validate::finite(z, "guess");
    Trim out;
    for (int it = 1; it <= 50; ++it) {
      const auto vj = lie::value_jacobian(residual, z);
      Eigen::FullPivLU<Eigen::Matrix3d> lu(vj.jacobian);
      if (!lu.isInvertible()) validate::fail("trim", "singular Jacobian of the trim equations");
      z -= lu.solve(vj.value);
      const double res = residual(z).cwiseAbs().maxCoeff();
      if (!std::isfinite(res)) break;
      if (res < tol) {
        out.alpha = z(0);
        out.beta = z(1);
        out.delta_e = z(2);
        out.x << V, 0.0, h, z(0), 0.0, z(1), 0.0;
        out.u << z(1), z(2);
        out.residual = res;
        out.iterations = it;
        return out;
      }
    }
    validate::fail("trim", "Newton's method did not converge (V = " + std::to_string(V) +
                               ", h = " + std::to_string(h) + ")");
  }
};

}  // namespace plants
}  // namespace dobc
