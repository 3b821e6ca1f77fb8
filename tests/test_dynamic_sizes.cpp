// Run-time (Eigen::Dynamic) sizes through the simulator and the deployable loop (issue 27 item
// 21): after start, run_continuous, run_sampled and Loop::update allocate nothing per step or
// sample, as fixed sizes do, and the run-time-sized composition gives the same numbers as the
// same composition with compile-time sizes, to the last bit.
//
// Two compositions, each built twice (compile-time sizes / Eigen::Dynamic everywhere):
//  A. the plant x1' = x2, x2' = -2 x1 - x2 + u + d with the full state measured
//     (plants::LinearPlant), the linear DO (2.22) with L = [0 10] (LinearDo), u = K x - d_hat,
//     K = [-3 -2] (StateFeedback in Dobc, measured feedback), saturation |u| <= 5;
//  B. the double integrator x1' = x2, x2' = u + d with y = x1 (LinearPlant), the linear ESO
//     (2.29) with all poles at -20 (LinearEso), u = K (x_hat - r) - f_hat / b0 (StateFeedback
//     on the estimated states: Dobc with feedback::estimated), K = [-16 -8], r = [1 0].
// d is a unit step at 0.505 s (inside a step of h = 0.01 / a sample of Ts = 0.01: both paths
// land on it with the left limit).
//
// Counting: the allocation counter (support/alloc_counter.hpp) is read at every recorded
// sample; from the first sample to the last, the runner's steps (integration stages, outputs,
// measurements, loop updates, write-backs) must allocate nothing. The records go into vectors
// reserved beforehand (no allocation of the test's own).
#include <cmath>
#include <cstdio>
#include <vector>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
namespace sg = dobc::signals;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using Xd = Eigen::MatrixXd;
using Vd = Eigen::VectorXd;

struct Record {
  std::vector<double> v;   // t, x, u, d_hat at every recorded sample
  long samples = 0;
  long allocs_between = -1;  // allocations from the first recorded sample to the last
  long allocs_run = -1;      // allocations of the whole run call (setup included)
  bool ok = false;
};

// one run of `sim` in the given mode, recording t, x, u and the controller's d_hat
template <class Sim, class X>
Record run(Sim& sim, bool continuous, const X& x0, long expect_samples) {
  Record rec;
  rec.v.reserve(static_cast<std::size_t>(8 * (expect_samples + 2)));
  long first = -1, last = -1;
  dobc_test::AllocGuard g;
  auto on_sample = [&](const auto& s) {
    const long now = g.count();
    if (first < 0) first = now;
    last = now;
    rec.v.push_back(s.t);
    for (Eigen::Index i = 0; i < s.x.size(); ++i) rec.v.push_back(s.x(i));
    rec.v.push_back(s.u(0));
    rec.v.push_back(s.loop->controller().disturbance_estimate()(0));
  };
  const auto res = continuous ? sim.run_continuous(0.0, 3.0, 0.01, x0, on_sample)
                              : sim.run_sampled(0.0, 3.0, 0.01, 4, x0, on_sample);
  rec.allocs_run = g.count();
  rec.allocs_between = last - first;
  rec.samples = res.samples;
  rec.ok = res.ok();
  return rec;
}

double worst_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double w = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) w = std::max(w, std::abs(a[i] - b[i]));
  return w;
}

void report(const char* name, const Record& f, const Record& d) {
  std::printf("%-34s fixed: %ld allocs in the run, %ld between samples; dynamic: %ld, %ld "
              "(%ld samples); worst |fixed - dynamic| = %.3g\n",
              name, f.allocs_run, f.allocs_between, d.allocs_run, d.allocs_between, d.samples,
              worst_difference(f.v, d.v));
}
}  // namespace

