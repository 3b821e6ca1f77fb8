#pragma once
// Chapter 9 scenarios (examples (9.25) and (9.26)), shared by the example binary
// examples/ch09_sliding_mode.cpp and the test tests/test_ch09.cpp, so that the figures and the
// asserted numbers come from the same code.
//
// FOUND (book): the system class (9.1)/(9.26); SMC c = 5, k = 3 (k = 1 in Table 9.2); I-SMC
// c1 = 5, c2 = 6, k = 3 (k = 1); scenario 1: x(0) = [-1, 1], d = 0.5 from 6 s, 0..10 s
// (Figs. 9.2-9.3); scenario 2: x(0) = [0, 0], d = -0.5 from 2 s, 0..6 s (Figs. 9.4-9.5);
// scenario 3: x(0) = [1, -1], d = 0 (t < 5), 0.6 (5 <= t < 10), 0.6 + 0.2 sin 2πt (t >= 10),
// 0..15 s (Figs. 9.7-9.8); DO-LSMC and I-SMC of Figs. 9.7-9.8 with the Section 9.2 gains.
// PROPOSED (lost in the book): a(x) = -2 x1 - x2 + e^{x1}, b = 1 (plants/example_9_25.hpp);
// the DOB-SMC row c = 5, l = 6, k = 3 (k = 1 in Table 9.2); NTSMC / FTDO-NTSMC β = 1, p = 5,
// q = 3, k = 3, α = 0.5; FTDO (9.31) of order 2 with (λ0, λ1, λ2) = (3, 1.5, 1.1), L = 10; the
// sample time Ts = 1 ms (ZOH, 4 RK4 sub-steps of the plant per sample). The sampled-data form
// (what a target runs) is the reference of the figures.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/sliding_mode.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/finite_time.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_9_25.hpp"
#include "dobc/plants/example_9_26.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch09 {

using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using Plant1 = dobc::plants::Example9_25;
using Plant2 = dobc::plants::Example9_26;

// ---- the NDO (9.10) of example (9.25): f = [x2, a(x)], g1 = [0, b], g2 = [1, 0], p = l x1 ----
struct NdoF {
  Plant1 m;
  V2 operator()(const V2& x) const { return V2(x(1), m.a(x)); }
};
struct NdoG1 {
  Plant1 m;
  V2 operator()(const V2& x) const { return V2(0.0, m.b(x)); }
};
struct NdoG2 {
  V2 operator()(const V2&) const { return V2(1.0, 0.0); }
};
struct NdoP {
  double l = 6.0;
  V1 operator()(const V2& x) const { return V1(l * x(0)); }
};
struct NdoL {
  double l = 6.0;
  Eigen::Matrix<double, 1, 2> operator()(const V2&) const {
    return Eigen::Matrix<double, 1, 2>(l, 0.0);
  }
};
using Ndo = dobc::NonlinearDo<2, 1, 1, NdoF, NdoG1, NdoG2, NdoP, NdoL>;

/// NDO (9.10), d̂ = p + l x1, ṗ = -l p - l (x2 + l x1) (a(x) and b cancel: g2 = [1, 0]),
/// started at x0 with d̂(0) = 0. Error dynamics ė_d = -l e_d + ḋ (Lemma 9.1, l g2 = l).
inline Ndo make_ndo(double l, const V2& x0, Plant1 m = Plant1{}) {
  Ndo o(NdoF{m}, NdoG1{m}, NdoG2{}, NdoP{l}, NdoL{l});
  o.initialize(x0, 0.0);
  return o;
}

// ---- the FTDO (9.31) of example (9.26), order 2 on both channels of x ----------------------
struct FtdoF {
  Plant2 m;
  V2 operator()(double, const V2& x, const V1& u) const {
    return V2(x(1), m.a(x) + m.b(x) * u(0));
  }
};
template <int Nd>
using Ftdo = dobc::FiniteTimeDo<2, 1, Nd, 2, FtdoF>;

/// FTDO on x1' = x2 + d (channel 0) and x2' = a + b u + d0 (channel 1); F = [1; 0] (Nd = 1:
/// d̂ = ŵ1) or F = I2 (Nd = 2: [d̂, d̂0], for (9.43)). Started with z0 = x(0) and zero
/// derivative estimates (Remark 9.5).
template <int Nd>
Ftdo<Nd> make_ftdo(const V2& x0, double L = 10.0, Plant2 m = Plant2{}) {
  Eigen::Matrix<double, 2, Nd> F = Eigen::Matrix<double, 2, Nd>::Zero();
  F(0, 0) = 1.0;
  if constexpr (Nd == 2) F(1, 1) = 1.0;
  Ftdo<Nd> o(F, Eigen::Vector3d(3.0, 1.5, 1.1), L, FtdoF{m});
  o.initialize(x0, 0.0);
  return o;
}

