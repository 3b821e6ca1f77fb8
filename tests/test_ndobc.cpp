// dobc::Ndobc, the NDOBC procedure of Chapter 5 (u = κ(t, y_b, r, d̂)), on example (3.8)
//   x1' = x2,  x2' = x1 x2 + (1 + sin^2 x1) u + d,
// with the book's law κ = (-k1 x1 - k2 x2 - x1 x2 - d̂)/(1 + sin^2 x1), k1 = 10, k2 = 30:
//  - nominal performance recovery: with d = 0 the composite loop is the baseline loop
//    (κ with d̂ ≡ 0), to 1e-9 in the continuous form and up to the NDO's O(Ts^2) step error in
//    the sampled form (order checked);
//  - under d = 5 from 6 s the baseline keeps the offset of its closed loop
//    x1'' + 30 x1' + 10 x1 = d, x1(∞) = d/k1 = 0.5, the composite law removes it;
//  - the sampled command equals the continuous-form output at the same state;
//  - update() allocates nothing (fixed sizes, and dynamic sizes with a law returning an
//    expression), a non-finite measurement is rejected and holds d̂;
//  - feedback::estimated hands κ the observer's x̂ (LinearEso, ADRC law of (2.31));
//  - the run-time contract (issue 27 items 3 and 10; tests/support/controller_contract.hpp):
//    x1 = DBL_MAX (the NDO accepts the step, κ = -inf: the observer restored), NaN (the NDO
//    rejects: the sample rejected, no command from the stale estimate), a wrong sample time,
//    wrong run-time sizes (rejected_size), snapshot / save / restore, check_sample_time.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "../examples/scenarios/ch03.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {
using V2 = Eigen::Vector2d;
using V1 = Eigen::Matrix<double, 1, 1>;

// the baseline: the same law with d̂ = 0 (a pure law of the controller concept)
auto baseline_loop() {
  return dobc::make_loop(dobc::law<ch03::Plant::Input, ch03::Plant::Output, double>(
      [](double, const V2& x, double) { return ch03::book_law(x, 0.0); }));
}

struct Traj {
  std::vector<double> x1, x2, u;
};
template <class LoopT, class Dist>
Traj run(LoopT loop, Dist dist, bool continuous, double tf, double Ts = 0.01) {
  auto sim = dobc::sim::simulate(ch03::Plant{}, std::move(loop), dist,
                                 dobc::signals::constant(0.0));
  Traj tr;
  auto rec = [&](const auto& s) {
    tr.x1.push_back(s.x(0));
    tr.x2.push_back(s.x(1));
    tr.u.push_back(s.u(0));
  };
  const ch03::Setup su;
  if (continuous) sim.run_continuous(0.0, tf, 1e-3, su.x0, rec, 10);
  else sim.run_sampled(0.0, tf, Ts, 10, su.x0, rec);
  return tr;
}
double max_diff(const std::vector<double>& a, const std::vector<double>& b, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n && i < a.size() && i < b.size(); ++i)
    m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}
}  // namespace

