#pragma once
/// @file
/// MAGLEV suspension of Chapter 12 (Yang, Zolotas, Chen, Michail, Li, ISA Trans. 50(3), 2011):
/// parameters (Table 12.1/12.2, FOUND), the linear model (12.11)-(12.15) and the nonlinear
/// model (12.1)-(12.5) with the Kb^2 correction, in the deviation coordinates of the book.
///
/// Coordinates (l.4244-4247): state @f$x = [i,\ \dot z,\ z_t - z]^T@f$ (current deviation
/// I - Io [A], electromagnet vertical velocity [m/s], air-gap deviation G - Go [m]); input
/// @f$u = u_c = V_c - V_o@f$ [V]; disturbance @f$d = \dot z_t@f$ (rail vertical velocity, m/s);
/// output @f$y = z_t - z@f$.
///
/// Nonlinear model (12.1)-(12.5), with @f$B = K_b I/G@f$, @f$F = K_f B^2@f$:
/// @f[ \frac{dI}{dt} = \frac{V_c - I R_c + \frac{N_c A_p K_b I}{G^2}(\dot z_t - \dot Z)}
///                          {\frac{N_c A_p K_b}{G} + L_c} , \qquad
///     \ddot Z = g - \frac{K_f K_b^2 I^2}{M_s G^2} , \qquad
///     \dot G = \dot z_t - \dot Z . @f]
/// The extracted (12.4) lacks @f$K_b^2@f$; since F = Kf B^2 = Kf Kb^2 I^2/G^2 it must be there
/// (without it a21 would be about -8.7e5; see docs/parameters.md, item a).
///
/// Operating point (Table 12.2): @f$F_o = M_s g@f$, @f$B_o = \sqrt{F_o/K_f}@f$,
/// @f$I_o = B_o G_o / K_b@f$, @f$V_o = I_o R_c@f$; with @f$L_{eff} = L_c + K_b N_c A_p / G_o@f$
/// the linearisation (12.12)-(12.15) is
/// @f[ A = \begin{bmatrix} a_{11} & a_{12} & 0 \\ a_{21} & 0 & a_{23} \\ 0 & -1 & 0
///     \end{bmatrix}, \quad
///     B_u = \begin{bmatrix} 1/L_{eff} \\ 0 \\ 0 \end{bmatrix}, \quad
///     B_d = \begin{bmatrix} -a_{12} \\ 0 \\ 1 \end{bmatrix}, \quad
///     C = [0\ 0\ 1] , @f]
/// @f[ a_{11} = -\frac{R_c}{L_{eff}}, \quad
///     a_{12} = -\frac{K_b N_c A_p I_o}{G_o^2 L_{eff}}, \quad
///     a_{21} = -\frac{2 K_f K_b^2 I_o}{M_s G_o^2}, \quad
///     a_{23} = \frac{2 K_f K_b^2 I_o^2}{M_s G_o^3} , @f]
/// and the lumped-disturbance input matrix of (12.17) is @f$B_{ld} = I_3@f$. With the FOUND
/// values: A = [-4.7619, -634.9206, 0; -1.962, 0, 1308; 0, -1, 0], Bu = [0.47619; 0; 0],
/// Bd = [634.9206; 0; 1]. (tests/test_plant_maglev.cpp checks these numbers, the Jacobian of the
/// nonlinear model against them, and the equilibrium.) Documentation: docs/plants/maglev.md.
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// Table 12.1 (system parameters) and the given air gap of Table 12.2. All FOUND (public MATLAB
/// reproduction of Yang et al. 2011, cross-checked: the book's Kx, Kd and ki are reproduced).
struct MaglevParams {
  double Ms = 1000.0;   ///< carriage mass [kg] (FOUND)
  double Rc = 10.0;     ///< coil resistance [Ohm] (FOUND)
  double Lc = 0.1;      ///< coil inductance [H] (FOUND)
  double Nc = 2000.0;   ///< number of turns [-] (FOUND)
  double Ap = 0.01;     ///< pole-face area [m^2] (FOUND)
  double Kb = 0.0015;   ///< flux constant, B = Kb I/G [T m/A] (FOUND)
  double Kf = 9810.0;   ///< force constant, F = Kf B^2 [N/T^2] (FOUND)
  double g = 9.81;      ///< gravity [m/s^2] (FOUND)
  double Go = 0.015;    ///< nominal air gap [m] (Table 12.2, FOUND)
};