struct Setup {
  double Ts = 1e-3;  // PROPOSED sample time [s]
  int substeps = 4;  // plant RK4 steps per sample
  double c = 5.0;    // FOUND (SMC, DOB-SMC)
  double c1 = 5.0, c2 = 6.0;  // FOUND (I-SMC)
  double l = 6.0;    // PROPOSED (the DOB-SMC row is lost)
  dobc::NtsmcGains ntsmc{1.0, 5, 3, 3.0};  // PROPOSED
  double alpha = 0.5;                      // PROPOSED
  double L = 10.0;                         // PROPOSED FTDO Lipschitz bound
};

/// One scenario of (9.25): initial state, disturbance step, span, switching gain.
struct Scenario {
  V2 x0;
  double t_d, d, T, k;
  const char* name;
};
inline Scenario scenario1() { return {V2(-1.0, 1.0), 6.0, 0.5, 10.0, 3.0, "scenario1"}; }
inline Scenario scenario2() { return {V2(0.0, 0.0), 2.0, -0.5, 6.0, 1.0, "scenario2"}; }

/// One run: t, x1, x2, u, d, d̂ (0 for the methods without an observer), e = d - d̂.
struct Trace {
  dobc::sim::Log log{"x1", "x2", "u", "d", "dhat"};
};

/// Per-method numbers of the summary tables.
struct Metrics {
  double settle = 0.0;        // time after the disturbance onset after which |x1| <= 0.02
  double ss_x1 = 0.0;         // max |x1| over the last window
  double tv_u = 0.0;          // total variation of u (chattering)
  double max_u = 0.0;         // largest |u|
  double tv_rate = 0.0;       // total variation of u per second of the run
  double ptp_u = 0.0;         // peak-to-peak of u over the steady-state window (chattering band)
};

template <class C, class = void>
struct has_dhat : std::false_type {};
template <class C>
struct has_dhat<C, std::void_t<decltype(std::declval<const C&>().disturbance_estimate())>>
    : std::true_type {};
/// d̂ of a controller with an observer, else 0.
template <class C>
double dhat_of(const C& c) {
  if constexpr (has_dhat<C>::value) return c.disturbance_estimate();
  else return 0.0;
}

/// Sampled-data run (the figures' reference): loop at Ts, ZOH, plant RK4 sub-steps.
template <class Plant, class LoopT, class Dist>
Trace run_sampled(const Setup& su, LoopT loop, Dist dist, const V2& x0, double T) {
  Trace tr;
  tr.log.reserve(static_cast<std::size_t>(T / su.Ts) + 2);
  auto sim = dobc::sim::simulate(Plant{}, std::move(loop), std::move(dist),
                                 dobc::signals::constant(0.0));
  sim.run_sampled(0.0, T, su.Ts, su.substeps, x0, [&](const auto& s) {
    tr.log.record(s.t, {s.x(0), s.x(1), s.u(0), s.d(0), dhat_of(s.loop->controller())});
  });
  return tr;
}
/// Continuous run (RK4 at h, plant and controller states stacked), recording every step.
template <class Plant, class LoopT, class Dist>
Trace run_continuous(LoopT loop, Dist dist, const V2& x0, double T, double h) {
  Trace tr;
  auto sim = dobc::sim::simulate(Plant{}, std::move(loop), std::move(dist),
                                 dobc::signals::constant(0.0));
  sim.run_continuous(0.0, T, h, x0, [&](const auto& s) {
    tr.log.record(s.t, {s.x(0), s.x(1), s.u(0), s.d(0), dhat_of(s.loop->controller())});
  });
  return tr;
}

// ---- the controllers of Figures 9.2-9.5 (example (9.25)) -----------------------------------
inline auto smc(const Setup& su, double k) {
  return dobc::make_loop(dobc::Smc<Plant1>(Plant1{}, su.c, k));
}
inline auto ismc(const Setup& su, double k) {
  return dobc::make_loop(dobc::IntegralSmc<Plant1>(Plant1{}, su.c1, su.c2, k));
}
inline auto dobsmc(const Setup& su, double k, const V2& x0) {
  return dobc::make_loop(dobc::make_dob_smc(make_ndo(su.l, x0), Plant1{}, su.c, k));
}

/// The three methods of Table 9.1 / 9.2 on one scenario of (9.25), sampled-data.
struct Runs925 {
  Trace dobsmc, ismc, smc;
};
inline Runs925 run_925(const Setup& su, const Scenario& sc) {
  const auto d = dobc::signals::step(sc.t_d, sc.d);
  Runs925 r;
  r.dobsmc = run_sampled<Plant1>(su, dobsmc(su, sc.k, sc.x0), d, sc.x0, sc.T);
  r.ismc = run_sampled<Plant1>(su, ismc(su, sc.k), d, sc.x0, sc.T);
  r.smc = run_sampled<Plant1>(su, smc(su, sc.k), d, sc.x0, sc.T);
  return r;
}

