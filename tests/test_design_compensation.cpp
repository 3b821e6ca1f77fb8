// Disturbance compensation gains (dobc/design/compensation_gain.hpp): book (12.26) for MAGLEV,
// (6.15) for the GESO example (6.30) and Remark 6.5, the Chapter 15 gains (15.22)-(15.23) with
// output disturbances against the printed Kdx, Kdy at the FITTED BTT nominal point, the
// steady-state property that defines them, and the rejections.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/plants/maglev.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/sim/runner.hpp"
#include "support/check.hpp"

int main() {
  namespace dd = dobc::design;
  using Eigen::MatrixXd;

  // MAGLEV (12.26) with Bld = I3 and the LQR gain of (12.31). Book (12.31) prints
  // Kd = [-2.1 36.0 742.2]; SciPy/NumPy (scripts/design_reference.py) gives
  // [-2.1, 35.973494451225015, 742.1562240481092] (VERIFIED in parameters.md item a);
  // Octave 7.3 + control 3.4 (scripts/design_reference.m): [-2.1, 35.97349445126056,
  // 742.1562240474774].
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    const MatrixXd Kx =
        dd::lqr(m.A, m.Bu, MatrixXd::Identity(3, 3), MatrixXd::Constant(1, 1, 0.1)).book_gain();
    const MatrixXd Kd = dd::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bld);
    CHECK(Kd.rows() == 1 && Kd.cols() == 3);
    CHECK_NEAR(Kd(0, 0), -2.1, 0.05);  // book, printed to 1 decimal
    CHECK_NEAR(Kd(0, 1), 36.0, 0.05);
    CHECK_NEAR(Kd(0, 2), 742.2, 0.05);
    CHECK_REL(Kd(0, 0), -2.1, 1e-9);  // SciPy
    CHECK_REL(Kd(0, 1), 35.973494451225015, 1e-9);
    CHECK_REL(Kd(0, 2), 742.1562240481092, 1e-9);
    // Kd(0,0) = -Leff (exact): the current channel is matched, Bu = e1 / Leff (Remark 6.5)
    CHECK_REL(Kd(0, 0), -2.1, 1e-12);
    // defining property: constant lumped disturbance -> zero steady-state air gap
    Eigen::Vector3d dl(0.3, -1.2, 0.01);
    const MatrixXd Acl = m.A + m.Bu * Kx;
    const Eigen::Vector3d xss = -Acl.partialPivLu().solve(m.Bu * (Kd * dl) + m.Bld * dl);
    CHECK(std::abs((m.C * xss)(0)) < 1e-12 * xss.norm());
    // without compensation the same disturbance moves the gap
    const Eigen::Vector3d x0 = -Acl.partialPivLu().solve(m.Bld * dl);
    CHECK(std::abs((m.C * x0)(0)) > 1e-5);
    // track disturbance through Bd only (1 column): Kd = -591.1771092852243 (NumPy)
    const MatrixXd Kd1 = dd::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bd);
    CHECK_REL(Kd1(0, 0), -591.1771092852243, 1e-9);
  }

  // MAGLEV DOBC closed loop in time (linear plant (12.17) + the state-space DO (12.19) with
  // L = 40 I3 + u = Kx x + Kd d_hat (12.20)) under the FOUND track input of Fig. 12.3: rail
  // acceleration trapezoid 0 -> 0.5 m/s^2 in 0.5 s, held 1 s, back to 0 in 0.5 s, so the rail
  // velocity d = zt' reaches 0.75 m/s (15 m/s x 5 %) at t = 2 s and stays there.
  // DO (12.19): d_hat = p + L x, p' = -L Bld (p + L x) - L (A x + Bu u).
  // The compensation gain makes the air gap return to zero; LQR alone keeps the offset
  // C x_ss = -C (A + Bu Kx)^-1 Bd d.
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    const Eigen::RowVector3d Kx =
        dd::lqr(m.A, m.Bu, MatrixXd::Identity(3, 3), MatrixXd::Constant(1, 1, 0.1)).book_gain();
    const Eigen::RowVector3d Kd = dd::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bld);
    const Eigen::Matrix3d L = 40.0 * Eigen::Matrix3d::Identity();
    auto track_velocity = [](double t) {  // integral of the trapezoidal acceleration
      if (t <= 0.0) return 0.0;
      if (t <= 0.5) return 0.5 * t * t;                        // jerk 1 m/s^3
      if (t <= 1.5) return 0.125 + 0.5 * (t - 0.5);             // acceleration 0.5 m/s^2
      if (t <= 2.0) return 0.75 - 0.5 * (2.0 - t) * (2.0 - t);  // symmetric ramp down
      return 0.75;
    };
    // the loop: linear plant (12.17) with the track velocity as its disturbance, the full
    // state measured (sensor map), the air gap as the performance output; DOBC = the composite
    // controller over the DO (12.19) (= (2.22), lumped disturbance through Bld = I) and the
    // state feedback u = Kx x, with Kd of (12.26); LQR = the same loop with Kd = 0.
    using Plant = dobc::plants::LinearPlant<3, 1, 1, 1>;
    const Plant plant(m.A, m.Bu, m.Bd, m.C);
    auto full_state = [](double, const Eigen::Vector3d& x, const Plant::Input&,
                         const Plant::Disturbance&) { return x; };
    auto make_ctrl = [&](bool dobc_on) {
      dobc::LinearDo<3, 1, 3> obs(m.A, m.Bu, m.Bld, L, 0.0);  // continuous form
      obs.initialize(Eigen::Vector3d::Zero());
      return dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(Kx),
                             dobc_on ? Eigen::RowVector3d(Kd) : Eigen::RowVector3d::Zero());
    };
    auto run = [&](bool dobc_on, double& peak, Eigen::Vector3d& dhat_end) {
      // the velocity's kinks (the acceleration's jumps) and the jerk's: declared breakpoints
      auto sim = dobc::sim::simulate(
          plant, dobc::make_loop(make_ctrl(dobc_on)),
          dobc::signals::with_breakpoints(track_velocity, {0.0, 0.5, 1.5, 2.0}),
          dobc::signals::smooth([](double) { return Eigen::Vector3d::Zero().eval(); }), full_state);
      peak = 0.0;
      const auto res = sim.run_continuous(0.0, 8.0, 1e-4, Eigen::Vector3d::Zero(), [&](const auto& smp) {
        peak = std::max(peak, std::abs(smp.y(0)));
      }, 100);
      CHECK(res.ok());
      dhat_end = sim.loop().controller().disturbance_estimate();
      return Eigen::Vector3d(res.x);
    };
    double peak_dobc = 0.0, peak_lqr = 0.0;
    Eigen::Vector3d dhat, dhat_lqr;
    const Eigen::Vector3d s_dobc = run(true, peak_dobc, dhat), s_lqr = run(false, peak_lqr, dhat_lqr);
    const Eigen::Matrix3d Acl = m.A + m.Bu * Kx;
    const double gap_lqr_ss = -(m.C * Acl.partialPivLu().solve(m.Bd * 0.75))(0);
    CHECK_REL(s_lqr(2), gap_lqr_ss, 1e-6);           // LQR: offset stays
    CHECK(std::abs(gap_lqr_ss) > 1e-4);
    CHECK(std::abs(s_dobc(2)) < 1e-6 * peak_dobc);     // DOBC: gap back to zero
    CHECK(peak_dobc > 1e-5);                           // ... after a real transient
    CHECK_NEAR(track_velocity(0.5), 0.125, 1e-15);     // profile: continuous, 0.75 m/s at 2 s
    CHECK_NEAR(track_velocity(1.5), 0.625, 1e-15);
    CHECK_NEAR(track_velocity(2.0), 0.75, 1e-15);
    // the lumped-disturbance estimate converges to Bld^-1 Bd d = [634.92 * 0.75, 0, 0.75]
    CHECK_REL(dhat(0), m.Bd(0) * 0.75, 1e-6);
    CHECK_NEAR(dhat(1), 0.0, 1e-6);
    CHECK_REL(dhat(2), 0.75, 1e-6);
    std::printf("MAGLEV track input: peak |gap| DOBC %.3e m, LQR %.3e m; LQR final gap %.3e m\n",
                peak_dobc, peak_lqr, s_lqr(2));
  }

  // GESO example (6.30): A = [0 1; -2 -1], bu = [0; 1], bd = [1; 0], C = [1 0]; for any
  // Kx = [k1, k2] (6.15) reduces to Kd = k2 - 1 (closed form derived in parameters.md item i);
  // PROPOSED Kx = [-4, -4] gives Kd = -5.
  {
    MatrixXd A(2, 2), bu(2, 1), bd(2, 1), C(1, 2), Kx(1, 2);
    A << 0, 1, -2, -1;
    bu << 0, 1;
    bd << 1, 0;
    C << 1, 0;
    Kx << -4, -4;
    CHECK_NEAR(dd::compensation_gain(A, bu, C, Kx, bd)(0, 0), -5.0, 1e-13);
    Kx << -7.5, -2.25;
    CHECK_NEAR(dd::compensation_gain(A, bu, C, Kx, bd)(0, 0), -3.25, 1e-13);
  }

  // Remark 6.5: bu = lambda bd -> Kd = -1/lambda, whatever Kx
  {
    MatrixXd A(3, 3), bd(3, 1), C(1, 3), Kx(1, 3);
    A << 0, 1, 0, 0, 0, 1, -1, -2, -3;
    bd << 0.2, -0.5, 1.0;
    C << 1, 0.5, 0;
    const double lambda = -2.5;
    const MatrixXd bu = lambda * bd;
    Kx << 0.3, -0.1, 0.4;  // A + bu Kx Hurwitz? check first, else the function must throw
    const bool h = dobc::validate::spectral_abscissa(MatrixXd(A + bu * Kx)) < 0.0;
    CHECK(h);
    if (h) CHECK_NEAR(dd::compensation_gain(A, bu, C, Kx, bd)(0, 0), -1.0 / lambda, 1e-12);
  }

  // Chapter 15 (15.22)-(15.23): BTT missile at the FITTED nominal point of parameters.md
  // item b (NOT the original Table 15.1), LQR (15.15), then Kdx, Kdy. Book (15.29)-(15.30):
  // Kdx = [0.0055 0.1883 0.0033 0.1252; -0.0004 -0.0407 0.0065 0.0364],
  // Kdy = [-1.232 0.1475; -0.0964 -0.1695].
  {
    const double a1 = 2.0595, a2 = 271.5287, a3 = 186.0611, a4 = 1.4993, a5 = 0.2710;
    const double b1 = 1.9757, b2 = 42.0502, b3 = 159.1773, b4 = 0.7564, b5 = 0.2424;
    const double wx = 413.539, vt = 1045.783, g = 9.81, rz = -0.95, ry = 0.95;  // e1 = e2 = 0
    MatrixXd A(4, 4), Bu(4, 2), C(2, 4), Du(2, 2), Q(4, 4), R(2, 2);
    A << -a1, -a2, rz * wx / 57.3, 0, 1, -a4, 0, -wx / 57.3, ry * wx / 57.3, 0, -b1, -b2, 0,
        wx / 57.3, 1, -b4;
    Bu << -a3, 0, -a5, 0, 0, -b3, 0, -b5;
    const double k = vt / (57.3 * g);
    C << 0, 0, 0, -b4 * k, 0, a4 * k, 0, 0;
    Du << 0, -b5 * k, a5 * k, 0;
    Q << 0.0882, 0.0128, 0.0264, 0.02, 0.0128, 0.204, 0.004, 0.0088, 0.0264, 0.004, 0.018,
        0.0064, 0.02, 0.0088, 0.0064, 1.5208;
    R << 2, 0, 0, 30;
    const MatrixXd Kx = dd::lqr(A, Bu, Q, R).book_gain();
    // SciPy: Kx = [0.1995982871947857 -0.46070736786601124 0.08097077493784635
    //              0.14126200031424183; 0.0046893125557611 -0.04047442635685096
    //              0.02630067611172864 0.12853443674663223]
    CHECK_REL(Kx(0, 1), -0.46070736786601124, 1e-9);
    CHECK_REL(Kx(1, 3), 0.12853443674663223, 1e-9);
    const dd::OutputCompensationGains gd = dd::output_compensation_gains(
        A, Bu, MatrixXd::Identity(4, 4), C, Du, MatrixXd::Identity(2, 2), Kx);
    MatrixXd Kdx_book(2, 4), Kdy_book(2, 2);
    Kdx_book << 0.0055, 0.1883, 0.0033, 0.1252, -0.0004, -0.0407, 0.0065, 0.0364;
    Kdy_book << -1.232, 0.1475, -0.0964, -0.1695;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) CHECK_NEAR(gd.Kdx(i, j), Kdx_book(i, j), 0.5e-4);  // printed digits
      for (int j = 0; j < 2; ++j) CHECK_NEAR(gd.Kdy(i, j), Kdy_book(i, j), 0.5e-3);
    }
    CHECK_REL(gd.Kdy(0, 0), -1.231987906337652, 1e-8);  // SciPy
    CHECK_REL(gd.Kdx(0, 1), 0.1883017541489587, 1e-8);
    // identity implied by the formulas: Kdx Bn + I + Kdy Dn = 0 (parameters.md item b)
    CHECK((gd.Kdx * Bu + MatrixXd::Identity(2, 2) + gd.Kdy * Du).cwiseAbs().maxCoeff() < 1e-12);
    // steady-state output zero for constant dx, dy
    Eigen::Vector4d dx(0.3, -0.2, 0.1, 0.5);
    Eigen::Vector2d dy(-0.4, 0.25);
    const MatrixXd Acl = A + Bu * Kx;
    const Eigen::VectorXd v = gd.Kdx * dx + gd.Kdy * dy;
    const Eigen::VectorXd xs = -Acl.partialPivLu().solve(Bu * v + dx);
    const Eigen::VectorXd ys = (C + Du * Kx) * xs + Du * v + dy;
    CHECK(ys.cwiseAbs().maxCoeff() < 1e-12);
    // with Du = 0 and Dd = 0, Kdx is the (6.15)/(12.26) gain
    const dd::OutputCompensationGains g0 = dd::output_compensation_gains(
        A, Bu, MatrixXd::Identity(4, 4), C, MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 2), Kx);
    const MatrixXd Kd = dd::compensation_gain(A, Bu, C, Kx, MatrixXd::Identity(4, 4));
    CHECK((g0.Kdx - Kd).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(g0.Kdy.isZero());
  }

  // rejections
  {
    MatrixXd A(2, 2), bu(2, 1), bd(2, 1), C(1, 2), Kx(1, 2);
    A << 0, 1, -2, -1;
    bu << 0, 1;
    bd << 1, 0;
    C << 1, 0;
    Kx << -4, -4;
    // non-Hurwitz A + Bu Kx
    MatrixXd Kbad(1, 2);
    Kbad << 4, 4;
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, C, Kbad, bd), "A + Bu*Kx");
    // singular C (A + Bu Kx)^-1 Bu: C = [0 1] sees x2 whose steady state is zero for u
    // (x1' = x2 -> x2_ss = 0): transmission zero at s = 0
    MatrixXd Cz(1, 2);
    Cz << 0, 1;
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, Cz, Kx, bd), "C*(A + Bu*Kx)^-1*Bu");
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, Cz, Kx, bd),
                        "singular compensation-gain condition");
    // more outputs than inputs
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, MatrixXd::Identity(2, 2), Kx, bd),
                        "must be square");
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, C, MatrixXd::Zero(1, 3), bd), "Kx");
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, C, Kx, MatrixXd::Zero(3, 1)), "Bd");
    CHECK_THROWS_NAMING(dd::compensation_gain(A, MatrixXd::Zero(3, 1), C, Kx, bd), "Bu");
    CHECK_THROWS_NAMING(dd::compensation_gain(A, bu, MatrixXd::Zero(1, 3), Kx, bd), "C");
    CHECK_THROWS_NAMING(dd::output_compensation_gains(A, bu, bd, C, MatrixXd::Zero(1, 2),
                                                      MatrixXd::Ones(1, 1), Kx),
                        "Du");
  }
  return dobc_test::report("test_design_compensation");
}
