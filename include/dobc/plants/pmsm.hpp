#pragma once
/// @file
/// Surface-mounted permanent-magnet synchronous motor of Chapter 13 in d-q coordinates, the
/// ideal model (13.1) as an averaged model (the inverter's PWM switching is not modelled: the
/// voltages ud, uq act directly). Documentation: docs/plants/pmsm.md.
///
/// State @f$x = [i_d,\ i_q,\ \omega]^T@f$ (d- and q-axis stator currents [A], mechanical rotor
/// speed [rad/s]); input @f$u = [u_d,\ u_q]^T@f$ [V]; disturbance @f$d = T_L@f$ (external load
/// torque [N m]); output y = x (all three are measured: currents by the Clarke/Park
/// transforms, speed by the encoder, Figure 13.1). With @f$L_d = L_q = L@f$, (13.1) is
/// @f[ \dot i_d = -\frac{R_s}{L} i_d + n_p \omega i_q + \frac{u_d}{L}, \qquad
///     \dot i_q = -n_p \omega i_d - \frac{R_s}{L} i_q - \frac{n_p \psi_f}{L}\omega
///                + \frac{u_q}{L}, \qquad
///     \dot\omega = \frac{3 n_p \psi_f}{2J} i_q - \frac{B}{J}\omega - \frac{T_L}{J} . @f]
/// The load torque is @f$T_L = d + c_r\,\omega\,[t \ge t_r]@f$: the external signal d plus an
/// optional resistive load (a generator feeding a resistor, the test rig of Figure 13.7),
/// torque proportional to speed, switched on at t_r (a breakpoint of the plant).
///
/// Lumped disturbances of the book, from the plant state:
/// (13.7) @f$a(t) = b\,(i_q - i_q^*) - \frac{B}{J}\omega - \frac{T_L}{J}@f$ with
/// @f$b = \frac{3 n_p\psi_f}{2J}@f$, so that @f$\dot\omega = b\,i_q^* + a@f$;
/// (13.10) @f$a_q(t) = -n_p\omega i_d - \frac{R_s}{L} i_q - \frac{n_p\psi_f}{L}\omega@f$, so
/// that @f$\dot i_q = a_q + u_q/L@f$.
///
/// The motor table of the book's source paper was not found: every value below is PROPOSED
/// (docs/parameters.md, Chapter 13), chosen to be consistent with the book's figures.
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// Motor, limits and load parameters. All PROPOSED (docs/parameters.md, Chapter 13).
struct PmsmParams {
  double np = 4.0;        ///< pole pairs [-] (PROPOSED)
  double Rs = 2.875;      ///< stator resistance [Ohm] (PROPOSED)
  double L = 1.8e-3;      ///< Ld = Lq [H] (PROPOSED: gives |a_q| ~ 4e4 A/s of Fig. 13.6(b))
  double psi_f = 0.175;   ///< rotor flux linkage [Wb] (PROPOSED)
  double J = 0.8e-3;      ///< rotor inertia [kg m^2] (PROPOSED)
  double B = 1.0e-3;      ///< viscous friction [N m s] (PROPOSED)
  double i_max = 12.0;    ///< current limit [A] (PROPOSED: iq* of Fig. 13.4 saturates at ~12 A)
  double V_dc = 311.0;    ///< DC bus [V] (PROPOSED); voltage limit |(ud, uq)| <= V_dc/sqrt(3)
  double c_r = 0.0;       ///< resistive load T = c_r omega [N m s] (0: none)
  double t_r = std::numeric_limits<double>::infinity();  ///< switch-on time of the resistive load
};

/// Throws dobc::invalid_argument naming the first bad parameter: np (>= 1), Rs, L, psi_f, J,
/// i_max, V_dc (finite and > 0), B, c_r (finite and >= 0), t_r (not NaN).
/// @param p the parameters
/// @throws dobc::invalid_argument naming "np" (not finite or < 1), "Rs", "L", "psi_f", "J",
///         "i_max", "V_dc" (not finite and > 0), "B", "c_r" (negative or not finite) or "t_r"
///         (NaN)
inline void validate_params(const PmsmParams& p) {
  validate::require(std::isfinite(p.np) && p.np >= 1.0, "np", "must be finite and >= 1");
  validate::positive(p.Rs, "Rs");
  validate::positive(p.L, "L");
  validate::positive(p.psi_f, "psi_f");
  validate::positive(p.J, "J");
  validate::nonnegative(p.B, "B");
  validate::positive(p.i_max, "i_max");
  validate::positive(p.V_dc, "V_dc");
  validate::nonnegative(p.c_r, "c_r");
  validate::require(!std::isnan(p.t_r), "t_r", "must not be NaN");
}

