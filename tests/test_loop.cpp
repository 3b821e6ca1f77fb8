// The composition layer: controller concept, composite controller over an observer, observer
// bank, deployable loop, actuator limits, multi-rate, the runner's modes, breakpoints, dead
// time, sensor noise, sweeps. Every check compares against a closed form, an exact solution
// or an independent hand-written computation.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/observers/bank.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "dobc/sim/sweep.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/dobc_rejected.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using Plant = dobc::plants::FirstOrder;
constexpr double kA = 0.7;

dobc::LinearDo<1, 1, 1> first_order_do(double l, double Ts = 0.0) {
  dobc::LinearDo<1, 1, 1> obs(V1(-kA), V1(1.0), V1(1.0), V1(l), Ts);
  obs.initialize(V1::Zero());
  return obs;
}

// x' = sin(t) + u + d: the known part of the model depends on time (high-order DO's f(t, x, u))
struct SinPlant {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = V1;
  using Input = V1;
  using Disturbance = V1;
  using Output = V1;
  double shift = 0.0;
  State derivative(double t, const State&, const Input& u, const Disturbance& d) const {
    return State(std::sin(t - shift) + u(0) + d(0));
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

// x' = u
struct Integrator {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = V1;
  using Input = V1;
  using Disturbance = V1;
  using Output = V1;
  State derivative(double, const State&, const Input& u, const Disturbance&) const { return u; }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

// x' = 1000 x + u: blows up
struct Unstable {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = V1;
  using Input = V1;
  using Disturbance = V1;
  using Output = V1;
  State derivative(double, const State& x, const Input& u, const Disturbance&) const {
    return State(1000.0 * x(0) + u(0));
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};
}  // namespace

int main() {
  namespace sg = dobc::signals;

  // ---- 1. the deployable loop driven by a hand-written loop == the runner's sampled run ----
  {
    const double Ts = 0.01, yr = 2.0;
    const int sub = 10;
    auto dist = sg::step(10.0, 2.0) + sg::after(20.0, sg::sine(2.0, 1.0));
    auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, Ts))),
                                   dist, sg::constant(yr));
    std::vector<double> y_runner, u_runner;
    sim.run_sampled(0.0, 30.0, Ts, sub, V1::Zero(), [&](const auto& s) {
      y_runner.push_back(s.y(0));
      u_runner.push_back(s.u(0));
    });
    // by hand: the same loop type, no runner
    auto loop = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, Ts)));
    Plant plant;
    V1 x = V1::Zero();
    loop.start(0.0, V1::Zero());
    std::vector<double> y_hand, u_hand;
    const long n = 3000;
    for (long k = 0; k <= n; ++k) {
      const double t = k * Ts;
      const V1 y = plant.output(t, x, V1::Zero(), V1::Zero());
      const V1 u = loop.update(t, y, yr);
      y_hand.push_back(y(0));
      u_hand.push_back(u(0));
      if (k == n) break;
      auto f = [&](double tt, const V1& xx) { return plant.derivative(tt, xx, u, V1(dist(tt))); };
      dobc::StepScratch<V1> scratch(x);
      dobc::integrate<dobc::Rk4>(f, t, t + Ts, x, Ts / sub, scratch,
                                 [&](double tt) { return sg::next_breakpoint(dist, tt); });
    }
    CHECK(y_hand.size() == y_runner.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < y_hand.size() && i < y_runner.size(); ++i)
      worst = std::max({worst, std::abs(y_hand[i] - y_runner[i]), std::abs(u_hand[i] - u_runner[i])});
    CHECK(worst == 0.0);  // bit for bit
    // and the loop removed the step: |e| small at 19.99 s, d_hat = 2
    CHECK_NEAR(y_runner[1999], yr, 1e-5);
    CHECK_NEAR(loop.controller().disturbance_estimate()(0), dist(30.0), 0.25);
  }

  // ---- 2. allocation-free update() of the loop and of every controller -----------------
  {
    auto loop = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)),
                                dobc::saturation(-5.0, 5.0));
    loop.start(0.0, V1::Zero());
    auto integ = dobc::make_loop(dobc::IntegralControl(6.0, 15.0, kA, 0.5),
                                 dobc::saturation(-5.0, 5.0).rate_limit(100.0));
    integ.start(0.0, V1::Zero());
    // dynamic sizes: the MAGLEV-sized DO with state feedback, all Eigen::Dynamic
    Eigen::MatrixXd A(2, 2), Bu(2, 1), Bd(2, 1), L(1, 2), K(1, 2);
    A << 0, 1, -2, -1;
    Bu << 0, 1;
    Bd << 0, 1;
    L << 0, 10;
    K << -3, -2;
    dobc::LinearDo<> ddo(A, Bu, Bd, L, 0.01);
    ddo.initialize(Eigen::VectorXd::Zero(2));
    auto dyn = dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedback<>(K), Eigen::MatrixXd::Constant(1, 1, -1.0)));
    dyn.start(0.0, Eigen::VectorXd::Zero(1));
    const Eigen::VectorXd yd = Eigen::VectorXd::Constant(2, 0.1), rd = Eigen::VectorXd::Zero(2);
    double sink = 0.0;
    // a run-time-sized loop used before start(t0, u_prev) rejects (its input size is unknown)
    auto unstarted = dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedback<>(K), Eigen::MatrixXd::Constant(1, 1, -1.0)));
    CHECK(unstarted.update(0.0, yd, rd).size() == 0);
    CHECK(unstarted.status() == dobc::StepStatus::rejected_size);
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) {
      sink += loop.update(k * 0.01, V1(0.01 * k), 2.0)(0);
      sink += integ.update(k * 0.01, V1(0.01 * k), 2.0)(0);
      sink += dyn.update(k * 0.01, yd, rd)(0);
    }
    CHECK(g.count() == 0);
    CHECK(std::isfinite(sink));
    CHECK(dyn.samples() == 100);
  }

  // ---- 3. a stateful controller: continuous vs sampled converge at order 1 in Ts --------
  {
    auto run_c = [&](double tf = 3.0) {
      auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::IntegralControl(6.0, 15.0, kA)),
                                     sg::step(1.0, 1.0), sg::constant(2.0));
      double y3 = 0.0;
      sim.run_continuous(0.0, tf, 1e-4, V1::Zero(), [&](const auto& s) { y3 = s.y(0); });
      return y3;
    };
    auto run_s = [&](double Ts) {
      auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::IntegralControl(6.0, 15.0, kA)),
                                     sg::step(1.0, 1.0), sg::constant(2.0));
      double y3 = 0.0;
      sim.run_sampled(0.0, 3.0, Ts, 4, V1::Zero(), [&](const auto& s) { y3 = s.y(0); });
      return y3;
    };
    const double yc = run_c();
    const double e1 = std::abs(run_s(2e-3) - yc), e2 = std::abs(run_s(1e-3) - yc);
    CHECK(e1 < 1e-2);
    CHECK_NEAR(e1 / e2, 2.0, 0.1);  // first order (ZOH of the input)
    // the integral state lives in the controller: with the constant disturbance the error
    // vanishes (integral action), analytically e(inf) = 0 (slowest pole -0.395: e^-15 by 40 s)
    CHECK(std::abs(yc - 2.0) > 1e-2);  // still in the transient at 3 s
    CHECK_NEAR(run_c(40.0), 2.0, 1e-5);
  }

  // ---- 4. observer clocks come from the loop: a run from t0 = 10 equals one from 0 -------
  {
    // high-order DO (q = 1) on x' = sin(t - shift) + u + d with f(t, x, u) = sin(t - shift) + u
    auto run = [&](double t0) {
      const double shift = t0;
      auto f = [shift](double t, const V1&, const V1& u) { return V1(std::sin(t - shift) + u(0)); };
      auto obs = dobc::make_high_order_do<1, 1, 1, 1>(V1(1.0), Eigen::Matrix<double, 1, 2>(20.0, 100.0), f);
      obs.initialize(V1::Zero(), 0.0);  // the user left the clock at 0: the loop sets it
      auto zero = dobc::siso_law([](double, double, double) { return 0.0; });
      auto ctrl = dobc::make_dobc(obs, zero, 0.0);
      auto sim = dobc::sim::simulate(SinPlant{shift}, dobc::make_loop(ctrl), sg::constant(0.0),
                                     sg::constant(0.0));
      std::vector<double> dh;
      sim.run_sampled(t0, t0 + 5.0, 1e-3, 4, V1::Zero(), [&](const auto& s) {
        dh.push_back(s.loop->controller().disturbance_estimate()(0));
      });
      return dh;
    };
    const auto a = run(0.0), b = run(10.0);
    double worst = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      peak = std::max(peak, std::abs(a[i]));
    }
    CHECK(a.size() == b.size());
    CHECK(worst < 1e-9);
    CHECK(peak < 1e-3);  // no disturbance, and the model is right: d_hat stays near 0
  }

  // ---- 5. input dead time (fractional) is exact for the held input ----------------------
  {
    // x' = u, u = 1 from t = 0, delay 0.35 s (3.5 samples of 0.1 s): x(t) = max(0, t - 0.35)
    auto one = dobc::siso_law([](double, double, double) { return 1.0; });
    auto sim = dobc::sim::simulate(Integrator{}, dobc::make_loop(one), sg::constant(0.0), sg::constant(0.0));
    sim.input_delay(0.35);
    double worst = 0.0;
    sim.run_sampled(0.0, 1.0, 0.1, 3, V1::Zero(), [&](const auto& s) {
      worst = std::max(worst, std::abs(s.x(0) - std::max(0.0, s.t - 0.35)));
      CHECK(s.u_plant(0) == (s.t >= 0.35 ? 1.0 : 0.0));
    });
    CHECK(worst < 1e-12);
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, 1.0, 0.01, V1::Zero(), [](const auto&) {}), "input_delay");
  }

  // ---- 6. actuator limits: rate then magnitude ---------------------------------------------
  {
    auto step_cmd = dobc::siso_law([](double, double, double) { return 10.0; });
    auto loop = dobc::make_loop(step_cmd, dobc::saturation(-1.5, 1.5).rate_limit(2.0));
    loop.start(0.0, V1::Zero());
    CHECK_NEAR(loop.update(0.0, V1::Zero(), 0.0)(0), 1.5, 0);  // first sample: magnitude only
    std::vector<double> got;
    auto l4 = dobc::make_loop(dobc::siso_law([](double t, double, double) { return t < 0.05 ? 0.0 : 10.0; }),
                              dobc::saturation(-1.5, 1.5).rate_limit(2.0));
    l4.start(0.0, V1::Zero());
    for (int k = 0; k <= 10; ++k) got.push_back(l4.update(0.1 * k, V1::Zero(), 0.0)(0));
    // 0, then +0.2 per sample until 1.5
    CHECK_NEAR(got[0], 0.0, 0);
    CHECK_NEAR(got[1], 0.2, 1e-15);
    CHECK_NEAR(got[5], 1.0, 1e-14);
    CHECK_NEAR(got[7], 1.4, 1e-14);
    CHECK_NEAR(got[8], 1.5, 1e-15);
    CHECK_NEAR(l4.command()(0), 10.0, 0);
    CHECK_THROWS_NAMING(dobc::saturation(1.0, -1.0), "hi");
    CHECK_THROWS_NAMING(dobc::saturation(-1.0, 1.0).rate_limit(0.0), "rate");
    // apply() skips the rate clamp unless a finite rate is set: a +inf rate is magnitude only,
    // and per channel an infinite rate leaves that channel to the magnitude bound
    using V2 = Eigen::Vector2d;
    const double inf = std::numeric_limits<double>::infinity();
    const auto none = dobc::ActuatorLimits<V2>(V2(-1.5, -1.5), V2(1.5, 1.5)).rate_limit(inf);
    CHECK(!none.rate_limited());
    V2 out;
    none.apply(V2(10.0, -0.3), V2(0.0, 0.0), 0.1, out);
    CHECK(out == V2(1.5, -0.3));
    const auto mixed = dobc::ActuatorLimits<V2>(V2(-1.5, -1.5), V2(1.5, 1.5)).rate_limit(V2(inf, 2.0));
    CHECK(mixed.rate_limited());
    mixed.apply(V2(10.0, 10.0), V2(0.0, 0.0), 0.1, out);
    CHECK(out == V2(1.5, 0.2));
    mixed.apply(V2(std::nan(""), 1.0), V2(0.0, 0.0), 0.1, out);  // NaN passes through
    CHECK(std::isnan(out(0)));
    CHECK(out(1) == 0.2);
    // a finite rate set after an infinite one takes effect
    auto later = dobc::ActuatorLimits<V2>(V2(-1.5, -1.5), V2(1.5, 1.5)).rate_limit(inf);
    later.rate_limit(1.0);
    later.apply(V2(10.0, -10.0), V2(0.0, 0.0), 0.1, out);
    CHECK_NEAR((out - V2(0.1, -0.1)).cwiseAbs().maxCoeff(), 0.0, 1e-16);
  }

  // ---- 7. non-finite data: rejected before the controller, input held --------------------
  {
    auto loop = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)));
    loop.start(0.0, V1::Zero());
    loop.update(0.0, V1(0.0), 2.0);
    const V1 u1 = loop.update(0.01, V1(0.1), 2.0);
    const V1 z = loop.controller().observer().state();
    const V1 u2 = loop.update(0.02, V1(NAN), 2.0);
    CHECK(u2(0) == u1(0));
    CHECK(loop.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(loop.controller().observer().state()(0) == z(0));
    CHECK(loop.rejected_samples() == 1);
    const V1 u3 = loop.update(0.03, V1(0.12), 2.0);  // recovers
    CHECK(loop.status() == dobc::StepStatus::ok);
    CHECK(std::isfinite(u3(0)));
    // a time that does not advance is rejected too
    loop.update(0.03, V1(0.12), 2.0);
    CHECK(loop.rejected_samples() == 2);
    // a loop used without start() whose first time is not finite: rejected, the loop stays
    // unstarted (its observer's clock is not set from it; update() is noexcept, so a throw
    // from the observer's set_time would end the program), and the next finite time starts it
    {
      auto fresh = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)));
      const V1 z0 = fresh.controller().observer().state();
      fresh.update(NAN, V1(0.1), 2.0);
      CHECK(fresh.status() == dobc::StepStatus::rejected_nonfinite);
      CHECK(fresh.rejected_samples() == 1);
      CHECK(fresh.controller().observer().state()(0) == z0(0));
      fresh.update(INFINITY, V1(0.1), 2.0);
      CHECK(fresh.rejected_samples() == 2);
      const V1 uf = fresh.update(0.5, V1(0.1), 2.0);
      auto clean = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)));
      const double u_first = clean.update(0.5, V1(0.1), 2.0)(0);  // no rejected sample before
      CHECK(fresh.status() == dobc::StepStatus::ok);
      CHECK(uf(0) == u_first && std::isfinite(u_first));
      CHECK(fresh.controller().observer().time() == 0.5);
    }
    // an unstable plant: the run stops and says when
    auto sim = dobc::sim::simulate(Unstable{}, dobc::make_loop(dobc::siso_law([](double, double, double) { return 1.0; })),
                                   sg::constant(0.0), sg::constant(0.0));
    const auto res = sim.run_continuous(0.0, 5.0, 1e-3, V1::Zero(), [](const auto&) {});
    CHECK(res.status == dobc::sim::RunStatus::nonfinite_state);
    CHECK(res.t_nonfinite > 0.5 && res.t_nonfinite < 1.0);
    CHECK(std::isfinite(res.x(0)) == false || res.x(0) > 1e300);
    // bad run parameters are named
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, 1.0, 1e-300, V1::Zero(), [](const auto&) {}), "h");
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, 1.0, 2.0, V1::Zero(), [](const auto&) {}), "h");
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, INFINITY, 0.1, V1::Zero(), [](const auto&) {}), "tf");
    CHECK_THROWS_NAMING(sim.run_sampled(0.0, 1.0, 0.1, 0, V1::Zero(), [](const auto&) {}), "substeps");
  }

  // ---- 8. multi-rate: a decimated outer controller in a cascade --------------------------
  {
    // outer: r_inner = t at its own samples; inner: u = r_inner. Outer at every 5th sample.
    auto outer = dobc::decimated(dobc::siso_law([](double t, double, double) { return t; }), 5);
    auto inner = dobc::siso_law([](double, double, double r) { return r; });
    auto loop = dobc::make_loop(dobc::cascade(outer, inner));
    loop.start(0.0, V1::Zero());
    for (int k = 0; k < 12; ++k) {
      const double u = loop.update(0.1 * k, V1::Zero(), 0.0)(0);
      CHECK_NEAR(u, 0.1 * (5 * (k / 5)), 1e-12);
    }
    CHECK_THROWS_NAMING(dobc::decimated(inner, 0), "n");
  }

  // ---- 9. observer bank: two SISO DOs on two channels == each run alone -------------------
  {
    using In = Eigen::Vector2d;
    auto bank = dobc::make_observer_bank<In, In>(
        dobc::channel(first_order_do(10.0, 0.01), dobc::Channels<0>{}, dobc::Channels<0>{}),
        dobc::channel(first_order_do(30.0, 0.01), dobc::Channels<1>{}, dobc::Channels<1>{}));
    auto a = first_order_do(10.0, 0.01), b = first_order_do(30.0, 0.01);
    dobc_test::AllocGuard g;
    for (int k = 1; k <= 50; ++k) {
      const In u(std::sin(0.1 * k), 1.0), y(0.01 * k, -0.02 * k);
      bank.step(0.01, u, y);
      a.step(0.01, V1(u(0)), V1(y(0)));
      b.step(0.01, V1(u(1)), V1(y(1)));
    }
    CHECK(g.count() == 0);
    CHECK(bank.disturbance_estimate()(0) == a.disturbance_estimate()(0));
    CHECK(bank.disturbance_estimate()(1) == b.disturbance_estimate()(0));
    CHECK(bank.state()(1) == b.state()(0));
    CHECK(std::abs(bank.disturbance_estimate()(1)) > 1e-3);
  }

  // ---- 10. sensor slot: a measurement map apart from the performance output; feedthrough --
  {
    // plant x' = -x + u, performance y = x + 0.5 u (feedthrough), measured state x
    Eigen::Matrix<double, 1, 1> A(-1.0), Bu(1.0), Bd(1.0), C(1.0), Du(0.5), Dd(0.0);
    dobc::plants::LinearPlant<1, 1, 1, 1> plant(A, Bu, Bd, C, Du, Dd);
    auto sensor = [](double, const V1& x, const V1&, const V1&) { return x; };
    auto law = dobc::siso_law([](double, double y, double r) { return 2.0 * (r - y); });
    auto sim = dobc::sim::simulate(plant, dobc::make_loop(law), sg::constant(0.0), sg::constant(1.0), sensor);
    double worst_s = 0.0, worst_c = 0.0;
    sim.run_sampled(0.0, 1.0, 0.01, 5, V1::Zero(), [&](const auto& s) {
      worst_s = std::max(worst_s, std::abs(s.y(0) - (s.x(0) + 0.5 * s.u(0))));
      CHECK(s.y_meas(0) == s.x(0));
    });
    sim.run_continuous(0.0, 1.0, 0.01, V1::Zero(), [&](const auto& s) {
      worst_c = std::max(worst_c, std::abs(s.y(0) - (s.x(0) + 0.5 * s.u(0))));
    });
    CHECK(worst_s < 1e-15);
    CHECK(worst_c < 1e-15);
  }

  // ---- 11. reproducible noise and a parallel sweep identical to the serial one -----------
  {
    auto run = [](std::size_t i) {
      auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01))),
                                     sg::step(1.0, 1.0 + 0.01 * static_cast<double>(i)), sg::constant(2.0));
      sim.measurement_noise(V1(0.01), 1000 + i);
      double iae = 0.0;
      sim.run_sampled(0.0, 3.0, 0.01, 2, V1::Zero(), [&](const auto& s) { iae += 0.01 * std::abs(2.0 - s.y(0)); });
      return iae;
    };
    CHECK(run(3) == run(3));
    CHECK(run(3) != run(4));
    const auto serial = dobc::sim::sweep(64, run, 1);
    const auto parallel = dobc::sim::sweep(64, run, 2);
    bool same = serial.size() == 64 && parallel.size() == 64;
    for (std::size_t i = 0; same && i < 64; ++i) same = serial[i] == parallel[i];
    CHECK(same);
  }

  // ---- 12. the composite controller: nominal recovery and shapes --------------------------
  {
    // before any disturbance the DOBC loop is the baseline loop (d_hat(0) = 0); continuous
    // mode, where the DO (2.22) of the exact model keeps d_hat = 0 exactly (the sampled DO
    // interpolates x linearly between samples, so its d_hat is O(Ts^2), not 0)
    auto base = dobc::make_loop(dobc::high_gain_control(6.0, kA));
    auto comp = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)));
    auto s1 = dobc::sim::simulate(Plant(), base, sg::step(5.0, 1.0), sg::constant(2.0));
    auto s2 = dobc::sim::simulate(Plant(), comp, sg::step(5.0, 1.0), sg::constant(2.0));
    std::vector<double> y1, y2;
    s1.run_continuous(0.0, 6.0, 0.01, V1::Zero(), [&](const auto& s) { y1.push_back(s.y(0)); });
    s2.run_continuous(0.0, 6.0, 0.01, V1::Zero(), [&](const auto& s) { y2.push_back(s.y(0)); });
    double worst = 0.0;
    for (std::size_t i = 0; i < 500; ++i) worst = std::max(worst, std::abs(y1[i] - y2[i]));
    CHECK(worst < 1e-12);
    CHECK(std::abs(y1.back() - y2.back()) > 1e-2);
    CHECK_THROWS_NAMING(dobc::make_dobc(first_order_do(10.0), dobc::high_gain_control(6.0, kA),
                                        Eigen::Matrix<double, 1, 1>(NAN)),
                        "Kd");
  }
  // ---- 13. run_sampled keeps an observer's operating point and starts from u_prev ----------
  {
    // FOPDT process y = K e^{-theta s}/(T s + 1) (u + d) at its operating point u0 = 1, y0 = K:
    // the FOPDT DOB of Chapter 10 set to that operating point estimates d_hat = 0 exactly until
    // the disturbance arrives (the dead time is the runner's exact input delay, 3.5 samples)
    const double K = 2.0, T = 5.0, theta = 0.35, Ts = 0.1, u0 = 1.0;
    Eigen::Matrix<double, 1, 1> A(-1.0 / T), B(K / T), C(1.0);
    dobc::plants::LinearPlant<1, 1, 1, 1> plant(A, B, B, C);
    auto dob = dobc::fopdt_dob(K, T, theta, 1.0, Ts);
    dob.set_operating_point(u0, K * u0);
    auto hold = dobc::siso_law([u0](double, double, double) { return u0; });
    auto sim = dobc::sim::simulate(plant, dobc::make_loop(dobc::make_dobc(dob, hold, 0.0)),
                                   sg::step(5.0, 0.5), sg::constant(0.0));
    sim.input_delay(theta);
    double worst_before = 0.0, last = 0.0;
    sim.run_sampled(0.0, 40.0, Ts, 5, V1(K * u0), [&](const auto& s) {
      const double dh = s.loop->controller().disturbance_estimate()(0);
      if (s.t < 5.0) worst_before = std::max(worst_before, std::abs(dh));
      last = dh;
    }, V1(u0));
    CHECK(worst_before < 1e-12);
    // d enters the plant undelayed through B_d = B: the input-equivalent estimate of the DOB
    // (which assumes the model's delay on d as well) still settles at d = 0.5
    CHECK_NEAR(last, 0.5, 1e-3);
  }
  // ---- 14. run_continuous: compile-time sizes and run-time sizes give the same run --------
  {
    // plant x1' = x2, x2' = -2 x1 - x2 + u + d, measured state; DO (2.22) with L = [0 10];
    // u = K x - d_hat. Fixed sizes take the runner's register path (compile-time segments),
    // Eigen::Dynamic the path over storage sized once; the arithmetic is the same, so the runs
    // must agree to the last bit. The step of d at 0.505 s falls inside a step of h = 0.01:
    // both paths land on it with the left limit.
    Eigen::Matrix2d A;
    A << 0, 1, -2, -1;
    const V2 Bu(0, 1), Bd(0, 1);
    const Eigen::RowVector2d L(0, 10), K(-3, -2);
    using P2 = dobc::plants::LinearPlant<2, 1, 1, 2>;
    dobc::LinearDo<2, 1, 1> fdo(A, Bu, Bd, L, 0.0);  // continuous form
    fdo.initialize(V2::Zero());
    auto fsim = dobc::sim::simulate(P2(A, Bu, Bd, Eigen::Matrix2d::Identity()),
                                    dobc::make_loop(dobc::make_dobc(fdo, dobc::StateFeedback<1, 2>(K), -1.0)),
                                    sg::step(0.505, 1.0), sg::smooth([](double) { return V2::Zero(); }));
    const Eigen::MatrixXd Ad = A, Bud = Bu, Bdd = Bd, Ld = L, Kdyn = K;
    dobc::LinearDo<> ddo(Ad, Bud, Bdd, Ld, 0.0);
    ddo.initialize(Eigen::VectorXd::Zero(2));
    struct DynStep {  // sg::step(0.505, 1.0) as a run-time-sized Disturbance
      Eigen::VectorXd operator()(double t) const { return Eigen::VectorXd::Constant(1, t >= 0.505 ? 1.0 : 0.0); }
      double next_breakpoint(double t) const { return t < 0.505 ? 0.505 : std::numeric_limits<double>::infinity(); }
    };
    std::vector<double> f, d;
    fsim.run_continuous(0.0, 3.0, 0.01, V2(0.1, 0.0), [&](const auto& s) {
      f.insert(f.end(), {s.t, s.x(0), s.x(1), s.u(0), s.loop->controller().disturbance_estimate()(0)});
    });
    auto dsim = dobc::sim::simulate(
        dobc::plants::LinearPlant<>(Ad, Bud, Bdd, Eigen::MatrixXd::Identity(2, 2)),
        dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedback<>(Kdyn),
                                        Eigen::MatrixXd::Constant(1, 1, -1.0))),
        DynStep{}, sg::smooth([](double) { return Eigen::VectorXd::Zero(2); }));
    dsim.run_continuous(0.0, 3.0, 0.01, Eigen::VectorXd(V2(0.1, 0.0)), [&](const auto& s) {
      d.insert(d.end(), {s.t, s.x(0), s.x(1), s.u(0), s.loop->controller().disturbance_estimate()(0)});
    });
    CHECK(f.size() == 5u * 301u);
    CHECK(f == d);
    // the estimate has converged to the step (d_hat -> d = 1: the DO pole is -10)
    CHECK_NEAR(f[f.size() - 1], 1.0, 1e-6);
  }
  // ---- 15. run_continuous: a breakpoint that ends a step, against the closed form ---------
  {
    // The Chapter 1 loop: (1.1) with the basic DOBC (1.16), k = 6, a = 0.7, and the linear DO
    // (2.22), l = 10; r = 2, d = 2 from 1 s, h = 1e-4, so that the jump ends the 10000th step.
    // With s = [x, z] (d_hat = z + l x) the loop is linear,
    //   x' = -(a + k + l) x - z + (k + a) r + d,   z' = l (a + k) (x - r),
    // with an input constant on [0, 1) and on [1, 2]: its closed form is two ZOH steps. RK4 at
    // this h is within 1e-12 of it. The steps without a breakpoint are taken directly, the one
    // ending on the jump through detail::advance, which evaluates its last stage with the left
    // limit; the same signal declared smooth (no breakpoint) is O(h) off.
    const double k = 6.0, l = 10.0, r = 2.0;
    Eigen::Matrix2d M;
    M << -(kA + k + l), -1.0, l * (kA + k), 0.0;
    auto leg = [&](const V2& s0, double d) {
      const V2 b((k + kA) * r + d, -l * (kA + k) * r);
      const auto ab = dobc::lti::c2d_zoh(M, b, 1.0);
      return V2(ab.Ad * s0 + ab.Bd);
    };
    const V2 s_closed = leg(leg(V2::Zero(), 0.0), 2.0);
    auto run = [&](auto dist) {
      auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(k, kA, first_order_do(l))),
                                     dist, sg::constant(r));
      const auto res = sim.run_continuous(0.0, 2.0, 1e-4, V1::Zero(), [](const auto&) {}, 1000);
      CHECK(res.ok());
      return V2(res.x(0), sim.loop().controller().state()(0));
    };
    const V2 s_bp = run(sg::step(1.0, 2.0));
    CHECK_NEAR(s_bp(0), s_closed(0), 1e-12);
    CHECK_NEAR(s_bp(1), s_closed(1), 1e-11);
    // the jump declared smooth (the mistake signals::smooth makes possible, on purpose)
    const V2 s_plain = run(sg::smooth([](double t) { return t >= 1.0 ? 2.0 : 0.0; }));
    CHECK(std::abs(s_plain(0) - s_closed(0)) > 1e-9);
  }

  // ---- 16. sample time (issue 27 item 1): no silent Ts; a component's rejection is reported --
  {
    const auto none = [](const auto&) {};
    auto sim0 = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.0))),
                                    sg::constant(0.0), sg::constant(1.0));
    CHECK_THROWS_NAMING(sim0.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none), "Ts");
    auto sim1 = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.02))),
                                    sg::constant(0.0), sg::constant(1.0));
    CHECK_THROWS_NAMING(sim1.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none), "Ts");
    auto loop = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.02)));
    CHECK_THROWS_NAMING(loop.start(0.0, V1::Zero(), 0.01), "Ts");
    loop.start(0.0, V1::Zero(), 0.02);  // the right Ts
    CHECK(loop.status() == dobc::StepStatus::ok);
    // a decimated controller is checked at its own rate n Ts; a cascade checks both parts
    auto dec = dobc::make_loop(dobc::decimated(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.05)), 5));
    dec.start(0.0, V1::Zero(), 0.01);
    CHECK_THROWS_NAMING(dec.start(0.0, V1::Zero(), 0.02), "Ts");
    auto cas = dobc::make_loop(dobc::cascade(dobc::siso_law([](double, double, double r) { return r; }),
                                             dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.02))));
    CHECK_THROWS_NAMING(cas.start(0.0, V1::Zero(), 0.01), "Ts");
    // started without Ts (nothing checked): the observer's rejection of dt = 1.5 Ts reaches
    // the loop's status and count, the input is held and the observer is untouched
    auto l2 = dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01)));
    l2.start(0.0, V1::Zero());
    l2.update(0.0, V1(0.0), 1.0);
    const V1 u1 = l2.update(0.01, V1(0.1), 1.0);
    const double z = l2.controller().observer().state()(0);
    const V1 u2 = l2.update(0.025, V1(0.2), 1.0);
    CHECK(l2.status() == dobc::StepStatus::rejected_sample_time);
    CHECK(l2.controller().status() == dobc::StepStatus::rejected_sample_time);
    CHECK(l2.rejected_samples() == 1 && l2.controller().rejected_samples() == 1);
    CHECK(u2(0) == u1(0));
    CHECK(l2.controller().observer().state()(0) == z);
    CHECK(std::string(dobc::to_string(l2.status())) == "rejected_sample_time");
    // and in the run result of run_sampled: a measurement that is NaN on [0.5, 0.52]
    auto glitchy = [](double t, const V1& x, const V1&, const V1&) {
      return V1(t >= 0.5 - 1e-9 && t <= 0.52 + 1e-9 ? NAN : x(0));
    };
    auto sim2 = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01))),
                                    sg::constant(0.0), sg::constant(1.0), glitchy);
    const auto res2 = sim2.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none);
    CHECK(res2.rejected_samples == 3);
    CHECK(res2.finished() && !res2.ok());
  }

  // ---- 17. a burst of bad samples costs those samples only (issue 27 item 2) ---------------
  {
    // the closed loop of Chapter 1 with a load step, measured by a clean sensor and by one
    // that gives NaN at the samples 0.50, 0.51, 0.52 s: the loop holds its input there; the
    // next good sample (dt = 4 Ts) is taken as four observer steps, and the glitched run
    // rejoins the clean one
    const double Ts = 0.01;
    auto glitchy = [](double t, const V1& x, const V1&, const V1&) {
      return V1(t >= 0.5 - 1e-9 && t <= 0.52 + 1e-9 ? NAN : x(0));
    };
    auto clean = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, Ts))),
                                     sg::step(0.2, 1.0), sg::constant(2.0));
    auto glitch = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, Ts))),
                                      sg::step(0.2, 1.0), sg::constant(2.0), glitchy);
    std::vector<double> dc, dg, tg, tc;
    const auto rc = clean.run_sampled(0.0, 4.0, Ts, 10, V1::Zero(), [&](const auto& s) {
      dc.push_back(s.loop->controller().disturbance_estimate()(0));
      tc.push_back(s.loop->controller().observer().time());
    });
    const auto rg = glitch.run_sampled(0.0, 4.0, Ts, 10, V1::Zero(), [&](const auto& s) {
      dg.push_back(s.loop->controller().disturbance_estimate()(0));
      tg.push_back(s.loop->controller().observer().time());
    });
    CHECK(rc.ok() && rg.rejected_samples == 3 && rg.finished());
    CHECK(dc.size() == dg.size() && dc.size() == 401);
    int k_rejoin = -1;
    double worst_after = 0.0, worst_clock = 0.0;
    for (std::size_t k = 53; k < dc.size() && k < dg.size(); ++k) {
      const double e = std::abs(dg[k] - dc[k]);
      if (k_rejoin < 0 && e < 1e-6) k_rejoin = static_cast<int>(k) - 53;
      if (k >= 53 + 150) worst_after = std::max(worst_after, e);
      worst_clock = std::max(worst_clock, std::abs(tg[k] - tc[k]));
    }
    CHECK(worst_clock < 1e-12);               // the observer's clock does not lag
    CHECK(k_rejoin > 0 && k_rejoin <= 150);   // within 1e-6 of the clean estimate
    CHECK(worst_after < 1e-6);
    std::printf("test_loop 17: glitch of 3 samples: d_hat within 1e-6 of the clean run %d samples after\n",
                k_rejoin);
  }

  // ---- 18. a rejected sample leaves every state as it was (issue 27 item 3) ----------------
  {
    // a baseline whose command overflows for a huge but finite measurement: the observer has
    // already taken the sample when the command comes out -inf; the composite restores it
    auto big = dobc::siso_law([](double, double y, double r) { return 1e300 * (r - y); });
    auto a = dobc::make_loop(dobc::make_dobc(first_order_do(10.0, 0.01), big, -1.0));
    a.start(0.0, V1::Zero(), 0.01);
    for (int k = 0; k < 5; ++k) a.update(0.01 * k, V1(0.1 * k), 1.0);
    auto before = a;
    const V1 u_bad = a.update(0.05, V1(1e10), 1.0);
    CHECK(a.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(u_bad(0) == before.applied()(0));
    CHECK(a.controller().observer().state()(0) == before.controller().observer().state()(0));
    CHECK(a.controller().observer().time() == before.controller().observer().time());
    CHECK(a.controller().disturbance_estimate()(0) == before.controller().disturbance_estimate()(0));
    CHECK(a.controller().compensation()(0) == before.controller().compensation()(0));
    // the next good samples: the same numbers as the loop that never saw the bad one
    for (int k = 6; k < 20; ++k) {
      const double ua = a.update(0.01 * k, V1(0.4), 1.0)(0);
      const double ub = before.update(0.01 * k, V1(0.4), 1.0)(0);
      CHECK(ua == ub);
    }
    CHECK(a.status() == dobc::StepStatus::ok);
    // the composite called directly: the same rule
    auto c = dobc::make_dobc(first_order_do(10.0, 0.01), big, -1.0);
    c.start(0.0, V1::Zero());
    c.update(0.0, 0.0, V1(0.1), 1.0, V1::Zero());
    const double zc = c.observer().state()(0);
    const V1 uc = c.update(0.01, 0.01, V1(1e10), 1.0, V1::Zero());
    CHECK(c.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(c.observer().state()(0) == zc && std::isfinite(uc(0)));
    // save / restore of the whole loop
    auto snap = a.snapshot();
    a.save(snap);
    const double u_next = a.update(0.2, V1(0.5), 1.0)(0);
    a.update(0.21, V1(0.6), 1.0);
    a.restore(snap);
    CHECK(a.update(0.2, V1(0.5), 1.0)(0) == u_next);
  }

  // ---- 19. two finite times whose difference overflows (issue 27 item 4) ------------------
  {
    auto l = dobc::make_loop(dobc::IntegralControl(6.0, 15.0, kA, 0.5));
    l.start(-1.7e308, V1::Zero());
    l.update(-1.7e308, V1(0.1), 1.0);
    const auto eta = l.controller().state();
    const V1 u = l.update(1.7e308, V1(0.1), 1.0);  // dt = +Inf
    CHECK(l.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(l.controller().state() == eta && std::isfinite(u(0)));
  }

  // ---- 20. a run repeated gives the same numbers; resume() continues (issue 27 item 20) -----
  {
    auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01))),
                                   sg::step(0.5, 1.0), sg::constant(2.0));
    std::vector<double> r1, r2, r3;
    sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), [&](const auto& s) { r1.push_back(s.u(0)); });
    sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), [&](const auto& s) { r2.push_back(s.u(0)); });
    CHECK(r1 == r2);
    sim.resume().run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), [&](const auto& s) { r3.push_back(s.u(0)); });
    CHECK(r3.size() == r1.size() && r3[0] != r1[0]);  // started from the estimate d_hat ~ 1
    std::vector<double> r4;
    sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), [&](const auto& s) { r4.push_back(s.u(0)); });
    CHECK(r4 == r1);  // resume() holds for one run
    // continuous runs
    auto simc = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.0))),
                                    sg::step(0.5, 1.0), sg::constant(2.0));
    const auto c1 = simc.run_continuous(0.0, 1.0, 1e-3, V1::Zero(), [](const auto&) {});
    const double z1 = simc.loop().controller().observer().state()(0);
    const auto c2 = simc.run_continuous(0.0, 1.0, 1e-3, V1::Zero(), [](const auto&) {});
    CHECK(c1.x(0) == c2.x(0) && z1 == simc.loop().controller().observer().state()(0));
  }

  // ---- 21. the magnitude limit scales a command whose norm overflows (issue 27 item 8) ------
  {
    const auto lim = dobc::magnitude_limit(1.0);
    const V2 cmd(1e200, -1e200);
    V2 out;
    lim.apply(cmd, cmd, 0.0, out);
    CHECK_NEAR(out(0), std::sqrt(0.5), 1e-15);
    CHECK_NEAR(out(1), -std::sqrt(0.5), 1e-15);
    lim.apply(V2(0.3, 0.4), cmd, 0.0, out);  // inside: unchanged
    CHECK(out(0) == 0.3 && out(1) == 0.4);
    lim.apply(V2(3.0, 4.0), cmd, 0.0, out);
    CHECK(out(0) == 3.0 * (1.0 / 5.0) && out(1) == 4.0 * (1.0 / 5.0));
  }

  // ---- 22. sweep: a thread that cannot be created is an exception, not std::terminate ------
  // (issue 27 item 11). In a child process whose address space leaves room for a few thread
  // stacks only; not under ASan (its shadow memory needs the address space).
