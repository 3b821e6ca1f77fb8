#pragma once
/// @file
/// Bank-to-turn (BTT) missile, coupled pitch/yaw dynamics of Chapter 15 ((15.1)-(15.6),
/// book l.5680-5760), with the roll rate ω_x taken as a parameter. Angles in degrees, rates
/// in deg/s (hence the 57.3 factors), x = [ω_z, α, ω_y, β], u = [δ_z, δ_y] (deg),
/// y = [n_z, n_y] (overloads, in g: k = v_t / (57.3 g)), d = [d_x (4); d_y (2)]:
/// @f[ \dot x = A x + B_u u + d_x, \qquad y = C x + D_u u + d_y \quad (15.2) @f]
/// with (rows separated by ";", angles in deg, w = ω_x/57.3)
///   A  = [ −a1−e1, e1·a4−a2, r_z·w, e1·w ;  1, −a4, 0, −w ;
///          r_y·w, −e2·w, −b1−e2, e2·b4−b2 ;  0, w, 1, −b4 ]                     (15.3)
///   Bu = [ −e1·a5−a3, 0 ;  −a5, 0 ;  0, e2·b5−b3 ;  0, −b5 ]                       (15.4)
///   C  = [ 0, 0, 0, −b4·k ;  0, a4·k, 0, 0 ],  Du = [ 0, −b5·k ;  a5·k, 0 ]          (15.5)-(15.6)
///   Bd = I4, Dd = I2, k = v_t/(57.3 g),
/// with r_z = (J_x − J_y)/J_z, r_y = (J_z − J_x)/J_y.
///
/// Labels (docs/parameters.md item b): the structure (15.1)-(15.6), |δ| <= 21 deg and
/// |β| < 5 deg FOUND (book). Table 15.1 (the aerodynamic data of the operating points) is lost:
/// the nominal point `btt_fitted_point()` is FITTED (solved so that the LQR of (15.15) and the
/// gains (15.22)-(15.23) reproduce the printed Kdx, Kdy (15.29)-(15.30) to all printed digits;
/// NOT the original table), and the time-varying table `btt_proposed_schedule()` of (15.31) is
/// PROPOSED (synthetic: a2, a3, b2, b3 +40 % and a1, a4, a5, b1, b4, b5 +20 % at t_7 = 25 s).
///
/// The aerodynamic coefficients vary in time as (15.31), linearly between the operating times
/// t_1..t_7 and held before t_1 and after t_7; the plant reports each operating time as a
/// breakpoint (`next_breakpoint`), so that the integrator never steps across a kink.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// The aerodynamic and inertial data of one operating point ((15.1); units as in the book:
/// 1/s, 1/s^2, deg/s, m/s).
struct BttAero {
  double a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0, a5 = 0.0;  ///< pitch coefficients
  double b1 = 0.0, b2 = 0.0, b3 = 0.0, b4 = 0.0, b5 = 0.0;  ///< yaw coefficients
  double e1 = 0.0, e2 = 0.0;                                ///< cross coefficients
  double wx = 0.0;     ///< roll rate ω_x [deg/s] (a parameter of the pitch/yaw model)
  double vt = 0.0;     ///< speed v_t [m/s]
  double rz = -0.95;   ///< (J_x − J_y)/J_z
  double ry = 0.95;    ///< (J_z − J_x)/J_y
  double g = 9.81;     ///< gravity [m/s^2]

  /// Throws naming the first entry that is not finite (vt and g: not > 0).
  /// @throws dobc::invalid_argument naming "a1".."a5", "b1".."b5", "e1", "e2", "wx", "vt",
  ///         "rz", "ry" or "g"
  void validate() const {
    const double* v[] = {&a1, &a2, &a3, &a4, &a5, &b1, &b2, &b3, &b4, &b5, &e1, &e2, &wx, &rz, &ry};
    const char* n[] = {"a1", "a2", "a3", "a4", "a5", "b1", "b2", "b3",
                       "b4", "b5", "e1", "e2", "wx", "rz", "ry"};
    for (int i = 0; i < 15; ++i) validate::finite(*v[i], n[i]);
    validate::positive(vt, "vt");
    validate::positive(g, "g");
  }
  /// @return k = v_t / (57.3 g), the factor of the overloads (15.5)-(15.6); never throws
  double k() const { return vt / (57.3 * g); }
};

