#pragma once
// Chapter 14 scenarios (small-scale helicopter, explicit NMPC with a disturbance observer),
// shared by the example binary examples/ch14_helicopter.cpp and the test tests/test_ch14.cpp.
// The book's results are flight tests (indoor testbed); these are simulations of the model
// (14.1)-(14.9) with PROPOSED derivatives (plants/helicopter.hpp, parameters.md item g).
//
// FOUND (book): the model structure, ρ = [4 4 4 2] with the collective extended by two
// integrators, the ENMPC law (14.44), the NDO (14.47) with a constant gain, u = ũ − û0 (14.54).
// FOUND/derived (parameters.md g): the closed-form ENMPC gain.
// PROPOSED (parameters.md g): T = 1 s, r = 2 (K = [1697 707 141 16.5] for x, y, z and
// [42 10.5] for ψ); DO gains l_force = 2 I3 on (u, v, w), l_trim = 5 [L_lat L_lon 0;
// M_lat M_lon 0; 0 0 N_ped]^-1 on (p, q, r), so −l g2 = −diag(2, 2, 2, 5, 5, 5); trims
// d_lat = d_lon = 0.05, d_ped = 0.03; wind force 0.5 m/s².
// PROPOSED (here): sample time 0.01 s (100 Hz), 4 RK4 plant steps per sample; the circle of
// Figure 14.4: radius 2 m about the origin at 1 m altitude (z = −1, NED), one lap in 25 s,
// yaw 0, from the start point (2, 0) with the reference's velocity; the wind as the body force d_x = 0.5 m/s²
// (the inertial x direction at ψ = 0) from t = 0.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/enmpc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/helicopter.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch14 {

using Plant = dobc::plants::Helicopter;
using X = Plant::State;
using U = Plant::Input;
using D = Plant::Disturbance;
using Law = dobc::EnmpcLaw<Plant>;
using Ref = Law::Reference;  // [x ẋ ẍ x⃛ x⁗ | y .. | z .. | ψ ψ̇ ψ̈]
using Mat6x14 = Eigen::Matrix<double, 6, 14>;

struct Setup {
  Plant::Params params;          // PROPOSED (parameters.md g)
  int r = 2;                     // PROPOSED control order
  double T = 1.0;                // PROPOSED horizon [s]
  double l_force = 2.0;          // PROPOSED: −l g2 = −l_force on (d_x, d_y, d_z)
  double l_trim = 5.0;           // PROPOSED: −l g2 = −l_trim on (d_lat, d_lon, d_ped)
  double Ts = 0.01;              // PROPOSED sample time [s]
  int substeps = 4;              // plant RK4 steps per sample
  double radius = 2.0;           // PROPOSED circle radius [m]
  double lap = 25.0;             // PROPOSED lap time [s]
  double altitude = 1.0;         // PROPOSED [m] (z = −altitude)
  D d = (D() << 0.5, 0.0, 0.0, 0.05, 0.05, 0.03).finished();  // PROPOSED wind + trims
  double t_end = 50.0;           // the book's time axis of Figures 14.5-14.6
};

/// The NDO gain l (6 x 14) of parameters.md g and its design function p(x) = l x.
inline Mat6x14 ndo_gain(const Setup& su) {
  const Plant::Params& p = su.params;
  Mat6x14 l = Mat6x14::Zero();
  l(0, Plant::U) = su.l_force;
  l(1, Plant::V) = su.l_force;
  l(2, Plant::W) = su.l_force;
  Eigen::Matrix3d Mt;
  Mt << p.L_lat(), p.L_lon(), 0.0, p.M_lat(), p.M_lon(), 0.0, 0.0, 0.0, p.N_ped;
  l.block<3, 3>(3, Plant::P) = su.l_trim * Mt.inverse();
  return l;
}
/// p(x) = l x (generic scalar: the NDO takes l from the Gain callable below).
struct Pfun {
  Mat6x14 l;
  Eigen::Matrix<double, 6, 1> operator()(const X& x) const { return l * x; }
};
/// l(x) = l (constant).
struct Lfun {
  Mat6x14 l;
  Mat6x14 operator()(const X&) const { return l; }
};
using Ndo = dobc::NonlinearDo<14, 4, 6, Plant::F, Plant::G1, Plant::G2, Pfun, Lfun>;

