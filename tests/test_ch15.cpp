// Chapter 15 end to end (bank-to-turn missile (15.1)-(15.6), DOBRC (15.17) with the state DO
// (15.12)-(15.13) and the output estimate (15.10), against LQR): the numbers behind Figures
// 15.2-15.6, from the same scenario code as examples/ch15_btt_missile.cpp.
//  - gains at the FITTED nominal point: Kx against SciPy, the closed-loop polynomial, Kdx and
//    Kdy equal the printed (15.29)-(15.30) to their printed digits; Kdx Bn + I + Kdy Dn = 0 to
//    1e-12 at every point of the PROPOSED table (15.31); the named error for a singular M;
//  - the plant: (15.3)-(15.6) entry by entry, the table (15.31) and its breakpoints, errors;
//  - OutputDo (15.10): exact, the observer conformance suite;
//  - constant external disturbances: DOBRC's overload errors return to zero (< 1e-6 of the
//    command), LQR keeps the offset its closed loop predicts; parameter variation: DOBRC in a
//    band of 0.5 % of the command, LQR drifts (its offset at 25 s near the quasi-static one
//    of the frozen end point);
//  - |delta| <= 21 deg at every sample with the limit active, the observers told the applied
//    input; |beta| < 5 deg;
//  - nominal recovery (no disturbance, nominal plant): d_hat_y = 0 exactly, DOBRC = LQR to 1e-9
//    in the simulator (make_linear_dobrc's state DO uses LinearDoHold::zoh_model; what is left
//    is the plant's RK4 error); LinearDo's default first-order hold of x would give an O(Ts^2)
//    difference instead (shown on the exact sampled plant, no integrator), and the library's
//    zoh_model observer equals an independent z-form implementation of it;
//  - the book's axis ranges; update() allocation-free; the controller contract.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../examples/scenarios/ch15.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/lti/c2d.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"
#include "support/controller_contract.hpp"

namespace {
double max_diff(const ch15::Trace& a, const ch15::Trace& b, const char* col) {
  double m = 0.0;
  const std::size_t n = std::min(a.log.rows(), b.log.rows());
  for (std::size_t k = 0; k < n; ++k)
    m = std::max(m, std::abs(a.log.column(col)[k] - b.log.column(col)[k]));
  return m;
}
}  // namespace