// ---- Figures 9.7-9.8 (example (9.26)) -----------------------------------------------------
/// d = 0 (t < 5), 0.6 (5 <= t < 10), 0.6 + 0.2 sin 2πt (t >= 10); d0 = 0 (FOUND); as the
/// plant's disturbance vector [d, d0], with the jumps reported as breakpoints.
struct Dist926 {
  double d0_amp = 0.0;  // matched d0 = d0_amp (t >= 5) for the (9.43) run; 0 in the book
  V2 operator()(double t) const {
    const double d = dobc::signals::step(5.0, 0.6)(t) +
                     dobc::signals::after(10.0, dobc::signals::sine(0.2, 2.0 * M_PI))(t);
    return V2(d, t >= 5.0 ? d0_amp : 0.0);
  }
  double next_breakpoint(double t) const {
    return t < 5.0 ? 5.0 : (t < 10.0 ? 10.0 : dobc::signals::never);
  }
};
inline V2 x0_926() { return V2(1.0, -1.0); }

inline auto ftdo_ntsmc(const Setup& su) {
  return dobc::make_loop(
      dobc::make_ftdo_ntsmc(make_ftdo<1>(x0_926(), su.L), Plant2{}, su.ntsmc, su.alpha));
}
/// (9.43): FTDO with F = I2 estimating [d, d0], the matched estimate compensated too.
inline auto ftdo_ntsmc_matched(const Setup& su) {
  return dobc::make_loop(dobc::make_ftdo_ntsmc(make_ftdo<2>(x0_926(), su.L), Plant2{},
                                                su.ntsmc, su.alpha, true));
}
inline auto ntsmc(const Setup& su) {
  return dobc::make_loop(dobc::Ntsmc<Plant2>(Plant2{}, su.ntsmc));
}
/// DO-LSMC: DOB-SMC (linear surface (9.11)) with the NDO (9.10), the Section 9.2 gains.
inline auto dolsmc(const Setup& su) {
  return dobc::make_loop(dobc::make_dob_smc(make_ndo(su.l, x0_926()), Plant2{}, su.c, 3.0));
}
inline auto ismc926(const Setup& su) {
  return dobc::make_loop(dobc::IntegralSmc<Plant2>(Plant2{}, su.c1, su.c2, 3.0));
}

struct Runs926 {
  Trace ftdo_ntsmc, ntsmc, dolsmc, ismc;
};
inline Runs926 run_926(const Setup& su, double T = 15.0) {
  Runs926 r;
  const V2 x0 = x0_926();
  r.ftdo_ntsmc = run_sampled<Plant2>(su, ftdo_ntsmc(su), Dist926{}, x0, T);
  r.ntsmc = run_sampled<Plant2>(su, ntsmc(su), Dist926{}, x0, T);
  r.dolsmc = run_sampled<Plant2>(su, dolsmc(su), Dist926{}, x0, T);
  r.ismc = run_sampled<Plant2>(su, ismc926(su), Dist926{}, x0, T);
  return r;
}

// ---- metrics ---------------------------------------------------------------------------
/// settle: the time after t_from after which |x1| stays <= band (absolute; +inf when |x1| is
/// above the band at the end); ss_x1: max |x1| and ptp_u: max u - min u over [t_ss, end];
/// tv_u (Σ|u_{k+1} - u_k|), tv_rate (per second) and max_u over the run.
inline Metrics metrics(const Trace& tr, double t_from, double t_ss, double band = 0.02) {
  Metrics m;
  const auto& t = tr.log.time();
  const auto& x1 = tr.log.column("x1");
  const auto& u = tr.log.column("u");
  std::size_t k = t.size();
  while (k > 0 && t[k - 1] >= t_from && std::abs(x1[k - 1]) <= band) --k;
  m.settle = (k == t.size()) ? std::numeric_limits<double>::infinity()
                             : std::max(0.0, t[k] - t_from);
  double ulo = std::numeric_limits<double>::infinity(), uhi = -ulo;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= t_ss) {
      m.ss_x1 = std::max(m.ss_x1, std::abs(x1[i]));
      ulo = std::min(ulo, u[i]);
      uhi = std::max(uhi, u[i]);
    }
    m.max_u = std::max(m.max_u, std::abs(u[i]));
  }
  m.ptp_u = uhi - ulo;
  m.tv_u = dobc::sim::metrics::total_variation(u);
  m.tv_rate = m.tv_u / (t.back() - t.front());
  return m;
}

/// max |a - b| of a column over the samples with t < t_to.
inline double max_diff_before(const Trace& a, const Trace& b, const char* col, double t_to) {
  const auto& t = a.log.time();
  const auto& va = a.log.column(col);
  const auto& vb = b.log.column(col);
  double m = 0.0;
  for (std::size_t i = 0; i < t.size() && i < vb.size() && t[i] < t_to; ++i)
    m = std::max(m, std::abs(va[i] - vb[i]));
  return m;
}

}  // namespace ch09
