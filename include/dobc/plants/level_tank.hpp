#pragma once
/// @file
/// The level tank of Chapter 10 (book l.3395-3545; X. Chen, J. Yang, S. Li, Q. Li, J. Process
/// Control 19 (2009) 1205-1213), with the valve/flow lag of the inner flow loop of Figure 10.4.
/// Time in minutes, flow in L/h, level in mm.
///
/// The tank (10.1)-(10.5) is first order, A R dH/dt + H = R Q_i + R Q_d, with the dead time of
/// the pipe / measurement in front of the level sensor ((10.6)-(10.7)); the book's identified
/// model (10.29) is
/// @f[ G_n(s) = \frac{9.98\,e^{-1.8 s}}{11.965 s + 1} \qquad \text{(FOUND)} . @f]
/// Units (PROPOSED reading): with the input in L/h a gain of 9.98 mm per L/h contradicts the
/// figures (flow changes of about 150 L/h go with level changes of about 150 mm), so the 9.98 is
/// read per 10 L/h: K = 0.998 mm per L/h here. In deviation from the operating point (327 mm,
/// 250 L/h; FOUND, l.3537):
/// @f[ \dot q = (v - q)/T_v, \qquad \dot h = \big(K (q + Q_d - q_0) - (h - h_0)\big)/T , @f]
/// v the valve command (in flow units), q the measured inflow, Q_d the disturbance inflow (it
/// enters where q does: G_d = G_n, PROPOSED), T_v = 0.05 min the valve/flow lag (PROPOSED). The
/// level is measured after the dead time θ = 1.8 min (FOUND), which the simulator applies as a
/// measurement delay on the level channel (sim::Simulation::measurement_delay): the inner flow
/// loop sees no delay. `output` = (q, h), both measured.
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// The level tank with its valve/flow lag (file comment).
struct LevelTank {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Vector2d;                   ///< (q [L/h], h [mm])
  using Input = Eigen::Matrix<double, 1, 1>;       ///< valve command v [L/h]
  using Disturbance = Eigen::Matrix<double, 1, 1>; ///< disturbance inflow Q_d [L/h]
  using Output = Eigen::Vector2d;                  ///< measured (q, h)
  struct Params {
    double K = 0.998;    ///< level gain [mm per L/h]: FOUND 9.98 (10.29), read per 10 L/h (PROPOSED)
    double T = 11.965;   ///< tank time constant [min] (FOUND, (10.29))
    double theta = 1.8;  ///< dead time in front of the level sensor [min] (FOUND, (10.29))
    double q0 = 250.0;   ///< nominal inflow [L/h] (FOUND, l.3537)
    double h0 = 327.0;   ///< nominal level [mm] (FOUND, l.3537)
    double Tv = 0.05;    ///< valve/flow lag [min] (PROPOSED)
  };
  Params p;

  /// The nominal tank (the values above); never throws.
  LevelTank() = default;
  /// @param params the parameters
  /// @throws dobc::invalid_argument naming "K" (not finite or 0), "T", "Tv" (not > 0),
  ///         "theta" (negative), "q0" or "h0" (not finite)
  explicit LevelTank(const Params& params) : p(params) {
    validate::require(std::isfinite(p.K) && p.K != 0.0, "K", "must be finite and nonzero");
    validate::positive(p.T, "T");
    validate::positive(p.Tv, "Tv");
    validate::nonnegative(p.theta, "theta");
    validate::finite(p.q0, "q0");
    validate::finite(p.h0, "h0");
  }

  /// The time (unnamed) is not used.
  /// @param x the state (q, h)
  /// @param u the valve command
  /// @param d the disturbance inflow
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State((u(0) - x(0)) / p.Tv, (p.K * (x(0) + d(0) - p.q0) - (x(1) - p.h0)) / p.T);
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return (q, h) (the level before its measurement dead time); never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
  /// The steady state at a constant inflow q and disturbance inflow Q_d.
  /// @param q   the inflow [L/h]
  /// @param q_d the disturbance inflow [L/h]
  /// @return (q, h0 + K (q + q_d - q0)); never throws
  State steady_state(double q, double q_d = 0.0) const {
    return State(q, p.h0 + p.K * (q + q_d - p.q0));
  }
};

}  // namespace plants
}  // namespace dobc