/// Operating point (Table 12.2), derived from the parameters.
struct MaglevOperatingPoint {
  double Fo;    ///< Ms g = 9810 N
  double Bo;    ///< sqrt(Fo/Kf) = 1 T
  double Io;    ///< Bo Go / Kb = 10 A
  double Vo;    ///< Io Rc = 100 V
  double Leff;  ///< Lc + Kb Nc Ap / Go = 2.1 H
};

/// Linear model (12.11)-(12.17).
struct MaglevLinearModel {
  Eigen::Matrix3d A;
  Eigen::Vector3d Bu;
  Eigen::Vector3d Bd;
  Eigen::RowVector3d C;
  Eigen::Matrix3d Bld;  ///< lumped-disturbance input matrix of (12.17), I3
};

namespace detail {
inline MaglevOperatingPoint maglev_operating_point_unchecked(const MaglevParams& p) noexcept {
  MaglevOperatingPoint o;
  o.Fo = p.Ms * p.g;
  o.Bo = std::sqrt(o.Fo / p.Kf);
  o.Io = o.Bo * p.Go / p.Kb;
  o.Vo = o.Io * p.Rc;
  o.Leff = p.Lc + p.Kb * p.Nc * p.Ap / p.Go;
  return o;
}
inline MaglevLinearModel maglev_linear_unchecked(const MaglevParams& p) noexcept {
  const MaglevOperatingPoint o = maglev_operating_point_unchecked(p);
  const double kg = p.Kb * p.Nc * p.Ap * o.Io / (p.Go * p.Go * o.Leff);
  const double kf = p.Kf * p.Kb * p.Kb;
  MaglevLinearModel m;
  m.A << -p.Rc / o.Leff, -kg, 0.0,                                     //
      -2.0 * kf * o.Io / (p.Ms * p.Go * p.Go), 0.0,
      2.0 * kf * o.Io * o.Io / (p.Ms * p.Go * p.Go * p.Go),  //
      0.0, -1.0, 0.0;
  m.Bu << 1.0 / o.Leff, 0.0, 0.0;
  m.Bd << kg, 0.0, 1.0;
  m.C << 0.0, 0.0, 1.0;
  m.Bld.setIdentity();
  return m;
}
}  // namespace detail

/// Throws dobc::invalid_argument naming the first parameter that is not finite and > 0.
/// @param p the parameters
/// @throws dobc::invalid_argument naming "Ms", "Rc", "Lc", "Nc", "Ap", "Kb", "Kf", "g" or "Go"
///         (the first that is not finite and > 0)
inline void validate_params(const MaglevParams& p) {
  validate::positive(p.Ms, "Ms");
  validate::positive(p.Rc, "Rc");
  validate::positive(p.Lc, "Lc");
  validate::positive(p.Nc, "Nc");
  validate::positive(p.Ap, "Ap");
  validate::positive(p.Kb, "Kb");
  validate::positive(p.Kf, "Kf");
  validate::positive(p.g, "g");
  validate::positive(p.Go, "Go");
}

/// Operating point of Table 12.2 (Fo, Bo, Io, Vo) and Leff. Validates the parameters.
/// @param p the parameters
/// @return the operating point
/// @throws dobc::invalid_argument naming the first bad parameter (validate_params)
inline MaglevOperatingPoint operating_point(const MaglevParams& p) {
  validate_params(p);
  return detail::maglev_operating_point_unchecked(p);
}

/// The linear model (A, Bu, Bd, C, Bld = I3) of (12.12)-(12.17). Validates the parameters.
/// @param p the parameters
/// @return the linear model
/// @throws dobc::invalid_argument naming the first bad parameter (validate_params)
inline MaglevLinearModel linear_model(const MaglevParams& p) {
  validate_params(p);
  return detail::maglev_linear_unchecked(p);
}

