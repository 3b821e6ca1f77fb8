#pragma once
// Chapter 11 scenarios (shared by examples/ch11_ball_mill.cpp and tests/test_ch11.cpp): the
// ball-mill grinding circuit (plants/ball_mill.hpp) under the 2x2 DMC (MPC) and under DOB-MPC,
// the same DMC with the two modified DOBs of Figure 11.3 / (11.9)-(11.20) as feed-forward
// (Figure 11.5): DOB I on the pair u1-y1 with the nominal G11, DOB II on u2-y2 with G22, each
// d̂_i = Q g_ii^{-1} y_i − Q e^{−τ_ii s} u_i, the coupling, the mismatch and the external
// disturbances lumped into D_i (11.10); u = u_DMC − d̂. Ts = 0.5 min, 200 min.
//  - Case I:   nominal plant, ore hardness +20 % at 20 min, feed size −20 % at 100 min;
//  - Case II:  nominal plant, ore hardness 0.2 sin(0.1 t);
//  - Case III: mismatch plant P, the steps of Case I;
//  - Case IV:  mismatch plant P, the sinusoid of Case II.
// Values: docs/parameters.md (Chapter 11).
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/adapters.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/step_response.hpp"
#include "dobc/mpc/dmc.hpp"
#include "dobc/observers/bank.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/plants/ball_mill.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch11 {
using V2 = Eigen::Vector2d;
using V4 = Eigen::Vector4d;
using Plant = dobc::plants::BallMill;

struct Setup {
  // DMC (PROPOSED, not printed): Ts = 0.5 min, P = 20, M = 2, We = diag(1, 1),
  // Wu = diag(0.1, 0.1); model horizon N = 80 samples (40 min, > 6 T of the slowest channel)
  int P = 20, M = 2, N = 80;
  double Ts = 0.5, We = 1.0, Wu = 0.1;
  // constraints (FOUND, l.4040-4046)
  V2 u_min{60.0, 40.0}, u_max{70.0, 50.0}, y_min{68.0, 140.0}, y_max{72.0, 170.0};
  // rate limit per sample (PROPOSED: 1 t/h and 1 m³/h per 0.5 min), in the DMC and on the
  // applied (DOB-MPC total) input
  V2 du_max{1.0, 1.0};
  // DOB filters Q = 1/(λ s + 1) (11.21) (PROPOSED, λ not printed): λ1 = 0.5 min; λ2 = 4 min
  // keeps the dilution water of the mismatch case inside Fig. 11.7(b)'s axis [43, 47]
  // (λ2 = 0.5 min dips to 42.0 m³/h, 3 min to 42.98; see docs/chapters/ch11.md)
  double lambda1 = 0.5, lambda2 = 4.0;
  // disturbances (FOUND: times and 20 %; PROPOSED: as fractions 0.2)
  double d_oh = 0.2, t_oh = 20.0, d_fps = -0.2, t_fps = 100.0, A = 0.2, w = 0.1;
  double t_end = 200.0;
  int substeps = 10;
};

