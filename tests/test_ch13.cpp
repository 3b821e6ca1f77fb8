// Chapter 13 end to end (PMSM speed regulation, speed ESOC vs current ESOC), from the same
// scenario code as examples/ch13_pmsm.cpp:
//  - the speed ESO (13.8) and the current ESO (13.11) converge to the true lumped disturbances
//    a(t) of (13.7) and a_q(t) of (13.10), computed from the plant state;
//  - the load dips at 1000 rpm (the book's experiment: 20 rpm speed ESOC, 13.25 rpm current
//    ESOC): the current ESOC's is the smaller, as in the book, with the PROPOSED q-axis PI of
//    the speed ESOC; its dependence on that unpublished PI (docs/chapters/ch13.md);
//  - currents and voltages within their limits at every sample; the book's axis ranges;
//  - update() allocates nothing; bad motor parameters and gains rejected with named errors.
// Motor, PIs, rates and load: PROPOSED (docs/parameters.md, Chapter 13); kq, pq, k, p: FOUND.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../examples/scenarios/ch13.hpp"
#include "dobc/controllers/pmsm.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {

// max |col - ref| over rows with t in [t0, t1]
double max_dev(const ch13::Trace& tr, const char* col, const char* ref, double t0, double t1) {
  const auto [a, b] = ch13::window(tr, t0, t1);
  double m = 0.0;
  for (std::size_t k = a; k < b; ++k)
    m = std::max(m, std::abs(tr.log.column(col)[k] - tr.log.column(ref)[k]));
  return m;
}
double max_abs(const ch13::Trace& tr, const char* col, double t0, double t1) {
  const auto [a, b] = ch13::window(tr, t0, t1);
  double m = 0.0;
  for (std::size_t k = a; k < b; ++k) m = std::max(m, std::abs(tr.log.column(col)[k]));
  return m;
}
// a sub-log of the columns `cols` (scaled by s) over [t0, t1], for the axis-range checks
dobc::sim::Log sub(const ch13::Trace& tr, std::initializer_list<const char*> cols, double t0,
                   double t1, double s = 1.0) {
  std::vector<std::string> names;
  for (const char* c : cols) names.emplace_back(c);
  dobc::sim::Log l(names);
  const auto [a, b] = ch13::window(tr, t0, t1);
  std::vector<double> row(names.size());
  for (std::size_t k = a; k < b; ++k) {
    for (std::size_t j = 0; j < names.size(); ++j) row[j] = s * tr.log.column(names[j])[k];
    l.record(tr.log.time()[k], row);
  }
  return l;
}

}  // namespace