/// Linear MAGLEV plant @f$\dot x = A x + B_u u + B_d d@f$, @f$y = C x@f$ (plant concept of
/// docs/design.md). The matrices are computed from `p` at construction; call `set_params` to
/// change them (derivative() stays allocation- and exception-free).
class MaglevLinear {
 public:
  static constexpr int nx = 3, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  using Params = MaglevParams;

  /// @param p the parameters (Table 12.1 by default)
  /// @throws dobc::invalid_argument naming the first bad parameter (validate_params)
  explicit MaglevLinear(const Params& p = Params{}) : p_(p), m_(linear_model(p)) {}
  /// Recomputes the matrices from p.
  /// @param p the parameters
  /// @throws dobc::invalid_argument naming the first bad parameter (validate_params); the plant
  ///         is then unchanged
  void set_params(const Params& p) {
    m_ = linear_model(p);
    p_ = p;
  }
  /// @return the parameters; never throws
  const Params& params() const { return p_; }
  /// @return the linear model; never throws
  const MaglevLinearModel& model() const { return m_; }

  /// The time (unnamed) is not used.
  /// @param x the state [I - Io, Z', G - Go]
  /// @param u the input Vc - Vo
  /// @param d the rail velocity zt'
  /// @return dx/dt; never throws, allocates nothing
  State derivative(double /*t*/, const State& x, const Input& u, const Disturbance& d) const {
    State dx;
    dx.noalias() = m_.A * x;
    dx += m_.Bu * u(0) + m_.Bd * d(0);
    return dx;
  }
  /// y = C x = G - Go; the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double /*t*/, const State& x, const Input& /*u*/,
                const Disturbance& /*d*/) const {
    return Output(m_.C * x);
  }

 private:
  Params p_;
  MaglevLinearModel m_;
};

/// Load variation of the Chapter 12 robustness test: the carriage mass ramps linearly from
/// Ms to `Ms_final` between `t_start` and `t_end`, then is held (book: 1000 -> 1400 kg "within
/// 10 seconds"; the ramp shape is PROPOSED). `Ms_final <= 0` means no variation.
struct MaglevLoad {
  double Ms_final = 0.0;  ///< [kg]; 0: constant mass
  double t_start = 0.0;   ///< [s]
  double t_end = 10.0;    ///< [s]
};

/// Nonlinear MAGLEV plant (12.1)-(12.5) (with Kb^2) in the deviation coordinates of the linear
/// model: x = [I - Io, Z', G - Go], u = Vc - Vo, d = zt'. The operating point (Io, Vo) is the
/// nominal one of `params()`; the mass seen by (12.4) follows `load()` (the controller keeps
/// the nominal linear model). derivative() allocates nothing and never throws; a state with
/// G <= 0 (magnet touching the rail) gives non-finite or meaningless derivatives: stop the
/// simulation before that.
class MaglevNonlinear {
 public:
  static constexpr int nx = 3, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  using Params = MaglevParams;

  /// @param p    the parameters (Table 12.1 by default)
  /// @param load the load variation (none by default)
  /// @throws dobc::invalid_argument naming the first bad parameter (validate_params), then
  ///         "load.t_start", "load.t_end" or "load.Ms_final" (not finite), or "load.t_end"
  ///         (not > load.t_start when Ms_final > 0)
  explicit MaglevNonlinear(const Params& p = Params{}, const MaglevLoad& load = MaglevLoad{})
      : p_(p), o_(operating_point(p)), load_(load) {
    validate::finite(load.t_start, "load.t_start");
    validate::finite(load.t_end, "load.t_end");
    validate::finite(load.Ms_final, "load.Ms_final");
    if (load.Ms_final > 0.0)
      validate::require(load.t_end > load.t_start, "load.t_end", "must be > load.t_start");
  }
  /// @return the parameters; never throws
  const Params& params() const { return p_; }
  /// @return the operating point (Io, Vo, ...); never throws
  const MaglevOperatingPoint& operating_point_values() const { return o_; }
  /// @return the load variation; never throws
  const MaglevLoad& load() const { return load_; }

