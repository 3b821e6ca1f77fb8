#pragma once
// Chapter 4 scenarios, shared by the example binary examples/ch04_advanced_do.cpp and the
// test tests/test_ch04.cpp, so that the figures and the asserted numbers come from the same
// code.
//
// Figures 4.1-4.5: plant (4.6) (PROPOSED x' = -x + u + d, u = 0, x(0) = 0, F = 1); gains from
// the book's legends (FOUND): ramp DO (20, 100), (40, 400); high-order DO (30, 300, 1000),
// (60, 1200, 8000), i.e. (s+10)^n and (s+20)^n; constant DO γ0 = 10, 20 (PROPOSED, the same
// pattern). Disturbances (PROPOSED): square wave sign(sin(2πt/0.5)); sawtooth from -0.5 to 1.5
// with period 0.5 s; d = 0.6 t - 0.35 t^2.
// Figure 4.6: example (4.32) (FOUND model) with the PROPOSED scenario of parameters.md:
// α = (3, 3, 1), ε = 0.01, φ = -x1 - 2x2, |u| <= 10, d = 2 sin t, x(0) = [0.3, 0],
// x̂(0) = [y(0), 0] (observer started from the first measurement; issue 9: fits the axes).
// Figure 4.7: example (4.40) (FOUND model and gains l = 3, λ = (8, 3, 1.5, 1.1), L = 5) with
// the PROPOSED disturbance 0 / 0.4 / 0.8 + 0.2 sin 2(t - 10) switching at 5 and 10 s; x(0) = 0.
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/finite_time.hpp"
#include "dobc/observers/high_gain.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/plants/example_4_32.hpp"
#include "dobc/plants/example_4_40.hpp"
#include "dobc/plants/example_4_6.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch04 {

using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// ---- Figures 4.1-4.5: plant (4.6) ------------------------------------------------------------
using Plant46 = dobc::plants::Example4_6;
struct F46 {
  V1 operator()(double, const V1& x, const V1& u) const { return Plant46{}.f(x, u); }
};
template <int Q>
using Hodo = dobc::HighOrderDo<1, 1, 1, Q, F46>;

/// The DO of order q with all error-polynomial roots at -omega.
template <int Q>
Hodo<Q> make_do(double omega) {
  return Hodo<Q>(Eigen::Matrix<double, 1, 1>::Ones(), dobc::high_order_do_gains(Q, omega), F46{});
}

/// u = 0: the observers of Figs. 4.1-4.5 and 4.7 run beside a zero law without compensation
/// (an estimation-only composite, K_d = 0).
template <class Y>
auto zero_law() {
  return dobc::law<V1, Y, double>([](double, const Y&, double) { return V1::Zero(); });
}
template <class Observer>
auto estimation_only(Observer obs) {
  return dobc::make_loop(
      dobc::make_dobc(std::move(obs), zero_law<typename Observer::Measurement>(), 0.0));
}

// The disturbances, as signals (their jumps are breakpoints of the runner).
inline const dobc::signals::Square square_wave = dobc::signals::square(1.0, 0.5);
inline const dobc::signals::Sawtooth sawtooth = dobc::signals::sawtooth(-0.5, 1.5, 0.5);
// a polynomial: declared smooth (a raw callable must say how it treats breakpoints)
inline const auto high_order = dobc::signals::smooth([](double t) { return 0.6 * t - 0.35 * t * t; });

struct Trace {
  dobc::sim::Log log{"d", "dhat"};
};

/// Runs plant (4.6) with u = 0 and the DO of order Q (roots at -omega) for the disturbance d,
/// RK4 at h, 0..T.
template <int Q, class D>
Trace run_46(double omega, D d, double T = 2.0, double h = 1e-3) {
  Trace tr;
  const V1 x0(0.0);
  Hodo<Q> obs = make_do<Q>(omega);
  obs.initialize(x0);
  auto sim = dobc::sim::simulate(Plant46{}, estimation_only(std::move(obs)), d, dobc::signals::constant(0.0));
  sim.run_continuous(0.0, T, h, x0, [&](const auto& s) {
    tr.log.record(s.t, {s.d(0), s.loop->controller().disturbance_estimate()(0)});
  });
  return tr;
}