#if !defined(__SANITIZE_ADDRESS__)
  {
    const pid_t pid = fork();
    if (pid == 0) {
      long pages = 0;
      if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
        std::fclose(f);
      }
      struct rlimit rl;
      getrlimit(RLIMIT_AS, &rl);
      rl.rlim_cur = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE)) +
                    (64u << 20);
      setrlimit(RLIMIT_AS, &rl);
      try {
        dobc::sim::sweep(
            1000,
            [](std::size_t i) {
              std::this_thread::sleep_for(std::chrono::milliseconds(2));
              return static_cast<double>(i);
            },
            1000);
        _exit(2);  // every thread started: the limit did not bite
      } catch (const std::system_error&) {
        _exit(0);
      } catch (...) {
        _exit(3);
      }
    }
    int st = 0;
    waitpid(pid, &st, 0);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  }
#endif

  // ---- 23. run parameters with a named bound (issue 27 items 12, 13) ------------------------
  {
    const auto none = [](const auto&) {};
    auto sim = dobc::sim::simulate(Plant(), dobc::make_loop(dobc::basic_dobc(6.0, kA, first_order_do(10.0, 0.01))),
                                   sg::constant(0.0), sg::constant(1.0));
    sim.input_delay(1e300);
    CHECK_THROWS_NAMING(sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none), "input_delay");
    sim.input_delay(1e9);
    CHECK_THROWS_NAMING(sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none), "input_delay");
    sim.input_delay(0.0);
    CHECK(sim.run_sampled(0.0, 1.0, 0.01, 4, V1::Zero(), none).ok());
    CHECK_THROWS_NAMING(sim.run_continuous(-1e308, 1e308, 1.0, V1::Zero(), none), "tf");
  }

  // ---- 24. run-time sizes: a measurement or reference of the wrong size (issue 27 item 10) ---
  {
    Eigen::MatrixXd A(2, 2), Bu(2, 1), Bd(2, 1), L(1, 2), K(1, 2);
    A << 0, 1, -2, -1;
    Bu << 0, 1;
    Bd << 0, 1;
    L << 0, 10;
    K << -3, -2;
    dobc::LinearDo<> ddo(A, Bu, Bd, L, 0.01);
    ddo.initialize(Eigen::VectorXd::Zero(2));
    auto dyn = dobc::make_loop(dobc::make_dobc(ddo, dobc::StateFeedback<>(K), Eigen::MatrixXd::Constant(1, 1, -1.0)));
    dyn.start(0.0, Eigen::VectorXd::Zero(1), 0.01);
    const Eigen::VectorXd y2 = Eigen::VectorXd::Constant(2, 0.1), r2 = Eigen::VectorXd::Zero(2);
    dyn.update(0.0, y2, r2);
    const Eigen::VectorXd u1 = dyn.update(0.01, y2, r2);
    const Eigen::VectorXd z = dyn.controller().observer().state();
    const Eigen::VectorXd y3 = Eigen::VectorXd::Constant(3, 0.1), r3 = Eigen::VectorXd::Zero(3);
    CHECK(dyn.update(0.02, y3, r2) == u1);
    CHECK(dyn.status() == dobc::StepStatus::rejected_size);
    CHECK(dyn.update(0.02, y2, r3) == u1);
    CHECK(dyn.status() == dobc::StepStatus::rejected_size);
    CHECK(dyn.controller().observer().state() == z);
    CHECK(dyn.rejected_samples() == 2);
  }
  // ---- Dobc over LinearDo and StateFeedback (both propose / commit, issue 29): an overflowing
  // command rejects the whole sample, and the observer, the state feedback's held command and
  // status and the composite's command are as they were; the next samples are those of the loop
  // that never saw the bad one ---------------------------------------------------------------
  {
    Eigen::Matrix3d A;
    A << 0, 1, 0, 30, 0, -2, 0, 0, -50;
    const Eigen::Vector3d Bu(0, 0, 20), Bd(1.0, 0.0, 0.0);
    const Eigen::RowVector3d L(40.0, 0.0, 0.0), K(-85.0, -10.0, -1.0);
    dobc::LinearDo<3, 1, 1> obs(A, Bu, Bd, L, 1e-3);
    auto a = dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(K), V1(-1.0)),
                             dobc::saturation(-400.0, 400.0));
    static_assert(dobc::StateFeedback<1, 3>::conditional_update, "fixed sizes: propose/commit");
    a.start(0.0, V1(0.0), 1e-3);
    auto xk = [](int k) { return Eigen::Vector3d(0.1 * std::sin(1e-2 * k), 0.01, 1e-3); };
    for (int k = 0; k < 20; ++k) a.update(1e-3 * k, xk(k), Eigen::Vector3d::Zero());
    CHECK(a.status() == dobc::StepStatus::ok);
    auto before = a;
    const double held = a.applied()(0);
    // r = -1e308: K (x - r) = -85e308 - 10e308 - 1e308 overflows to -inf
    CHECK(a.update(0.02, xk(20), Eigen::Vector3d::Constant(-1e308))(0) == held);
    // the ESO / DO, the baseline (its held command and status) and the command as they were
    dobc_test::check_dobc_sample_rejected(a, before);
    bool same = true;
    for (int k = 21; k < 80; ++k) {
      const double ua = a.update(1e-3 * k, xk(k), Eigen::Vector3d::Zero())(0);
      const double ub = before.update(1e-3 * k, xk(k), Eigen::Vector3d::Zero())(0);
      same = same && ua == ub;
    }
    CHECK(same);
    CHECK(a.status() == dobc::StepStatus::ok && a.rejected_samples() == 1);
    // the same controller with the checkpoint path (a run-time-sized feedback gain: no
    // propose / commit) gives the same numbers
    auto c = dobc::make_loop(
        dobc::make_dobc(obs, dobc::StateFeedback<1, Eigen::Dynamic>(Eigen::MatrixXd(K)), V1(-1.0)),
        dobc::saturation(-400.0, 400.0));
    static_assert(!dobc::StateFeedback<1, Eigen::Dynamic>::conditional_update, "run-time sizes");
    auto d = dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(K), V1(-1.0)),
                             dobc::saturation(-400.0, 400.0));
    c.start(0.0, V1(0.0), 1e-3);
    d.start(0.0, V1(0.0), 1e-3);
    bool agree = true;
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd xd = xk(k);
      agree = agree && c.update(1e-3 * k, xd, Eigen::VectorXd::Zero(3))(0) ==
                           d.update(1e-3 * k, xk(k), Eigen::Vector3d::Zero())(0);
    }
    CHECK(agree);
  }

  return dobc_test::report("test_loop");
}
