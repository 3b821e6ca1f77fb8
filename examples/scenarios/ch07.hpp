#pragma once
// Chapter 7 scenarios (pitch-axis missile (7.25)-(7.30) at Mach 3, 20,000 ft), shared by the
// example binary examples/ch07_missile.cpp and the test tests/test_ch07.cpp.
//
// FOUND (book): the missile data and coefficients (plants/missile_pitch.hpp), kq = 0.06 s,
// k0 = 20 (l.2168), the uncertainty cases f1, f2 +20 % (Figs. 7.4-7.5) and f1 −20 %, f2 −7 %
// (Figs. 7.6-7.7), the laws NDIC (7.31), NDIC+I (7.52), NDOBRC (7.50) with β of (7.19).
// PROPOSED (not printed in the book): k1 = 100, k2 = 20 (double pole at −10); prefilter
// ωn = 6 rad/s, ζ = 0.8, ω_cmd = 10 deg from t = 0; NDO (7.2) p(x) = L x, L = 20 I3;
// x(0) = 0, d̂(0) = 0; external disturbances (Figs. 7.2-7.3) d1 = 1 deg/s from 1 s,
// d2 = 20 deg/s^2 from 2 s, d3 = −10 deg/s from 3 s (steps); RK4 step h = 1e-3 s.
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/ndobc.hpp"
#include "dobc/controllers/ndobrc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/missile_pitch.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch07 {

namespace pl = dobc::plants;
using V3 = Eigen::Vector3d;
using Model = pl::MissilePitchModel;

enum class Method { ndobrc, ndic, ndici };
inline const char* name(Method m) {
  return m == Method::ndobrc ? "NDOBRC" : m == Method::ndic ? "NDIC" : "NDIC+I";
}
enum class Case { external, plus20, minus20_7 };
inline const char* name(Case c) {
  return c == Case::external ? "external" : c == Case::plus20 ? "plus20" : "minus20_minus7";
}

/// Step disturbances d_i = value_i for t >= t_i (PROPOSED values), with breakpoints.
struct StepDisturbances {
  V3 t_on = V3(1.0, 2.0, 3.0);
  V3 value = V3(1.0, 20.0, -10.0);
  V3 operator()(double t) const {
    V3 d;
    for (int i = 0; i < 3; ++i) d(i) = t >= t_on(i) ? value(i) : 0.0;
    return d;
  }
  double next_breakpoint(double t) const {
    double b = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i)
      if (t < t_on(i) && value(i) != 0.0) b = std::min(b, t_on(i));
    return b;
  }
  double first() const { return std::min(t_on(0), std::min(t_on(1), t_on(2))); }
};
struct NoDisturbance {
  V3 operator()(double) const { return V3::Zero(); }
  double next_breakpoint(double) const { return dobc::signals::never; }  // smooth (zero)
};

struct Setup {
  pl::MissilePitchParams p{};  // FOUND
  double k1 = 100.0, k2 = 20.0;  // PROPOSED
  double k0 = 20.0;              // FOUND (l.2168)
  double wn = 6.0, zeta = 0.8;   // prefilter, PROPOSED
  double wcmd = 10.0;            // PROPOSED [deg]
  double L = 20.0;               // NDO gain, PROPOSED
  double h = 1e-3;               // RK4 step [s]
  StepDisturbances dist{};       // PROPOSED
};

inline pl::MissilePitchParams case_params(const Setup& su, Case c) {
  pl::MissilePitchParams p = su.p;
  if (c == Case::plus20) p.f1_scale = p.f2_scale = 1.2;  // FOUND (Figs. 7.4-7.5)
  if (c == Case::minus20_7) {                             // FOUND (Figs. 7.6-7.7)
    p.f1_scale = 0.8;
    p.f2_scale = 0.93;
  }
  return p;
}
inline double case_duration(Case c) { return c == Case::external ? 4.0 : 10.0; }

