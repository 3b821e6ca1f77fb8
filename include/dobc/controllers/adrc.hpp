#pragma once
/// @file
/// Linear active disturbance rejection control (ADRC) of order 1 or 2 from one set of
/// settings (b0, ω_c, ω_o, Ts, limits), as MATLAB's "Active Disturbance Rejection Control"
/// block takes them, composed from the existing parts of dobc (no new observer or controller
/// mathematics): the linear ESO (2.29) (observers/linear_eso.hpp), the composite law
/// dobc::Dobc with feedback::estimated ((2.31): u = (u0 − f̂)/b0), a dobc::Law for u0, the
/// actuator saturation and the deployable dobc::Loop. Documentation: docs/controllers/adrc.md.
///
/// The plant model of the ESO (Chapter 2): @f$ y^{(n)} = f + b_0 u @f$, n = N ∈ {1, 2}, with the
/// lumped disturbance f (unknown dynamics, load, the error of b0). Bandwidth parameterisation
/// (Gao 2003): the observer's n + 1 error poles at −ω_o (LinearEso::bandwidth), and the
/// controller on the estimates, both poles of the nominal loop at −ω_c:
/// @f[ N = 2:\quad u_0 = k_p (r - \hat x_1) - k_d \hat x_2,\quad
///     k_p = \omega_c^2,\ k_d = 2\omega_c; \qquad
///     N = 1:\quad u_0 = k_p (r - \hat x_1),\quad k_p = \omega_c , @f]
/// @f[ u = \frac{u_0 - \hat f}{b_0}, \qquad
///     u_{applied} = \mathrm{sat}_{[u_{min},\,u_{max}]}(u) . @f]
/// In dobc's composite form u = u_b + K_d d̂ with u_b = u0/b0 and K_d = −1/b0.
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_eso.hpp"