/// The NDO (14.47), its error dynamics −l g2 checked Hurwitz, started at x0 with d̂ = d_hat0
/// (0 by default: nominal performance recovery).
inline Ndo make_ndo(const Setup& su, const X& x0, double t0 = 0.0, const D& d_hat0 = D::Zero()) {
  const Plant plant(su.params);
  const Mat6x14 l = ndo_gain(su);
  Ndo obs(plant.f(), plant.g1(), plant.g2(), Pfun{l}, Lfun{l});
  obs.require_hurwitz_at(x0);
  obs.initialize(x0, t0, d_hat0);
  return obs;
}
/// The ENMPC law with ρ = [4 4 4 2].
inline Law make_law(const Setup& su) {
  dobc::EnmpcSettings s;
  s.r = su.r;
  s.T = su.T;
  return Law(Plant(su.params), {4, 4, 4, 2}, s);
}
/// G_u of (14.54): û0 = [d̂_lat, d̂_lon, 0, d̂_ped].
inline Eigen::Matrix<double, 4, 6> trim_gain() {
  Eigen::Matrix<double, 4, 6> G = Eigen::Matrix<double, 4, 6>::Zero();
  G(0, 3) = 1.0;
  G(1, 4) = 1.0;
  G(3, 5) = 1.0;
  return G;
}

/// The circle reference with its derivatives up to the fourth (PROPOSED, file comment).
struct Circle {
  double radius = 2.0, omega = 2.0 * 3.14159265358979323846 / 25.0, altitude = 1.0;
  Ref operator()(double t) const {
    Ref w = Ref::Zero();
    const double c = std::cos(omega * t), s = std::sin(omega * t);
    double a = radius;
    const double cx[4] = {c, -s, -c, s}, sy[4] = {s, c, -s, -c};  // d^k/dt^k of cos, sin / Ω^k
    for (int k = 0; k <= 4; ++k) {
      w(k) = a * cx[k % 4];
      w(5 + k) = a * sy[k % 4];
      a *= omega;
    }
    w(10) = -altitude;
    return w;
  }
};
/// A constant set-point (hover): position (xs, ys, zs), yaw psi_s.
inline Ref hover_reference(double xs, double ys, double zs, double psi_s = 0.0) {
  Ref w = Ref::Zero();
  w(0) = xs;
  w(5) = ys;
  w(10) = zs;
  w(15) = psi_s;
  return w;
}
/// Hover state at position (x, y, z) with attitude (φ, θ) and collective δ_col.
inline X hover_state(double x, double y, double z, double phi = 0.0, double theta = 0.0,
                     double col = 0.0) {
  X s = X::Zero();
  s(Plant::X) = x;
  s(Plant::Y) = y;
  s(Plant::Z) = z;
  s(Plant::PHI) = phi;
  s(Plant::THETA) = theta;
  s(Plant::COL) = col;
  return s;
}

inline auto make_enmpc_loop(const Setup& su) { return dobc::make_loop(dobc::Enmpc<Plant>(make_law(su))); }
inline auto make_enmpc_do_loop(const Setup& su, const X& x0, double t0 = 0.0,
                               const D& d_hat0 = D::Zero()) {
  return dobc::make_loop(
      dobc::make_enmpc_dobc(make_ndo(su, x0, t0, d_hat0), make_law(su), trim_gain()));
}

struct Trace {
  dobc::sim::Log log{"x", "y", "z", "psi", "phi", "theta", "xr", "yr", "zr", "lat", "lon", "col",
                     "ped", "dhx", "dhy", "dhz", "dhlat", "dhlon", "dhped", "rejected"};
};

/// Runs a loop (sampled at su.Ts) against the plant from x0 with the reference `ref` and the
/// disturbance signal `dist`, recording every `every`-th sample.
template <class LoopT, class RefSig, class DistSig>
Trace run(const Setup& su, LoopT loop, RefSig ref, DistSig dist, const X& x0, double t_end,
          int every = 1, double t0 = 0.0) {
  Trace tr;
  auto sim = dobc::sim::simulate(Plant(su.params), std::move(loop), std::move(dist), std::move(ref));
  long k = 0;
  sim.run_sampled(t0, t_end, su.Ts, su.substeps, x0, [&](const auto& s) {
    if (k++ % every != 0) return;
    const D dh = dobc::disturbance_estimate_or(s.loop->controller(), D(D::Zero()));
    tr.log.record(s.t, {s.x(Plant::X), s.x(Plant::Y), s.x(Plant::Z), s.x(Plant::PSI),
                        s.x(Plant::PHI), s.x(Plant::THETA), s.r(0), s.r(5), s.r(10), s.u(0),
                        s.u(1), s.x(Plant::COL), s.u(3), dh(0), dh(1), dh(2), dh(3), dh(4), dh(5),
                        static_cast<double>(s.loop->rejected_samples())});
  });
  return tr;
}