/// rpm <-> rad/s of the mechanical speed.
inline constexpr double rpm_per_rad_s = 60.0 / (2.0 * 3.14159265358979323846);
/// @param rpm speed [rpm]
/// @return the speed [rad/s]; never throws
inline double rpm_to_rad_s(double rpm) { return rpm / rpm_per_rad_s; }
/// @param w speed [rad/s]
/// @return the speed [rpm]; never throws
inline double rad_s_to_rpm(double w) { return w * rpm_per_rad_s; }

/// The averaged d-q model (13.1) with the load of the file comment.
class Pmsm {
 public:
  static constexpr int nx = 3, nu = 2, nd = 1, ny = 3;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  using Params = PmsmParams;

  /// @param p the parameters (the PROPOSED defaults by default)
  /// @throws dobc::invalid_argument naming the bad parameter (validate_params).
  explicit Pmsm(const Params& p = Params{}) : p_(p) { validate_params(p); }
  /// @return the parameters; never throws
  const Params& params() const { return p_; }

  /// Speed-loop control gain b = 3 np psi_f / (2 J) of (13.7) [rad/s^2 per A].
  /// @return b; never throws (noexcept)
  double b() const noexcept { return 1.5 * p_.np * p_.psi_f / p_.J; }
  /// Voltage-magnitude limit of the inverter, V_dc / sqrt(3) (SVPWM linear range) [V].
  /// @return V_dc / sqrt(3); never throws (noexcept)
  double voltage_limit() const noexcept { return p_.V_dc / std::sqrt(3.0); }
  /// Total load torque at t: d + c_r omega after t_r.
  /// @param t     time
  /// @param omega the speed [rad/s]
  /// @param d     the external load torque [N m]
  /// @return T_L [N m]; never throws (noexcept)
  double load_torque(double t, double omega, double d) const noexcept {
    return d + (t >= p_.t_r ? p_.c_r * omega : 0.0);
  }

  /// (13.1) with the load of the file comment.
  /// @param t time
  /// @param x the state [id, iq, ω]
  /// @param u the input [ud, uq]
  /// @param d the external load torque
  /// @return dx/dt; never throws (noexcept)
  State derivative(double t, const State& x, const Input& u, const Disturbance& d) const noexcept {
    const double id = x(0), iq = x(1), w = x(2);
    State dx;
    dx(0) = (-p_.Rs * id + p_.np * w * p_.L * iq + u(0)) / p_.L;
    dx(1) = (-p_.Rs * iq - p_.np * w * p_.L * id - p_.np * p_.psi_f * w + u(1)) / p_.L;
    dx(2) = (1.5 * p_.np * p_.psi_f * iq - p_.B * w - load_torque(t, w, d(0))) / p_.J;
    return dx;
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws (noexcept)
  Output output(double, const State& x, const Input&, const Disturbance&) const noexcept {
    return x;
  }
  /// The switch-on of the resistive load.
  /// @param t time
  /// @return t_r if t < t_r, otherwise +inf; never throws (noexcept)
  double next_breakpoint(double t) const noexcept {
    return t < p_.t_r ? p_.t_r : std::numeric_limits<double>::infinity();
  }

  /// Lumped disturbance a(t) of the speed loop (13.7) for the reference current iq_ref.
  /// @param t      time
  /// @param x      the state [id, iq, ω]
  /// @param iq_ref the reference current iq*
  /// @param d      the external load torque
  /// @return a(t); never throws (noexcept)
  double lumped_speed_disturbance(double t, const State& x, double iq_ref, double d) const noexcept {
    return b() * (x(1) - iq_ref) - p_.B / p_.J * x(2) - load_torque(t, x(2), d) / p_.J;
  }
  /// Lumped disturbance a_q(t) of the q-axis current loop (13.10).
  /// @param x the state [id, iq, ω]
  /// @return a_q(t); never throws (noexcept)
  double lumped_current_disturbance(const State& x) const noexcept {
    return -p_.np * x(2) * x(0) - p_.Rs / p_.L * x(1) - p_.np * p_.psi_f / p_.L * x(2);
  }

 private:
  Params p_;
};

}  // namespace plants
}  // namespace dobc
