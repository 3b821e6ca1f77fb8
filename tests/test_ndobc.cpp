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
//  - feedback::estimated hands κ the observer's x̂ (LinearEso, ADRC law of (2.31)).
#include <cmath>
#include <cstdio>
#include <limits>

#include "../examples/scenarios/ch03.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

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
  return dobc_test::report("test_ndobc");
}