/// The FITTED nominal operating point (docs/parameters.md item b: e1 = e2 = 0,
/// (Jx − Jy)/Jz = −0.95, (Jz − Jx)/Jy = +0.95, g = 9.81 fixed; the rest solved to reproduce
/// the printed Kdx, Kdy (15.29)-(15.30); NOT the original Table 15.1).
/// @return the point; never throws
inline BttAero btt_fitted_point() {
  BttAero p;
  p.a1 = 2.0595;
  p.a2 = 271.5287;
  p.a3 = 186.0611;
  p.a4 = 1.4993;
  p.a5 = 0.2710;
  p.b1 = 1.9757;
  p.b2 = 42.0502;
  p.b3 = 159.1773;
  p.b4 = 0.7564;
  p.b5 = 0.2424;
  p.e1 = 0.0;
  p.e2 = 0.0;
  p.wx = 413.539;
  p.vt = 1045.783;
  p.rz = -0.95;
  p.ry = 0.95;
  p.g = 9.81;
  return p;
}

/// The matrices of (15.2)-(15.6) at one operating point.
struct BttLinearModel {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> Bu;
  Eigen::Matrix4d Bd;  ///< I4
  Eigen::Matrix<double, 2, 4> C;
  Eigen::Matrix2d Du;
  Eigen::Matrix2d Dd;  ///< I2
};

namespace detail {
/// (15.3)-(15.6) at p, unchecked (p validated by the caller).
inline BttLinearModel btt_matrices(const BttAero& p) {
  const double w = p.wx / 57.3, k = p.k();
  BttLinearModel m;
  m.A << -p.a1 - p.e1, p.e1 * p.a4 - p.a2, p.rz * w, p.e1 * w,  //
      1.0, -p.a4, 0.0, -w,                                     //
      p.ry * w, -p.e2 * w, -p.b1 - p.e2, p.e2 * p.b4 - p.b2,   //
      0.0, w, 1.0, -p.b4;
  m.Bu << -p.e1 * p.a5 - p.a3, 0.0, -p.a5, 0.0, 0.0, p.e2 * p.b5 - p.b3, 0.0, -p.b5;
  m.Bd.setIdentity();
  m.C << 0.0, 0.0, 0.0, -p.b4 * k, 0.0, p.a4 * k, 0.0, 0.0;
  m.Du << 0.0, -p.b5 * k, p.a5 * k, 0.0;
  m.Dd.setIdentity();
  return m;
}
}  // namespace detail

/// (15.3)-(15.6) at the point p (file comment).
/// @param p the operating point
/// @return A, Bu, Bd = I4, C, Du, Dd = I2
/// @throws dobc::invalid_argument naming the offending entry of p (BttAero::validate)
inline BttLinearModel btt_linear_model(const BttAero& p) {
  p.validate();
  return detail::btt_matrices(p);
}

/// The time-varying aerodynamic data (15.31): operating points at the times t_1 < ... < t_7,
/// piecewise-linear in between, held before t_1 and after t_7.
class BttSchedule {
 public:
  static constexpr int points = 7;  ///< t_1..t_7 of (15.31)