/// Analytic estimation errors e = d̂ - d for d = 0.6 t - 0.35 t^2 (E = -s^{q+1} D / P):
/// constant DO (s+10), ramp DO (s+10)^2, high-order DO (s+w)^3.
inline double e_constant10(double t) {
  return 0.07 * t - 0.067 * (1.0 - std::exp(-10.0 * t));
}
inline double e_ramp10(double t) {
  const double E = std::exp(-10.0 * t);
  return -0.6 * t * E + 0.007 * (1.0 - E - 10.0 * t * E);
}
inline double e_high_order(double w, double t) {
  // E = -(0.6 s - 0.7)/(s+w)^3; L^-1{1/(s+w)^3} = t^2 e^{-wt}/2, L^-1{s/(s+w)^3} = (t - w t^2/2) e^{-wt}
  const double E = std::exp(-w * t);
  return -0.6 * (t - 0.5 * w * t * t) * E + 0.35 * t * t * E;
}

template <class Ref>
double max_dev(const Trace& tr, Ref ref, double t_from = 0.0) {
  double m = 0.0;
  const auto& t = tr.log.time();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from)
      m = std::max(m, std::abs(tr.log.column("dhat")[i] - tr.log.column("d")[i] - ref(t[i])));
  return m;
}
/// Root-mean-square of d̂ - d over [t_from, end].
inline double rms_error(const Trace& tr, double t_from = 0.0) {
  double s = 0.0;
  long n = 0;
  const auto& t = tr.log.time();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from) {
      const double e = tr.log.column("dhat")[i] - tr.log.column("d")[i];
      s += e * e;
      ++n;
    }
  return n ? std::sqrt(s / n) : 0.0;
}

// ---- Figure 4.6: extended high-gain observer on (4.32) ---------------------------------------
using Plant432 = dobc::plants::Example4_32;
/// Saturation level M of (4.31), |u| <= M (PROPOSED).
inline constexpr double kSaturation432 = 10.0;
struct BHat {
  double operator()(const V2& x) const { return std::sin(x(0)) + std::exp(x(0)); }
};
struct AHat {
  double operator()(const V2&) const { return 1.0; }
};
struct Phi {
  double operator()(const V2& x) const { return -x(0) - 2.0 * x(1); }
};
using Ehgo = dobc::ExtendedHighGainObserver<2, BHat, AHat>;

/// The output-feedback law (4.30)-(4.31) as a composite: the baseline reads x̂ and gives
/// (φ(x̂) - b̂(x̂))/â, the compensation is K_d σ̂ with K_d = -1/â, and the loop's actuator
/// saturates at ±M. With â constant (here 1) u = sat_M(u_b + K_d σ̂) = M sat(ψ/M), ψ of (4.30).
inline auto ehgo_baseline() {
  return dobc::law<V1, V2, double>([](double, const V2& xh, double) {
    return V1((Phi{}(xh) - BHat{}(xh)) / AHat{}(xh));
  });
}
inline auto make_ehgo_loop(const Ehgo& obs, double M) {
  return dobc::make_loop(dobc::make_dobc_estimated(obs, ehgo_baseline(), -1.0 / AHat{}(V2::Zero())),
                         dobc::saturation(-M, M));
}
/// The observer of Fig. 4.6: ε, α = (3, 3, 1), started from the first measurement,
/// x̂(0) = [y(0), 0], σ̂(0) = 0 (PROPOSED: from x̂(0) = 0 the peaking drives x̂2 to 24 and σ̂ to
/// 692, far outside the book's 0.3, 1 and 2 axes; the saturation then switches during the
/// peaking and the fixed step converges at first order only).
inline Ehgo make_ehgo(double eps, double y0) {
  Ehgo obs(eps, V3(3.0, 3.0, 1.0), BHat{}, AHat{});
  obs.initialize(V1(y0), 0.0);
  return obs;
}
/// The same observer started at x̂(0) = 0, σ̂(0) = 0: the peaking start that the saturation
/// of (4.31) exists for (tests of the saturated loop).
inline Ehgo make_ehgo_zero_start(double eps) {
  Ehgo obs(eps, V3(3.0, 3.0, 1.0), BHat{}, AHat{});
  obs.reset(V3::Zero(), 0.0);
  return obs;
}
inline V2 ehgo_x0() { return V2(0.3, 0.0); }
inline auto ehgo_disturbance() { return dobc::signals::sine(2.0, 1.0); }