int main() {
  const ch13::Setup su;
  const dobc::plants::Pmsm motor(su.motor);
  const double b = motor.b();
  CHECK_NEAR(b, 1312.5, 1e-9);  // 3 np psi_f / (2 J) with the PROPOSED motor
  // the observer-accuracy windows of docs/chapters/ch13.md ("Numbers and what the tests
  // assert"), closed [t0, t1] over the recorded samples (every 50 us); "before the load" is
  // [t0, t_load): its last sample is t_load - Ts = 0.09995 s (a(t) jumps at t_load)
  const double pre = su.t_load - 0.5 * su.gains.Ts;
  // the worst value over 1000/500/1500 rpm (and both methods where both have the observer)
  double w_z2_pre = 0.0, w_z2_end = 0.0, w_z12_30 = 0.0, w_z12_50 = 0.0, w_z12_120 = 0.0,
         w_z12_rel = 0.0, w_eq_ratio = 0.0;
  double w_z2_after[2] = {0.0, 0.0};  // relative to the double-pole bound at 5 ms, 20 ms

  for (double rpm : {1000.0, 500.0, 1500.0}) {
    const ch13::Trace s = ch13::run(su, ch13::Method::speed_esoc, rpm);
    const ch13::Trace c = ch13::run(su, ch13::Method::current_esoc, rpm);
    CHECK(s.log.rows() == 3001);
    for (const ch13::Trace* tr : {&s, &c}) {
      // limits at every sample: current magnitude <= i_max, voltage magnitude <= V_dc/sqrt(3),
      // |iq*| <= i_max
      double imax = 0.0, umax = 0.0, iref = 0.0;
      for (std::size_t k = 0; k < tr->log.rows(); ++k) {
        imax = std::max(imax, std::hypot(tr->log.column("id")[k], tr->log.column("iq")[k]));
        umax = std::max(umax, tr->log.column("u_norm")[k]);
        iref = std::max(iref, std::abs(tr->log.column("iq_ref")[k]));
      }
      CHECK(imax <= su.motor.i_max);
      CHECK(umax <= motor.voltage_limit() * (1.0 + 1e-12));
      CHECK(iref <= su.motor.i_max);
      CHECK(umax > 0.99 * motor.voltage_limit());  // the voltage limit does act at start-up
      // offset-free: speed at the reference 50 ms after the load (ESO integral action)
      CHECK(std::abs(tr->log.column("w_rpm").back() - rpm) < 0.01);
      // ESO (13.8) -> a(t) of (13.7), |a| ~ 65-200 rad/s^2 before the load: within 2 rad/s^2
      // over [60 ms, t_load)
      const double z2_pre = max_dev(*tr, "z2", "a", 0.06, pre);
      w_z2_pre = std::max(w_z2_pre, z2_pre);
      CHECK(z2_pre < 2.0);
      // after the load jump of a by -TL/J the ESO error decays like the double pole p:
      // |e(t_L + s)| = (TL/J)(1 + p s) e^{-p s} for a pure step (10 % allowed for the
      // simultaneous change of b (iq - iq*))
      for (int j = 0; j < 2; ++j) {
        const double s_after = j == 0 ? 0.005 : 0.02, p = su.gains.p;
        const double pole = su.TL / su.motor.J * (1.0 + p * s_after) * std::exp(-p * s_after);
        const double dev = max_dev(*tr, "z2", "a", su.t_load + s_after, su.T_sim);
        w_z2_after[j] = std::max(w_z2_after[j], dev / pole);
        CHECK(dev < 1.1 * pole);
      }
      const double z2_end = std::abs(tr->log.column("z2").back() - tr->log.column("a").back());
      w_z2_end = std::max(w_z2_end, z2_end);
      CHECK(z2_end < 0.5);
    }
    // ESO (13.11) -> a_q(t) of (13.10) (current ESOC): |a_q| ~ 2e4-6e4 A/s
    // (windows: [30 ms, t_load), [50 ms, t_load), [120 ms, 150 ms], and [t_load, 150 ms]
    // relative to max |a_q| there; right after the load step the error is larger)
    const double z12_30 = max_dev(c, "z12", "aq", 0.03, pre);
    const double z12_50 = max_dev(c, "z12", "aq", 0.05, pre);
    const double z12_120 = max_dev(c, "z12", "aq", 0.12, su.T_sim);
    const double z12_rel = max_dev(c, "z12", "aq", su.t_load, su.T_sim) /
                           max_abs(c, "aq", su.t_load, su.T_sim);
    w_z12_30 = std::max(w_z12_30, z12_30);
    w_z12_50 = std::max(w_z12_50, z12_50);
    w_z12_120 = std::max(w_z12_120, z12_120);
    w_z12_rel = std::max(w_z12_rel, z12_rel);
    CHECK(z12_30 < 10.0);
    CHECK(z12_50 < 0.1);
    CHECK(z12_120 < 2.0);
    CHECK(z12_rel < 0.1);
    // the current ESO makes iq follow iq* much more closely at constant speed (book l.4966:
    // "it takes a shorter settling time for the q-axis current to track its reference")
    const double eq_s = max_dev(s, "iq", "iq_ref", 0.05, pre);
    const double eq_c = max_dev(c, "iq", "iq_ref", 0.05, pre);
    w_eq_ratio = std::max(w_eq_ratio, eq_c / eq_s);
    std::printf("rpm %4.0f: |iq - iq*| at constant speed: speed ESOC %.3e A, current ESOC %.3e A\n",
                rpm, eq_s, eq_c);
    CHECK(eq_c < 0.05 * eq_s);

    const ch13::Metrics ms = ch13::metrics(s), mc = ch13::metrics(c);
    std::printf("rpm %4.0f: load dip speed ESOC %.3f rpm, current ESOC %.3f rpm; overshoot %.3f / "
                "%.3f rpm\n", rpm, ms.load_dip_rpm, mc.load_dip_rpm, ms.overshoot_rpm,
                mc.overshoot_rpm);
    // the book's ordering (experiment at 1000 rpm: 20 rpm speed ESOC vs 13.25 rpm current
    // ESOC; "the proposed method can reduce the overshoot"), reproduced with the PROPOSED
    // q-axis PI of the speed ESOC (kp = 15, ki = 3000; the book prints no PI gains): the current
    // ESOC's dip is the smaller at every speed, its overshoot at 1000 and 1500 rpm (at 500 rpm
    // the speed ESOC's is smaller: 4.5 vs 5.2 rpm, docs/chapters/ch13.md)
    CHECK(mc.load_dip_rpm < ms.load_dip_rpm);
    if (rpm != 500.0) CHECK(mc.overshoot_rpm < ms.overshoot_rpm);
    // and the dip is close to the TL step's first-order estimate: the ESO (p = 330) lags a jump
    // of TL/J; both dips lie in [10, 20] rpm
    CHECK(ms.load_dip_rpm > 10.0 && ms.load_dip_rpm < 20.0);

    // axis ranges of the book's figures (tick labels around the captions)
    if (rpm == 1000.0) {
      // Fig. 13.4(a)/(b): iq, iq* in [0, 12] A over [0, 0.15] s (lower end: start-up dip of
      // iq* after the overshoot, allowed to -0.5 A as in panels (e)/(f))
      CHECK_AXIS_RANGE("Fig. 13.4(a)", sub(s, {"iq", "iq_ref"}, 0.0, 0.15), -0.5, 12.0, "iq", "iq_ref");
      CHECK_AXIS_RANGE("Fig. 13.4(b)", sub(c, {"iq", "iq_ref"}, 0.0, 0.15), -0.5, 12.0, "iq", "iq_ref");
      // Fig. 13.4(c)/(d): start-up windows [0, 0.01] s and [0, 0.004] s, [0, 12] A
      CHECK_AXIS_RANGE("Fig. 13.4(c)", sub(s, {"iq", "iq_ref"}, 0.0, 0.01), 0.0, 12.0, "iq", "iq_ref");
      CHECK_AXIS_RANGE("Fig. 13.4(d)", sub(c, {"iq", "iq_ref"}, 0.0, 0.004), 0.0, 12.0, "iq", "iq_ref");
      // Fig. 13.4(e)/(f): [0.099, 0.103] s, [-0.5, 3] A
      CHECK_AXIS_RANGE("Fig. 13.4(e)", sub(s, {"iq", "iq_ref"}, 0.099, 0.103), -0.5, 3.0, "iq", "iq_ref");
      CHECK_AXIS_RANGE("Fig. 13.4(f)", sub(c, {"iq", "iq_ref"}, 0.099, 0.103), -0.5, 3.0, "iq", "iq_ref");
      // Fig. 13.5(a): speed <= 1010 rpm over [0, 0.12] s (lower end 950 cuts the start-up)
      CHECK_AXIS_RANGE("Fig. 13.5(a) upper", sub(s, {"w_rpm"}, 0.0, 0.12), 0.0, 1010.0, "w_rpm");
      CHECK_AXIS_RANGE("Fig. 13.5(a) upper", sub(c, {"w_rpm"}, 0.0, 0.12), 0.0, 1010.0, "w_rpm");
      // Fig. 13.5(c): [0.098, 0.105] s, [970, 1010] rpm
      CHECK_AXIS_RANGE("Fig. 13.5(c)", sub(s, {"w_rpm"}, 0.098, 0.105), 970.0, 1010.0, "w_rpm");
      CHECK_AXIS_RANGE("Fig. 13.5(c)", sub(c, {"w_rpm"}, 0.098, 0.105), 970.0, 1010.0, "w_rpm");
      // Fig. 13.6(a): -a/b, -z2/b within the panel's [0, 20] A over [0, 0.15] s, except a dip of
      // -a/b to -0.8 A at the end of the start-up (allowed to -1, docs/chapters/ch13.md)
      CHECK_AXIS_RANGE("Fig. 13.6(a)", sub(c, {"a", "z2"}, 0.0, 0.15, -1.0 / b), -1.0, 20.0, "a", "z2");
      // Fig. 13.6(e): -a/b, -z2/b (current units, the book's sign) in [-1, 3] over [0.099, 0.103]
      CHECK_AXIS_RANGE("Fig. 13.6(e)", sub(c, {"a", "z2"}, 0.099, 0.103, -1.0 / b), -1.0, 3.0, "a", "z2");
      // Fig. 13.6(f): -aq, -z12 in [4.0e4, 4.5e4] A/s over [0.099, 0.106]
      CHECK_AXIS_RANGE("Fig. 13.6(f)", sub(c, {"aq", "z12"}, 0.099, 0.106, -1.0), 4.0e4, 4.5e4, "aq", "z12");
    }
  }
  // the numbers docs/chapters/ch13.md states for these windows (worst over the speeds)
  std::printf("observer accuracy (worst over 1000/500/1500 rpm): |z2 - a| %.3g rad/s^2 in "
              "[0.06, t_load), %.3g x / %.3g x the double-pole bound after t_load + 5 ms / "
              "+ 20 ms, %.3g at 0.15 s; |z12 - aq| %.3g A/s in [0.03, t_load), %.3g in "
              "[0.05, t_load), %.3g in [0.12, 0.15], %.3g of max |aq| in [t_load, 0.15]; "
              "|iq - iq*| current/speed ESOC %.3g in [0.05, t_load)\n",
              w_z2_pre, w_z2_after[0], w_z2_after[1], w_z2_end, w_z12_30, w_z12_50, w_z12_120,
              w_z12_rel, w_eq_ratio);

  // experiment scenarios (Figs. 13.8-13.10): resistive load T = c_r ω from 1 s
  {
    const double lo[3] = {970.0, 490.0, 1470.0}, hi[3] = {1010.0, 505.0, 1520.0};
    const double t0[3] = {1.0, 1.0, 0.5}, t1[3] = {2.0, 2.0, 2.5};
    const double rpms[3] = {1000.0, 500.0, 1500.0};
    double dip[3][2] = {};
    for (int i = 0; i < 3; ++i)
      for (ch13::Method m : {ch13::Method::speed_esoc, ch13::Method::current_esoc}) {
        const ch13::Trace tr = ch13::run(su, m, rpms[i], true);
        CHECK_AXIS_RANGE(std::string("Figs. 13.8(c)/13.9(b)/13.10(b) ") + ch13::name(m),
                         sub(tr, {"w_rpm"}, t0[i], t1[i]), lo[i], hi[i], "w_rpm");
        if (rpms[i] == 1000.0)
          CHECK_AXIS_RANGE("Fig. 13.8(a)", sub(tr, {"iq", "iq_ref"}, 0.0, 0.5), -5.0, 15.0, "iq", "iq_ref");
        // resistive load: the dip scales with the speed (T = c_r ω)
        const ch13::Metrics mt = ch13::metrics(tr);
        CHECK(mt.load_dip_rpm > 0.5 * 14.0 * rpms[i] / 1000.0 &&
              mt.load_dip_rpm < 1.5 * 14.0 * rpms[i] / 1000.0);
        dip[i][m == ch13::Method::speed_esoc ? 0 : 1] = mt.load_dip_rpm;
      }
    std::printf("experiment 1000 rpm: load dip speed ESOC %.2f rpm (book 20), current ESOC %.2f "
                "rpm (book 13.25)\n", dip[0][0], dip[0][1]);
    // the book's ordering (l.4969-4970) at every speed
    for (int i = 0; i < 3; ++i) CHECK(dip[i][1] < dip[i][0]);
  }

  // sensitivity to the unpublished q-axis PI of the speed ESOC (docs/chapters/ch13.md):
  //  - strong PI (kp = 25, ki = 5000, the d axis's): both current loops follow iq* almost
  //    equally well during the load transient; the dips agree within 3 % (simulation and
  //    experiment scenario) and the book's ordering is lost;
  //  - weak PI (kp = 10, ki = 2000): the ordering holds, but the speed ESOC's start-up
  //    overshoot leaves Fig. 13.5(a)'s axis (1010 rpm), which is why it is not the default.
  {
    ch13::Setup strong = su;
    strong.gains.kp_q = 25.0;
    strong.gains.ki_q = 5000.0;
    for (bool experiment : {false, true}) {
      const ch13::Metrics ms =
          ch13::metrics(ch13::run(strong, ch13::Method::speed_esoc, 1000.0, experiment));
      const ch13::Metrics mc =
          ch13::metrics(ch13::run(strong, ch13::Method::current_esoc, 1000.0, experiment));
      std::printf("strong q-axis PI (25, 5000), %s: load dip speed ESOC %.2f rpm, current ESOC "
                  "%.2f rpm; overshoot %.2f / %.2f rpm\n", experiment ? "experiment" : "simulation",
                  ms.load_dip_rpm, mc.load_dip_rpm, ms.overshoot_rpm, mc.overshoot_rpm);
      CHECK(std::abs(mc.load_dip_rpm - ms.load_dip_rpm) < 0.03 * ms.load_dip_rpm);
    }
    ch13::Setup weak = su;
    weak.gains.kp_q = 10.0;
    weak.gains.ki_q = 2000.0;
    const ch13::Trace ts = ch13::run(weak, ch13::Method::speed_esoc, 1000.0);
    const ch13::Metrics ms = ch13::metrics(ts);
    const ch13::Metrics mc = ch13::metrics(ch13::run(weak, ch13::Method::current_esoc, 1000.0));
    std::printf("weak q-axis PI (10, 2000): load dip speed ESOC %.2f rpm, current ESOC %.2f rpm; "
                "overshoot %.2f / %.2f rpm\n", ms.load_dip_rpm, mc.load_dip_rpm,
                ms.overshoot_rpm, mc.overshoot_rpm);
    CHECK(mc.load_dip_rpm < ms.load_dip_rpm);
    CHECK(mc.overshoot_rpm < ms.overshoot_rpm);
    CHECK(max_abs(ts, "w_rpm", 0.0, 0.12) > 1010.0);
  }

  // update() allocates nothing (both loops, with the ESOs stepping and the limits acting)
  {
    auto ls = dobc::make_speed_esoc(motor, su.gains);
    auto lc = dobc::make_current_esoc(motor, su.gains);
    // started with the sample time: the components are checked against it, and the
    // decimated speed loop counts a dt of two samples (after a rejected one) as two
    ls.start(0.0, Eigen::Vector2d::Zero(), su.gains.Ts);
    lc.start(0.0, Eigen::Vector2d::Zero(), su.gains.Ts);
    dobc::plants::Pmsm::Output y(0.0, 0.0, 0.0);
    const double r = dobc::plants::rpm_to_rad_s(1000.0);
    const long n0 = dobc_test::alloc_count().load();
    double acc = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double t = k * su.gains.Ts;
      y(1) = 0.01 * k;
      y(2) = 0.5 * k;
      acc += ls.update(t, y, r)(1) + lc.update(t, y, r)(1);
    }
    const long n_alloc = dobc_test::alloc_count().load() - n0;
    if (n_alloc != 0) std::printf("update(): %ld allocations\n", n_alloc);
    CHECK(n_alloc == 0);
    CHECK(std::isfinite(acc));
    // a non-finite measurement is rejected and the applied input held
    const Eigen::Vector2d u_before = lc.applied();
    y(2) = std::numeric_limits<double>::quiet_NaN();
    lc.update(200 * su.gains.Ts, y, r);
    CHECK(lc.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK((lc.applied() - u_before).norm() == 0.0);
    y(2) = 100.0;
    lc.update(201 * su.gains.Ts, y, r);
    CHECK(lc.status() == dobc::StepStatus::ok);
  }

  // the continuous form of the composition (OnChannel, Clamped, DqCurrentLoop, Cascade) gives
  // the sampled command from the controller state at a sample where both loops have just run
  {
    auto ls = dobc::make_speed_esoc(motor, su.gains);
    auto lc = dobc::make_current_esoc(motor, su.gains);
    const double r = dobc::plants::rpm_to_rad_s(1000.0);
    dobc::plants::Pmsm::Output y(0.0, 0.0, 0.0);
    double t = 0.0;
    for (int k = 0; k <= 10; ++k) {
      t = k * su.gains.Ts;
      y << 0.02 * std::sin(0.3 * k), 0.05 * k, 2.0 * k;
      ls.update(t, y, r);
      lc.update(t, y, r);
    }
    const Eigen::Vector2d us = ls.controller().output(t, ls.controller().state(), y, r);
    const Eigen::Vector2d uc = lc.controller().output(t, lc.controller().state(), y, r);
    CHECK((us - ls.command()).norm() < 1e-9 * (1.0 + ls.command().norm()));
    CHECK((uc - lc.command()).norm() < 1e-9 * (1.0 + lc.command().norm()));
    CHECK(ls.controller().state().size() == 4);  // [z1 z2 | eta_d | eta_q]
    CHECK(lc.controller().state().size() == 5);  // [z1 z2 | eta_d | z11 z12]
  }

  // named errors
  {
    auto bad = [](auto f) {
      dobc::plants::PmsmParams p;
      f(p);
      return p;
    };
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.L = 0.0; })), "L");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.L = -1e-3; })), "L");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.J = 0.0; })), "J");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.i_max = 0.0; })), "i_max");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.i_max = -5.0; })), "i_max");
    CHECK_THROWS_NAMING(
        dobc::plants::Pmsm(bad([](auto& p) { p.Rs = std::numeric_limits<double>::quiet_NaN(); })), "Rs");
    CHECK_THROWS_NAMING(
        dobc::plants::Pmsm(bad([](auto& p) { p.psi_f = std::numeric_limits<double>::infinity(); })), "psi_f");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.np = 0.0; })), "np");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.V_dc = 0.0; })), "V_dc");
    CHECK_THROWS_NAMING(dobc::plants::Pmsm(bad([](auto& p) { p.B = -1.0; })), "B");
    dobc::PmsmEsocGains g;
    g.kq = 0.0;
    CHECK_THROWS_NAMING(dobc::make_current_esoc(motor, g), "kq");
    g = dobc::PmsmEsocGains{};
    g.pq = -1.0;
    CHECK_THROWS_NAMING(dobc::make_current_esoc(motor, g), "pq");
    g = dobc::PmsmEsocGains{};
    g.p = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_NAMING(dobc::make_speed_esoc(motor, g), "p");
    g = dobc::PmsmEsocGains{};
    g.speed_divider = 0;
    CHECK_THROWS_NAMING(dobc::make_speed_esoc(motor, g), "speed_divider");
    g = dobc::PmsmEsocGains{};
    g.Ts = 0.0;
    CHECK_THROWS_NAMING(dobc::make_speed_esoc(motor, g), "Ts");
    CHECK_THROWS_NAMING(dobc::magnitude_limit(0.0), "umax");
  }
  // the magnitude limit keeps the direction and scales to umax
  {
    const auto lim = dobc::magnitude_limit(5.0);
    Eigen::Vector2d out;
    const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
    lim.apply(Eigen::Vector2d(6.0, 8.0), zero, 0.0, out);
    CHECK_NEAR(out(0), 3.0, 1e-14);
    CHECK_NEAR(out(1), 4.0, 1e-14);
    lim.apply(Eigen::Vector2d(3.0, -4.0), zero, 0.0, out);
    CHECK(out(0) == 3.0 && out(1) == -4.0);
  }
  return dobc_test::report("test_ch13");
}