/// The nominal model G as the DMC's step-response model.
inline dobc::Dmc<2, 2> make_dmc(const Setup& su) {
  const Plant::Params g = Plant::nominal();
  dobc::DmcSettings s;
  s.P = su.P;
  s.M = su.M;
  s.We = su.We * Eigen::Matrix2d::Identity();
  s.Wu = su.Wu * Eigen::Matrix2d::Identity();
  s.u_min = su.u_min;
  s.u_max = su.u_max;
  s.du_max = su.du_max;
  s.y_min = su.y_min;
  s.y_max = su.y_max;
  return dobc::Dmc<2, 2>(dobc::lti::step_response_model(
                             std::vector<std::vector<dobc::lti::TransferFunction>>{
                                 {g.g[0][0].tf(), g.g[0][1].tf()}, {g.g[1][0].tf(), g.g[1][1].tf()}},
                             su.Ts, su.N),
                         s);
}
/// A bank selector: entry I of a vector as a deviation from its operating value v0. The model
/// (11.5) is in deviation variables (y − y* = G (u − u0) + ...), so each DOB sees u_i − u0_i
/// and y_i − y*_i and its estimate is 0 at the operating point (absolute values would make
/// d̂_i = y*_i/G_ii(0) − u0_i, e.g. 70/(−0.58) − 65 = −186 t/h, the offset of the affine plant).
template <int I>
struct Deviation {
  double v0 = 0.0;
  template <class V>
  Eigen::Matrix<double, 1, 1> operator()(const V& v) const noexcept {
    return Eigen::Matrix<double, 1, 1>(v(I) - v0);
  }
};
/// The two modified DOBs (Fig. 11.3 (c)) side by side: DOB I on (u1, y1) with G11, DOB II on
/// (u2, y2) with G22, in deviation variables, d̂ = 0 at the operating point.
inline auto make_observers(const Setup& su) {
  const Plant::Params g = Plant::nominal();
  dobc::FopdtDob d1 = dobc::fopdt_dob(g.g[0][0].K, g.g[0][0].T, g.g[0][0].theta, su.lambda1, su.Ts);
  dobc::FopdtDob d2 = dobc::fopdt_dob(g.g[1][1].K, g.g[1][1].T, g.g[1][1].theta, su.lambda2, su.Ts);
  d1.set_operating_point(0.0, 0.0);
  d2.set_operating_point(0.0, 0.0);
  return dobc::make_observer_bank<V2, V2>(
      dobc::channel(std::move(d1), Deviation<0>{g.u0(0)}, Deviation<0>{g.y0(0)}),
      dobc::channel(std::move(d2), Deviation<1>{g.u0(1)}, Deviation<1>{g.y0(1)}));
}
/// DOB-MPC (Figure 11.5): u = u_DMC − d̂, the composite dobc::Dobc over the bank and the DMC.
inline auto make_dob_mpc(const Setup& su) {
  return dobc::make_dobc(make_observers(su), make_dmc(su), (-Eigen::Matrix2d::Identity()).eval());
}
/// The loop's limits on the four input copies: magnitude and rate per channel.
inline dobc::ActuatorLimits<V4> limits(const Setup& su) {
  dobc::ActuatorLimits<V4> l(V4(su.u_min(0), su.u_min(0), su.u_min(1), su.u_min(1)),
                             V4(su.u_max(0), su.u_max(0), su.u_max(1), su.u_max(1)));
  l.rate_limit(V4(su.du_max(0), su.du_max(0), su.du_max(1), su.du_max(1)) / su.Ts);
  return l;
}
inline auto make_mpc_loop(const Setup& su) {
  return dobc::make_loop(dobc::input_copies<0, 0, 1, 1>(make_dmc(su)), limits(su));
}
inline auto make_dob_mpc_loop(const Setup& su) {
  return dobc::make_loop(dobc::input_copies<0, 0, 1, 1>(make_dob_mpc(su)), limits(su));
}

enum class Case { I = 1, II = 2, III = 3, IV = 4 };
inline bool mismatched(Case c) { return c == Case::III || c == Case::IV; }
inline bool sinusoidal(Case c) { return c == Case::II || c == Case::IV; }

/// The plant's four disturbance copies (d_oh(t−θh11), d_oh(t−θh21), d_fps(t−θh12),
/// d_fps(t−θh22)) (plants/ball_mill.hpp, `delayed_disturbance(d_oh, d_fps)`) as signals: each a delayed
/// signal, so its jump (or, for the sinusoid switched on at 0, its kink) is a breakpoint at the
/// delayed time (20.52 / 20.46 / 100.58 / 100.63 min for the steps, θh_ij for the sinusoid),
/// where the runner lands a step. (A plain lambda was integrated across the jumps: effective
/// jump times 20.508 / 20.462 / 100.592 min, up to 0.9 % on the table numbers; issue 27.)
/// Cases I, III: ore hardness +d_oh from t_oh, feed size d_fps from t_fps.
inline auto step_disturbance(const Setup& su, const Plant& plant) {
  namespace sg = dobc::signals;
  return plant.delayed_disturbance(sg::step(su.t_oh, su.d_oh), sg::step(su.t_fps, su.d_fps));
}
/// Cases II, IV: ore hardness A sin(w t) from t = 0 (zero before), feed size 0.
inline auto sine_disturbance(const Setup& su, const Plant& plant) {
  namespace sg = dobc::signals;
  return plant.delayed_disturbance(sg::after(0.0, sg::sine(su.A, su.w)), sg::constant(0.0));
}

