// Chapter 11: the ball-mill grinding circuit under MPC (2x2 DMC with input, rate and output
// constraints) and DOB-MPC (the same DMC with the two modified DOBs of Fig. 11.3 as
// feed-forward), Cases I-IV (examples/scenarios/ch11.hpp):
//  - the plant realisation (one lag and one input dead time per pair) against
//    lti::step_response of each FOUND / PROPOSED transfer function, nominal and mismatch;
//  - input magnitude and rate limits hold at every sample in every case; the output
//    constraints (feasible here: the disturbance effects are far smaller than the bands) hold
//    at every sample;
//  - step cases (I, III): both controllers return to the set-points; DOB-MPC has the lower IAE
//    and peak deviation on both outputs (Tables 11.2, 11.3: their numbers are not in the text,
//    only the ordering);
//  - sinusoidal cases (II, IV): DOB-MPC has the lower IAE on both outputs (Figs 11.9);
//  - the curves stay inside the book's axis ranges (Figs 11.6-11.11);
//  - update() of the 2x2 DOB-MPC allocates nothing;
//  - the disturbance's jumps are breakpoints at the delayed times, and the Case I / III table
//    numbers are the exact solution's (SciPy, scripts/ch11_reference.py).
// Eigen's bounds checks on in this TU (also in Release): the DenseQp regression below writes
// out of bounds without the fix, which only an assertion reliably shows
#undef NDEBUG
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "dobc/lti/step_response.hpp"
#include "../examples/scenarios/ch11.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {
using namespace ch11;

// an open-loop controller: holds u0 + step on input channel j from t = 0
struct StepInput {
  static constexpr int nc = 0;
  using Input = V2;
  using Measurement = V2;
  using Reference = V2;
  using State = dobc::NoState;
  V2 u;
  V2 seen = V2::Zero();  // the applied input it was told
  void start(double, const Input&) {}
  const Input& update(double, double, const Measurement&, const Reference&,
                      const Input& u_applied) noexcept {
    seen = u_applied;
    return u;
  }
  State state() const { return {}; }
};

// y_i(k Ts) - y0_i of a unit step on input j, through the runner (input copies + delays)
double realisation_error(const Plant::Params& p, int j) {
  const Plant plant(p);
  V2 u = p.u0;
  u(j) += 1.0;
  const double Ts = 0.1;
  const int N = 200;
  auto loop = dobc::make_loop(dobc::input_copies<0, 0, 1, 1>(StepInput{u}));
  auto sim = dobc::sim::simulate(plant, std::move(loop),
                                 dobc::signals::smooth([](double) { return V4::Zero().eval(); }),
                                 dobc::signals::smooth([](double) { return V2::Zero().eval(); }));
  sim.input_delay(plant.input_delays());
  std::vector<V2> y;
  sim.run_sampled(0.0, N * Ts, Ts, 50, Plant::State::Zero(),
                  [&](const auto& s) { y.push_back(s.y - p.y0); },
                  V4(p.u0(0), p.u0(0), p.u0(1), p.u0(1)));
  double err = 0.0;
  for (int i = 0; i < 2; ++i) {
    const Eigen::VectorXd a = dobc::lti::step_response(p.g[i][j].tf(), Ts, N);
    for (int k = 1; k <= N; ++k) err = std::max(err, std::abs(y[k](i) - a(k - 1)));
  }
  return err;
}
}  // namespace