int main() {
  const ch03::Setup su;
  // ---- nominal recovery and the offset, sampled (Ts = 0.01) and continuous (h = 1e-3) ----
  for (bool continuous : {false, true}) {
    const auto d = dobc::signals::step(6.0, 5.0);
    const Traj base = run(baseline_loop(), d, continuous, 40.0);
    const Traj comp = run(ch03::make_loop(su, ch03::make_constant_ndo(10.0)), d, continuous, 40.0);
    CHECK(base.x1.size() == 4001 && comp.x1.size() == 4001);  // every 0.01 s in both forms
    // before the step (t < 6 s: the first 600 records) the loops coincide
    // before the step (t < 6 s: the first 600 records) the loops coincide: exactly (to
    // round-off) in the continuous form, where d̂' = -λ d̂ keeps d̂ = 0; in the sampled form up to
    // the observer's step error, O(Ts^2) (below)
    const double tol = continuous ? 1e-9 : 1e-4;
    CHECK(max_diff(base.x1, comp.x1, 600) < tol);
    CHECK(max_diff(base.x2, comp.x2, 600) < tol);
    CHECK(max_diff(base.u, comp.u, 600) < tol);
    // baseline offset x1(∞) = d/k1 = 0.5; at 40 s the slow root -15 + sqrt(215) = -0.337 has
    // decayed to e^{-0.337·34} = 1e-5; the composite law is offset-free
    CHECK_NEAR(base.x1.back(), 0.5, 1e-4);
    CHECK_NEAR(base.x2.back(), 0.0, 1e-5);
    CHECK(std::abs(comp.x1.back()) < 1e-4);
  }
  // sampled form, d = 0: the composite command differs from the baseline's by the NDO's
  // sampled-step error (the measured x is held over a sample), second order in Ts
  {
    const auto d = dobc::signals::constant(0.0);
    double du[3];
    int i = 0;
    for (double Ts : {0.01, 0.005, 0.0025}) {
      const Traj base = run(baseline_loop(), d, false, 1.0, Ts);
      const Traj comp = run(ch03::make_loop(su, ch03::make_constant_ndo(10.0)), d, false, 1.0, Ts);
      du[i++] = max_diff(base.u, comp.u, base.u.size());
    }
    std::printf("sampled nominal |u - u_baseline|: %.3g %.3g %.3g (Ts = 0.01, 0.005, 0.0025)\n",
                du[0], du[1], du[2]);
    CHECK(du[0] < 1e-4 && du[0] > 1e-7);
    CHECK(std::log2(du[0] / du[1]) > 1.8 && std::log2(du[0] / du[1]) < 2.3);
    CHECK(std::log2(du[1] / du[2]) > 1.8 && std::log2(du[1] / du[2]) < 2.3);
  }
  // ---- sampled command == continuous output at the same state; NaN rejected ----
  {
    auto ctrl = dobc::make_ndobc<double>(
        [&] {
          auto o = ch03::make_constant_ndo(10.0);
          o.initialize(su.x0, 0.0);
          return o;
        }(),
        ch03::BookKappa{});
    ctrl.start(0.0, ch03::Plant::Input::Zero());
    V2 x = su.x0;
    ch03::Plant::Input u = ctrl.update(0.0, 0.0, x, 0.0, ch03::Plant::Input::Zero());
    for (int k = 1; k <= 50; ++k) {
      x += 0.01 * V2(x(1), 0.3);  // any measurement sequence
      u = ctrl.update(0.01 * k, 0.01, x, 0.0, u);
    }
    CHECK(ctrl.rejected_samples() == 0);
    CHECK(std::abs(ctrl.disturbance_estimate()(0)) > 1e-3);
    const auto uc = ctrl.output(0.5, ctrl.state(), x, 0.0);
    CHECK_NEAR(uc(0), u(0), 1e-14);
    CHECK_NEAR(u(0), ch03::book_law(x, ctrl.disturbance_estimate()(0))(0), 1e-15);
    const double dh = ctrl.disturbance_estimate()(0);
    {
      dobc_test::AllocGuard g;
      const V2 bad(std::numeric_limits<double>::quiet_NaN(), 0.0);
      ctrl.update(0.51, 0.01, bad, 0.0, u);
      CHECK(g.count() == 0);
    }
    CHECK(ctrl.rejected_samples() == 1);
    CHECK(ctrl.last_observer_status() != dobc::StepStatus::ok);
    CHECK(ctrl.disturbance_estimate()(0) == dh);
    {
      dobc_test::AllocGuard g;
      for (int k = 0; k < 100; ++k) u = ctrl.update(0.52 + 0.01 * k, 0.01, x, 0.0, u);
      CHECK(g.count() == 0);
    }
    CHECK(std::isfinite(u(0)));
  }
  // ---- dynamic sizes: a linear DO x' = -x + u + d with κ = -d̂ - 2x, no allocation ----
  {
    Eigen::MatrixXd A(1, 1), B(1, 1), L(1, 1);
    A << -1.0;
    B << 1.0;
    L << 20.0;
    dobc::LinearDo<> ldo(A, B, B, L, 0.01);
    Eigen::VectorXd x0(1);
    x0 << 0.2;
    ldo.initialize(x0);
    auto ctrl = dobc::make_ndobc<Eigen::VectorXd>(
        ldo, [](double, const Eigen::VectorXd& x, const Eigen::VectorXd&,
                const Eigen::VectorXd& dh) { return -dh - 2.0 * x; });
    Eigen::VectorXd u = Eigen::VectorXd::Zero(1), x = x0, r = Eigen::VectorXd::Zero(1);
    ctrl.start(0.0, u);
    ctrl.update(0.0, 0.0, x, r, u);
    // the DO's sampled plant with d = 1: after 5 s d̂ ≈ 1 and x ≈ 0 (x' = -3x + d - d̂)
    dobc_test::AllocGuard g;
    for (int k = 1; k <= 500; ++k) {
      x(0) += 0.01 * (-x(0) + u(0) + 1.0);
      u = ctrl.update(0.01 * k, 0.01, x, r, u);
    }
    CHECK(g.count() == 0);
    CHECK_NEAR(ctrl.disturbance_estimate()(0), 1.0, 1e-2);
    CHECK(std::abs(x(0)) < 1e-2);
  }
  // ---- feedback::estimated: κ reads x̂ of a LinearEso (ADRC law of (2.31)) ----
  {
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    eso.initialize(V1(0.5));
    auto ctrl = dobc::make_ndobc_estimated<double>(
        eso, [](double, const Eigen::Vector2d& xh, double, const V1& f) {
          return -4.0 * xh(0) - 4.0 * xh(1) - f(0);
        });
    V1 u = V1::Zero();
    ctrl.start(0.0, u);
    for (int k = 0; k <= 20; ++k) u = ctrl.update(0.01 * k, k == 0 ? 0.0 : 0.01, V1(0.5 - 0.01 * k), 0.0, u);
    const auto xh = ctrl.observer().state_estimate();
    CHECK_NEAR(u(0), -4.0 * xh(0) - 4.0 * xh(1) - ctrl.disturbance_estimate()(0), 1e-14);
    CHECK_NEAR(ctrl.output(0.2, ctrl.state(), V1(0.3), 0.0)(0),
               -4.0 * xh(0) - 4.0 * xh(1) - ctrl.disturbance_estimate()(0), 1e-12);
  }
  // ---- the run-time contract (issue 27 items 3, 10) --------------------------------------
  {
    using dobc::StepStatus;
    const double Ts = 0.01;
    std::vector<V2> xs;
    for (int k = 0; k < 60; ++k) xs.emplace_back(su.x0(0) * std::cos(0.05 * k), 0.2 * std::sin(0.07 * k));
    auto obs = ch03::make_constant_ndo(10.0);
    obs.initialize(xs[0], 0.0);
    const auto ctrl = dobc::make_ndobc<double>(obs, ch03::BookKappa{});
    const auto u0 = ch03::Plant::Input::Zero().eval();
    auto obs_accepted = [](const auto& c) { return c.last_observer_status() == StepStatus::ok; };
    auto obs_rejected = [](const auto& c) {
      return c.last_observer_status() == StepStatus::rejected_nonfinite;
    };
    // x1 = DBL_MAX: rejected (by the NDO: its frozen model has ∂(x1 x2)/∂x2 = x1)
    dobc_test::check_bad_sample_skipped("Ndobc DBL_MAX", ctrl, u0, Ts, xs, 0.0, 25,
                                        V2(DBL_MAX, 0.0), StepStatus::rejected_nonfinite);
    // the restore path: the NDO accepts x = (800, 0), a law with e^{x1} overflows there
    const auto ctrl_big = dobc::make_ndobc<double>(
        obs, [](double, const V2& x, double, const V1& d) {
          return ch03::book_law(x, d(0))(0) + 1e-300 * std::exp(x(0));
        });
    dobc_test::check_bad_sample_skipped("Ndobc law overflow", ctrl_big, u0, Ts, xs, 0.0, 25,
                                        V2(800.0, 0.0), StepStatus::rejected_nonfinite,
                                        obs_accepted, "the NDO accepted the step (restore path)");
    dobc_test::check_bad_sample_skipped("Ndobc NaN", ctrl, u0, Ts, xs, 0.0, 25,
                                        V2(std::nan(""), 0.0), StepStatus::rejected_nonfinite,
                                        obs_rejected, "the NDO rejected the step");
    dobc_test::check_save_restore("Ndobc", ctrl, u0, Ts, xs, 0.0, 30);
    {  // the counts, a negative dt, start()
      auto c = ctrl;
      c.start(0.0, u0);
      auto u = c.update(0.0, 0.0, xs[0], 0.0, u0);
      c.update(Ts, Ts, V2(DBL_MAX, 0.0), 0.0, u);
      CHECK(c.rejected_samples() == 1 && c.status() == StepStatus::rejected_nonfinite);
      c.update(Ts, -Ts, xs[1], 0.0, u);
      CHECK(c.rejected_samples() == 2 && c.status() == StepStatus::rejected_nonfinite);
      c.update(Ts, std::numeric_limits<double>::infinity(), xs[1], 0.0, u);
      CHECK(c.rejected_samples() == 3);
      u = c.update(Ts, Ts, xs[1], 0.0, u);
      CHECK(c.status() == StepStatus::ok && std::isfinite(u(0)));
      c.start(Ts, u);
      CHECK(c.rejected_samples() == 0 && c.status() == StepStatus::ok);
    }
    // a sampled observer discretised for another Ts: the sample is rejected, the command held
    {
      auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
      eso.initialize(V1(0.5));
      auto c = dobc::make_ndobc_estimated<double>(
          eso, [](double, const Eigen::Vector2d& xh, double, const V1& f) {
            return -4.0 * xh(0) - 4.0 * xh(1) - f(0);
          });
      V1 u = V1::Zero();
      c.start(0.0, u);
      u = c.update(0.0, 0.0, V1(0.5), 0.0, u);
      u = c.update(Ts, Ts, V1(0.45), 0.0, u);
      const auto z = c.state();
      const V1 held = u;
      u = c.update(2.5 * Ts, 1.5 * Ts, V1(0.4), 0.0, u);
      CHECK(c.status() == StepStatus::rejected_sample_time);
      CHECK(c.last_observer_status() == StepStatus::rejected_sample_time);
      CHECK(u(0) == held(0) && dobc_test::same_bits_vec(c.state(), z));
      CHECK(c.rejected_samples() == 1);
      c.check_sample_time(Ts);  // discretised for Ts: no throw
      CHECK_THROWS_NAMING(c.check_sample_time(2.0 * Ts), "Ts");
    }
    // run-time sizes (item 10): y and u_applied of the wrong size are rejected_size, nothing
    // is read out of bounds, nothing allocated
    {
      Eigen::MatrixXd A(1, 1), B(1, 1), L(1, 1);
      A << -1.0;
      B << 1.0;
      L << 20.0;
      dobc::LinearDo<> ldo(A, B, B, L, Ts);
      Eigen::VectorXd x0(1);
      x0 << 0.2;
      ldo.initialize(x0);
      auto c = dobc::make_ndobc<Eigen::VectorXd>(
          ldo, [](double, const Eigen::VectorXd& x, const Eigen::VectorXd&,
                  const Eigen::VectorXd& dh) { return -dh - 2.0 * x; });
      Eigen::VectorXd u = Eigen::VectorXd::Zero(1), r = Eigen::VectorXd::Zero(1);
      Eigen::VectorXd y2 = Eigen::VectorXd::Constant(2, 0.1), u2 = Eigen::VectorXd::Zero(2);
      c.start(0.0, u);
      u = c.update(0.0, 0.0, x0, r, u);
      u = c.update(Ts, Ts, x0, r, u);  // the observer accepts: y's size is known from here
      CHECK(c.status() == StepStatus::ok);
      const Eigen::VectorXd held = u, z = c.state();
      long allocs = 0;
      StepStatus s1, s2, s3;
      {
        dobc_test::AllocGuard g;
        c.update(2 * Ts, Ts, y2, r, u);
        s1 = c.status();
        c.update(2 * Ts, Ts, x0, r, u2);
        s2 = c.status();
        c.start(2 * Ts, u);
        c.update(2 * Ts, 0.0, y2, r, u);  // first sample: no observer step to check y
        s3 = c.status();
        allocs = g.count();
      }
      CHECK(s1 == StepStatus::rejected_size && s2 == StepStatus::rejected_size &&
            s3 == StepStatus::rejected_size);
      CHECK(allocs == 0);
      CHECK(u(0) == held(0) && dobc_test::same_bits_vec(c.state(), z));
    }
  }
  return dobc_test::report("test_ndobc");
}
