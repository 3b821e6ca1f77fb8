#pragma once
/// @file
/// Pitch-axis missile of Chapter 7 (book (7.25)-(7.30), l.2070-2100), Mach 3 at 20,000 ft
/// (6,095 m), |α| <= 20 deg, all angles in degrees:
/// @f[ \dot\alpha = f_1(\alpha) + q + b_1(\alpha)\delta + d_1,\quad
///     \dot q = f_2(\alpha) + b_2\delta + d_2,\quad
///     \dot\delta = (-\delta + u)/t_1 + d_3,\qquad y = \alpha + k_q q \quad (7.25)\text{-}(7.30) @f]
/// @f[ f_1 = K_\alpha\cos(\pi\alpha/180)(1.03\cdot10^{-4}\alpha^3 - 9.45\cdot10^{-3}\alpha|\alpha|
///     - 0.170\,\alpha),\quad
///     f_2 = K_q(2.15\cdot10^{-4}\alpha^3 - 1.95\cdot10^{-2}\alpha|\alpha| + 5.1\cdot10^{-2}\alpha),@f]
/// @f[ b_1 = -3.4\cdot10^{-2}K_\alpha\cos(\pi\alpha/180),\quad b_2 = -0.206\,K_q,\qquad
///     K_\alpha = \frac{180\,g\,Q\,S}{\pi W V},\quad K_q = \frac{180\,Q\,S\,d}{\pi I_{yy}} @f]
///
/// Labels: W, V, Iyy, Q, S, d, g, t1 FOUND (book l.2095-2099); kq = 0.06 s FOUND ((7.37));
/// the coefficients of f2, b1, b2 and the first two of f1 FOUND (book (7.26)-(7.28)); the last
/// term −0.170 α of f1 is cut off in the book's text and FOUND in the model's sources (Reichert;
/// Mracek & Cloutier 1997; Chen, JGCD 26(1), 2003: C_n = 0.000103α³ − 0.00945α|α| − 0.170α −
/// 0.034δ), VERIFIED by the trim the book's figures show (y = 10.2 deg at α = 10 deg,
/// q = 3.72 deg/s, δ = −5.95 deg; tests/test_ch07.cpp).
///
/// Uncertainty (Figs. 7.4-7.7): the true f1, f2 are `f1_scale`, `f2_scale` times the nominal
/// ones (FOUND: +20 % / +20 %, and −20 % / −7 %); the controllers use the nominal model
/// (MissilePitchModel).
///
/// The plant's output is the performance output y = α + kq q (7.30); the controllers of
/// Chapter 7 measure the whole state (MissileStateSensor, the sensor map of sim::simulate).
#include <algorithm>
#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

namespace detail {
inline constexpr double missile_pi = 3.14159265358979323846;
}  // namespace detail

/// Physical data of the missile (book l.2095-2099, FOUND) and the uncertainty scales.
struct MissilePitchParams {
  double W = 4410.0;      ///< mass [kg] (FOUND; the book calls it W)
  double V = 947.6;       ///< velocity [m/s] (FOUND)
  double Iyy = 247.44;    ///< pitch moment of inertia [kg m^2] (FOUND)
  double Q = 293638.0;    ///< dynamic pressure [N/m^2] (FOUND)
  double S = 0.04087;     ///< reference area [m^2] (FOUND)
  double d = 0.229;       ///< reference diameter [m] (FOUND)
  double g = 9.8;         ///< gravitational acceleration [m/s^2] (FOUND)
  double t1 = 0.1;        ///< fin actuator time constant [s] (FOUND)
  double kq = 0.06;       ///< output weight y = α + kq q [s] (FOUND, (7.37))
  double f1_scale = 1.0;  ///< true f1 / nominal f1 (uncertainty, Figs. 7.4-7.7: 1.2 or 0.8)
  double f2_scale = 1.0;  ///< true f2 / nominal f2 (uncertainty, Figs. 7.4-7.7: 1.2 or 0.93)