int main() {
  // ---- the realisation against the transfer functions ----
  for (const auto& p : {Plant::nominal(), Plant::mismatch()})
    for (int j = 0; j < 2; ++j) {
      const double e = realisation_error(p, j);
      std::printf("realisation: unit step on u%d, max |y - step_response| = %.2e\n", j + 1, e);
      CHECK(e < 1e-6);
    }
  const Setup su;
  const Pair step = run_pair(su, false), sine = run_pair(su, true);
  const struct {
    Case c;
    const Run& m;
    const Run& d;
  } cases[] = {{Case::I, step.mpc_nom, step.dob_nom},
               {Case::II, sine.mpc_nom, sine.dob_nom},
               {Case::III, step.mpc_mis, step.dob_mis},
               {Case::IV, sine.mpc_mis, sine.dob_mis}};
  for (const auto& cs : cases) {
    const Case c = cs.c;
    const Run& m = cs.m;
    const Run& d = cs.d;
    CHECK(m.ok && d.ok && m.rejected == 0 && d.rejected == 0);
    // every DMC sample solved the full QP (input, rate and output constraints)
    CHECK(m.fallbacks == 0 && m.holds == 0 && d.fallbacks == 0 && d.holds == 0);
    const int ci = static_cast<int>(c);
    // limits at every sample (applied inputs; the runner's u), tolerance for round-off
    for (const Run* r : {&m, &d})
      for (std::size_t k = 0; k < r->t.size(); ++k) {
        CHECK(r->u1[k] >= su.u_min(0) - 1e-9 && r->u1[k] <= su.u_max(0) + 1e-9);
        CHECK(r->u2[k] >= su.u_min(1) - 1e-9 && r->u2[k] <= su.u_max(1) + 1e-9);
        CHECK(std::abs(r->dcmd1[k]) <= su.du_max(0) + 1e-9);
        CHECK(std::abs(r->dcmd2[k]) <= su.du_max(1) + 1e-9);
        CHECK(r->y1[k] >= su.y_min(0) && r->y1[k] <= su.y_max(0));
        CHECK(r->y2[k] >= su.y_min(1) && r->y2[k] <= su.y_max(1));
      }
    const Metrics m1 = metrics(m.t, m.y1, 70.0), m2 = metrics(m.t, m.y2, 150.0);
    const Metrics d1 = metrics(d.t, d.y1, 70.0), d2 = metrics(d.t, d.y2, 150.0);
    std::printf("Case %d: y1 peak %.3f (MPC) vs %.3f (DOB-MPC), IAE %.2f vs %.2f; y2 peak %.3f vs "
                "%.3f, IAE %.2f vs %.2f; final %.1e %.1e / %.1e %.1e\n",
                ci, m1.peak, d1.peak, m1.iae, d1.iae, m2.peak, d2.peak, m2.iae, d2.iae,
                m1.final_error, m2.final_error, d1.final_error, d2.final_error);
    CHECK(d1.iae < m1.iae);
    CHECK(d2.iae < m2.iae);
    if (!sinusoidal(c)) {
      CHECK(d1.peak < m1.peak);
      CHECK(d2.peak < m2.peak);
      // back at the set-point at the end of the run (100 min after the last step)
      CHECK(std::abs(d1.final_error) < 1e-3 && std::abs(d2.final_error) < 1e-2);
      CHECK(std::abs(m1.final_error) < 1e-2 && std::abs(m2.final_error) < 5e-2);
    }
  }
  // ---- the exact solution (issue 27 item 14) ----
  // The disturbance copies are delayed signals: their jumps are breakpoints at the delayed
  // times, where the runner lands a step (a plain lambda was integrated across them).
  {
    const Plant pn;
    const auto d = step_disturbance(su, pn);
    const auto& h = pn.p.h;
    double b = 0.0;
    std::vector<double> bps;
    while (std::isfinite(b = d.next_breakpoint(b))) bps.push_back(b);
    CHECK(bps.size() == 4);
    if (bps.size() == 4) {
      CHECK(bps[0] == su.t_oh + h[1][0].theta && bps[1] == su.t_oh + h[0][0].theta);
      CHECK(bps[2] == su.t_fps + h[0][1].theta && bps[3] == su.t_fps + h[1][1].theta);
      CHECK(std::abs(bps[0] - 20.46) < 1e-12 && std::abs(bps[1] - 20.52) < 1e-12 &&
            std::abs(bps[2] - 100.58) < 1e-12 && std::abs(bps[3] - 100.63) < 1e-12);
    }
    CHECK(d(20.52)(0) == su.d_oh && d(std::nextafter(20.52, 0.0))(0) == 0.0);
    const auto w = sine_disturbance(su, pn);
    CHECK(w.next_breakpoint(0.0) == h[1][0].theta);  // the sinusoid's switch-on (a kink)
  }
  // The plant open loop (u = u0) under the step disturbance: the external effect on y1 is
  // H11 d_oh + H12 d_fps, exactly -6.4 0.2 (1 - e^{-(t - 20.52)/4.8}) until 100.58 min; the
  // runner's discontinuity check finds nothing. The same copies from a plain callable declared
  // smooth (the scenario before the fix) are off by 4.3e-4 and the check reports the first jump
  // (20.46) in the step that holds it.
  {
    const Plant pn;
    auto open_loop = [&](auto dist, double& y_at_30, dobc::sim::RunResult<Plant::State>& res) {
      auto sim = dobc::sim::simulate(pn, dobc::make_loop(dobc::input_copies<0, 0, 1, 1>(StepInput{pn.p.u0})),
                                     std::move(dist),
                                     dobc::signals::smooth([](double) { return V2::Zero().eval(); }));
      sim.input_delay(pn.input_delays());
      sim.check_discontinuities(true);
      const double h = su.Ts / su.substeps;
      res = sim.run_sampled(0.0, 40.0, su.Ts, su.substeps, Plant::State::Zero(), [&](const auto& s) {
        if (std::abs(s.t - 30.0) < 1e-9) y_at_30 = Plant::disturbance_effect(s.x)(0);
      }, V4(pn.p.u0(0), pn.p.u0(0), pn.p.u0(1), pn.p.u0(1)));
      return h;
    };
    const double exact = -6.4 * 0.2 * (1.0 - std::exp(-(30.0 - 20.52) / 4.8));
    double y_new = 0.0, y_old = 0.0;
    dobc::sim::RunResult<Plant::State> r_new, r_old;
    const double h = open_loop(step_disturbance(su, pn), y_new, r_new);
    open_loop(dobc::signals::smooth([pn, su](double t) {
                const auto raw = [&su](double tt) {
                  return V2(tt >= su.t_oh ? su.d_oh : 0.0, tt >= su.t_fps ? su.d_fps : 0.0);
                };
                const auto& hh = pn.p.h;  // the copies evaluated at t - theta, no breakpoints
                return V4(raw(t - hh[0][0].theta)(0), raw(t - hh[1][0].theta)(0),
                          raw(t - hh[0][1].theta)(1), raw(t - hh[1][1].theta)(1));
              }),
              y_old, r_old);
    std::printf("open loop, external effect on y1 at 30 min: %.12f (delayed signals), %.12f (a "
                "plain callable), exact %.12f; suspected discontinuity %ld / %ld at %.3f\n",
                y_new, y_old, exact, r_new.suspected_discontinuities,
                r_old.suspected_discontinuities, r_old.t_suspected_discontinuity);
    CHECK_NEAR(y_new, exact, 1e-9);
    CHECK(std::abs(y_old - exact) > 1e-4);
    CHECK(r_new.ok() && r_new.suspected_discontinuities == 0);
    CHECK(r_old.suspected_discontinuities >= 1);
    CHECK(r_old.t_suspected_discontinuity <= 20.46 && r_old.t_suspected_discontinuity >= 20.46 - h * (1 + 1e-9));
  }
  // Tables 11.2 / 11.3 against an independent computation: scripts/ch11_reference.py
  // integrates the plant with SciPy's solve_ivp (DOP853, rtol 1e-12), split at every switch of
  // a delayed input and at the exact delayed disturbance jumps, driven by the inputs this
  // scenario applied; its outputs agree with the run's to 8e-10 at every sample, and these are
  // its numbers. With the jumps integrated across (before the fix) the run was up to 0.9 % off
  // (DOB-MPC particle-size peak 0.3384 instead of 0.3413; 14 of the 16 numbers by > 1e-4).
  {
    const struct {
      const Run& r;
      double size_peak, size_iae, load_peak, load_iae;
    } ref[] = {{step.mpc_nom, 0.3927477305, 5.1932815008, 0.9231266165, 9.6083234903},
               {step.dob_nom, 0.3413363383, 2.3126918636, 0.7886354930, 4.7704184332},
               {step.mpc_mis, 0.5594809633, 7.8836283996, 1.3646654754, 22.1335283081},
               {step.dob_mis, 0.4025708126, 5.0209293703, 0.9852540286, 8.2777475980}};
    for (const auto& e : ref) {
      const Metrics m1 = metrics(e.r.t, e.r.y1, 70.0), m2 = metrics(e.r.t, e.r.y2, 150.0);
      CHECK_NEAR(m1.peak, e.size_peak, 1e-8);
      CHECK_NEAR(m1.iae, e.size_iae, 1e-8);
      CHECK_NEAR(m2.peak, e.load_peak, 1e-8);
      CHECK_NEAR(m2.iae, e.load_iae, 1e-8);
    }
  }
  // ---- the book's axis ranges (tick labels around the captions) ----
  {
    const Figures fs = figures(step), fw = figures(sine);
    // Fig. 11.6(a): ticks 70.0-71.0 survive; the lower ones are lost (y1 falls below 70 after
    // the hardness step, H11 < 0): the range of Fig. 11.9(a), 69.0-71.0
    CHECK_AXIS_RANGE("Fig. 11.6(a)", fs.outputs, 69.0, 71.0, "size_DOB-MPC-nominal",
                     "size_MPC-nominal", "size_DOB-MPC-mismatch", "size_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.6(b)", fs.outputs, 147.0, 153.0, "load_DOB-MPC-nominal",
                     "load_MPC-nominal", "load_DOB-MPC-mismatch", "load_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.7(a)", fs.inputs, 60.0, 70.0, "ore_DOB-MPC-nominal",
                     "ore_MPC-nominal", "ore_DOB-MPC-mismatch", "ore_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.7(b)", fs.inputs, 43.0, 47.0, "water_DOB-MPC-nominal",
                     "water_MPC-nominal", "water_DOB-MPC-mismatch", "water_MPC-mismatch");
    // Figs 11.8(a), 11.11(a): the external effect and the nominal case's lumped disturbance
    // and estimate; the mismatch case's lumped D1 (with (P11 - G11) Δu1 + P12 Δu2) reaches
    // -2.2 (steps) and ±2.1 (sinusoid), outside the book's axes (docs/chapters/ch11.md)
    CHECK_AXIS_RANGE("Fig. 11.8(a)", fs.effects, -1.5, 1.0, "size_estimate-nominal",
                     "size_lumped-nominal", "size_external");
    // Fig. 11.8(b): only the top tick (8) survives
    CHECK_AXIS_RANGE("Fig. 11.8(b)", fs.effects, -8.0, 8.0, "load_estimate-nominal",
                     "load_estimate-mismatch", "load_external", "load_lumped-nominal",
                     "load_lumped-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.9(a)", fw.outputs, 69.0, 71.0, "size_DOB-MPC-nominal",
                     "size_MPC-nominal", "size_DOB-MPC-mismatch", "size_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.9(b)", fw.outputs, 147.0, 153.0, "load_DOB-MPC-nominal",
                     "load_MPC-nominal", "load_DOB-MPC-mismatch", "load_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.10(a)", fw.inputs, 61.0, 69.0, "ore_DOB-MPC-nominal",
                     "ore_MPC-nominal", "ore_DOB-MPC-mismatch", "ore_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.10(b)", fw.inputs, 43.0, 47.0, "water_DOB-MPC-nominal",
                     "water_MPC-nominal", "water_DOB-MPC-mismatch", "water_MPC-mismatch");
    CHECK_AXIS_RANGE("Fig. 11.11(a)", fw.effects, -1.5, 1.5, "size_estimate-nominal",
                     "size_lumped-nominal", "size_external");
    CHECK_AXIS_RANGE("Fig. 11.11(b)", fw.effects, -6.0, 6.0, "load_estimate-nominal",
                     "load_estimate-mismatch", "load_external", "load_lumped-nominal",
                     "load_lumped-mismatch");
  }
  // ---- the DOBs estimate the lumped disturbances (11.10) (sinusoid, after 50 min) ----
  // DOB i gives d̂_i = Q g_ii^{-1} D_i (11.14)-(11.17), so the plotted K_ii d̂_i is
  // Q(s) (T_ii s + 1) D_i: for the sinusoid ω = 0.1 rad/min the relative error is the closed
  // form ρ_i = |(1 + jωT_ii)/(1 + jωλ_i) − 1| (0.200 in loop 1, 0.046 in loop 2)
  {
    const Plant::Params g = Plant::nominal();
    const std::complex<double> j(0.0, 1.0);
    const double w = su.w;
    const double rho1 = std::abs((1.0 + j * w * g.g[0][0].T) / (1.0 + j * w * su.lambda1) - 1.0);
    const double rho2 = std::abs((1.0 + j * w * g.g[1][1].T) / (1.0 + j * w * su.lambda2) - 1.0);
    for (const Run* r : {&sine.dob_nom, &sine.dob_mis}) {
      double e1 = 0.0, e2 = 0.0, a1 = 0.0, a2 = 0.0;
      for (std::size_t k = 0; k < r->t.size(); ++k)
        if (r->t[k] >= 50.0) {
          e1 = std::max(e1, std::abs(r->est1[k] - r->lumped1[k]));
          e2 = std::max(e2, std::abs(r->est2[k] - r->lumped2[k]));
          a1 = std::max(a1, std::abs(r->lumped1[k]));
          a2 = std::max(a2, std::abs(r->lumped2[k]));
        }
      std::printf("K d̂ vs lumped D: relative error %.4f (closed form %.4f) in loop 1, %.4f (%.4f) "
                  "in loop 2\n", e1 / a1, rho1, e2 / a2, rho2);
      CHECK(std::abs(e1 / a1 - rho1) < 0.05 * rho1);
      CHECK(std::abs(e2 / a2 - rho2) < 0.1 * rho2);
    }
  }
  // ---- regression (DenseQp): DOBs fed absolute values (d̂ = y*/G(0) − u0, −186 t/h) put
  // the DMC's share far outside its input bounds: the QP is infeasible at every sample; with
  // a loose rate bound the dual active-set step once took a round-off slope for a full step
  // and added an (n+1)-th active row (an out-of-bounds write, found here; fixed in qp.hpp;
  // without the fix Eigen's index assertion aborts this test)
  {
    Setup sx;
    sx.du_max = V2(10.0, 10.0);
    const Plant::Params g = Plant::nominal();
    dobc::FopdtDob d1 = dobc::fopdt_dob(g.g[0][0].K, g.g[0][0].T, g.g[0][0].theta, 0.5, sx.Ts);
    dobc::FopdtDob d2 = dobc::fopdt_dob(g.g[1][1].K, g.g[1][1].T, g.g[1][1].theta, 0.5, sx.Ts);
    d1.set_operating_point(g.u0(0), g.y0(0));
    d2.set_operating_point(g.u0(1), g.y0(1));
    auto bank = dobc::make_observer_bank<V2, V2>(
        dobc::channel(std::move(d1), dobc::Channels<0>{}, dobc::Channels<0>{}),
        dobc::channel(std::move(d2), dobc::Channels<1>{}, dobc::Channels<1>{}));
    const Run r = run(sx, Case::I,
                      dobc::make_loop(dobc::input_copies<0, 0, 1, 1>(dobc::make_dobc(
                                          std::move(bank), make_dmc(sx),
                                          (-Eigen::Matrix2d::Identity()).eval())),
                                      limits(sx)));
    std::printf("absolute-variable DOBs: %ld of %zu DMC samples held (no out-of-bounds write)\n",
                r.holds, r.t.size());
    CHECK(r.holds == static_cast<long>(r.t.size()));
  }
  // ---- the input-copy adapter ----
  {
    bool threw = false;
    try {
      dobc::input_copies<0, 0>(StepInput{V2(1.0, 2.0)});  // input 1 has no copy
    } catch (const dobc::invalid_argument& e) {
      threw = std::string(e.what()).find("J") != std::string::npos;
    }
    CHECK(threw);
    auto c = dobc::input_copies<1, 0, 1>(StepInput{V2(1.0, 2.0)});
    c.start(0.0, Eigen::Vector3d(5.0, 6.0, 7.0));
    const Eigen::Vector3d u = c.update(0.0, 0.0, V2::Zero(), V2::Zero(), Eigen::Vector3d(5.0, 6.0, 7.0));
    CHECK(u == Eigen::Vector3d(2.0, 1.0, 2.0));
    CHECK(c.inner().seen == V2(6.0, 5.0));  // channel 0 from copy 1, channel 1 from copy 0
  }
  // ---- allocation-free update() of the 2x2 DOB-MPC ----
  {
    auto c = dobc::input_copies<0, 0, 1, 1>(make_dob_mpc(su));
    V4 u(65.0, 65.0, 45.0, 45.0);
    c.start(0.0, u);
    const V2 r(70.0, 150.0);
    u = c.update(0.0, 0.0, V2(70.0, 150.0), r, u);
    dobc_test::AllocGuard g;
    for (int k = 1; k < 100; ++k)
      u = c.update(k * su.Ts, su.Ts, V2(70.0 - 0.01 * k, 150.0 + 0.05 * k), r, u);
    CHECK(g.count() == 0);
    CHECK(c.rejected_samples() == 0);
  }
  return dobc_test::report("test_ch11");
}