struct Run {
  std::vector<double> t, y1, y2, u1, u2;  // outputs, applied inputs
  std::vector<double> dcmd1, dcmd2;       // applied input change per sample
  std::vector<double> real1, real2;       // effect of the external disturbances on y (H d)
  std::vector<double> est1, est2;         // estimated effect, K_ii d̂_i (DOB-MPC only)
  std::vector<double> lumped1, lumped2;   // the lumped D_i = y_i − y*_i − G_ii (u_i − u0_i) (11.14)
  long rejected = 0, fallbacks = 0, holds = 0;  // DMC samples without the full QP's optimum
  bool ok = false;
};

/// One case under a loop and a disturbance signal (step_disturbance or sine_disturbance).
template <class LoopT, class DistT>
Run run_with(const Setup& su, LoopT loop, const Plant& plant, DistT dist) {
  auto sim = dobc::sim::simulate(plant, std::move(loop), std::move(dist),
                                 dobc::signals::smooth([y0 = plant.p.y0](double) { return y0; }));
  sim.input_delay(plant.input_delays());
  const V4 u0(plant.p.u0(0), plant.p.u0(0), plant.p.u0(1), plant.p.u0(1));
  const double K1 = Plant::nominal().g[0][0].K, K2 = Plant::nominal().g[1][1].K;
  Run r;
  double u1p = plant.p.u0(0), u2p = plant.p.u0(1);
  const auto res = sim.run_sampled(
      0.0, su.t_end, su.Ts, su.substeps, Plant::State::Zero(),
      [&](const auto& s) {
        r.t.push_back(s.t);
        r.y1.push_back(s.y(0));
        r.y2.push_back(s.y(1));
        r.u1.push_back(s.u(0));
        r.u2.push_back(s.u(2));
        r.dcmd1.push_back(s.u(0) - u1p);
        r.dcmd2.push_back(s.u(2) - u2p);
        u1p = s.u(0);
        u2p = s.u(2);
        const V2 e = Plant::disturbance_effect(s.x);
        r.real1.push_back(e(0));
        r.real2.push_back(e(1));
        using Inner = std::decay_t<decltype(s.loop->controller().inner())>;
        if constexpr (!std::is_same_v<Inner, dobc::Dmc<2, 2>>) {
          const V2 dh = s.loop->controller().inner().observer().disturbance_estimate();
          r.est1.push_back(K1 * dh(0));
          r.est2.push_back(K2 * dh(1));
        }
      },
      u0);
  r.rejected = res.rejected_samples;
  // the lumped disturbance of loop i (11.10)/(11.14), what DOB i estimates: the output minus
  // the nominal G_ii's response to the applied u_i (exact at the samples for the held input:
  // the step-response coefficients of G_ii)
  {
    const Plant::Params g = Plant::nominal();
    const std::size_t n = r.t.size();
    const Eigen::VectorXd a1 = dobc::lti::step_response(g.g[0][0].tf(), su.Ts, static_cast<int>(n));
    const Eigen::VectorXd a2 = dobc::lti::step_response(g.g[1][1].tf(), su.Ts, static_cast<int>(n));
    r.lumped1.assign(n, 0.0);
    r.lumped2.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      double m1 = 0.0, m2 = 0.0;
      for (std::size_t l = 0; l < k; ++l) {  // move at sample l acts from l on: a_{k-l}
        const double du1 = r.u1[l] - (l ? r.u1[l - 1] : plant.p.u0(0));
        const double du2 = r.u2[l] - (l ? r.u2[l - 1] : plant.p.u0(1));
        m1 += a1(static_cast<Eigen::Index>(k - l - 1)) * du1;
        m2 += a2(static_cast<Eigen::Index>(k - l - 1)) * du2;
      }
      r.lumped1[k] = r.y1[k] - plant.p.y0(0) - m1;
      r.lumped2[k] = r.y2[k] - plant.p.y0(1) - m2;
    }
  }
  const auto& inner = sim.loop().controller().inner();
  if constexpr (std::is_same_v<std::decay_t<decltype(inner)>, dobc::Dmc<2, 2>>) {
    r.fallbacks = inner.fallbacks();
    r.holds = inner.holds();
  } else {
    r.fallbacks = inner.baseline().fallbacks();
    r.holds = inner.baseline().holds();
  }
  r.ok = res.ok();
  return r;
}
/// One case under a loop (make_mpc_loop or make_dob_mpc_loop).
template <class LoopT>
Run run(const Setup& su, Case c, LoopT loop) {
  const Plant plant(mismatched(c) ? Plant::mismatch() : Plant::nominal());
  if (sinusoidal(c)) return run_with(su, std::move(loop), plant, sine_disturbance(su, plant));
  return run_with(su, std::move(loop), plant, step_disturbance(su, plant));
}

