// MAGLEV suspension of Chapter 12 (dobc/plants/maglev.hpp): FOUND parameters (Table 12.1/12.2),
// operating point, linear model numbers (parameters.md item a, recomputed by
// scripts/design_reference.py), the nonlinear model (12.1)-(12.5) with the Kb^2 correction
// (equilibria, Jacobian = linear model), the closed loop with the book's LQR gain, the load
// ramp, allocation-free derivative() and parameter rejections.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/integrators.hpp"
#include "dobc/design/hurwitz.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/plants/maglev.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

int main() {
  using namespace dobc::plants;
  const MaglevParams p;

  // Table 12.2 operating point (FOUND): Fo = 9810 N, Bo = 1 T, Io = 10 A, Vo = 100 V; Leff = 2.1 H
  {
    const MaglevOperatingPoint o = operating_point(p);
    CHECK_REL(o.Fo, 9810.0, 1e-15);
    CHECK_REL(o.Bo, 1.0, 1e-15);
    CHECK_REL(o.Io, 10.0, 1e-14);
    CHECK_REL(o.Vo, 100.0, 1e-14);
    CHECK_REL(o.Leff, 2.1, 1e-15);
  }
  // linear model (12.12)-(12.15), FOUND values; NumPy (scripts/design_reference.py):
  // A = [-4.7619047619047619, -634.92063492063494, 0; -1.962, 0, 1308.0000000000002; 0, -1, 0]
  {
    const MaglevLinearModel m = linear_model(p);
    CHECK_REL(m.A(0, 0), -4.7619047619047619, 1e-14);
    CHECK_REL(m.A(0, 1), -634.92063492063494, 1e-14);
    CHECK(m.A(0, 2) == 0.0);
    CHECK_REL(m.A(1, 0), -1.962, 1e-14);
    CHECK(m.A(1, 1) == 0.0);
    CHECK_REL(m.A(1, 2), 1308.0, 1e-14);
    CHECK(m.A(2, 0) == 0.0 && m.A(2, 1) == -1.0 && m.A(2, 2) == 0.0);
    CHECK_REL(m.Bu(0), 1.0 / 2.1, 1e-15);
    CHECK(m.Bu(1) == 0.0 && m.Bu(2) == 0.0);
    CHECK_REL(m.Bd(0), 634.92063492063494, 1e-14);
    CHECK(m.Bd(1) == 0.0 && m.Bd(2) == 1.0);
    CHECK(m.C == Eigen::RowVector3d(0, 0, 1));
    CHECK(m.Bld == Eigen::Matrix3d::Identity());
    // open loop unstable (the suspension needs feedback): a real eigenvalue > 0
    CHECK(dobc::design::spectral_abscissa(m.A) > 0.0);
    // without Kb^2 in (12.4)/(12.12) a21 would be -2 Kf Io/(Ms Go^2) = -8.72e5 (parameters.md)
    CHECK_REL(m.A(1, 0) / (p.Kb * p.Kb), -8.72e5, 1e-3);
  }
  // nonlinear model: the operating point is an equilibrium; another equilibrium for a constant
  // voltage offset u: I = (Vo + u)/Rc and G = Kb I sqrt(Kf/(Ms g))
  {
    const MaglevNonlinear nl(p);
    const MaglevNonlinear::State dx0 =
        nl.derivative(0.0, MaglevNonlinear::State::Zero(), MaglevNonlinear::Input::Zero(),
                      MaglevNonlinear::Disturbance::Zero());
    CHECK(dx0.cwiseAbs().maxCoeff() < 1e-12);
    const double u = 7.0, I = (100.0 + u) / p.Rc, G = p.Kb * I * std::sqrt(p.Kf / (p.Ms * p.g));
    MaglevNonlinear::State xe(I - 10.0, 0.0, G - p.Go);
    const MaglevNonlinear::State dxe = nl.derivative(
        0.0, xe, MaglevNonlinear::Input::Constant(u), MaglevNonlinear::Disturbance::Zero());
    CHECK(dxe.cwiseAbs().maxCoeff() < 1e-12);
    // output is the air-gap deviation
    CHECK(nl.output(0.0, xe, MaglevNonlinear::Input::Zero(), MaglevNonlinear::Disturbance::Zero())(0) == G - p.Go);
  }
  // Jacobian of the nonlinear model at the operating point (central differences) equals
  // A, Bu, Bd of the linear model (this is what the Kb^2 correction makes consistent)
  {
    const MaglevNonlinear nl(p);
    const MaglevLinearModel m = linear_model(p);
    using S = MaglevNonlinear::State;
    const MaglevNonlinear::Input u0 = MaglevNonlinear::Input::Zero();
    const MaglevNonlinear::Disturbance d0 = MaglevNonlinear::Disturbance::Zero();
    const double hs[3] = {1e-4, 1e-5, 1e-7};
    for (int j = 0; j < 3; ++j) {
      S e = S::Zero();
      e(j) = hs[j];
      const S col = (nl.derivative(0.0, e, u0, d0) - nl.derivative(0.0, -e, u0, d0)) / (2 * hs[j]);
      for (int i = 0; i < 3; ++i)
        CHECK_NEAR(col(i), m.A(i, j), 1e-6 * (1.0 + std::abs(m.A(i, j))));
    }
    const double h = 1e-3;
    const S cu = (nl.derivative(0.0, S::Zero(), MaglevNonlinear::Input::Constant(h), d0) -
                  nl.derivative(0.0, S::Zero(), MaglevNonlinear::Input::Constant(-h), d0)) /
                 (2 * h);
    for (int i = 0; i < 3; ++i) CHECK_NEAR(cu(i), m.Bu(i), 1e-9);
    const S cd = (nl.derivative(0.0, S::Zero(), u0, MaglevNonlinear::Disturbance::Constant(h)) -
                  nl.derivative(0.0, S::Zero(), u0, MaglevNonlinear::Disturbance::Constant(-h))) /
                 (2 * h);
    for (int i = 0; i < 3; ++i) CHECK_NEAR(cd(i), m.Bd(i), 1e-7 * (1.0 + std::abs(m.Bd(i))));
  }
  // closed loop with the LQR gain (Q = I3, R = 0.1, book convention u = Kx x), constant track
  // velocity d = 0.01 m/s: the linear plant settles at x_ss = -(A + Bu Kx)^-1 Bd d; the
  // nonlinear plant with a small disturbance stays close to the linear one
  {
    const MaglevLinear lin(p);
    const MaglevNonlinear nl(p);
    const Eigen::Matrix<double, 1, 3> Kx =
        dobc::design::lqr(lin.model().A, lin.model().Bu, Eigen::Matrix3d::Identity(),
                          Eigen::Matrix<double, 1, 1>::Constant(0.1))
            .book_gain();
    const double dv = 0.01;
    const MaglevLinear::Disturbance d = MaglevLinear::Disturbance::Constant(dv);
    auto fl = [&](double t, const Eigen::Vector3d& x) {
      return lin.derivative(t, x, MaglevLinear::Input::Constant(Kx * x), d);
    };
    auto fn = [&](double t, const Eigen::Vector3d& x) {
      return nl.derivative(t, x, MaglevNonlinear::Input::Constant(Kx * x), d);
    };
    Eigen::Vector3d xl = Eigen::Vector3d::Zero(), xn = xl;
    dobc::integrate<dobc::Rk4>(fl, 0.0, 5.0, xl, 1e-4);
    dobc::integrate<dobc::Rk4>(fn, 0.0, 5.0, xn, 1e-4);
    const Eigen::Matrix3d Acl = lin.model().A + lin.model().Bu * Kx;
    const Eigen::Vector3d xss = -Acl.partialPivLu().solve(lin.model().Bd * dv);
    CHECK((xl - xss).cwiseAbs().maxCoeff() < 1e-8 * (1.0 + xss.cwiseAbs().maxCoeff()));
    CHECK(std::abs(xss(2)) > 1e-6);  // LQR alone leaves a gap offset under track velocity
    CHECK(std::abs(xn(2) - xl(2)) < 0.02 * std::abs(xl(2)));  // small-signal agreement
    CHECK(lin.output(0.0, xl, MaglevLinear::Input::Zero(), d)(0) == xl(2));
  }
  // load ramp (book: 1000 -> 1400 kg within 10 s; linear ramp shape PROPOSED)
  {
    MaglevLoad load;
    load.Ms_final = 1400.0;
    const MaglevNonlinear nl(p, load);
    CHECK(nl.mass(-1.0) == 1000.0);
    CHECK_NEAR(nl.mass(5.0), 1200.0, 1e-12);
    CHECK(nl.mass(10.0) == 1400.0);
    CHECK(nl.mass(20.0) == 1400.0);
    // at the nominal point the heavier carriage accelerates downward: Z'' = g (1 - 1000/1400)
    const MaglevNonlinear::State dx =
        nl.derivative(12.0, MaglevNonlinear::State::Zero(), MaglevNonlinear::Input::Zero(),
                      MaglevNonlinear::Disturbance::Zero());
    CHECK_NEAR(dx(1), 9.81 * (1.0 - 1000.0 / 1400.0), 1e-12);
    CHECK(MaglevNonlinear(p).mass(15.0) == 1000.0);  // no variation by default
  }
  // derivative() allocates nothing
  {
    const MaglevLinear lin(p);
    const MaglevNonlinear nl(p);
    MaglevLinear::State x(0.1, -0.2, 0.001), acc = MaglevLinear::State::Zero();
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) {
      acc += lin.derivative(0.0, x, MaglevLinear::Input::Constant(1.0),
                            MaglevLinear::Disturbance::Constant(0.1));
      acc += nl.derivative(0.0, x, MaglevNonlinear::Input::Constant(1.0),
                           MaglevNonlinear::Disturbance::Constant(0.1));
    }
    CHECK(g.count() == 0);
    CHECK(std::isfinite(acc.sum()));
  }
  // set_params recomputes the matrices: a heavier carriage (Ms = 1400) scales a21 by
  // Io'/Io * Ms/Ms' = sqrt(1.4)/1.4 and a23 by (Io'/Io)^2 * Ms/Ms' = 1
  {
    MaglevLinear lin(p);
    MaglevParams q = p;
    q.Ms = 1400.0;
    lin.set_params(q);
    CHECK_REL(lin.model().A(1, 0), -1.962 * std::sqrt(1.4) / 1.4, 1e-13);
    CHECK_REL(lin.model().A(1, 2), 1308.0, 1e-13);
    CHECK(lin.params().Ms == 1400.0);
  }
  // rejections
  {
    MaglevParams bad = p;
    bad.Ms = -1.0;
    CHECK_THROWS_NAMING(linear_model(bad), "Ms");
    CHECK_THROWS_NAMING(MaglevLinear{bad}, "Ms");
    bad = p;
    bad.Go = 0.0;
    CHECK_THROWS_NAMING(MaglevNonlinear{bad}, "Go");
    bad = p;
    bad.Kb = std::nan("");
    CHECK_THROWS_NAMING(operating_point(bad), "Kb");
    MaglevLoad load;
    load.Ms_final = 1400.0;
    load.t_end = -1.0;
    CHECK_THROWS_NAMING(MaglevNonlinear(p, load), "load.t_end");
    MaglevLinear lin(p);
    bad = p;
    bad.Rc = 0.0;
    CHECK_THROWS_NAMING(lin.set_params(bad), "Rc");
    CHECK(lin.params().Rc == 10.0);  // unchanged after the rejected update
  }
  return dobc_test::report("test_plant_maglev");
}