/// A constant disturbance signal.
inline auto constant_disturbance(const D& d) {
  return dobc::signals::smooth([d](double) { return d; });
}
/// The circle as a reference signal.
inline auto circle_reference(const Setup& su) {
  const Circle c{su.radius, 2.0 * 3.14159265358979323846 / su.lap, su.altitude};
  return dobc::signals::smooth([c](double t) { return c(t); });
}
/// The start point of the circle in level flight with the reference's velocity (0, R Ω, 0)
/// (ψ = 0: body axes = inertial axes).
inline X circle_start(const Setup& su) {
  X x = hover_state(su.radius, 0.0, -su.altitude);
  x(Plant::V) = su.radius * 2.0 * 3.14159265358979323846 / su.lap;
  return x;
}

/// The closed-loop equilibrium of the nominal ENMPC (d̂ = 0 in the prediction) under a
/// constant disturbance d at a constant set-point w: x* with f(x*) + g1 ũ(x*) + g2 d = 0,
/// by Newton's method with a central-difference Jacobian from the start x_guess (the 14
/// equations in the 14 unknowns; ψ-rate and δ̇_col rows as they are). Returns x*.
inline X enmpc_equilibrium(const Setup& su, const Ref& w, const D& d, X x) {
  const Plant plant(su.params);
  const Law law = make_law(su);
  auto F = [&](const X& xs) {
    U u = U::Zero();
    law.control(xs, w, D::Zero(), u);
    return X(plant.derivative(0.0, xs, u, d));
  };
  for (int it = 0; it < 50; ++it) {
    const X f0 = F(x);
    if (f0.cwiseAbs().maxCoeff() < 1e-13) break;
    Eigen::Matrix<double, 14, 14> J;
    for (int j = 0; j < 14; ++j) {
      X xp = x, xm = x;
      const double h = 1e-6;
      xp(j) += h;
      xm(j) -= h;
      J.col(j) = (F(xp) - F(xm)) / (2.0 * h);
    }
    x -= J.fullPivLu().solve(f0);
  }
  return x;
}

// ---- Figures 14.7-14.10: hover, the observer switched in at 25 s, wind from 60 s ----------
// FOUND (book l.5489-5585): ENMPC alone from take-off, the DO switched on after 25 s, the fan
// (wind about 3 m/s) from 60 s, the trim attitudes of about 0.01 rad seen as d_x ≈ 0.1 and
// d_y ≈ -0.1 m/s² (14.75). PROPOSED: the trim attitudes θ0 = φ0 = 0.01 rad as the force
// disturbances d_x = g sin θ0, d_y = -g cos θ0 sin φ0 of (14.75) (an asymmetric structure
// tilting the lift), the trims d_lat = d_lon = 0.05, d_ped = 0.03, the wind as the body force
// d_x += 0.5 m/s² from 60 s (parameters.md g), rising linearly over 3 s (a fan spinning up; a
// step gives an attitude transient of 0.107 rad, outside the book's ±0.08 axis of Figure
// 14.10), hover at (0, 0, -1) m from rest there.
struct Hover {
  double theta0 = 0.01, phi0 = 0.01;  // trim attitudes (FOUND magnitude)
  double t_on = 25.0;                 // observer switched into the law (FOUND)
  double t_wind = 60.0;               // wind on (FOUND)
  double wind = 0.5;                  // PROPOSED [m/s²]
  double wind_rise = 3.0;             // PROPOSED: the fan's flow builds up linearly over 3 s
  double t_end = 100.0;               // the book's axis 10..100 s
};
/// The hover disturbance: trim-attitude forces and trims, the wind from t_wind (breakpoint).
inline auto hover_disturbance(const Setup& su, const Hover& h) {
  const double g = su.params.g;
  D d0 = su.d;
  d0(0) = g * std::sin(h.theta0);
  d0(1) = -g * std::cos(h.theta0) * std::sin(h.phi0);
  d0(2) = 0.0;
  const double tw = h.t_wind, tr = h.t_wind + h.wind_rise, wind = h.wind;
  return dobc::signals::with_breakpoints(
      [d0, tw, tr, wind](double t) {
        D d = d0;
        if (t >= tr) d(0) += wind;
        else if (t > tw) d(0) += wind * (t - tw) / (tr - tw);
        return d;
      },
      {tw, tr});
}
/// The composite law with the estimate switched in at t_on (before it: the nominal ENMPC,
/// the observer running).
struct SwitchedKappa {
  dobc::EnmpcKappa<Plant> k;
  double t_on;
  template <class Dv>
  U operator()(double t, const X& x, const Ref& w, const Dv& d_hat, dobc::StepStatus& st) const noexcept {
    if (t < t_on) return k(t, x, w, D::Zero(), st);
    return k(t, x, w, d_hat, st);
  }
};
inline auto make_switched_loop(const Setup& su, const X& x0, double t_on) {
  return dobc::make_loop(dobc::make_ndobc<Ref>(
      make_ndo(su, x0), SwitchedKappa{dobc::EnmpcKappa<Plant>{make_law(su), trim_gain()}, t_on}));
}