  /// @param times  the operating times t_1 < t_2 < ... < t_7 [s], finite
  /// @param values the operating points at those times
  /// @throws dobc::invalid_argument naming "times" (not finite, not strictly increasing) or the
  ///         offending entry of a point (BttAero::validate)
  BttSchedule(const std::array<double, points>& times, const std::array<BttAero, points>& values)
      : t_(times), p_(values) {
    for (int j = 0; j < points; ++j) {
      validate::finite(t_[j], "times");
      if (j > 0)
        validate::require(t_[j] > t_[j - 1], "times",
                          "must be strictly increasing (t_" + std::to_string(j + 1) +
                              " <= t_" + std::to_string(j) + ")");
      p_[j].validate();
    }
  }
  /// A constant schedule: the point p at every time (no breakpoint).
  /// @param p the operating point
  /// @throws dobc::invalid_argument naming the offending entry of p
  explicit BttSchedule(const BttAero& p) : constant_(true) {
    p.validate();
    for (int j = 0; j < points; ++j) {
      t_[j] = static_cast<double>(j);
      p_[j] = p;
    }
  }

  /// (15.31): a_i(t) = a_i(t_1) for t < t_1, linear between t_{j−1} and t_j, a_i(t_7) after.
  /// @param t time [s]
  /// @return the operating point at t; never throws
  BttAero at(double t) const {
    if (constant_ || !(t > t_[0])) return p_[0];
    if (t >= t_[points - 1]) return p_[points - 1];
    int j = 1;
    while (t >= t_[j]) ++j;
    const double s = (t - t_[j - 1]) / (t_[j] - t_[j - 1]);
    const BttAero& a = p_[j - 1];
    const BttAero& b = p_[j];
    auto lerp = [s](double x, double y) { return x + s * (y - x); };
    BttAero r;
    r.a1 = lerp(a.a1, b.a1);
    r.a2 = lerp(a.a2, b.a2);
    r.a3 = lerp(a.a3, b.a3);
    r.a4 = lerp(a.a4, b.a4);
    r.a5 = lerp(a.a5, b.a5);
    r.b1 = lerp(a.b1, b.b1);
    r.b2 = lerp(a.b2, b.b2);
    r.b3 = lerp(a.b3, b.b3);
    r.b4 = lerp(a.b4, b.b4);
    r.b5 = lerp(a.b5, b.b5);
    r.e1 = lerp(a.e1, b.e1);
    r.e2 = lerp(a.e2, b.e2);
    r.wx = lerp(a.wx, b.wx);
    r.vt = lerp(a.vt, b.vt);
    r.rz = lerp(a.rz, b.rz);
    r.ry = lerp(a.ry, b.ry);
    r.g = lerp(a.g, b.g);
    return r;
  }
  /// @param t time [s]
  /// @return the first operating time strictly after t (+inf when none: after t_7, or a
  ///         constant schedule); never throws
  double next_breakpoint(double t) const {
    if (!constant_)
      for (double tj : t_)
        if (tj > t) return tj;
    return std::numeric_limits<double>::infinity();
  }
  /// @return the operating times; never throws
  const std::array<double, points>& times() const { return t_; }
  /// @return the operating points; never throws
  const std::array<BttAero, points>& values() const { return p_; }
  /// @return whether the schedule is one constant point; never throws
  bool constant() const { return constant_; }

 private:
  std::array<double, points> t_{};
  std::array<BttAero, points> p_{};
  bool constant_ = false;
};

/// The PROPOSED time-varying table of (15.31) (docs/parameters.md item b; synthetic, the
/// book's Table 15.1 is lost): t_j = 0, 4, 8, 12, 16, 20, 25 s; the FITTED point at t_1; at
/// t_j the coefficients a2, a3, b2, b3 are (1 + 0.4 (j−1)/6) times and a1, a4, a5, b1, b4, b5
/// (1 + 0.2 (j−1)/6) times their nominal values (linear in the table index: +40 % and +20 % at
/// t_7; the slope changes at t_6 = 20 s, where the last interval is 5 s long); v_t, ω_x, e1,
/// e2 and the inertia ratios constant.
/// @param nominal the point at t_1 (default: the FITTED point)
/// @return the schedule
/// @throws dobc::invalid_argument naming the offending entry of nominal
inline BttSchedule btt_proposed_schedule(const BttAero& nominal = btt_fitted_point()) {
  const std::array<double, BttSchedule::points> t{{0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 25.0}};
  std::array<BttAero, BttSchedule::points> v;
  for (int j = 0; j < BttSchedule::points; ++j) {
    const double f40 = 1.0 + 0.4 * j / 6.0, f20 = 1.0 + 0.2 * j / 6.0;
    BttAero p = nominal;
    p.a2 *= f40;
    p.a3 *= f40;
    p.b2 *= f40;
    p.b3 *= f40;
    p.a1 *= f20;
    p.a4 *= f20;
    p.a5 *= f20;
    p.b1 *= f20;
    p.b4 *= f20;
    p.b5 *= f20;
    v[j] = p;
  }
  return BttSchedule(t, v);
}

