#pragma once
// Chapter 15 scenarios (bank-to-turn missile autopilot, DOBRC against LQR), shared by the
// example binary examples/ch15_btt_missile.cpp and the test tests/test_ch15.cpp, so that the
// figures and the asserted numbers come from the same code.
//
// Values (docs/parameters.md item b):
//   FOUND: the model structure (15.1)-(15.6), Q and R of (15.15), |delta| <= 21 deg,
//          |beta| < 5 deg, the side-overload step at t = 1 s (l.5956), the run lengths 4 s and
//          25 s (Figs. 15.2, 15.5).
//   FITTED: the nominal operating point (plants::btt_fitted_point(), reproduces the printed
//          Kdx, Kdy (15.29)-(15.30); NOT the original Table 15.1).
//   PROPOSED: the time-varying table of (15.31) (plants::btt_proposed_schedule()), the DO gain
//          L = 20 I4, the external disturbances (steps at t = 2 s: d_wz = 1 deg/s^2,
//          d_alpha = 0.2 deg/s, d_wy = -1 deg/s^2, d_beta = 0.1 deg/s, d_nz = d_ny = 0.2),
//          the command n_z = 0, n_y = 10 from t = 1 s, the sample time Ts = 1 ms of the digital
//          autopilot (RK4, 4 sub-steps per sample), x(0) = 0, d_hat(0) = 0.
// The controllers always use the nominal (FITTED) model.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/linear_dobrc.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/plants/btt_missile.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch15 {

namespace pl = dobc::plants;
namespace sg = dobc::signals;
using V2 = Eigen::Vector2d;
using V4 = Eigen::Vector4d;
using V6 = Eigen::Matrix<double, 6, 1>;

/// Q and R of (15.15) (FOUND).
inline Eigen::Matrix4d lqr_Q() {
  Eigen::Matrix4d Q;
  Q << 0.0882, 0.0128, 0.0264, 0.02, 0.0128, 0.204, 0.004, 0.0088, 0.0264, 0.004, 0.018, 0.0064,
      0.02, 0.0088, 0.0064, 1.5208;
  return Q;
}
inline Eigen::Matrix2d lqr_R() { return Eigen::Vector2d(2.0, 30.0).asDiagonal(); }

/// The gains of Section 15.4 on the nominal model: LQR K_x (15.15)-(15.16), K_dx, K_dy
/// (15.22)-(15.23), the reference feedforward N = -K_dy.
inline dobc::LinearDobrcGains design_gains(const pl::BttAero& p = pl::btt_fitted_point()) {
  const pl::BttLinearModel m = pl::btt_linear_model(p);
  const Eigen::MatrixXd Kx = dobc::design::lqr(m.A, m.Bu, lqr_Q(), lqr_R()).book_gain();
  return dobc::linear_dobrc_gains(m.A, m.Bu, m.C, m.Du, Kx);
}

struct Setup {
  pl::BttAero nominal = pl::btt_fitted_point();  // FITTED
  double L = 20.0;                               // DO gain L = 20 I4, PROPOSED
  double Ts = 1e-3;                              // autopilot sample time [s], PROPOSED
  int substeps = 4;                              // RK4 steps per sample
  double t_cmd = 1.0;                            // side-overload step (FOUND, l.5956)
  double ny_cmd = 10.0;                          // its size (PROPOSED, Fig. 15.2(b) axis)
  double t_dist = 2.0;                           // external disturbances on (PROPOSED)
  V6 dist = (V6() << 1.0, 0.2, -1.0, 0.1, 0.2, 0.2).finished();  // PROPOSED (file comment)
  double umax = pl::BttMissile::deflection_limit_deg;             // 21 deg (FOUND)
};

enum class Method { dobrc, lqr };
inline const char* name(Method m) { return m == Method::dobrc ? "DOBRC" : "LQR"; }
inline constexpr Method methods[2] = {Method::dobrc, Method::lqr};

/// The two scenarios of the chapter.
enum class Case { external, variation };
inline double duration(Case c) { return c == Case::external ? 4.0 : 25.0; }

using Dobrc = dobc::LinearDobrc<4, 2, 2>;
using Lqr = dobc::LinearOutputLqr<4, 2, 2>;

inline Dobrc make_dobrc(const Setup& su, const dobc::LinearDobrcGains& g) {
  const pl::BttLinearModel m = pl::btt_linear_model(su.nominal);
  return dobc::make_linear_dobrc<4, 2, 2>(m.A, m.Bu, m.C, m.Du, g,
                                          Eigen::Matrix4d(su.L * Eigen::Matrix4d::Identity()),
                                          su.Ts);
}
inline Lqr make_lqr(const dobc::LinearDobrcGains& g) {
  return dobc::make_linear_output_lqr<4, 2, 2>(g);
}
inline auto limits(const Setup& su) {
  return dobc::saturation(V2(-su.umax, -su.umax), V2(su.umax, su.umax));
}