  /// Throws naming the first parameter that is not finite or not positive (scales: finite).
  /// @throws dobc::invalid_argument naming "W", "V", "Iyy", "Q", "S", "d", "g", "t1", "kq",
  ///         "f1_scale" or "f2_scale"
  void validate() const {
    validate::positive(W, "W");
    validate::positive(V, "V");
    validate::positive(Iyy, "Iyy");
    validate::positive(Q, "Q");
    validate::positive(S, "S");
    validate::positive(d, "d");
    validate::positive(g, "g");
    validate::positive(t1, "t1");
    validate::finite(kq, "kq");
    validate::finite(f1_scale, "f1_scale");
    validate::finite(f2_scale, "f2_scale");
  }
  /// @return K_α = 180 g Q S / (π W V) [1/s] (1.612508 for the FOUND data); never throws
  double k_alpha() const { return 180.0 * g * Q * S / (detail::missile_pi * W * V); }
  /// @return K_q = 180 Q S d / (π Iyy) [1/s^2] (636.3633 for the FOUND data); never throws
  double k_q() const { return 180.0 * Q * S * d / (detail::missile_pi * Iyy); }
};

/// The nominal aerodynamics (7.26)-(7.28) and their derivatives in α (the derivatives are
/// what the inversion's m(x) needs, (7.31)); all in degrees. Computed in `Scalar` (the
/// run-time scalar of a float law, docs/precision.md): K_α, K_q from the double data, cast
/// once, the coefficients cast per use (nothing changes for double).
template <class Scalar = double>
struct MissileAeroOf {
  using S = Scalar;
  S Ka = S(0), Kq = S(0);
  explicit MissileAeroOf(const MissilePitchParams& p)
      : Ka(static_cast<S>(p.k_alpha())), Kq(static_cast<S>(p.k_q())) {}
  static S c(S a) {
    using std::cos;
    return cos(S(detail::missile_pi) * a / S(180.0));
  }
  static S s(S a) {
    using std::sin;
    return sin(S(detail::missile_pi) * a / S(180.0));
  }
  /// Normal-force polynomial and its derivative (degree-3, odd).
  static S pn(S a) {
    using std::abs;
    return S(1.03e-4) * a * a * a - S(9.45e-3) * a * abs(a) - S(0.170) * a;
  }
  static S pn_d(S a) {
    using std::abs;
    return S(3.09e-4) * a * a - S(1.89e-2) * abs(a) - S(0.170);
  }
  /// pn(α)/α (the state-dependent coefficient of (7.43), with the −0.170 term).
  static S pn_bar(S a) {
    using std::abs;
    return S(1.03e-4) * a * a - S(9.45e-3) * abs(a) - S(0.170);
  }
  static S pm(S a) {
    using std::abs;
    return S(2.15e-4) * a * a * a - S(1.95e-2) * a * abs(a) + S(5.1e-2) * a;
  }
  static S pm_d(S a) {
    using std::abs;
    return S(6.45e-4) * a * a - S(3.9e-2) * abs(a) + S(5.1e-2);
  }
  static S pm_bar(S a) {
    using std::abs;
    return S(2.15e-4) * a * a - S(1.95e-2) * abs(a) + S(5.1e-2);
  }

  /// @return f1(α) (7.26); never throws
  S f1(S a) const { return Ka * c(a) * pn(a); }
  /// @return df1/dα; never throws
  S f1_d(S a) const {
    return Ka * (c(a) * pn_d(a) - S(detail::missile_pi / 180.0) * s(a) * pn(a));
  }
  /// @return f1(α)/α (7.43) (finite at α = 0); never throws
  S f1_bar(S a) const { return Ka * c(a) * pn_bar(a); }
  /// @return f2(α) (7.26); never throws
  S f2(S a) const { return Kq * pm(a); }
  /// @return df2/dα; never throws
  S f2_d(S a) const { return Kq * pm_d(a); }
  /// @return f2(α)/α (7.44); never throws
  S f2_bar(S a) const { return Kq * pm_bar(a); }
  /// @return b1(α) (7.27); never throws
  S b1(S a) const { return S(-3.4e-2) * Ka * c(a); }
  /// @return db1/dα; never throws
  S b1_d(S a) const { return S(3.4e-2) * Ka * S(detail::missile_pi / 180.0) * s(a); }
  /// @return b2 (7.28); never throws
  S b2() const { return S(-0.206) * Kq; }
};
/// The aerodynamics in double (the plant's).
using MissileAero = MissileAeroOf<double>;

