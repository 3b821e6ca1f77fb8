// The ADRC builder (controllers/adrc.hpp, issue 27 item 19): make_adrc_loop<N>(settings)
// composes LinearEso + Dobc (feedback::estimated) + law + saturation + Loop from (b0, omega_c,
// omega_o, Ts, limits) given once. Checked against the hand composition of the former README
// quickstart (bit for bit), against the bandwidth formulas, and in closed loop against the
// steady state the ESO theorem gives (y -> r with zero offset after a load step, f_hat -> the
// lumped disturbance).
#include <cmath>
#include <limits>
#include <vector>

#include "dobc/controllers/adrc.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/dobc_rejected.hpp"
#include "support/readme_adrc.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;

// m x'' + c x' + k x = u + d (the plant of the README quickstart)
struct MassSpringDamper {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;
  double m = 2.0, c = 0.5, k = 3.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), (-k * x(0) - c * x(1) + u(0) + d(0)) / m);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(x(0));
  }
};

dobc::AdrcSettings quickstart_settings() { return dobc_test::readme_adrc_settings(); }

// the loop of the former README quickstart (docs/snippets/loop_quickstart.cpp before the
// builder): b0 three times, Ts twice
auto hand_composed_loop() {
  const double Ts = 1e-3, b0 = 1.0 / 2.0;
  auto eso = dobc::LinearEso<2>::bandwidth(40.0, b0, Ts);
  eso.initialize(Eigen::Matrix<double, 1, 1>(0.0));
  auto pd = dobc::law<Eigen::Matrix<double, 1, 1>, Eigen::Vector2d, double>(
      [=](double, const Eigen::Vector2d& xh, double r) {
        return (100.0 * (r - xh(0)) - 20.0 * xh(1)) / b0;
      });
  return dobc::make_loop(dobc::make_dobc_estimated(eso, pd, -1.0 / b0),
                         dobc::saturation(-50.0, 50.0));
}

struct Trace {
  std::vector<double> t, u_cmd, u, y, fhat;
  bool ok = false;
  long rejected = -1;
};

// the quickstart run: r = 1, a load step d = 2 at t = 2 s, 5 s at Ts = 1e-3
template <class Plant, class LoopT>
Trace run(const Plant& plant, const LoopT& loop, double d_step, double tf) {
  auto sim = dobc::sim::simulate(plant, loop, dobc::signals::step(2.0, d_step),
                                 dobc::signals::constant(1.0));
  Trace tr;
  const auto res = sim.run_sampled(
      0.0, tf, 1e-3, 4, typename Plant::State(Plant::State::Zero()), [&](const auto& s) {
        tr.t.push_back(s.t);
        tr.u_cmd.push_back(s.u_cmd(0));
        tr.u.push_back(s.u(0));
        tr.y.push_back(s.y(0));
        tr.fhat.push_back(s.loop->controller().disturbance_estimate()(0));
      });
  tr.ok = res.ok();
  tr.rejected = res.rejected_samples;
  return tr;
}

double max_abs_after(const Trace& tr, const std::vector<double>& v, double t_from, double ref) {
  double worst = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (tr.t[i] >= t_from) worst = std::max(worst, std::abs(v[i] - ref));
  return worst;
}
}  // namespace