/// The disturbance signal: the PROPOSED steps at t_dist (Case::external), none (variation).
inline auto disturbance(const Setup& su, bool on) {
  const double s = on ? 1.0 : 0.0;
  return sg::stacked(sg::step(su.t_dist, s * su.dist(0)), sg::step(su.t_dist, s * su.dist(1)),
                     sg::step(su.t_dist, s * su.dist(2)), sg::step(su.t_dist, s * su.dist(3)),
                     sg::step(su.t_dist, s * su.dist(4)), sg::step(su.t_dist, s * su.dist(5)));
}
/// The command: n_z = 0, n_y = ny_cmd from t_cmd.
inline auto reference(const Setup& su) {
  return sg::stacked(sg::constant(0.0), sg::step(su.t_cmd, su.ny_cmd));
}

/// What a run records (every sample).
struct Trace {
  dobc::sim::Log log{"nz", "ny", "rz", "ry", "dz", "dy", "wz", "alpha", "wy", "beta",
                     "dhat1", "dhat2", "dhat3", "dhat4", "dhat5", "dhat6", "dz_cmd", "dy_cmd"};
  bool ok = true;
  long rejected = 0;
};


/// Runs controller c (sampled, Ts) in dobc::Loop with the |delta| <= 21 deg limits on the
/// plant, under the scenario's disturbances (Case::external: the PROPOSED steps, nominal
/// plant; Case::variation: the PROPOSED time-varying table (15.31), no external disturbance),
/// from x(0) = 0.
template <class Ctrl>
Trace run_with(const Setup& su, Ctrl c, Case cs, const pl::BttMissile& plant, double T) {
  Trace tr;
  tr.log.reserve(static_cast<std::size_t>(T / su.Ts) + 2);
  auto sim = dobc::sim::simulate(plant, dobc::make_loop(std::move(c), limits(su)),
                                 disturbance(su, cs == Case::external), reference(su),
                                 pl::BttSensor{plant});
  const auto res = sim.run_sampled(0.0, T, su.Ts, su.substeps, V4::Zero(), [&](const auto& s) {
    const V6 e = dobc::disturbance_estimate_or(s.loop->controller(), V6(V6::Constant(std::numeric_limits<double>::quiet_NaN())));
    tr.log.record(s.t, {s.y(0), s.y(1), s.r(0), s.r(1), s.u(0), s.u(1), s.x(0), s.x(1), s.x(2),
                        s.x(3), e(0), e(1), e(2), e(3), e(4), e(5), s.u_cmd(0), s.u_cmd(1)});
  });
  tr.ok = res.ok();
  tr.rejected = res.rejected_samples;
  return tr;
}
inline pl::BttMissile plant_for(const Setup& su, Case cs) {
  return cs == Case::external ? pl::BttMissile(pl::BttSchedule(su.nominal))
                              : pl::BttMissile(pl::btt_proposed_schedule(su.nominal));
}
/// Runs method m in case cs over [0, T] (T = 0: the figure's duration).
inline Trace run(const Setup& su, Method m, Case cs, const dobc::LinearDobrcGains& g,
                 double T = 0.0) {
  const pl::BttMissile plant = plant_for(su, cs);
  const double Tr = T > 0.0 ? T : duration(cs);
  return m == Method::dobrc ? run_with(su, make_dobrc(su, g), cs, plant, Tr)
                            : run_with(su, make_lqr(g), cs, plant, Tr);
}

/// The LQR's steady state under constant lumped disturbances d_x, d_y and the command r on
/// the nominal plant (u = K_x x + N r, no limit active): x_s = -(A + B K_x)^-1 (B N r + d_x),
/// y_s = (C + D K_x) x_s + D N r + d_y.
inline V2 lqr_steady_output(const dobc::LinearDobrcGains& g, const pl::BttAero& p, const V4& dx,
                            const V2& dy, const V2& r) {
  const pl::BttLinearModel m = pl::btt_linear_model(p);
  const Eigen::Matrix<double, 2, 4> Kx = g.Kx;
  const V2 v = g.N * r;
  const Eigen::Matrix4d Acl = m.A + m.Bu * Kx;
  const V4 xs = -Acl.partialPivLu().solve(m.Bu * v + dx);
  return (m.C + m.Du * Kx) * xs + m.Du * v + dy;
}

/// max |col - ref| over [t_from, t_to].
inline double max_abs_error(const Trace& tr, const char* col, const char* ref, double t_from,
                            double t_to = std::numeric_limits<double>::infinity()) {
  const auto& t = tr.log.time();
  const auto& y = tr.log.column(col);
  const auto& r = tr.log.column(ref);
  double m = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t_from - 1e-12 && t[k] <= t_to + 1e-12) m = std::max(m, std::abs(y[k] - r[k]));
  return m;
}
/// max |col| over the run.
inline double max_abs(const Trace& tr, const char* col) {
  double m = 0.0;
  for (double v : tr.log.column(col)) m = std::max(m, std::abs(v));
  return m;
}
/// The value of col at the last sample.
inline double last(const Trace& tr, const char* col) { return tr.log.column(col).back(); }

}  // namespace ch15