/// Table 11.2 / 11.3 numbers of one output: the peak deviation from the set-point (the
/// "peak overshoot", in the output's unit) and the IAE over the run.
struct Metrics {
  double peak = 0.0, iae = 0.0, final_error = 0.0;
};
inline Metrics metrics(const std::vector<double>& t, const std::vector<double>& y, double r) {
  Metrics m;
  std::vector<double> e(y.size());
  for (std::size_t k = 0; k < y.size(); ++k) {
    e[k] = y[k] - r;
    m.peak = std::max(m.peak, std::abs(e[k]));
  }
  m.iae = dobc::sim::metrics::iae(t, e);
  m.final_error = e.back();
  return m;
}

/// The four runs of one pair of cases (nominal, mismatch) for the figures.
struct Pair {
  Run mpc_nom, dob_nom, mpc_mis, dob_mis;
};
inline Pair run_pair(const Setup& su, bool sine) {
  const Case n = sine ? Case::II : Case::I, m = sine ? Case::IV : Case::III;
  return Pair{run(su, n, make_mpc_loop(su)), run(su, n, make_dob_mpc_loop(su)),
              run(su, m, make_mpc_loop(su)), run(su, m, make_dob_mpc_loop(su))};
}
/// Figures 11.6/11.9 (outputs: size_, load_), 11.7/11.10 (inputs: ore_, water_) and
/// 11.8/11.11 (effects of the disturbances on the outputs: the external H d, the lumped D_i
/// of the DOB-MPC runs and its estimate K_ii d̂_i).
struct Figures {
  dobc::sim::Log outputs, inputs, effects;
};
inline Figures figures(const Pair& p) {
  Figures f{dobc::sim::Log{"size_DOB-MPC-nominal", "size_MPC-nominal", "size_DOB-MPC-mismatch",
                           "size_MPC-mismatch", "load_DOB-MPC-nominal", "load_MPC-nominal",
                           "load_DOB-MPC-mismatch", "load_MPC-mismatch"},
            dobc::sim::Log{"ore_DOB-MPC-nominal", "ore_MPC-nominal", "ore_DOB-MPC-mismatch",
                           "ore_MPC-mismatch", "water_DOB-MPC-nominal", "water_MPC-nominal",
                           "water_DOB-MPC-mismatch", "water_MPC-mismatch"},
            dobc::sim::Log{"size_estimate-nominal", "size_estimate-mismatch", "size_external",
                           "size_lumped-nominal", "size_lumped-mismatch",
                           "load_estimate-nominal", "load_estimate-mismatch", "load_external",
                           "load_lumped-nominal", "load_lumped-mismatch"}};
  for (std::size_t k = 0; k < p.dob_nom.t.size(); ++k) {
    const double t = p.dob_nom.t[k];
    f.outputs.record(t, {p.dob_nom.y1[k], p.mpc_nom.y1[k], p.dob_mis.y1[k], p.mpc_mis.y1[k],
                         p.dob_nom.y2[k], p.mpc_nom.y2[k], p.dob_mis.y2[k], p.mpc_mis.y2[k]});
    f.inputs.record(t, {p.dob_nom.u1[k], p.mpc_nom.u1[k], p.dob_mis.u1[k], p.mpc_mis.u1[k],
                        p.dob_nom.u2[k], p.mpc_nom.u2[k], p.dob_mis.u2[k], p.mpc_mis.u2[k]});
    f.effects.record(t, {p.dob_nom.est1[k], p.dob_mis.est1[k], p.dob_nom.real1[k],
                         p.dob_nom.lumped1[k], p.dob_mis.lumped1[k], p.dob_nom.est2[k],
                         p.dob_mis.est2[k], p.dob_nom.real2[k], p.dob_nom.lumped2[k],
                         p.dob_mis.lumped2[k]});
  }
  return f;
}

}  // namespace ch11