// ---- NDO (7.2) on the nominal model: p(x) = L x, l = L, g2 = I --------------------------
struct F {
  Model m;
  V3 operator()(const V3& x) const { return m.f(x); }
};
struct G1 {
  Model m;
  V3 operator()(const V3& x) const { return m.g1(x); }
};
struct G2 {
  Model m;
  Eigen::Matrix3d operator()(const V3& x) const { return m.g2(x); }
};
struct P {
  double L = 20.0;
  V3 operator()(const V3& x) const { return L * x; }
};
struct Lgain {
  double L = 20.0;
  Eigen::Matrix3d operator()(const V3&) const { return L * Eigen::Matrix3d::Identity(); }
};
using Ndo = dobc::NonlinearDo<3, 1, 3, F, G1, G2, P, Lgain>;

inline Ndo make_ndo(const Setup& su) {
  const Model m(su.p);
  Ndo o(F{m}, G1{m}, G2{m}, P{su.L}, Lgain{su.L});
  o.initialize(V3::Zero(), 0.0);  // d̂(0) = 0 (nominal performance recovery)
  return o;
}
inline dobc::Ndic<Model> make_ndic(const Setup& su) { return {Model(su.p), su.k1, su.k2}; }
inline dobc::SecondOrderPrefilter<V3> make_prefilter(const Setup& su) {
  return dobc::SecondOrderPrefilter<V3>(su.wn, su.zeta);
}
inline auto make_ndobrc(const Setup& su) {
  return dobc::cascade(make_prefilter(su),
                       dobc::make_ndobc<dobc::ReferenceTriple>(
                           make_ndo(su), dobc::NdobrcLaw<Model>(make_ndic(su), V3::Zero())));
}
inline auto make_ndic_control(const Setup& su) {
  return dobc::cascade(make_prefilter(su), dobc::ndic_control(Model(su.p), su.k1, su.k2));
}
inline auto make_ndici(const Setup& su) {
  return dobc::cascade(make_prefilter(su),
                       dobc::NdicIntegral<Model>(Model(su.p), su.k0, su.k1, su.k2));
}

struct Trace {
  dobc::sim::Log log{"y", "w", "u", "alpha", "q", "delta", "d1", "d2", "d3",
                     "dhat1", "dhat2", "dhat3"};
  bool ok = true;
};

namespace detail {
template <class C>
auto estimate_of(const C& c, int) -> decltype(V3(c.inner().disturbance_estimate())) {
  return V3(c.inner().disturbance_estimate());
}
template <class C>
V3 estimate_of(const C&, long) {
  return V3::Constant(std::numeric_limits<double>::quiet_NaN());
}
}  // namespace detail

/// Runs controller c on the missile with params p and disturbance dist, continuous mode
/// (plant, prefilter, NDO / integral integrated together by RK4 at su.h), from x(0) = 0.
template <class Ctrl, class Dist>
Trace run_with(const Setup& su, const pl::MissilePitchParams& p, Ctrl c, Dist dist, double T) {
  Trace tr;
  auto sim = dobc::sim::simulate(pl::MissilePitch(p), dobc::make_loop(std::move(c)),
                                 std::move(dist), dobc::signals::constant(su.wcmd),
                                 pl::MissileStateSensor{});
  const auto res = sim.run_continuous(0.0, T, su.h, V3::Zero(), [&](const auto& s) {
    const V3 e = detail::estimate_of(s.loop->controller(), 0);
    const double w = s.loop->controller().outer().state()(0);  // prefilter state [ω, ω̇]
    tr.log.record(s.t, {s.y(0), w, s.u(0), s.x(0), s.x(1), s.x(2), s.d(0), s.d(1), s.d(2),
                        e(0), e(1), e(2)});
  });
  tr.ok = res.ok();
  return tr;
}