namespace dobc {

/// The settings of a linear ADRC loop, each given once. The four without a usable default
/// (b0, omega_c, omega_o, Ts) start at 0 and are rejected, named, until they are set: there is
/// no silent default sample time or gain. C++17 has no designated initialisers, so set the
/// members by name:
/// @code
/// dobc::AdrcSettings s;  s.b0 = 0.5;  s.omega_c = 10.0;  s.omega_o = 40.0;  s.Ts = 1e-3;
/// s.u_min = -50.0;  s.u_max = 50.0;
/// @endcode
struct AdrcSettings {
  double b0 = 0.0;       ///< nominal input gain b0 of y^(n) = f + b0 u: finite, nonzero
  double omega_c = 0.0;  ///< controller bandwidth ω_c [rad/s], > 0 (both nominal poles at −ω_c)
  double omega_o = 0.0;  ///< observer bandwidth ω_o [rad/s], > 0 (ESO poles at −ω_o; 3-10 ω_c)
  double Ts = 0.0;       ///< sample time [s], > 0 (the ESO's exact ZOH discretisation)
  double u_min = -std::numeric_limits<double>::infinity();  ///< actuator lower limit
  double u_max = std::numeric_limits<double>::infinity();   ///< actuator upper limit, > u_min
  double y0 = 0.0;  ///< first measurement: the ESO starts at x̂1 = y0, x̂2 = 0, f̂ = 0
  EsoDiscretization method = EsoDiscretization::exact_zoh;  ///< how the ESO is sampled
};

/// The law u_b = u0 / b0 of the file comment (the baseline of the composite; the
/// compensation −f̂/b0 is dobc::Dobc's K_d d̂). A plain value type, so that the composed
/// types can be named (dobc::Adrc<N>, dobc::AdrcLoop<N>).
template <int N, class Scalar = double>
struct AdrcLaw {
  static_assert(N == 1 || N == 2, "dobc::AdrcLaw<N>: linear ADRC is offered for order N = 1 or 2");
  Scalar kp = 0;  ///< ω_c² (N = 2) or ω_c (N = 1)
  Scalar kd = 0;  ///< 2 ω_c (N = 2); 0 for N = 1
  Scalar b0 = 1;  ///< the nominal input gain
  /// @param xh the ESO's state estimate x̂ (N entries)
  /// @param r  the reference of y
  /// @return u0 / b0; never throws
  Scalar operator()(double, const Eigen::Matrix<Scalar, N, 1>& xh, Scalar r) const noexcept {
    if constexpr (N == 2) return (kp * (r - xh(0)) - kd * xh(1)) / b0;
    else return (kp * (r - xh(0))) / b0;
  }
};

/// The baseline controller of dobc::Adrc: the law AdrcLaw<N> on the ESO's estimate x̂.
template <int N, class Scalar = double>
using AdrcBaseline = Law<Eigen::Matrix<Scalar, 1, 1>, Eigen::Matrix<Scalar, N, 1>, Scalar,
                         AdrcLaw<N, Scalar>>;
/// The composed ADRC controller: LinearEso<N> + AdrcBaseline<N>, feedback::estimated,
/// K_d = −1/b0.
/// `Scalar` the run-time scalar (double, or float: Adrc<2, float>; the design stays double).
template <int N, class Scalar = double>
using Adrc = Dobc<LinearEso<N, Scalar>, AdrcBaseline<N, Scalar>, feedback::estimated>;
/// The composed ADRC loop: Adrc<N> inside dobc::Loop with the saturation [u_min, u_max].
template <int N, class Scalar = double>
using AdrcLoop = Loop<Adrc<N, Scalar>, ActuatorLimits<Eigen::Matrix<Scalar, 1, 1>>>;

/// Checks the settings (what make_adrc() and make_adrc_loop() do first).
/// @param s the settings
/// @throws dobc::invalid_argument naming "b0" (zero or not finite), "omega_c" or "omega_o"
///         (not finite and > 0, or the gains overflow), "Ts" (not finite and > 0), "u_min"
///         (NaN or +inf) or "u_max" (NaN, or not > u_min)
inline void validate_adrc_settings(const AdrcSettings& s) {
  if (!(std::isfinite(s.b0) && s.b0 != 0.0)) {
    validate::Message os;
    os << "must be finite and nonzero (got " << s.b0 << ")";
    validate::fail("b0", os.str());
  }
  validate::positive(s.omega_c, "omega_c");
  validate::require(std::isfinite(s.omega_c * s.omega_c / s.b0), "omega_c",
                    "too large: the gain omega_c^2 / b0 is not finite");
  validate::positive(s.omega_o, "omega_o");
  validate::positive(s.Ts, "Ts");
  if (std::isnan(s.u_min) || s.u_min == std::numeric_limits<double>::infinity()) {
    validate::Message os;
    os << "must be a number < +inf (got " << s.u_min << ")";
    validate::fail("u_min", os.str());
  }
  if (!(s.u_max > s.u_min)) {
    validate::Message os;
    os << "must be > u_min (got u_min = " << s.u_min << ", u_max = " << s.u_max << ")";
    validate::fail("u_max", os.str());
  }
}

/// The bandwidth-parameterised law of the file comment for the settings.
/// @tparam N the order, 1 or 2
/// @param s the settings (b0 and omega_c are used)
/// @return kp = ω_c² and kd = 2 ω_c (N = 2), kp = ω_c and kd = 0 (N = 1), b0
/// @throws dobc::invalid_argument as validate_adrc_settings()
template <int N, class Scalar = double>
AdrcLaw<N, Scalar> adrc_law(const AdrcSettings& s) {
  validate_adrc_settings(s);
  AdrcLaw<N, Scalar> law;
  law.kp = static_cast<Scalar>(N == 2 ? s.omega_c * s.omega_c : s.omega_c);
  law.kd = static_cast<Scalar>(N == 2 ? 2.0 * s.omega_c : 0.0);
  law.b0 = static_cast<Scalar>(s.b0);
  return law;
}

/// The ADRC controller of the file comment (without the loop: e.g. inside a dobc::Cascade).
/// The ESO is LinearEso<N>::bandwidth(omega_o, b0, Ts, method), initialised from y0.
/// @tparam N the order, 1 or 2
/// @param s the settings (the limits are not used here)
/// @return the composed controller dobc::Adrc<N>
/// @throws dobc::invalid_argument as validate_adrc_settings(), and what LinearEso's
///         bandwidth() throws ("omega" when its gains overflow); "y0" when not finite
template <int N, class Scalar = double>
Adrc<N, Scalar> make_adrc(const AdrcSettings& s) {
  static_assert(N == 1 || N == 2,
                "dobc::make_adrc<N>: linear ADRC is offered for order N = 1 or 2");
  const AdrcLaw<N, Scalar> law = adrc_law<N, Scalar>(s);
  validate::finite(s.y0, "y0");
  LinearEso<N, Scalar> eso = LinearEso<N, Scalar>::bandwidth(s.omega_o, s.b0, s.Ts, s.method);
  eso.initialize(Eigen::Matrix<Scalar, 1, 1>(static_cast<Scalar>(s.y0)));
  return Adrc<N, Scalar>(std::move(eso), AdrcBaseline<N, Scalar>(law), -1.0 / s.b0);
}

/// `auto loop = dobc::make_adrc_loop<2>(settings);`: the ADRC controller inside the deployable
/// loop with the saturation [u_min, u_max] (file comment). Run it at the settings' Ts.
/// @tparam N the order, 1 or 2
/// @param s the settings
/// @return the composed loop dobc::AdrcLoop<N>
/// @throws dobc::invalid_argument as make_adrc()
template <int N, class Scalar = double>
AdrcLoop<N, Scalar> make_adrc_loop(const AdrcSettings& s) {
  static_assert(N == 1 || N == 2,
                "dobc::make_adrc_loop<N>: linear ADRC is offered for order N = 1 or 2");
  Adrc<N, Scalar> c = make_adrc<N, Scalar>(s);
  if constexpr (std::is_same<Scalar, double>::value) {
    return make_loop(std::move(c), saturation(s.u_min, s.u_max));
  } else {
    using U = Eigen::Matrix<Scalar, 1, 1>;
    return make_loop(std::move(c), ActuatorLimits<U>(U(static_cast<Scalar>(s.u_min)),
                                                     U(static_cast<Scalar>(s.u_max))));
  }
}

}  // namespace dobc