int main() {
  // ---- the bandwidth parameterisation: gains from omega_c, observer from omega_o, b0 and Ts
  // given once --------------------------------------------------------------------------------
  {
    const dobc::AdrcSettings s = quickstart_settings();
    const auto loop = dobc::make_adrc_loop<2>(s);
    const auto& law = loop.controller().baseline().function();
    CHECK(law.kp == 100.0);  // omega_c^2
    CHECK(law.kd == 20.0);   // 2 omega_c
    CHECK(law.b0 == 0.5);
    const auto& eso = loop.controller().observer();
    CHECK(eso.order() == 2);
    CHECK(eso.b0() == 0.5);
    CHECK(eso.sample_time() == 1e-3);
    CHECK(eso.method() == dobc::EsoDiscretization::exact_zoh);
    // (s + omega_o)^3: beta = 3 w, 3 w^2, w^3
    CHECK(eso.gains()(0) == 120.0 && eso.gains()(1) == 4800.0 && eso.gains()(2) == 64000.0);
    CHECK(loop.controller().compensation_gain()(0, 0) == -2.0);  // K_d = -1/b0
    CHECK(eso.state() == Eigen::Vector3d::Zero());               // initialised from y0 = 0
    // the saturation: a command of 1e3 is applied as 50, -1e3 as -50
    V1 u;
    loop.limits().apply(V1(1e3), V1(0.0), 0.0, u);
    CHECK(u(0) == 50.0);
    loop.limits().apply(V1(-1e3), V1(0.0), 0.0, u);
    CHECK(u(0) == -50.0);

    dobc::AdrcSettings s1 = s;
    s1.omega_c = 7.0;
    s1.y0 = 0.25;
    const auto c1 = dobc::make_adrc<1>(s1);
    CHECK(c1.baseline().function().kp == 7.0);  // omega_c
    CHECK(c1.baseline().function().kd == 0.0);
    CHECK(c1.observer().order() == 1);
    CHECK(c1.observer().gains()(0) == 80.0 && c1.observer().gains()(1) == 1600.0);  // (s + w)^2
    CHECK(c1.observer().state()(0) == 0.25 && c1.observer().state()(1) == 0.0);
    // the law: u0 / b0
    CHECK(c1.baseline().function()(0.0, V1(0.25), 1.0) == 7.0 * 0.75 / 0.5);
    CHECK(law(0.0, Eigen::Vector2d(0.5, -2.0), 1.0) == (100.0 * 0.5 + 40.0) / 0.5);
  }

  // ---- bit for bit the hand-composed quickstart loop ----------------------------------------
  {
    const Trace hand = run(MassSpringDamper{}, hand_composed_loop(), 2.0, 5.0);
    const Trace built =
        run(MassSpringDamper{}, dobc::make_adrc_loop<2>(quickstart_settings()), 2.0, 5.0);
    CHECK(hand.ok && built.ok && hand.rejected == 0 && built.rejected == 0);
    CHECK(hand.t.size() == 5001 && built.t.size() == hand.t.size());
    bool same = built.t.size() == hand.t.size();
    for (std::size_t i = 0; same && i < hand.t.size(); ++i)
      same = hand.u_cmd[i] == built.u_cmd[i] && hand.u[i] == built.u[i] &&
             hand.y[i] == built.y[i] && hand.fhat[i] == built.fhat[i];
    CHECK(same);
    // the saturation acts at the start (u = 50 at t = 0+: the law asks for 200 / 0.5)
    CHECK(built.u_cmd[1] > 50.0 && built.u[1] == 50.0);
  }

  // ---- closed loop: y -> r with zero offset after the load step, f_hat -> the lumped f -------
  {
    // b0 = 1/m: f = (-k x1 - c x2 + d)/m -> (-3 + 2)/2 = -0.5 at y = 1
    const Trace tr =
        run(MassSpringDamper{}, dobc::make_adrc_loop<2>(quickstart_settings()), 2.0, 6.0);
    CHECK(tr.ok && tr.rejected == 0);
    CHECK_NEAR(tr.y.back(), 1.0, 1e-9);
    CHECK_NEAR(tr.fhat.back(), -0.5, 1e-9);
    CHECK(max_abs_after(tr, tr.y, 5.0, 1.0) < 1e-8);  // settled, no offset
    // the load step moved y (the disturbance did act) and the loop brought it back
    double dev = 0.0;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      if (tr.t[i] > 2.0 && tr.t[i] < 3.0) dev = std::max(dev, std::abs(tr.y[i] - 1.0));
    CHECK(dev > 1e-3);

    // b0 = 0.4, not 1/m = 0.5: f = (-k x1 - c x2 + d)/m + (1/m - b0) u with u = k - d = 1 at
    // the steady state: f = -0.5 + 0.1 = -0.4, and still y -> 1
    dobc::AdrcSettings s = quickstart_settings();
    s.b0 = 0.4;
    const Trace mis = run(MassSpringDamper{}, dobc::make_adrc_loop<2>(s), 2.0, 6.0);
    CHECK(mis.ok && mis.rejected == 0);
    CHECK_NEAR(mis.y.back(), 1.0, 1e-9);
    CHECK_NEAR(mis.u.back(), 1.0, 1e-8);
    CHECK_NEAR(mis.fhat.back(), -0.4, 1e-9);

    // order 1 on x' = -a x + u + d (a = 0.7), b0 = 1: f = -a y + d -> -0.7 + 0.5 = -0.2
    dobc::AdrcSettings s1;
    s1.b0 = 1.0;
    s1.omega_c = 5.0;
    s1.omega_o = 20.0;
    s1.Ts = 1e-3;
    s1.u_min = -10.0;
    s1.u_max = 10.0;
    const Trace fo = run(dobc::plants::FirstOrder{}, dobc::make_adrc_loop<1>(s1), 0.5, 8.0);
    CHECK(fo.ok && fo.rejected == 0);
    CHECK_NEAR(fo.y.back(), 1.0, 1e-9);
    CHECK_NEAR(fo.fhat.back(), -0.2, 1e-9);
    CHECK_NEAR(fo.u.back(), 0.2, 1e-9);  // u = a r - d
  }

  // ---- the deployable loop: update() allocates nothing; a NaN sample holds the input ---------
  {
    auto loop = dobc::make_adrc_loop<2>(quickstart_settings());
    loop.start(0.0, V1(0.0));
    double acc = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 200; ++k) acc += loop.update(1e-3 * k, V1(1e-3 * k), 1.0)(0);
    CHECK(g.count() == 0);
    CHECK(std::isfinite(acc));
    const double held = loop.applied()(0);
    const Eigen::Vector3d z = loop.controller().observer().state();
    loop.update(0.2, V1(std::numeric_limits<double>::quiet_NaN()), 1.0);
    CHECK(loop.status() != dobc::StepStatus::ok);
    CHECK(loop.applied()(0) == held);
    CHECK(loop.controller().observer().state() == z);
  }

  // ---- an overflowing command rejects the whole sample: the ESO, the law and the composite
  // are proposed and committed together (Dobc over LinearEso and a Law: no snapshots), and a
  // rejected sample changes none of them, the law's held command and status included ---------
  {
    const auto s = quickstart_settings();
    auto eso = dobc::LinearEso<2>::bandwidth(s.omega_o, s.b0, s.Ts);
    eso.initialize(V1(0.0));
    using V2 = Eigen::Vector2d;
    // the PD law of the quickstart, times 1e300 for |r - x1_hat| > 1: -inf for a far set-point
    auto pd = dobc::law<V1, V2, double>([](double, const V2& xh, double r) {
      const double e = r - xh(0);
      return (std::abs(e) > 1.0 ? 1e300 : 1.0) * (100.0 * e - 20.0 * xh(1)) / 0.5;
    });
    auto a = dobc::make_loop(dobc::make_dobc_estimated(eso, pd, -1.0 / s.b0),
                             dobc::saturation(-50.0, 50.0));
    a.start(0.0, V1(0.0), s.Ts);
    for (int k = 0; k < 20; ++k) a.update(1e-3 * k, V1(1e-4 * k), 1.0);
    CHECK(a.status() == dobc::StepStatus::ok);
    auto before = a;
    const double held = a.applied()(0);
    // r = 1e303: 1e300 * 100 (r - x1_hat) overflows to +inf, the command is not finite
    CHECK(a.update(0.02, V1(2e-3), 1e303)(0) == held);
    // the ESO / DO, the baseline (its held command and status) and the command as they were
    dobc_test::check_dobc_sample_rejected(a, before);
    CHECK(a.rejected_samples() == 1 && a.controller().rejected_samples() == 1);
    // the next good samples (dt = 2 Ts: the catch-up rule): the numbers of the loop that never
    // saw the bad one
    for (int k = 21; k < 60; ++k) {
      const double ua = a.update(1e-3 * k, V1(1e-4 * k), 1.0)(0);
      const double ub = before.update(1e-3 * k, V1(1e-4 * k), 1.0)(0);
      CHECK(ua == ub);
    }
    CHECK(a.status() == dobc::StepStatus::ok);
    // the first sample (no observer step) takes the same rule
    auto f = dobc::make_loop(dobc::make_dobc_estimated(eso, pd, -1.0 / s.b0));
    f.start(0.0, V1(0.0), s.Ts);
    CHECK(f.update(0.0, V1(0.0), 1e303)(0) == 0.0);
    CHECK(f.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(f.controller().observer().state() == eso.state());
    CHECK(f.controller().baseline().status() == dobc::StepStatus::ok);
    CHECK(std::isfinite(f.update(1e-3, V1(0.0), 1.0)(0)) && f.status() == dobc::StepStatus::ok);
  }

  // ---- the settings' Ts is the ESO's: the loop (and run_sampled) at another Ts is a named error
  {
    auto loop = dobc::make_adrc_loop<2>(quickstart_settings());
    CHECK_THROWS_NAMING(loop.start(0.0, V1(0.0), 2e-3), "Ts");
    loop.start(0.0, V1(0.0), 1e-3);
    CHECK(loop.status() == dobc::StepStatus::ok);
    auto sim =
        dobc::sim::simulate(MassSpringDamper{}, dobc::make_adrc_loop<2>(quickstart_settings()),
                            dobc::signals::constant(0.0), dobc::signals::constant(1.0));
    const Eigen::Vector2d x0 = Eigen::Vector2d::Zero();
    CHECK_THROWS_NAMING((void)sim.run_sampled(0.0, 0.1, 5e-4, 4, x0, [](const auto&) {}), "Ts");
  }

  // ---- validation, named ---------------------------------------------------------------------
  {
    const dobc::AdrcSettings none;  // nothing set: no silent default
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(none), "b0");
    auto with = [](auto edit) {
      dobc::AdrcSettings s = quickstart_settings();
      edit(s);
      return s;
    };
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.b0 = 0.0; })), "b0");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.b0 = NAN; })), "b0");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.omega_c = 0.0; })),
                        "omega_c");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.omega_c = -1.0; })),
                        "omega_c");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.omega_c = 1e200; })),
                        "omega_c");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<1>(with([](auto& s) { s.omega_o = 0.0; })),
                        "omega_o");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<1>(with([](auto& s) { s.omega_o = INFINITY; })),
                        "omega_o");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.Ts = 0.0; })), "Ts");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.Ts = -1e-3; })), "Ts");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.u_min = 50.0; })),
                        "u_max");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.u_max = -60.0; })),
                        "u_max");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.u_min = NAN; })),
                        "u_min");
    CHECK_THROWS_NAMING((void)dobc::make_adrc_loop<2>(with([](auto& s) { s.u_max = NAN; })),
                        "u_max");
    CHECK_THROWS_NAMING((void)dobc::make_adrc<2>(with([](auto& s) { s.y0 = INFINITY; })), "y0");
    // no limits at all is allowed (both infinite)
    dobc::AdrcSettings open = quickstart_settings();
    open.u_min = -INFINITY;
    open.u_max = INFINITY;
    auto l = dobc::make_adrc_loop<2>(open);
    V1 u;
    l.limits().apply(V1(1e9), V1(0.0), 0.0, u);
    CHECK(u(0) == 1e9);
    std::string msg;
    dobc_test::throws_naming([] { (void)dobc::make_adrc_loop<2>(dobc::AdrcSettings()); }, "b0",
                             &msg);
    CHECK(msg == "dobc: b0: must be finite and nonzero (got 0)");
  }

  return dobc_test::report("test_adrc");
}