/// The BTT missile (15.2) with the time-varying data of a BttSchedule, in the plant concept:
/// x = [ω_z, α, ω_y, β], u = [δ_z, δ_y], d = [d_ωz, d_α, d_ωy, d_β, d_nz, d_ny], the
/// performance output y = [n_z, n_y] (with the direct feedthrough D_u u and the output
/// disturbance d_y).
class BttMissile {
 public:
  static constexpr int nx = 4, nu = 2, nd = 6, ny = 2;
  using State = Eigen::Vector4d;
  using Input = Eigen::Vector2d;
  using Disturbance = Eigen::Matrix<double, 6, 1>;
  using Output = Eigen::Vector2d;

  /// The missile at the FITTED nominal point, constant in time.
  BttMissile() : s_(btt_fitted_point()) {}
  /// @param s the time-varying data (15.31)
  explicit BttMissile(BttSchedule s) : s_(std::move(s)) {}

  /// @param t time
  /// @param x the state
  /// @param u the fin deflections [deg]
  /// @param d the disturbances (d_x on the state equations, d_y on the outputs)
  /// @return dx/dt = A(t) x + Bu(t) u + d_x; never throws
  State derivative(double t, const State& x, const Input& u, const Disturbance& d) const {
    const BttLinearModel m = model(t);
    State dx = m.A * x;
    dx.noalias() += m.Bu * u;
    dx += d.head<4>();
    return dx;
  }
  /// @param t time
  /// @param x the state
  /// @param u the fin deflections
  /// @param d the disturbances
  /// @return y = C(t) x + Du(t) u + d_y (overloads [g]); never throws
  Output output(double t, const State& x, const Input& u, const Disturbance& d) const {
    const BttLinearModel m = model(t);
    Output y = m.C * x;
    y.noalias() += m.Du * u;
    y += d.tail<2>();
    return y;
  }
  /// @param t time
  /// @return the next operating time after t (a kink of the coefficients); never throws
  double next_breakpoint(double t) const { return s_.next_breakpoint(t); }
  /// @param t time
  /// @return the matrices of (15.3)-(15.6) at t; never throws (the schedule is validated)
  BttLinearModel model(double t) const { return detail::btt_matrices(s_.at(t)); }
  /// @return the schedule; never throws
  const BttSchedule& schedule() const { return s_; }

  /// The actuator limit |δ| <= 21 deg (book l.5777, FOUND).
  static constexpr double deflection_limit_deg = 21.0;
  /// The sideslip requirement |β| < 5 deg (book l.5777, FOUND).
  static constexpr double sideslip_limit_deg = 5.0;

 private:
  BttSchedule s_;
};

/// Sensor map of the DOBRC: the whole state and the overloads are measured,
/// y_meas = [x; n_z; n_y] (the overloads with their feedthrough and output disturbance, from
/// the plant at the input acting when measured).
struct BttSensor {
  BttMissile plant;
  /// @return [x; y]; never throws
  template <class X, class U, class D>
  Eigen::Matrix<double, 6, 1> operator()(double t, const X& x, const U& u, const D& d) const {
    Eigen::Matrix<double, 6, 1> m;
    m.head<4>() = x;
    m.tail<2>() = plant.output(t, BttMissile::State(x), BttMissile::Input(u),
                               BttMissile::Disturbance(d));
    return m;
  }
};

}  // namespace plants
}  // namespace dobc
