// StateSpace (include/dobc/lti/state_space.hpp): validation naming the parameter, the DC gains
// G(0) = D - C A^{-1} B and G_d(1) = D + C (I - A)^{-1} B against hand-computed values,
// poles, continuous/discrete stability, fixed <-> dynamic conversion, no-state systems.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "dobc/lti/state_space.hpp"
#include "support/check.hpp"

using dobc::lti::make_state_space;
using dobc::lti::StateSpace;
using dobc::lti::StateSpaceXd;

int main() {
  // ---- 1/(s^2+3s+2) in companion form; DC gain by hand: A^{-1} B = [-1/2; 0] -> G(0) = 1/2 ----
  Eigen::Matrix2d A;
  A << 0, 1, -2, -3;
  const Eigen::Vector2d B(0, 1);
  const Eigen::RowVector2d C(1, 0);
  Eigen::Matrix<double, 1, 1> D;
  D << 0.0;
  {
    const StateSpace<2, 1, 1> ss(A, B, C, D);
    CHECK(ss.nx() == 2 && ss.nu() == 1 && ss.ny() == 1);
    CHECK_NEAR(ss.dc_gain()(0, 0), 0.5, 1e-15);
    CHECK(ss.is_stable());
    std::vector<double> p = {ss.poles()(0).real(), ss.poles()(1).real()};
    std::sort(p.begin(), p.end());
    CHECK_NEAR(p[0], -2.0, 1e-14);
    CHECK_NEAR(p[1], -1.0, 1e-14);
    CHECK_NEAR(std::abs(ss.poles()(0).imag()) + std::abs(ss.poles()(1).imag()), 0.0, 1e-14);
    // D adds to the DC gain
    StateSpace<2, 1, 1> s2 = ss;
    s2.D(0, 0) = 0.3;
    CHECK_NEAR(s2.dc_gain()(0, 0), 0.8, 1e-15);
  }
  // ---- make_state_space deduces sizes; dynamic copy gives the same numbers -------------------
  {
    const auto ss = make_state_space(A, B, C, D);
    static_assert(decltype(ss)::nx_at_compile_time == 2, "fixed Nx deduced");
    const StateSpaceXd sx(ss);
    CHECK(sx.nx() == 2);
    CHECK_NEAR(sx.dc_gain()(0, 0), 0.5, 1e-15);
    const StateSpace<2, 1, 1> back(sx);
    CHECK((back.A - A).cwiseAbs().maxCoeff() == 0.0);
    const auto sd = make_state_space(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(C),
                                     Eigen::MatrixXd::Constant(1, 1, D(0, 0)));
    static_assert(decltype(sd)::nx_at_compile_time == Eigen::Dynamic, "dynamic Nx deduced");
    CHECK_NEAR(sd.dc_gain()(0, 0), 0.5, 1e-15);
  }
  // ---- MIMO DC gain: A = diag(-1,-2), B = I, C = [1 1; 0 1] -> -C A^{-1} B = [1 .5; 0 .5] ----
  {
    const Eigen::Matrix2d Am = Eigen::Vector2d(-1, -2).asDiagonal();
    Eigen::Matrix2d Cm;
    Cm << 1, 1, 0, 1;
    const StateSpace<2, 2, 2> ss(Am, Eigen::Matrix2d::Identity(), Cm, Eigen::Matrix2d::Zero());
    const Eigen::Matrix2d g = ss.dc_gain();
    CHECK_NEAR(g(0, 0), 1.0, 1e-15);
    CHECK_NEAR(g(0, 1), 0.5, 1e-15);
    CHECK_NEAR(g(1, 0), 0.0, 1e-15);
    CHECK_NEAR(g(1, 1), 0.5, 1e-15);
  }
  // ---- stability -----------------------------------------------------------------------------
  {
    Eigen::Matrix2d Au;  // s^2 + s - 2 = (s+2)(s-1): unstable
    Au << 0, 1, 2, -1;
    CHECK(!StateSpace<2, 1, 1>(Au, B, C, D).is_stable());
    Eigen::Matrix2d Ai;  // double integrator: marginal -> not asymptotically stable
    Ai << 0, 1, 0, 0;
    const StateSpace<2, 1, 1> si(Ai, B, C, D);
    CHECK(!si.is_stable());
    CHECK_THROWS_NAMING(si.dc_gain(), "A");
    Eigen::Matrix2d Ao;  // undamped oscillator: eigenvalues +-2j, not asymptotically stable
    Ao << 0, 1, -4, 0;
    CHECK(!StateSpace<2, 1, 1>(Ao, B, C, D).is_stable());
    // discrete: diag(0.5, -0.9) is Schur, diag(0.5, 1) and diag(0.5, -1.01) are not
    const auto dss = [&](double a, double b) {
      return StateSpace<2, 1, 1>(Eigen::Vector2d(a, b).asDiagonal(), B, C, D);
    };
    CHECK(dss(0.5, -0.9).is_stable_discrete());
    CHECK(!dss(0.5, 1.0).is_stable_discrete());
    CHECK(!dss(0.5, -1.01).is_stable_discrete());
    CHECK(dss(-0.5, -0.9).is_stable());  // continuous: both eigenvalues < 0
    CHECK_THROWS_NAMING(dss(0.5, 1.0).dc_gain_discrete(), "A");
    // discrete DC gain of x+ = 0.5 x + u, y = x: 1/(1 - 0.5) = 2
    const StateSpace<1, 1, 1> d1(Eigen::Matrix<double, 1, 1>(0.5), Eigen::Matrix<double, 1, 1>(1.0),
                                 Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(0.0));
    CHECK_NEAR(d1.dc_gain_discrete()(0, 0), 2.0, 1e-15);
  }
  // ---- no states: a static gain ------------------------------------------------------------
  {
    StateSpaceXd s0(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1), Eigen::MatrixXd(1, 0),
                    Eigen::MatrixXd::Constant(1, 1, 4.0));
    CHECK(s0.nx() == 0 && s0.is_stable() && s0.is_stable_discrete());
    CHECK(s0.dc_gain()(0, 0) == 4.0 && s0.dc_gain_discrete()(0, 0) == 4.0);
    CHECK(s0.poles().size() == 0);
  }
  // ---- default construction: zeros for fixed sizes -----------------------------------------
  {
    const StateSpace<2, 1, 1> z;
    CHECK(z.A.cwiseAbs().sum() + z.B.cwiseAbs().sum() + z.C.cwiseAbs().sum() + z.D.cwiseAbs().sum() ==
          0.0);
  }
  // ---- validation names the parameter --------------------------------------------------------
  {
    using M = Eigen::MatrixXd;
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 3), M::Zero(2, 1), M::Zero(1, 2), M::Zero(1, 1)), "A");
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 2), M::Zero(3, 1), M::Zero(1, 2), M::Zero(1, 1)), "B");
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 2), M::Zero(2, 0), M::Zero(1, 2), M::Zero(1, 0)), "B");
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 2), M::Zero(2, 1), M::Zero(1, 3), M::Zero(1, 1)), "C");
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 2), M::Zero(2, 1), M::Zero(1, 2), M::Zero(2, 1)), "D");
    M c = M::Zero(1, 2);
    c(0, 1) = std::nan("");
    CHECK_THROWS_NAMING(StateSpaceXd(M::Zero(2, 2), M::Zero(2, 1), c, M::Zero(1, 1)), "C");
    Eigen::Matrix2d an = A;
    an(1, 1) = INFINITY;
    CHECK_THROWS_NAMING((StateSpace<2, 1, 1>(an, B, C, D)), "A");
    Eigen::Matrix<double, 1, 1> dn;
    dn << std::nan("");
    CHECK_THROWS_NAMING((StateSpace<2, 1, 1>(A, B, C, dn)), "D");
    Eigen::Vector2d bn = B;
    bn(0) = -INFINITY;
    CHECK_THROWS_NAMING((StateSpace<2, 1, 1>(A, bn, C, D)), "B");
    // make_state_space checks the run-time shapes before converting
    CHECK_THROWS_NAMING(make_state_space(M::Zero(2, 2), M::Zero(2, 1), M::Zero(1, 3), M::Zero(1, 1)),
                        "C");
    // dynamic -> fixed conversion with the wrong state dimension
    const StateSpaceXd s3(M::Identity(3, 3) * -1.0, M::Ones(3, 1), M::Ones(1, 3), M::Zero(1, 1));
    CHECK_THROWS_NAMING((StateSpace<2, 1, 1>(s3)), "A");
    // members edited by hand are checked by validate()
    StateSpaceXd e = s3;
    e.B.resize(2, 1);
    CHECK_THROWS_NAMING(e.validate(), "B");
  }
  return dobc_test::report("test_lti_state_space");
}