/// The same in sampled-data mode (what a target runs): loop at Ts, the plant integrated with
/// `substeps` RK4 steps per sample; the NDO, the integral and the prefilter step on their own.
template <class Ctrl, class Dist>
Trace run_sampled_with(const Setup& su, const pl::MissilePitchParams& p, Ctrl c, Dist dist,
                       double T, double Ts, int substeps) {
  Trace tr;
  auto sim = dobc::sim::simulate(pl::MissilePitch(p), dobc::make_loop(std::move(c)),
                                 std::move(dist), dobc::signals::constant(su.wcmd),
                                 pl::MissileStateSensor{});
  const auto res = sim.run_sampled(0.0, T, Ts, substeps, V3::Zero(), [&](const auto& s) {
    const V3 e = detail::estimate_of(s.loop->controller(), 0);
    const double w = s.loop->controller().inner_reference()(0);  // the prefilter's ω at t_k
    tr.log.record(s.t, {s.y(0), w, s.u(0), s.x(0), s.x(1), s.x(2), s.d(0), s.d(1), s.d(2),
                        e(0), e(1), e(2)});
  });
  tr.ok = res.ok();
  return tr;
}

template <class Dist>
Trace run_method(const Setup& su, Method m, const pl::MissilePitchParams& p, Dist dist,
                 double T) {
  switch (m) {
    case Method::ndobrc: return run_with(su, p, make_ndobrc(su), std::move(dist), T);
    case Method::ndic: return run_with(su, p, make_ndic_control(su), std::move(dist), T);
    default: return run_with(su, p, make_ndici(su), std::move(dist), T);
  }
}
/// One figure's run: Case::external with the PROPOSED step disturbances (Figs. 7.2-7.3), the
/// uncertainty cases without external disturbances (Figs. 7.4-7.7).
inline Trace run(const Setup& su, Method m, Case c) {
  if (c == Case::external) return run_method(su, m, su.p, su.dist, case_duration(c));
  return run_method(su, m, case_params(su, c), NoDisturbance{}, case_duration(c));
}

// ---- steady states ------------------------------------------------------------------------
/// Newton's method with a forward-difference Jacobian for a 3-equation system F(z) = 0.
template <class Fn>
V3 newton3(Fn fn, V3 z, int iters = 60) {
  for (int k = 0; k < iters; ++k) {
    const V3 r = fn(z);
    if (r.norm() < 1e-13) break;
    Eigen::Matrix3d J;
    for (int j = 0; j < 3; ++j) {
      V3 zp = z;
      const double hstep = 1e-7 * std::max(1.0, std::abs(z(j)));
      zp(j) += hstep;
      J.col(j) = (fn(zp) - r) / hstep;
    }
    z -= J.partialPivLu().solve(r);
  }
  return z;
}

/// Trim of the missile at output y (ẋ = 0 with u = δ, no disturbance): [α, q, δ].
inline V3 trim(const pl::MissilePitchParams& p, double y) {
  const pl::MissilePitch plant(p);
  auto fn = [&](const V3& x) {
    const V3 dx = plant.derivative(0.0, x, pl::MissilePitch::Input(x(2)), V3::Zero());
    return V3(dx(0), dx(1), x(0) + p.kq * x(1) - y);
  };
  return newton3(fn, V3(y, 0.0, 0.0));
}

/// Trim of the missile at angle of attack α (ẋ = 0 with u = δ, no disturbance): [α, q, δ].
inline V3 trim_at_alpha(const pl::MissilePitchParams& p, double alpha) {
  const pl::MissilePitch plant(p);
  auto fn = [&](const V3& x) {
    const V3 dx = plant.derivative(0.0, x, pl::MissilePitch::Input(x(2)), V3::Zero());
    return V3(dx(0), dx(1), x(0) - alpha);
  };
  return newton3(fn, V3(alpha, 0.0, 0.0));
}