int main() {
  namespace pl = dobc::plants;
  using Eigen::MatrixXd;
  const ch15::Setup su;
  const dobc::LinearDobrcGains g = ch15::design_gains(su.nominal);
  const pl::BttLinearModel mn = pl::btt_linear_model(su.nominal);

  // ---- gains at the FITTED nominal point (parameters.md item b) ---------------------------
  {
    // LQR (15.15) against SciPy (scripts/design_reference.py, as in test_design_compensation)
    CHECK_REL(g.Kx(0, 0), 0.1995982871947857, 1e-9);
    CHECK_REL(g.Kx(0, 1), -0.46070736786601124, 1e-9);
    CHECK_REL(g.Kx(0, 2), 0.08097077493784635, 1e-9);
    CHECK_REL(g.Kx(0, 3), 0.14126200031424183, 1e-9);
    CHECK_REL(g.Kx(1, 0), 0.0046893125557611, 1e-9);
    CHECK_REL(g.Kx(1, 1), -0.04047442635685096, 1e-9);
    CHECK_REL(g.Kx(1, 2), 0.02630067611172864, 1e-9);
    CHECK_REL(g.Kx(1, 3), 0.12853443674663223, 1e-9);
    // closed loop s^4 + 47.52 s^3 + 765.0 s^2 + 7473.6 s + 20652 (parameters.md item b)
    const Eigen::Matrix4d Acl = mn.A + mn.Bu * Eigen::Matrix<double, 2, 4>(g.Kx);
    const Eigen::VectorXd c = dobc::characteristic_polynomial(Acl);
    CHECK_NEAR(c(1), 47.52, 0.005);
    CHECK_NEAR(c(2), 765.0, 0.05);
    CHECK_NEAR(c(3), 7473.6, 0.05);
    CHECK_NEAR(c(4), 20652.0, 0.5);
    // (15.29)-(15.30), to their printed digits
    MatrixXd Kdx_book(2, 4), Kdy_book(2, 2);
    Kdx_book << 0.0055, 0.1883, 0.0033, 0.1252, -0.0004, -0.0407, 0.0065, 0.0364;
    Kdy_book << -1.232, 0.1475, -0.0964, -0.1695;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) CHECK_NEAR(g.Kdx(i, j), Kdx_book(i, j), 0.5e-4);
      CHECK_NEAR(g.Kdy(i, 0), Kdy_book(i, 0), i == 0 ? 0.5e-3 : 0.5e-4);
      CHECK_NEAR(g.Kdy(i, 1), Kdy_book(i, 1), 0.5e-4);
    }
    CHECK((g.N + g.Kdy).cwiseAbs().maxCoeff() == 0.0);  // N = -Kdy (M^-1 (-I))
  }
  // Kdx Bn + I + Kdy Dn = 0 at every point of the PROPOSED table (each point's own LQR and
  // gains), and the defining property: zero steady-state output for constant d_x, d_y
  {
    const pl::BttSchedule sch = pl::btt_proposed_schedule(su.nominal);
    double worst = 0.0, worst_ss = 0.0;
    for (const pl::BttAero& p : sch.values()) {
      const dobc::LinearDobrcGains gj = ch15::design_gains(p);
      const pl::BttLinearModel m = pl::btt_linear_model(p);
      worst = std::max(worst, (gj.Kdx * m.Bu + MatrixXd::Identity(2, 2) + gj.Kdy * m.Du)
                                  .cwiseAbs()
                                  .maxCoeff());
      const ch15::V4 dx(0.7, -0.2, 0.4, 0.1);
      const ch15::V2 dy(0.3, -0.5);
      const Eigen::Matrix<double, 2, 4> Kx = gj.Kx;
      const ch15::V2 v = gj.Kdx * dx + gj.Kdy * dy;
      const ch15::V4 xs = -(m.A + m.Bu * Kx).partialPivLu().solve(m.Bu * v + dx);
      worst_ss = std::max(worst_ss, ((m.C + m.Du * Kx) * xs + m.Du * v + dy).cwiseAbs().maxCoeff());
    }
    std::printf("identity Kdx Bn + I + Kdy Dn over the table: %.3e; steady output %.3e\n", worst,
                worst_ss);
    CHECK(worst < 1e-12);
    CHECK(worst_ss < 1e-12);
  }
  // Remark 15.3: matched case B_ld = B_n, D_n = D_ld = 0 -> K_dx = -I, K_dy = 0
  {
    const dobc::design::OutputCompensationGains gm = dobc::design::output_compensation_gains(
        mn.A, mn.Bu, mn.Bu, mn.C, MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 2), g.Kx);
    CHECK((gm.Kdx + MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(gm.Kdy.cwiseAbs().maxCoeff() == 0.0);
  }
  // singular M: no output the inputs can hold (C = 0, Du = 0) -> the named error
  {
    const MatrixXd Kx = g.Kx;
    CHECK_THROWS_NAMING(dobc::linear_dobrc_gains(mn.A, mn.Bu, MatrixXd::Zero(2, 4),
                                                 MatrixXd::Zero(2, 2), Kx),
                        "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du");
    CHECK_THROWS_NAMING(dobc::linear_dobrc_gains(mn.A, mn.Bu, MatrixXd::Zero(2, 4),
                                                 MatrixXd::Zero(2, 2), Kx),
                        "singular");
    CHECK_THROWS_NAMING(dobc::linear_dobrc_gains(mn.A, mn.Bu, mn.C, mn.Du, MatrixXd(-Kx)),
                        "A + Bu*Kx");
    CHECK_THROWS_NAMING(dobc::linear_dobrc_gains(mn.A, mn.Bu, mn.C, MatrixXd::Zero(2, 3), Kx),
                        "Du");
    const ch15::Setup s2;
    const Eigen::Matrix4d Lneg = -Eigen::Matrix4d::Identity(), Lpos = Eigen::Matrix4d::Identity();
    auto build = [&](const Eigen::Matrix4d& L, double Ts) {
      return dobc::make_linear_dobrc<4, 2, 2>(mn.A, mn.Bu, mn.C, mn.Du, g, L, Ts);
    };
    CHECK_THROWS_NAMING(build(Lneg, s2.Ts), "L");
    CHECK_THROWS_NAMING(build(Lpos, 0.0), "Ts");
  }

  // ---- the plant ----------------------------------------------------------------------
  {
    pl::BttAero p = su.nominal;
    p.e1 = 0.05;
    p.e2 = 0.07;
    const pl::BttLinearModel m = pl::btt_linear_model(p);
    const double w = p.wx / 57.3, k = p.vt / (57.3 * p.g);
    CHECK_NEAR(m.A(0, 0), -p.a1 - p.e1, 1e-15);
    CHECK_NEAR(m.A(0, 1), p.e1 * p.a4 - p.a2, 1e-12);
    CHECK_NEAR(m.A(0, 2), p.rz * w, 1e-15);
    CHECK_NEAR(m.A(0, 3), p.e1 * w, 1e-15);
    CHECK_NEAR(m.A(1, 3), -w, 1e-15);
    CHECK_NEAR(m.A(2, 0), p.ry * w, 1e-15);
    CHECK_NEAR(m.A(2, 1), -p.e2 * w, 1e-15);
    CHECK_NEAR(m.A(2, 3), p.e2 * p.b4 - p.b2, 1e-12);
    CHECK_NEAR(m.A(3, 1), w, 1e-15);
    CHECK_NEAR(m.Bu(0, 0), -p.e1 * p.a5 - p.a3, 1e-12);
    CHECK_NEAR(m.Bu(2, 1), p.e2 * p.b5 - p.b3, 1e-12);
    CHECK_NEAR(m.C(0, 3), -p.b4 * k, 1e-15);
    CHECK_NEAR(m.C(1, 1), p.a4 * k, 1e-15);
    CHECK_NEAR(m.Du(0, 1), -p.b5 * k, 1e-15);
    CHECK_NEAR(m.Du(1, 0), p.a5 * k, 1e-15);
    // the plant in the concept: derivative and output
    const pl::BttMissile plant;
    const ch15::V4 x(1.0, -2.0, 0.5, 0.25);
    const ch15::V2 u(-3.0, 1.5);
    ch15::V6 d;
    d << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
    CHECK((plant.derivative(0.0, x, u, d) - (mn.A * x + mn.Bu * u + d.head<4>())).norm() < 1e-12);
    CHECK((plant.output(0.0, x, u, d) - (mn.C * x + mn.Du * u + d.tail<2>())).norm() < 1e-12);
    CHECK(std::isinf(plant.next_breakpoint(0.0)));  // constant: no breakpoint
    // the PROPOSED table (15.31): breakpoints at the operating times, interpolation, holds
    const pl::BttSchedule sch = pl::btt_proposed_schedule(su.nominal);
    const pl::BttMissile pv(sch);
    CHECK(pv.next_breakpoint(-1.0) == 0.0);
    CHECK(pv.next_breakpoint(0.0) == 4.0);
    CHECK(pv.next_breakpoint(3.999) == 4.0);
    CHECK(pv.next_breakpoint(4.0) == 8.0);
    CHECK(pv.next_breakpoint(20.0) == 25.0);
    CHECK(std::isinf(pv.next_breakpoint(25.0)));
    CHECK(sch.at(-5.0).a2 == su.nominal.a2);  // held before t_1
    CHECK_NEAR(sch.at(2.0).a2, su.nominal.a2 * (1.0 + 0.4 / 12.0), 1e-10);
    CHECK_NEAR(sch.at(22.5).a3, su.nominal.a3 * (1.0 + 0.4 * 5.5 / 6.0), 1e-10);
    CHECK_NEAR(sch.at(25.0).b5, su.nominal.b5 * 1.2, 1e-12);
    CHECK_NEAR(sch.at(40.0).b3, su.nominal.b3 * 1.4, 1e-10);  // held after t_7
    CHECK(sch.at(10.0).vt == su.nominal.vt && sch.at(10.0).wx == su.nominal.wx);
    // errors
    std::array<double, 7> tb{{0.0, 4.0, 4.0, 12.0, 16.0, 20.0, 25.0}};
    CHECK_THROWS_NAMING(pl::BttSchedule(tb, sch.values()), "times");
    pl::BttAero bad = su.nominal;
    bad.vt = -1.0;
    CHECK_THROWS_NAMING(pl::btt_linear_model(bad), "vt");
    bad = su.nominal;
    bad.a3 = std::nan("");
    CHECK_THROWS_NAMING(pl::BttMissile(pl::BttSchedule(bad)), "a3");
  }

  // ---- OutputDo (15.10) ----------------------------------------------------------------
  {
    dobc::OutputDo<4, 2, 2> o(mn.C, mn.Du);
    ch15::V6 m;
    m << 1.0, -2.0, 0.5, 0.25, 3.0, -1.0;
    const ch15::V2 u(-3.0, 1.5);
    CHECK(o.step(1e-3, u, m) == dobc::StepStatus::ok);
    const ch15::V2 ref = m.tail<2>() - mn.C * m.head<4>() - mn.Du * u;
    CHECK((o.disturbance_estimate() - ref).norm() < 1e-14);
    dobc_test::check_observer_conformance("OutputDo", o, 1e-3, u, m);
    dobc_test::check_snapshot("OutputDo", o, 1e-3, [](int k) { return ch15::V2(0.1 * k, 1.0); },
                              [&](int k) {
                                ch15::V6 v = m;
                                v(4) += 0.01 * k;
                                return v;
                              },
                              10);
    CHECK_THROWS_NAMING((dobc::OutputDo<4, 2, 2>(MatrixXd::Zero(2, 3), mn.Du)), "C");
    CHECK_THROWS_NAMING((dobc::OutputDo<4, 2, 2>(mn.C, MatrixXd::Constant(2, 2, NAN))), "D");
  }

  // ---- Figures 15.2-15.4: constant external disturbances --------------------------------
  {
    const ch15::Trace d = ch15::run(su, ch15::Method::dobrc, ch15::Case::external, g);
    const ch15::Trace l = ch15::run(su, ch15::Method::lqr, ch15::Case::external, g);
    CHECK(d.ok && l.ok && d.rejected == 0 && l.rejected == 0);
    // the book's axis ranges (tick labels around the captions)
    CHECK_AXIS_RANGE("Fig. 15.2(a) nz", d.log, -2.0, 2.0, "nz", "rz");
    CHECK_AXIS_RANGE("Fig. 15.2(a) nz", l.log, -2.0, 2.0, "nz");
    CHECK_AXIS_RANGE("Fig. 15.2(b) ny", d.log, -2.0, 12.0, "ny", "ry");
    CHECK_AXIS_RANGE("Fig. 15.2(b) ny", l.log, -2.0, 12.0, "ny");
    CHECK_AXIS_RANGE("Fig. 15.3(a) delta_z", d.log, -6.0, 2.0, "dz");
    CHECK_AXIS_RANGE("Fig. 15.3(a) delta_z", l.log, -6.0, 2.0, "dz");
    CHECK_AXIS_RANGE("Fig. 15.3(b) delta_y", d.log, -1.0, 2.0, "dy");
    CHECK_AXIS_RANGE("Fig. 15.3(b) delta_y", l.log, -1.0, 2.0, "dy");
    CHECK_AXIS_RANGE("Fig. 15.4(a) omega_z", d.log, -4.0, 12.0, "wz");
    CHECK_AXIS_RANGE("Fig. 15.4(a) omega_z", l.log, -4.0, 12.0, "wz");
    CHECK_AXIS_RANGE("Fig. 15.4(b) alpha", d.log, -2.0, 6.0, "alpha");
    CHECK_AXIS_RANGE("Fig. 15.4(b) alpha", l.log, -2.0, 6.0, "alpha");
    CHECK_AXIS_RANGE("Fig. 15.4(c) omega_y", d.log, -40.0, 10.0, "wy");
    CHECK_AXIS_RANGE("Fig. 15.4(c) omega_y", l.log, -40.0, 10.0, "wy");
    CHECK_AXIS_RANGE("Fig. 15.4(d) beta", d.log, -2.0, 2.0, "beta");
    CHECK_AXIS_RANGE("Fig. 15.4(d) beta", l.log, -2.0, 2.0, "beta");
    // |beta| < 5 deg, |delta| <= 21 deg
    CHECK(ch15::max_abs(d, "beta") < 5.0 && ch15::max_abs(l, "beta") < 5.0);
    CHECK(ch15::max_abs(d, "dz") <= 21.0 && ch15::max_abs(d, "dy") <= 21.0);
  }
  // steady state of the same scenario (run to 10 s): DOBRC offset-free, LQR as predicted
  {
    const ch15::Trace d = ch15::run(su, ch15::Method::dobrc, ch15::Case::external, g, 10.0);
    const ch15::Trace l = ch15::run(su, ch15::Method::lqr, ch15::Case::external, g, 10.0);
    const double ez = std::abs(ch15::last(d, "nz")), ey = std::abs(ch15::last(d, "ny") - su.ny_cmd);
    std::printf("external, t = 10 s: DOBRC |nz| = %.3e, |ny - r| = %.3e\n", ez, ey);
    CHECK(ez < 1e-6 * su.ny_cmd && ey < 1e-6 * su.ny_cmd);
    // the estimates converge to the lumped disturbances (nominal plant: the external ones)
    for (int i = 0; i < 6; ++i)
      CHECK_NEAR(d.log.column("dhat" + std::to_string(i + 1)).back(), su.dist(i), 1e-9);
    const ch15::V2 ys = ch15::lqr_steady_output(g, su.nominal, su.dist.head<4>(),
                                                su.dist.tail<2>(), ch15::V2(0.0, su.ny_cmd));
    std::printf("external: LQR nz = %.6f (predicted %.6f), ny = %.6f (predicted %.6f)\n",
                ch15::last(l, "nz"), ys(0), ch15::last(l, "ny"), ys(1));
    CHECK_NEAR(ch15::last(l, "nz"), ys(0), 1e-6);
    CHECK_NEAR(ch15::last(l, "ny"), ys(1), 1e-6);
    CHECK(std::abs(ys(0)) > 0.1 && std::abs(ys(1) - su.ny_cmd) > 0.1);  // a real offset
  }

  // ---- Figures 15.5-15.6: parameter variation (PROPOSED table) -----------------------------
  {
    const ch15::Trace d = ch15::run(su, ch15::Method::dobrc, ch15::Case::variation, g);
    const ch15::Trace l = ch15::run(su, ch15::Method::lqr, ch15::Case::variation, g);
    CHECK(d.ok && l.ok);
    const double band = 0.005 * su.ny_cmd;
    const double dz = ch15::max_abs_error(d, "nz", "rz", 3.0), dy = ch15::max_abs_error(d, "ny", "ry", 3.0);
    const double lz = std::abs(ch15::last(l, "nz")), ly = std::abs(ch15::last(l, "ny") - su.ny_cmd);
    std::printf("variation, t in [3, 25] s: DOBRC max |nz| = %.4f, max |ny - r| = %.4f; LQR at 25 s "
                "|nz| = %.4f, |ny - r| = %.4f\n", dz, dy, lz, ly);
    CHECK(dz < band && dy < band);
    CHECK(ly > 10.0 * band);  // LQR drifts
    // LQR at 25 s near its quasi-static offset on the frozen end point t_7
    const pl::BttAero p7 = pl::btt_proposed_schedule(su.nominal).values().back();
    const ch15::V2 ys7 = ch15::lqr_steady_output(g, p7, ch15::V4::Zero(), ch15::V2::Zero(),
                                                 ch15::V2(0.0, su.ny_cmd));
    std::printf("variation: LQR at 25 s nz = %.5f ny = %.5f; frozen-t7 steady state %.5f %.5f\n",
                ch15::last(l, "nz"), ch15::last(l, "ny"), ys7(0), ys7(1));
    CHECK_NEAR(ch15::last(l, "ny"), ys7(1), 0.02 * std::abs(ys7(1) - su.ny_cmd));
    CHECK_AXIS_RANGE("Fig. 15.5(a) nz", d.log, -2.0, 2.0, "nz");
    CHECK_AXIS_RANGE("Fig. 15.5(a) nz", l.log, -2.0, 2.0, "nz");
    CHECK_AXIS_RANGE("Fig. 15.5(b) ny", d.log, -2.0, 12.0, "ny");
    CHECK_AXIS_RANGE("Fig. 15.5(b) ny", l.log, -2.0, 12.0, "ny");
    CHECK_AXIS_RANGE("Fig. 15.5(c) delta_z", d.log, -8.0, 2.0, "dz");
    CHECK_AXIS_RANGE("Fig. 15.5(c) delta_z", l.log, -8.0, 2.0, "dz");
    CHECK_AXIS_RANGE("Fig. 15.5(d) delta_y", d.log, -1.0, 2.0, "dy");
    CHECK_AXIS_RANGE("Fig. 15.5(d) delta_y", l.log, -1.0, 2.0, "dy");
    CHECK_AXIS_RANGE("Fig. 15.6(a) omega_z", d.log, -2.0, 12.0, "wz");
    CHECK_AXIS_RANGE("Fig. 15.6(a) omega_z", l.log, -2.0, 12.0, "wz");
    CHECK_AXIS_RANGE("Fig. 15.6(b) alpha", d.log, -2.0, 6.0, "alpha");
    CHECK_AXIS_RANGE("Fig. 15.6(b) alpha", l.log, -2.0, 6.0, "alpha");
    CHECK_AXIS_RANGE("Fig. 15.6(c) omega_y", d.log, -40.0, 10.0, "wy");
    CHECK_AXIS_RANGE("Fig. 15.6(c) omega_y", l.log, -40.0, 10.0, "wy");
    CHECK_AXIS_RANGE("Fig. 15.6(d) beta", d.log, -2.0, 2.0, "beta");
    CHECK_AXIS_RANGE("Fig. 15.6(d) beta", l.log, -2.0, 2.0, "beta");
    CHECK(ch15::max_abs(d, "beta") < 5.0 && ch15::max_abs(l, "beta") < 5.0);
  }

  // ---- the actuator limit in the loop: a command that saturates (n_y = 60, nominal plant,
  // no disturbance): |delta| <= 21 deg at every sample while the command exceeds it, and the
  // state DO, told the applied input, sees no disturbance (fed the command it would see
  // B (u_cmd - u_applied))
  {
    ch15::Setup s2;
    s2.ny_cmd = 60.0;
    s2.dist.setZero();
    const ch15::Trace d = ch15::run(s2, ch15::Method::dobrc, ch15::Case::external, g);
    const double cmd = std::max(ch15::max_abs(d, "dz_cmd"), ch15::max_abs(d, "dy_cmd"));
    const double app = std::max(ch15::max_abs(d, "dz"), ch15::max_abs(d, "dy"));
    double dh = 0.0;
    for (int i = 1; i <= 6; ++i) dh = std::max(dh, ch15::max_abs(d, ("dhat" + std::to_string(i)).c_str()));
    // what a DO fed the command would see: Bn (u_cmd - u_applied)
    double wrong = 0.0;
    for (std::size_t k = 0; k < d.log.rows(); ++k) {
      const ch15::V2 du(d.log.column("dz_cmd")[k] - d.log.column("dz")[k],
                        d.log.column("dy_cmd")[k] - d.log.column("dy")[k]);
      wrong = std::max(wrong, (mn.Bu * du).cwiseAbs().maxCoeff());
    }
    std::printf("saturating command: max |u_cmd| = %.2f deg, max |u| = %.2f deg, max |d_hat| = "
                "%.2e (fed the command: %.3g)\n", cmd, app, dh, wrong);
    CHECK(d.ok);
    CHECK(cmd > 25.0);
    CHECK(app <= 21.0);
    CHECK(dh < 1e-4 * wrong);  // the sampling error of the DO only (order Ts^2, see below)
  }

  // ---- nominal recovery: no disturbance, nominal plant ----------------------------------
  {
    ch15::Setup s0;
    s0.dist.setZero();
    double diff[2] = {0.0, 0.0};
    const double Ts[2] = {2e-3, 1e-3};
    for (int i = 0; i < 2; ++i) {
      ch15::Setup s = s0;
      s.Ts = Ts[i];
      const ch15::Trace d = ch15::run(s, ch15::Method::dobrc, ch15::Case::external, g);
      const ch15::Trace l = ch15::run(s, ch15::Method::lqr, ch15::Case::external, g);
      diff[i] = std::max(max_diff(d, l, "ny"), max_diff(d, l, "nz"));
      // the output estimate (15.10) is exact at every sample
      const double dhy = std::max(ch15::max_abs(d, "dhat5"), ch15::max_abs(d, "dhat6"));
      std::printf("nominal recovery Ts = %g: max |y_DOBRC - y_LQR| = %.3e, max |d_hat_y| = %.3e\n",
                  Ts[i], diff[i], dhy);
      CHECK(dhy < 1e-12);
    }
    // issue 25: with no disturbance the DOBRC equals the LQR (the state DO's zoh_model form
    // estimates nothing on the nominal sampled plant; measured 1.3e-10 and 8.0e-12: the plant's
    // RK4 error, of order 4 in Ts)
    CHECK(diff[0] < 1e-9);
    CHECK(diff[1] < 1e-9);

    // Why the default hold would not give it (issue 25; docs/chapters/ch15.md "Nominal
    // recovery"): the sampled LinearDo by default (LinearDoHold::first_order)
    // integrates (15.12) with x interpolated LINEARLY between samples (first-order hold), and
    // under a ZOH input the nominal plant's x is not linear over a sample. The observer then
    // sees the trapezoidal residual (x_k - x_{k-1})/Ts - A (x_k + x_{k-1})/2 - B u = O(Ts^2)
    // as a disturbance. Not the runner (RK4 sub-steps, breakpoints) and not the start: the same
    // LinearDo driven by the EXACT sampled plant x_k = Ad x_{k-1} + Bd u_{k-1} (c2d_zoh, no
    // integrator) gives the same O(Ts^2) difference. A discretisation consistent with the ZOH
    // plant (x between samples from the nominal model with the lumped disturbance held over the
    // sample: d_k = Gd^-1 (x_k - Ad x_{k-1} - Gu u_{k-1}), d_hat_k = e^{-L Ts} d_hat_{k-1} +
    // (I - e^{-L Ts}) d_k) gives d_hat = 0 and DOBRC = LQR to rounding. It has LinearDo's update
    // structure z_k = Phi z_{k-1} + Gam_u u + Gam_x0 x_{k-1} + Lam_x x_k with Phi = e^{-L Ts}
    // (unchanged), Psi = I - Phi, Gam_u = -Psi Gd^-1 Gu, Gam_x0 = Phi L - Psi Gd^-1 Ad,
    // Lam_x = Psi Gd^-1 - L: LinearDoHold::zoh_model, run here in that z form independently of
    // the library and against the library's observer.
    for (int i = 0; i < 2; ++i) {
      const double T = Ts[i];
      const Eigen::MatrixXd A = mn.A, Bu = mn.Bu, C = mn.C, Du = mn.Du;
      Eigen::MatrixXd BB(4, 6);
      BB << Bu, Eigen::MatrixXd::Identity(4, 4);
      const auto pz = dobc::lti::c2d_zoh(A, BB, T);  // the exact sampled plant, u and d held
      const Eigen::MatrixXd Gu = pz.Bd.leftCols(2), Gd_inv = pz.Bd.rightCols(4).inverse();
      const Eigen::MatrixXd Lm = s0.L * Eigen::MatrixXd::Identity(4, 4);
      const auto ob = dobc::lti::c2d_zoh(Eigen::MatrixXd(-Lm), Lm, T);  // e^{-L T}, I - e^{-L T}
      const Eigen::MatrixXd Phi = ob.Ad, Psi = ob.Bd, Gam_u = -Psi * Gd_inv * Gu,
                            Gam_x0 = Phi * Lm - Psi * Gd_inv * pz.Ad, Lam_x = Psi * Gd_inv - Lm;
      CHECK((Psi + Phi - Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff() < 1e-13);
      dobc::LinearDobrcTypes<4, 2, 2>::StateObserver foh(mn.A, mn.Bu, Eigen::Matrix4d::Identity(),
                                         Eigen::Matrix4d(Lm), T);
      foh.initialize(ch15::V4::Zero());
      dobc::LinearDobrcTypes<4, 2, 2>::StateObserver zoh(mn.A, mn.Bu, Eigen::Matrix4d::Identity(),
                                         Eigen::Matrix4d(Lm), T, dobc::LinearDoHold::zoh_model);
      zoh.initialize(ch15::V4::Zero());
      double dz = 0.0;
      Eigen::VectorXd xl = Eigen::VectorXd::Zero(4), xc = xl, xf = xl, ul = Eigen::VectorXd::Zero(2),
                      uc = ul, uf = ul, z = xl, w = xl;
      double dc = 0.0, df = 0.0, wmax = 0.0;
      const long n = std::lround(4.0 / T);
      for (long k = 0; k <= n; ++k) {
        Eigen::VectorXd r = Eigen::VectorXd::Zero(2);
        if (k * T >= s0.t_cmd - 1e-12) r(1) = s0.ny_cmd;
        if (k > 0) {
          const Eigen::VectorXd xc_prev = xc;
          xl = pz.Ad * xl + Gu * ul;
          xc = pz.Ad * xc + Gu * uc;
          xf = pz.Ad * xf + Gu * uf;
          z = Phi * z + Gam_u * uc + Gam_x0 * xc_prev + Lam_x * xc;  // the ZOH-consistent observer
          w = z + Lm * xc;
          CHECK(foh.step(T, ch15::V2(uf), ch15::V4(xf)) == dobc::StepStatus::ok);  // LinearDo (FOH)
          CHECK(zoh.step(T, ch15::V2(uc), ch15::V4(xc)) == dobc::StepStatus::ok);  // zoh_model
          dz = std::max(dz, (Eigen::VectorXd(zoh.disturbance_estimate()) - w).cwiseAbs().maxCoeff());
        }
        wmax = std::max(wmax, w.cwiseAbs().maxCoeff());
        // d_hat_y = y_k - C x_k - D u_{k-1} = 0 exactly for the nominal plant (checked above)
        ul = g.Kx * xl - g.Kdy * r;
        uc = g.Kx * xc + g.Kdx * w - g.Kdy * r;
        uf = g.Kx * xf + g.Kdx * Eigen::VectorXd(foh.disturbance_estimate()) - g.Kdy * r;
        const Eigen::VectorXd yl = C * xl + Du * ul;
        dc = std::max(dc, (C * xc + Du * uc - yl).cwiseAbs().maxCoeff());
        df = std::max(df, (C * xf + Du * uf - yl).cwiseAbs().maxCoeff());
      }
      std::printf("exact sampled plant, Ts = %g: max |y_DOBRC - y_LQR| = %.3e with LinearDo (FOH "
                  "of x), %.3e with the ZOH-consistent observer (max |d_hat| %.2e)\n",
                  T, df, dc, wmax);
      CHECK(dc < 1e-9);
      CHECK(wmax < 1e-9);
      std::printf("  library zoh_model vs the z form above: max |d_hat difference| = %.2e\n", dz);
      CHECK(dz < 1e-10);  // both at round-off: |d_hat| itself is below 1e-11
      CHECK(df > 1e4 * diff[i]);  // the first-order hold's O(Ts^2), which the simulator no longer shows
    }
  }

  // ---- run time: update() allocation-free; the controller contract ----------------------
  {
    auto loop = dobc::make_loop(ch15::make_dobrc(su, g), ch15::limits(su));
    loop.start(0.0, ch15::V2::Zero(), su.Ts);
    ch15::V6 y = ch15::V6::Zero();
    const ch15::V2 r(0.0, 10.0);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 200; ++k) {
        y(1) = 0.01 * k;
        y(5) = 0.02 * k;
        loop.update(k * su.Ts, y, r);
      }
      allocs = guard.count();
    }
    CHECK(allocs == 0);
    std::vector<ch15::V6> ys;
    for (int k = 0; k < 40; ++k) {
      ch15::V6 v;
      v << 0.1 * std::sin(0.3 * k), 0.05 * k, -0.02 * k, 0.01 * std::cos(0.2 * k), 0.3, 0.1 * k;
      ys.push_back(v);
    }
    ch15::V6 ybad = ys[12];
    ybad(2) = std::nan("");
    dobc_test::check_bad_sample_skipped("DOBRC", ch15::make_dobrc(su, g), ch15::V2::Zero(), su.Ts,
                                        ys, r, 12, ybad, dobc::StepStatus::rejected_nonfinite);
    ybad = ys[12];
    ybad(5) = std::nan("");  // only the output estimate sees it: the state DO is restored
    dobc_test::check_bad_sample_skipped("DOBRC (output channel)", ch15::make_dobrc(su, g),
                                        ch15::V2::Zero(), su.Ts, ys, r, 12, ybad,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("DOBRC", ch15::make_dobrc(su, g), ch15::V2::Zero(), su.Ts, ys, r,
                                  15);
  }
  return dobc_test::report("test_ch15");
}