/// The missile (7.25)-(7.30) in the plant concept; x = [α, q, δ], d = [d1, d2, d3].
class MissilePitch {
 public:
  static constexpr int nx = 3, nu = 1, nd = 3, ny = 1;
  using State = Eigen::Vector3d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Vector3d;
  using Output = Eigen::Matrix<double, 1, 1>;
  using Params = MissilePitchParams;

  /// @param p the physical data and the uncertainty scales
  /// @throws dobc::invalid_argument naming the offending parameter (MissilePitchParams::validate)
  explicit MissilePitch(const Params& p = Params()) : p_(p), aero_(p) { p_.validate(); }

  /// (7.25)-(7.29) with the true (scaled) f1, f2.
  /// @param x the state [α, q, δ]
  /// @param u the commanded fin deflection
  /// @param d the disturbances [d1, d2, d3]
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    const double a = x(0);
    return State(p_.f1_scale * aero_.f1(a) + x(1) + aero_.b1(a) * x(2) + d(0),
                 p_.f2_scale * aero_.f2(a) + aero_.b2() * x(2) + d(1),
                 (-x(2) + u(0)) / p_.t1 + d(2));
  }
  /// @param x the state
  /// @return y = α + kq q (7.30); never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(x(0) + p_.kq * x(1));
  }
  /// @return the parameters; never throws
  const Params& params() const { return p_; }
  /// @return the nominal aerodynamics; never throws
  const MissileAero& aero() const { return aero_; }

 private:
  Params p_;
  MissileAero aero_;
};

/// Sensor map: the whole state [α, q, δ] is measured (the NDO (7.2) and the inversion need it).
struct MissileStateSensor {
  template <class X, class U, class D>
  Eigen::Vector3d operator()(double, const X& x, const U&, const D&) const {
    return Eigen::Vector3d(x);
  }
};

/// The nominal design model of the missile for Chapter 7's controllers: the form (7.1) /
/// (7.39), ẋ = f(x) + g1 u + g2 d, y = h(x), its relative-degree-2 inversion (the Lie
/// derivatives of (7.31)) and its state-dependent-coefficient form (7.41)-(7.44)
/// (f(x) = f̄(x) x, h = h̄ x, L_f h = ℓ1(x) x, L_f² h = ℓ2(x) x), used by
/// dobc::Ndic / dobc::NdicIntegral / dobc::NdobrcLaw (controllers/ndobrc.hpp).
template <class Scalar_ = double>
class MissilePitchModelOf {
 public:
  static constexpr int nx = 3, nu = 1, nd = 3;
  using Scalar = Scalar_;  ///< the run-time scalar (the laws' of controllers/ndobrc.hpp)
  using S = Scalar;
  using State = Eigen::Matrix<S, 3, 1>;
  using Row = Eigen::Matrix<S, 1, 3>;
  using Matrix = Eigen::Matrix<S, 3, 3>;
  using G1 = Eigen::Matrix<S, 3, 1>;
  using G2 = Eigen::Matrix<S, 3, 3>;

  /// @param p the physical data (the uncertainty scales are ignored: this is the nominal model;
  ///        double, cast once to the scalar)
  /// @throws dobc::invalid_argument naming the offending parameter
  explicit MissilePitchModelOf(const MissilePitchParams& p = MissilePitchParams())
      : p_(p), a_(p), kq_(static_cast<S>(p.kq)), t1_(static_cast<S>(p.t1)) {
    p_.validate();
  }
  const MissilePitchParams& params() const { return p_; }
  const MissileAeroOf<S>& aero() const { return a_; }

  // ---- form (7.1)/(7.39) ----------------------------------------------------------------
  /// @return f(x) = [f1 + q + b1 δ, f2 + b2 δ, −δ/t1]; never throws
  State f(const State& x) const {
    const S a = x(0);
    return State(a_.f1(a) + x(1) + a_.b1(a) * x(2), a_.f2(a) + a_.b2() * x(2), -x(2) / t1_);
  }
  /// @return g1 = [0, 0, 1/t1]^T; never throws
  G1 g1(const State&) const { return G1(S(0), S(0), S(1) / t1_); }
  /// @return g2 = I3 (d1, d2, d3 act on α̇, q̇, δ̇); never throws
  G2 g2(const State&) const { return G2::Identity(); }