/// Closed-loop steady state of NDIC (7.31) on the plant params p under the constant
/// disturbance d, reference ω (ω̇ = ω̈ = 0): the root of ẋ = 0 with u = u_ndic(x).
inline V3 ndic_steady_state(const Setup& su, const pl::MissilePitchParams& p, const V3& d,
                            double w) {
  const pl::MissilePitch plant(p);
  const dobc::Ndic<Model> ndic = make_ndic(su);
  auto fn = [&](const V3& x) {
    const double u = ndic(0.0, x, dobc::ReferenceTriple(w, 0.0, 0.0));
    return V3(plant.derivative(0.0, x, pl::MissilePitch::Input(u), d));
  };
  return newton3(fn, trim(su.p, w));
}
/// Jacobian of the NDIC closed loop ẋ = f_true(x) + g1 u_ndic(x, [ω, 0, 0]) at x (forward
/// differences): its eigenvalues decide the local stability of a steady state.
inline Eigen::Matrix3d ndic_closed_loop_jacobian(const Setup& su, const pl::MissilePitchParams& p,
                                                 const V3& x, double w) {
  const pl::MissilePitch plant(p);
  const dobc::Ndic<Model> ndic = make_ndic(su);
  auto fn = [&](const V3& z) {
    const double u = ndic(0.0, z, dobc::ReferenceTriple(w, 0.0, 0.0));
    return V3(plant.derivative(0.0, z, pl::MissilePitch::Input(u), V3::Zero()));
  };
  Eigen::Matrix3d J;
  const V3 f0 = fn(x);
  for (int j = 0; j < 3; ++j) {
    V3 z = x;
    z(j) += 1e-6;
    J.col(j) = (fn(z) - f0) / 1e-6;
  }
  return J;
}

/// NDIC offset its closed-loop gains predict for constant d (from ÿ of (7.31) with the
/// disturbance; derivation on docs/chapters/ch07.md):
/// y − ω = [k2 (d1 + kq d2) + m1(x) d1 + d2 + (b1 + kq b2) d3] / k1 at the steady state x.
inline double ndic_offset_predicted(const Setup& su, const V3& x, const V3& d) {
  const Model m(su.p);
  const double c = m.aero().b1(x(0)) + su.p.kq * m.aero().b2();
  return (su.k2 * (d(0) + su.p.kq * d(1)) + m.m1(x) * d(0) + d(1) + c * d(2)) / su.k1;
}
/// The closed form of β(x) (7.19) for the missile (derivation on docs/chapters/ch07.md):
/// β = −t1/(b1 + kq b2) [k2 + m1, k2 kq + 1, b1 + kq b2].
inline Eigen::RowVector3d beta_closed_form(const Setup& su, const V3& x) {
  const Model m(su.p);
  const double g = m.aero().b1(x(0)) + su.p.kq * m.aero().b2();
  return -su.p.t1 / g * Eigen::RowVector3d(su.k2 + m.m1(x), su.k2 * su.p.kq + 1.0, g);
}

// ---- metrics --------------------------------------------------------------------------------
/// y − ω over the log.
inline std::vector<double> tracking_error(const Trace& tr) {
  std::vector<double> e(tr.log.rows());
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = tr.log.column("y")[k] - tr.log.column("w")[k];
  return e;
}
/// Metrics of y − ω over [t_from, t_to).
struct Window {
  double iae = 0.0, peak = 0.0, end_error = 0.0;
};
inline Window window(const Trace& tr, double t_from, double t_to) {
  const auto& t = tr.log.time();
  const std::vector<double> e = tracking_error(tr);
  Window w;
  double last = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t_from - 1e-12 || t[k] > t_to + 1e-12) continue;
    if (k > 0 && t[k - 1] >= t_from - 1e-12)
      w.iae += 0.5 * (std::abs(e[k]) + std::abs(e[k - 1])) * (t[k] - t[k - 1]);
    if (std::abs(e[k]) > std::abs(w.peak)) w.peak = e[k];
    last = e[k];
  }
  w.end_error = last;
  return w;
}
/// Value of column col at time t (nearest recorded sample).
inline double at(const Trace& tr, const char* col, double t) {
  const auto& tt = tr.log.time();
  std::size_t best = 0;
  for (std::size_t k = 0; k < tt.size(); ++k)
    if (std::abs(tt[k] - t) < std::abs(tt[best] - t)) best = k;
  return tr.log.column(col)[best];
}

}  // namespace ch07