  /// Carriage mass at time t [kg].
  /// @param t time
  /// @return the mass; never throws (noexcept)
  double mass(double t) const noexcept {
    if (!(load_.Ms_final > 0.0) || t <= load_.t_start) return p_.Ms;
    if (t >= load_.t_end) return load_.Ms_final;
    const double s = (t - load_.t_start) / (load_.t_end - load_.t_start);
    return p_.Ms + s * (load_.Ms_final - p_.Ms);
  }

  /// The kinks of the load ramp (t_start, t_end), for the runner, which lands a step on each
  /// (+inf after the last one, or without a load variation).
  /// @param t time
  /// @return t_start or t_end, whichever is the next after t, or +inf; never throws (noexcept)
  double next_breakpoint(double t) const noexcept {
    if (load_.Ms_final > 0.0) {
      if (t < load_.t_start) return load_.t_start;
      if (t < load_.t_end) return load_.t_end;
    }
    return std::numeric_limits<double>::infinity();
  }

  /// @param t time (for the mass)
  /// @param x the state [I - Io, Z', G - Go]
  /// @param u the input Vc - Vo
  /// @param d the rail velocity zt'
  /// @return dx/dt; never throws, allocates nothing
  State derivative(double t, const State& x, const Input& u, const Disturbance& d) const {
    const double I = o_.Io + x(0);
    const double Zdot = x(1);
    const double G = p_.Go + x(2);
    const double Vc = o_.Vo + u(0);
    const double NAK = p_.Nc * p_.Ap * p_.Kb;
    const double gap_rate = d(0) - Zdot;
    State dx;
    dx(0) = (Vc - I * p_.Rc + NAK * I / (G * G) * gap_rate) / (NAK / G + p_.Lc);
    dx(1) = p_.g - p_.Kf * p_.Kb * p_.Kb * I * I / (mass(t) * G * G);
    dx(2) = gap_rate;
    return dx;
  }
  /// y = G - Go; the time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y; never throws
  Output output(double /*t*/, const State& x, const Input& /*u*/,
                const Disturbance& /*d*/) const {
    return Output(x(2));
  }

 private:
  Params p_;
  MaglevOperatingPoint o_;
  MaglevLoad load_;
};

/// The deterministic track input of Figure 12.3 (vehicle speed 15 m/s, 5 % gradient; FOUND:
/// Castillo's reproduction script of Yang et al. 2011, docs/parameters.md item a): the rail
/// vertical acceleration is a trapezoid, ramping 0 -> a_max over t_ramp (jerk a_max/t_ramp),
/// held for t_hold, ramping back to 0 over t_ramp, then 0, so the rail velocity reaches
/// v_end = a_max (t_ramp + t_hold) = 0.75 m/s (= 15 m/s x 5 %) at t0 + 2 t_ramp + t_hold and
/// stays there. The call operator is the disturbance of the plant, d = zt' (rail velocity,
/// m/s); `acceleration` and `position` are its derivative and integral (exact piecewise
/// polynomials). `scale` multiplies the whole profile (1: the book's input). Breakpoints (kinks
/// of the acceleration) are reported for the runner. Make it with maglev_track_input().
struct MaglevTrackInput {
  double t0 = 0.0;      ///< start time [s] (book: 0 in Fig. 12.4, 15 s in Fig. 12.7)
  double scale = 1.0;   ///< profile multiplier [-]
  double a_max = 0.5;   ///< peak rail acceleration [m/s^2] (FOUND)
  double t_ramp = 0.5;  ///< ramp time, up and down [s] (FOUND; jerk 1 m/s^3)
  double t_hold = 1.0;  ///< hold time at a_max [s] (FOUND)