// ---- Figures 14.11-14.12: pirouette ---------------------------------------------------------
// FOUND: from hover, a straight line while yawing at 120 deg/s (time axis 40-46 s).
// PROPOSED: the line x = -1 + (t - 40)/3 m (2 m in 6 s) at y = 0, z = -1, ψ = 120 deg/s (t - 40),
// started at 40 s on the reference with its velocity and yaw rate; ENMPC + DO with the
// observer's estimate converged in the hover before (ξ̂(40) = the hover disturbance, no wind).
struct Pirouette {
  double t0 = 40.0, t1 = 46.0, speed = 1.0 / 3.0, x_start = -1.0;
  double yaw_rate = 120.0 * 3.14159265358979323846 / 180.0;
  Ref operator()(double t) const {
    Ref w = Ref::Zero();
    w(0) = x_start + speed * (t - t0);
    w(1) = speed;
    w(10) = -1.0;
    w(15) = yaw_rate * (t - t0);
    w(16) = yaw_rate;
    return w;
  }
};
inline X pirouette_start(const Pirouette& pr) {
  X x = hover_state(pr.x_start, 0.0, -1.0);
  x(Plant::U) = pr.speed;  // ψ = 0: body x = inertial x
  x(Plant::R) = pr.yaw_rate;
  return x;
}

/// Index of the first recorded sample at or after t.
inline std::size_t index_at(const Trace& tr, double t) {
  const auto& tt = tr.log.time();
  return static_cast<std::size_t>(std::lower_bound(tt.begin(), tt.end(), t - 1e-9) - tt.begin());
}
/// max |a - b| of two columns over [t0, t1].
inline double max_dev(const Trace& tr, const char* a, const char* b, double t0, double t1) {
  const auto& t = tr.log.time();
  const auto& va = tr.log.column(a);
  const auto& vb = tr.log.column(b);
  double m = 0.0;
  for (std::size_t i = index_at(tr, t0); i < t.size() && t[i] <= t1 + 1e-9; ++i)
    m = std::max(m, std::abs(va[i] - vb[i]));
  return m;
}
/// RMS of the horizontal tracking error over [t0, t1].
inline double rms_xy_error(const Trace& tr, double t0, double t1) {
  const auto& t = tr.log.time();
  double s = 0.0;
  long n = 0;
  for (std::size_t i = index_at(tr, t0); i < t.size() && t[i] <= t1 + 1e-9; ++i, ++n) {
    const double ex = tr.log.column("x")[i] - tr.log.column("xr")[i];
    const double ey = tr.log.column("y")[i] - tr.log.column("yr")[i];
    s += ex * ex + ey * ey;
  }
  return n > 0 ? std::sqrt(s / n) : 0.0;
}
/// Min and max of a column over [t0, t1].
inline std::pair<double, double> range_of(const Trace& tr, const char* c, double t0, double t1) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(c);
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = index_at(tr, t0); i < t.size() && t[i] <= t1 + 1e-9; ++i) {
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  return {lo, hi};
}

}  // namespace ch14