int main() {
  // ---- A. LinearPlant + LinearDo + StateFeedback in Dobc (measured feedback) --------------
  {
    Eigen::Matrix2d A;
    A << 0, 1, -2, -1;
    const V2 Bu(0, 1), Bd(0, 1);
    const Eigen::RowVector2d L(0, 10), K(-3, -2);
    const Xd Ad = A, Bud = Bu, Bdd = Bd, Ld = L, Kd = K;
    auto dist = sg::stacked(sg::step(0.505, 1.0));
    auto ref = sg::stacked(sg::constant(0.0), sg::constant(0.0));
    for (const bool continuous : {true, false}) {
      const double Ts = continuous ? 0.0 : 0.01;
      dobc::LinearDo<2, 1, 1> fdo(A, Bu, Bd, L, Ts);
      fdo.initialize(V2::Zero());
      auto fsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<2, 1, 1, 2>(A, Bu, Bd, Eigen::Matrix2d::Identity()),
          dobc::make_loop(dobc::make_dobc(fdo, dobc::StateFeedback<1, 2>(K), -1.0),
                          dobc::saturation(-5.0, 5.0)),
          dist, ref);
      dobc::LinearDo<> ddo(Ad, Bud, Bdd, Ld, Ts);
      ddo.initialize(Vd::Zero(2));
      auto dsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<>(Ad, Bud, Bdd, Xd::Identity(2, 2)),
          dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedback<>(Kd), Xd::Constant(1, 1, -1.0)),
                          dobc::saturation(Vd(Vd::Constant(1, -5.0)), Vd(Vd::Constant(1, 5.0)))),
          dist, ref);
      const Record f = run(fsim, continuous, V2(0.1, 0.0), 301);
      const Record d = run(dsim, continuous, Vd(V2(0.1, 0.0)), 301);
      report(continuous ? "A run_continuous" : "A run_sampled", f, d);
      CHECK(f.ok && d.ok);
      CHECK(f.samples == 301 && d.samples == 301);
      CHECK(f.allocs_between == 0);
      CHECK(d.allocs_between == 0);
      // continuous: bit for bit; sampled: the observer's packed step (section "A by hand")
      if (continuous) CHECK(f.v == d.v);
      else CHECK(worst_difference(f.v, d.v) <= 4e-15);
      // the estimate has converged to the step (the DO pole is -10: e^-25 by 3 s)
      CHECK_NEAR(d.v.back(), 1.0, continuous ? 1e-6 : 1e-4);
    }
  }
  // ---- A by hand: Loop::update, fixed and run-time sizes, and the runner's sampled run ----
  {
    Eigen::Matrix2d A;
    A << 0, 1, -2, -1;
    const V2 Bu(0, 1), Bd(0, 1);
    const Eigen::RowVector2d L(0, 10), K(-3, -2);
    const Xd Ad = A, Bud = Bu, Bdd = Bd, Ld = L, Kd = K;
    const double Ts = 0.01;
    dobc::LinearDo<2, 1, 1> fdo(A, Bu, Bd, L, Ts);
    fdo.initialize(V2::Zero());
    dobc::LinearDo<> ddo(Ad, Bud, Bdd, Ld, Ts);
    ddo.initialize(Vd::Zero(2));
    auto floop = dobc::make_loop(dobc::make_dobc(fdo, dobc::StateFeedback<1, 2>(K), -1.0),
                                 dobc::saturation(-5.0, 5.0));
    auto dloop = dobc::make_loop(
        dobc::make_dobc(ddo, dobc::StateFeedback<>(Kd), Xd::Constant(1, 1, -1.0)),
        dobc::saturation(Vd(Vd::Constant(1, -5.0)), Vd(Vd::Constant(1, 5.0))));
    auto dloop_sim = dloop;  // for the runner below, before any update
    floop.start(0.0, V1::Zero());
    dloop.start(0.0, Vd::Zero(1));
    V2 yf;
    Vd yd(2), rd = Vd::Zero(2);
    const V2 rf = V2::Zero();
    double worst = 0.0, sink = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 300; ++k) {
      yf << std::sin(0.05 * k), std::cos(0.03 * k);
      yd(0) = yf(0);
      yd(1) = yf(1);
      const double uf = floop.update(k * Ts, yf, rf)(0), ud = dloop.update(k * Ts, yd, rd)(0);
      worst = std::max(worst, std::abs(uf - ud));
      sink += ud;
    }
    const long allocs = g.count();
    std::printf("A Loop::update (300 samples)       dynamic: %ld allocs; worst |u fixed - u "
                "dynamic| = %.3g\n", allocs, worst);
    CHECK(allocs == 0);
    CHECK(dloop.samples() == 300 && floop.samples() == 300);
    // not bit for bit: LinearDo's run-time-sized step sums its products in one packed pass
    // (observers/detail/nonlinear_common.hpp, PackedProduct: each product on its own, then in
    // term order), the fixed-size step product by product: a few units in the last place of
    // |u| <= 5 (measured 4.4e-15)
    CHECK(worst <= 1e-14);

    // the runner's sampled run == the same run-time-sized loop driven by hand, bit for bit:
    // whatever differs from the fixed-size run is the observer's, not the runner's
    const int sub = 4;
    auto dist = sg::stacked(sg::step(0.505, 1.0));
    const dobc::plants::LinearPlant<> plant(Ad, Bud, Bdd, Xd::Identity(2, 2));
    auto dsim = dobc::sim::simulate(plant, dloop_sim, dist, sg::stacked(sg::constant(0.0), sg::constant(0.0)));
    std::vector<double> by_runner, by_hand;
    by_runner.reserve(1000);
    dsim.run_sampled(0.0, 3.0, Ts, sub, Vd(V2(0.1, 0.0)), [&](const auto& s) {
      by_runner.push_back(s.x(0));
      by_runner.push_back(s.u(0));
    });
    Vd x = V2(0.1, 0.0), y(2), u_prev = Vd::Zero(1), dv(1);
    dloop_sim.start(0.0, u_prev, Ts);
    dobc::StepScratch<Vd> scratch(x);
    for (long k = 0; k <= 300; ++k) {
      const double t = k * Ts;
      dv = dist(t);
      plant.output(t, x, u_prev, dv, y);
      const Vd u = dloop_sim.update(t, y, rd);
      by_hand.push_back(x(0));
      by_hand.push_back(u(0));
      if (k == 300) break;
      auto f = [&](double tt, const Vd& xx, Vd& dx) {
        Vd d = dist(tt);
        plant.derivative(tt, xx, u, d, dx);
      };
      dobc::integrate<dobc::Rk4>(f, t, t + Ts, x, Ts / sub, scratch,
                                 [&](double tt) { return sg::next_breakpoint(dist, tt); });
      u_prev = u;
    }
    CHECK(by_runner.size() == 602u);
    CHECK(by_runner == by_hand);
    (void)sink;
  }

  // ---- B. LinearPlant + LinearEso + StateFeedback on the estimated states ---------------
  {
    Eigen::Matrix2d A;
    A << 0, 1, 0, 0;
    const V2 Bu(0, 1), Bd(0, 1);
    const Eigen::RowVector2d C(1, 0), K(-16, -8);
    const Eigen::Vector3d beta(60.0, 1200.0, 8000.0);  // (s + 20)^3
    const Xd Ad = A, Bud = Bu, Bdd = Bd, Cd = C, Kd = K;
    const Vd betad = beta;
    auto dist = sg::stacked(sg::step(0.505, 1.0));
    auto ref = sg::stacked(sg::constant(1.0), sg::constant(0.0));
    for (const bool continuous : {true, false}) {
      const double Ts = continuous ? 0.0 : 0.01;
      dobc::LinearEso<2> feso(beta, 1.0, Ts);
      feso.initialize(V1::Zero());
      auto fsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<2, 1, 1, 1>(A, Bu, Bd, C),
          dobc::make_loop(dobc::make_dobc_estimated(feso, dobc::StateFeedback<1, 2>(K), -1.0)),
          dist, ref);
      dobc::LinearEso<> deso(betad, 1.0, Ts);
      deso.initialize(V1::Zero());
      auto dsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<>(Ad, Bud, Bdd, Cd),
          dobc::make_loop(dobc::make_dobc_estimated(deso, dobc::StateFeedback<>(Kd),
                                                    Xd::Constant(1, 1, -1.0))),
          dist, ref);
      const Record f = run(fsim, continuous, V2::Zero(), 301);
      const Record d = run(dsim, continuous, Vd(V2::Zero()), 301);
      report(continuous ? "B run_continuous" : "B run_sampled", f, d);
      CHECK(f.ok && d.ok);
      CHECK(f.samples == 301 && d.samples == 301);
      CHECK(f.allocs_between == 0);
      CHECK(d.allocs_between == 0);
      if (continuous) CHECK(f.v == d.v);  // bit for bit
      else CHECK(worst_difference(f.v, d.v) <= 1e-13);  // the observer's packed step (above)
      // f_hat -> d = 1 (the lumped disturbance of the exact model), x1 -> r = 1
      CHECK_NEAR(d.v.back(), 1.0, 1e-4);
      CHECK_NEAR(d.v[d.v.size() - 4], 1.0, 1e-4);
    }
  }
  // ---- C. A with integral action: StateFeedbackIntegral (a baseline with a state) --------
  {
    // eta' = x1 - r1, u = Kx (x - r) + Ki eta - d_hat: closed loop s^3 + 3 s^2 + 5 s + 2
    Eigen::Matrix2d A;
    A << 0, 1, -2, -1;
    const V2 Bu(0, 1), Bd(0, 1);
    const Eigen::RowVector2d L(0, 10), Kx(-3, -2), Ci(1, 0);
    const V1 Ki(-2.0);
    const Xd Ad = A, Bud = Bu, Bdd = Bd, Ld = L, Kxd = Kx, Kid = Ki, Cid = Ci;
    auto dist = sg::stacked(sg::step(0.505, 1.0));
    auto ref = sg::stacked(sg::constant(1.0), sg::constant(0.0));
    for (const bool continuous : {true, false}) {
      const double Ts = continuous ? 0.0 : 0.01;
      dobc::LinearDo<2, 1, 1> fdo(A, Bu, Bd, L, Ts);
      fdo.initialize(V2::Zero());
      auto fsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<2, 1, 1, 2>(A, Bu, Bd, Eigen::Matrix2d::Identity()),
          dobc::make_loop(dobc::make_dobc(fdo, dobc::StateFeedbackIntegral<1, 2, 1>(Kx, Ki, Ci), -1.0)),
          dist, ref);
      dobc::LinearDo<> ddo(Ad, Bud, Bdd, Ld, Ts);
      ddo.initialize(Vd::Zero(2));
      auto dsim = dobc::sim::simulate(
          dobc::plants::LinearPlant<>(Ad, Bud, Bdd, Xd::Identity(2, 2)),
          dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedbackIntegral<>(Kxd, Kid, Cid),
                                          Xd::Constant(1, 1, -1.0))),
          dist, ref);
      const Record f = run(fsim, continuous, V2::Zero(), 301);
      const Record d = run(dsim, continuous, Vd(V2::Zero()), 301);
      report(continuous ? "C run_continuous" : "C run_sampled", f, d);
      CHECK(f.ok && d.ok);
      CHECK(f.allocs_between == 0);
      CHECK(d.allocs_between == 0);
      // continuous: bit for bit; sampled: the run-time-sized sampled steps of the loop (the
      // LinearDo's packed step, section "A by hand"; the integral controller's run-time-sized
      // products) round differently: measured 4.2e-15 with |u| <= 5
      if (continuous) CHECK(f.v == d.v);
      else CHECK(worst_difference(f.v, d.v) <= 1e-14);
    }
  }
  return dobc_test::report("test_dynamic_sizes");
}
