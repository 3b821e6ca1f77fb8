// Time-domain linear DO (2.22): the error decays exactly with exp(-L Bd t) (2.24) for
// constant disturbances (closed form of the triangular matrix exponential), for square and
// non-square (multi-input) Bd, fixed and dynamic sizes; the sampled observer converges to the
// continuous one with order 2; rejection of bad gains and non-finite data; no allocation.
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/linear_do.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
// exp(F t) for the upper-triangular 2x2 F = [a b; 0 c], a != c (closed form).
Eigen::Matrix2d expm_tri(double a, double b, double c, double t) {
  Eigen::Matrix2d E;
  E << std::exp(a * t), b * (std::exp(a * t) - std::exp(c * t)) / (a - c), 0.0, std::exp(c * t);
  return E;
}

// Plant x' = A x + Bu u + Bd d stacked with the continuous observer; returns d_hat - d at T.
template <class Obs, class MA, class MBu, class MBd>
Eigen::VectorXd continuous_error(const Obs& obs, const MA& A, const MBu& Bu, const MBd& Bd,
                                 const Eigen::VectorXd& d, const Eigen::VectorXd& x0, double T) {
  const Eigen::Index nx = A.rows(), nd = Bd.cols();
  Eigen::VectorXd s = Eigen::VectorXd::Zero(nx + nd);
  s.head(nx) = x0;
  auto f = [&](double t, const Eigen::VectorXd& st) {
    Eigen::VectorXd ds(st.size());
    Eigen::VectorXd u = Eigen::VectorXd::Constant(Bu.cols(), std::sin(t));
    Eigen::VectorXd x = st.head(nx), z = st.tail(nd);
    ds.head(nx) = A * x + Bu * u + Bd * d;
    ds.tail(nd) = obs.derivative(t, z, u, x);
    return ds;
  };
  dobc::integrate<dobc::Rk4>(f, 0.0, T, s, 1e-4);
  Eigen::VectorXd x = s.head(nx), z = s.tail(nd);
  return obs.disturbance_output(z, x) - d;
}
}  // namespace