struct EhgoTrace {
  dobc::sim::Log log{"x1", "x2", "x1hat", "x2hat", "d", "dhat", "u", "psi"};
};
/// Fig. 4.6 in continuous mode, RK4 at h = ε/20 by default, 0..T.
inline EhgoTrace run_ehgo(double eps = 0.01, double T = 10.0, double h = 0.0) {
  const Plant432 plant{};
  auto sim = dobc::sim::simulate(plant, make_ehgo_loop(make_ehgo(eps, ehgo_x0()(0)), kSaturation432),
                                 ehgo_disturbance(), dobc::signals::constant(0.0));
  EhgoTrace tr;
  sim.run_continuous(0.0, T, h > 0.0 ? h : eps / 20.0, ehgo_x0(), [&](const auto& s) {
    const V3 z = s.loop->controller().observer().state();
    tr.log.record(s.t, {s.x(0), s.x(1), z(0), z(1), s.d(0), z(2), s.u(0), s.u_cmd(0)});
  });
  return tr;
}

/// The CSV of Fig. 4.6 (panels x1, x2, x3 = d): every sample of the first 0.2 s (the fast
/// observer transient), every 10th after.
inline dobc::sim::Log fig_4_6_log(const EhgoTrace& tr) {
  dobc::sim::Log fig{"x1_state", "x1_estimate", "x1_error", "x2_state", "x2_estimate",
                     "x2_error", "x3_disturbance", "x3_estimate", "x3_error"};
  const auto& L = tr.log;
  for (std::size_t r = 0; r < L.rows(); ++r) {
    if (r % 10 && r > 400) continue;  // thin out after the transient
    fig.record(L.time()[r], {L.column("x1")[r], L.column("x1hat")[r], L.column("x1")[r] - L.column("x1hat")[r],
                             L.column("x2")[r], L.column("x2hat")[r], L.column("x2")[r] - L.column("x2hat")[r],
                             L.column("d")[r], L.column("dhat")[r], L.column("d")[r] - L.column("dhat")[r]});
  }
  return fig;
}

// ---- Figure 4.7: finite-time DO on (4.40) ----------------------------------------------------
using Plant440 = dobc::plants::Example4_40;
struct F440 {
  V2 operator()(double, const V2& x, const V1& u) const { return Plant440{}.f(x, u); }
};
using Ftdo = dobc::FiniteTimeDo<2, 1, 1, 3, F440>;
inline Ftdo make_ftdo() {
  return Ftdo(Eigen::Matrix<double, 2, 1>(0.0, 1.0), Eigen::Vector4d(8.0, 3.0, 1.5, 1.1), 5.0,
              F440{});
}
struct FtdoTrace {
  dobc::sim::Log log{"x1", "x2", "d", "dhat"};
};
inline FtdoTrace run_ftdo(double h = 1e-4, double T = 15.0) {
  const V2 x0(0.0, 0.0);
  Ftdo obs = make_ftdo();
  obs.initialize(x0);
  auto sim = dobc::sim::simulate(Plant440{}, estimation_only(std::move(obs)),
                                 Plant440::disturbance(), dobc::signals::constant(0.0));
  FtdoTrace tr;
  sim.run_continuous(0.0, T, h, x0, [&](const auto& s) {
    tr.log.record(s.t, {s.x(0), s.x(1), s.d(0), s.loop->controller().disturbance_estimate()(0)});
  }, 10);
  return tr;
}
/// The CSV of Fig. 4.7: d, d̂, d̂ - d every 5th record (5 ms).
inline dobc::sim::Log fig_4_7_log(const FtdoTrace& tr) {
  dobc::sim::Log fig{"d_disturbance", "d_estimate", "d_error"};
  const auto& L = tr.log;
  for (std::size_t r = 0; r < L.rows(); r += 5)
    fig.record(L.time()[r], {L.column("d")[r], L.column("dhat")[r], L.column("dhat")[r] - L.column("d")[r]});
  return fig;
}
/// Last recorded time in [t_from, t_to) with |d̂ - d| > tol (t_from if none).
inline double last_time_above(const FtdoTrace& tr, double tol, double t_from, double t_to) {
  double last = t_from;
  const auto& t = tr.log.time();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from && t[i] < t_to &&
        std::abs(tr.log.column("dhat")[i] - tr.log.column("d")[i]) > tol)
      last = t[i];
  return last;
}
inline double max_abs_error(const FtdoTrace& tr, double t_from, double t_to) {
  double m = 0.0;
  const auto& t = tr.log.time();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from && t[i] < t_to)
      m = std::max(m, std::abs(tr.log.column("dhat")[i] - tr.log.column("d")[i]));
  return m;
}

}  // namespace ch04