  // ---- relative-degree-2 inversion of y = h(x) = α + kq q (7.31) --------------------------
  /// @return h(x) = α + kq q; never throws
  S h(const State& x) const { return x(0) + kq_ * x(1); }
  /// @return L_f h = f1 + q + b1 δ + kq (f2 + b2 δ) (= ẏ without disturbances); never throws
  S lfh(const State& x) const {
    const S a = x(0);
    return a_.f1(a) + x(1) + a_.b1(a) * x(2) + kq_ * (a_.f2(a) + a_.b2() * x(2));
  }
  /// m1(x) = f1'(α) + b1'(α) δ + kq f2'(α) (parameters.md item c; the book's m1 of (7.47)).
  /// @return m1; never throws
  S m1(const State& x) const {
    const S a = x(0);
    return a_.f1_d(a) + a_.b1_d(a) * x(2) + kq_ * a_.f2_d(a);
  }
  /// m(x) = m1 (f1 + q + b1 δ) + f2 + b2 δ: the part of ÿ without δ̇ ((7.31), (7.52)).
  /// @return m; never throws
  S m(const State& x) const {
    const S a = x(0);
    return m1(x) * (a_.f1(a) + x(1) + a_.b1(a) * x(2)) + a_.f2(a) + a_.b2() * x(2);
  }
  /// @return L_g1 L_f h = (b1 + kq b2)/t1, the input gain of the inversion; never throws
  S lglfh(const State& x) const { return (a_.b1(x(0)) + kq_ * a_.b2()) / t1_; }
  /// @return L_f² h = m − (b1 + kq b2) δ / t1; never throws
  S lf2h(const State& x) const { return m(x) - lglfh(x) * x(2); }

  // ---- state-dependent coefficients (7.41)-(7.44) -----------------------------------------
  /// @return f̄(x) = [f̄1 1 b1; f̄2 0 b2; 0 0 −1/t1] (7.41), f = f̄ x; never throws
  Matrix fbar(const State& x) const {
    const S a = x(0);
    Matrix F;
    F << a_.f1_bar(a), S(1), a_.b1(a), a_.f2_bar(a), S(0), a_.b2(), S(0), S(0), S(-1) / t1_;
    return F;
  }
  /// @return h̄ = [1, kq, 0] (7.42); never throws
  Row hbar(const State&) const { return Row(S(1), kq_, S(0)); }
  /// @return ℓ1(x) = [f̄1 + kq f̄2, 1, b1 + kq b2] with L_f h = ℓ1 x; never throws
  Row lfh_bar(const State& x) const {
    const S a = x(0);
    return Row(a_.f1_bar(a) + kq_ * a_.f2_bar(a), S(1), a_.b1(a) + kq_ * a_.b2());
  }
  /// @return ℓ2(x) = [m1 f̄1 + f̄2, m1, m1 b1 + b2 − (b1 + kq b2)/t1] with L_f² h = ℓ2 x;
  ///         never throws
  Row lf2h_bar(const State& x) const {
    const S a = x(0), m1v = m1(x);
    return Row(m1v * a_.f1_bar(a) + a_.f2_bar(a), m1v, m1v * a_.b1(a) + a_.b2() - lglfh(x));
  }
  /// Smallest |L_g1 L_f h| over the envelope |α| <= alpha_max (b1 + kq b2 is monotone in
  /// |α|, so the ends and α = 0 bound it).
  /// @param alpha_max the envelope [deg]
  /// @return min |b1(α) + kq b2| / t1 over |α| <= alpha_max (in double: a design number);
  ///         never throws
  double min_input_gain(double alpha_max = 20.0) const {
    if constexpr (std::is_same_v<S, double>) {
      const double g0 = std::abs(lglfh(State(0.0, 0.0, 0.0)));
      const double g1v = std::abs(lglfh(State(alpha_max, 0.0, 0.0)));
      return std::min(g0, g1v);
    } else {
      return MissilePitchModelOf<double>(p_).min_input_gain(alpha_max);
    }
  }

 private:
  MissilePitchParams p_;
  MissileAeroOf<S> a_;
  S kq_, t1_;  // kq and t1 in the scalar
};
/// The design model in double (what Chapter 7's examples use).
using MissilePitchModel = MissilePitchModelOf<double>;

}  // namespace plants
}  // namespace dobc