int main() {
  // ---- (2.24): e_d(t) = exp(-L Bd t) e_d(0) for constant d, square Bd (PROPOSED (2.21)
  // matrices of parameters.md item i, with a non-diagonal L so that -L Bd is not a multiple
  // of I: -L Bd = [-20 -5; 0 -10]).
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    Eigen::Vector2d Bu(0, 1);
    Eigen::Matrix2d Bd = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d L;
    L << 20, 5, 0, 10;
    dobc::LinearDo<2, 1, 2> obs(A, Bu, Bd, L);
    CHECK_NEAR(obs.error_matrix()(0, 0), -20.0, 0.0);
    CHECK_NEAR(obs.error_matrix()(0, 1), -5.0, 0.0);
    CHECK_NEAR(obs.error_matrix()(1, 1), -10.0, 0.0);
    Eigen::VectorXd d(2), x0(2);
    d << 2.0, 3.0;
    x0 << 0.5, -0.3;
    const Eigen::Vector2d e0 = L * Eigen::Vector2d(x0) - Eigen::Vector2d(d);  // z0 = 0
    for (double T : {0.05, 0.2}) {
      const Eigen::VectorXd e = continuous_error(obs, A, Bu, Bd, d, x0, T);
      const Eigen::Vector2d ref = expm_tri(-20, -5, -10, T) * e0;
      CHECK_NEAR(e(0), ref(0), 1e-9);
      CHECK_NEAR(e(1), ref(1), 1e-9);
    }
    // the same observer with dynamic sizes gives the same numbers
    dobc::LinearDo<> dyn{Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd),
                         Eigen::MatrixXd(L)};
    const Eigen::VectorXd ef = continuous_error(obs, A, Bu, Bd, d, x0, 0.2);
    const Eigen::VectorXd ed = continuous_error(dyn, Eigen::MatrixXd(A), Eigen::MatrixXd(Bu),
                                                Eigen::MatrixXd(Bd), d, x0, 0.2);
    CHECK_NEAR(ef(0), ed(0), 1e-14);
    CHECK_NEAR(ef(1), ed(1), 1e-14);
  }

  // ---- multi-input disturbance with a non-square Bd (nx = 3, nd = 2):
  // L Bd = [12 2; 0 15], so e_d(t) = exp([-12 -2; 0 -15] t) e_d(0).
  {
    Eigen::Matrix3d A;
    A << 0, 1, 0, 0, 0, 1, -6, -11, -6;
    Eigen::Vector3d Bu(0, 0, 1);
    Eigen::Matrix<double, 3, 2> Bd;
    Bd << 1, 0, 0, 1, 1, 1;
    Eigen::Matrix<double, 2, 3> L;
    L << 10, 0, 2, 0, 15, 0;
    dobc::LinearDo<3, 1, 2> obs(A, Bu, Bd, L);
    Eigen::VectorXd d(2), x0(3);
    d << -1.0, 0.7;
    x0 << 0.1, 0.2, -0.4;
    const Eigen::Vector2d e0 = L * Eigen::Vector3d(x0) - Eigen::Vector2d(d);
    const Eigen::VectorXd e = continuous_error(obs, A, Bu, Bd, d, x0, 0.15);
    const Eigen::Vector2d ref = expm_tri(-12, -2, -15, 0.15) * e0;
    CHECK_NEAR(e(0), ref(0), 1e-9);
    CHECK_NEAR(e(1), ref(1), 1e-9);
    // the sampled observer's transition matrix is exp(-L Bd Ts) exactly
    dobc::LinearDo<3, 1, 2> s(A, Bu, Bd, L, 0.01);
    const Eigen::Matrix2d E = expm_tri(-12, -2, -15, 0.01);
    CHECK_NEAR((s.transition() - E).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  }

  // ---- sampled vs continuous: same plant trajectory (u = sin(t_k) held), smooth d; the
  // sampled estimate converges with order 2 in Ts (first-order hold of x).
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    Eigen::Vector2d Bu(0, 1);
    Eigen::Matrix2d Bd = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d L = 20.0 * Eigen::Matrix2d::Identity();
    auto run = [&](double Ts, bool sampled) {
      dobc::LinearDo<2, 1, 2> obs(A, Bu, Bd, L, Ts);
      Eigen::Matrix<double, 4, 1> s = Eigen::Matrix<double, 4, 1>::Zero();
      s(0) = 0.3;
      obs.initialize(s.head<2>());
      s.tail<2>() = obs.state();
      const int n = static_cast<int>(std::lround(1.0 / Ts));
      for (int k = 0; k < n; ++k) {
        const double tk = k * Ts;
        Eigen::Matrix<double, 1, 1> u(std::sin(2.0 * tk));
        auto f = [&](double t, const Eigen::Matrix<double, 4, 1>& st) {
          Eigen::Vector2d dd(std::sin(3.0 * t), 1.0 + std::cos(t));
          Eigen::Matrix<double, 4, 1> ds;
          ds.head<2>() = A * st.head<2>() + Bu * u + Bd * dd;
          ds.tail<2>() = obs.derivative(t, st.tail<2>(), u, st.head<2>());
          return ds;
        };
        dobc::integrate<dobc::Rk4>(f, tk, tk + Ts, s, 1e-4);
        if (sampled) obs.step(Ts, u, s.head<2>());
      }
      Eigen::Vector2d x = s.head<2>();
      return sampled ? Eigen::Vector2d(obs.disturbance_estimate()) : Eigen::Vector2d(obs.disturbance_output(s.tail<2>(), x));
    };
    const double e1 = (run(0.02, true) - run(0.02, false)).norm();
    const double e2 = (run(0.01, true) - run(0.01, false)).norm();
    const double e3 = (run(0.005, true) - run(0.005, false)).norm();
    CHECK(e1 > 1e-6);  // the difference is real, not zero
    CHECK_NEAR(std::log2(e1 / e2), 2.0, 0.15);
    CHECK_NEAR(std::log2(e2 / e3), 2.0, 0.15);
  }

  // ---- non-finite data is rejected and the state held; the observer continues afterwards
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    dobc::LinearDo<2, 1, 2> obs(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                                Eigen::Matrix2d::Identity() * 20.0, 0.01);
    Eigen::Matrix<double, 1, 1> u(0.5);
    CHECK(obs.step(0.01, u, Eigen::Vector2d(0.1, 0.2)) == dobc::StepStatus::ok);
    const Eigen::Vector2d z = obs.state(), e = obs.disturbance_estimate();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(obs.step(0.01, u, Eigen::Vector2d(nan, 0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(0.01, Eigen::Matrix<double, 1, 1>(INFINITY), Eigen::Vector2d(0.1, 0.2)) ==
          dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.step(nan, u, Eigen::Vector2d(0.1, 0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(obs.state() == z);
    CHECK(obs.disturbance_estimate() == e);
    CHECK(obs.step(0.01, u, Eigen::Vector2d(0.1, 0.2)) == dobc::StepStatus::ok);
    CHECK(obs.state() != z);
  }

  // ---- bad parameters are rejected with the parameter named
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    Eigen::Vector2d Bu(0, 1);
    Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d Lbad;
    Lbad << 1, 0, 0, -1;  // -L Bd has the eigenvalue +1
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, Lbad)), "L");
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, Eigen::Matrix2d::Zero())), "L");
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, I, -0.1)), "Ts");
    Eigen::Matrix2d Anan = A;
    Anan(0, 0) = NAN;
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(Anan, Bu, I, I)), "A");
    CHECK_THROWS_NAMING((dobc::LinearDo<>(Eigen::MatrixXd(A), Eigen::MatrixXd::Zero(3, 1),
                                          Eigen::MatrixXd(I), Eigen::MatrixXd(I))),
                        "Bu");
    CHECK_THROWS_NAMING((dobc::LinearDo<>(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu),
                                          Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(3, 2))),
                        "L");
  }

  // ---- step() and derivative() allocate nothing (fixed sizes, and dynamic sizes with the
  // in-place derivative)
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    dobc::LinearDo<2, 1, 2> fx(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                               Eigen::Matrix2d::Identity() * 20.0, 0.01);
    dobc::LinearDo<> dy(Eigen::MatrixXd(A), Eigen::MatrixXd(Eigen::Vector2d(0, 1)),
                        Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2) * 20.0, 0.01);
    Eigen::Matrix<double, 1, 1> u(0.5);
    Eigen::Vector2d x(0.1, 0.2);
    Eigen::VectorXd ud = u, xd = x, zd = Eigen::VectorXd::Zero(2), dzd(2);
    Eigen::Vector2d dzf;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) {
      fx.step(0.01, u, x);
      dy.step(0.01, ud, xd);
      dzf = fx.derivative(0.0, fx.state(), u, x);
      dy.derivative(0.0, zd, ud, xd, dzd);
    }
    CHECK(g.count() == 0);
    CHECK_NEAR((fx.disturbance_estimate() - Eigen::Vector2d(dy.disturbance_estimate())).norm(), 0.0, 1e-12);
    CHECK_NEAR((dzf - Eigen::Vector2d(fx.derivative(0.0, fx.state(), u, x))).norm(), 0.0, 0.0);
  }
  return dobc_test::report("test_observers_linear_do");
}