  /// End of the transient, t0 + 2 t_ramp + t_hold (2 s after t0 for the FOUND profile).
  /// @return t0 + 2 t_ramp + t_hold; never throws (noexcept)
  double t_end() const noexcept { return t0 + 2.0 * t_ramp + t_hold; }
  /// Final rail velocity scale a_max (t_ramp + t_hold) [m/s] (0.75 m/s).
  /// @return scale a_max (t_ramp + t_hold); never throws (noexcept)
  double v_end() const noexcept { return scale * a_max * (t_ramp + t_hold); }

  /// Rail vertical acceleration zt'' [m/s^2].
  /// @param t time
  /// @return zt''(t); never throws (noexcept)
  double acceleration(double t) const noexcept {
    const double s = t - t0, j = a_max / t_ramp;
    double a = 0.0;
    if (s <= 0.0) a = 0.0;
    else if (s <= t_ramp) a = j * s;
    else if (s <= t_ramp + t_hold) a = a_max;
    else if (s <= 2.0 * t_ramp + t_hold) a = j * (2.0 * t_ramp + t_hold - s);
    return scale * a;
  }
  /// Rail vertical velocity zt' [m/s]: the disturbance d of the plant.
  /// @param t time
  /// @return zt'(t); never throws (noexcept)
  double operator()(double t) const noexcept {
    const double s = t - t0, j = a_max / t_ramp, T2 = t_ramp + t_hold, T3 = T2 + t_ramp;
    double v = 0.0;
    if (s <= 0.0) v = 0.0;
    else if (s <= t_ramp) v = 0.5 * j * s * s;
    else if (s <= T2) v = 0.5 * a_max * t_ramp + a_max * (s - t_ramp);
    else if (s <= T3) v = a_max * T2 - 0.5 * j * (T3 - s) * (T3 - s);
    else v = a_max * T2;
    return scale * v;
  }
  /// Rail vertical position zt - zt(t0) [m].
  /// @param t time
  /// @return zt(t) - zt(t0); never throws (noexcept)
  double position(double t) const noexcept {
    const double s = t - t0, j = a_max / t_ramp, T1 = t_ramp, T2 = T1 + t_hold, T3 = T2 + T1;
    const double p1 = j * T1 * T1 * T1 / 6.0, v1 = 0.5 * a_max * T1;
    const double p2 = p1 + v1 * t_hold + 0.5 * a_max * t_hold * t_hold, v2 = v1 + a_max * t_hold;
    const double p3 = p2 + v2 * T1 + 0.5 * a_max * T1 * T1 - j * T1 * T1 * T1 / 6.0;
    double p = 0.0;
    if (s <= 0.0) p = 0.0;
    else if (s <= T1) p = j * s * s * s / 6.0;
    else if (s <= T2) p = p1 + v1 * (s - T1) + 0.5 * a_max * (s - T1) * (s - T1);
    else if (s <= T3) {
      const double r = s - T2;
      p = p2 + v2 * r + 0.5 * a_max * r * r - j * r * r * r / 6.0;
    } else {
      p = p3 + a_max * T2 * (s - T3);
    }
    return scale * p;
  }
  /// The first kink of the acceleration strictly after t (+inf after the last).
  /// @param t time
  /// @return the next kink after t, or +inf; never throws (noexcept)
  double next_breakpoint(double t) const noexcept {
    const double b[4] = {t0, t0 + t_ramp, t0 + t_ramp + t_hold, t_end()};
    for (double x : b)
      if (x > t) return x;
    return std::numeric_limits<double>::infinity();
  }
};

/// The FOUND track input of Fig. 12.3 starting at t0, multiplied by `scale`.
/// @param t0    start time
/// @param scale profile multiplier (1: the book's input)
/// @return the track input
/// @throws dobc::invalid_argument naming "track.t0" or "track.scale" (not finite).
inline MaglevTrackInput maglev_track_input(double t0 = 0.0, double scale = 1.0) {
  validate::finite(t0, "track.t0");
  validate::finite(scale, "track.scale");
  MaglevTrackInput s;
  s.t0 = t0;
  s.scale = scale;
  return s;
}

}  // namespace plants
}  // namespace dobc
