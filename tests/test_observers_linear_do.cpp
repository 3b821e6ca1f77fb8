// Time-domain linear DO (2.22): the error decays exactly with exp(-L Bd t) (2.24) for
// constant disturbances (closed form of the triangular matrix exponential), for square and
// non-square (multi-input) Bd, fixed and dynamic sizes; the sampled observer converges to the
// continuous one with order 2; rejection of bad gains and non-finite data; no allocation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/observers/linear_do.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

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
    dobc::LinearDo<2, 1, 2> obs(A, Bu, Bd, L, 0.0);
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
                         Eigen::MatrixXd(L), 0.0};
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
    dobc::LinearDo<3, 1, 2> obs(A, Bu, Bd, L, 0.0);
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
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, Lbad, 0.0)), "L");
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, Eigen::Matrix2d::Zero(), 0.0)), "L");
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, I, I, -0.1)), "Ts");
    Eigen::Matrix2d Anan = A;
    Anan(0, 0) = NAN;
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(Anan, Bu, I, I, 0.0)), "A");
    CHECK_THROWS_NAMING((dobc::LinearDo<>(Eigen::MatrixXd(A), Eigen::MatrixXd::Zero(3, 1),
                                          Eigen::MatrixXd(I), Eigen::MatrixXd(I), 0.0)),
                        "Bu");
    CHECK_THROWS_NAMING((dobc::LinearDo<>(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu),
                                          Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(3, 2), 0.0)),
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
  // ---- issue 8 reliability rows and the conformance suite --------------------------------
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    const Eigen::Vector2d Bu(0, 1);
    const Eigen::Matrix2d Bd = Eigen::Matrix2d::Identity(), L = 20.0 * Eigen::Matrix2d::Identity();
    const double Ts = 1e-3;
    using V1 = Eigen::Matrix<double, 1, 1>;
    dobc::LinearDo<2, 1, 2> fx(A, Bu, Bd, L, Ts);
    dobc::LinearDo<> dy(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd), Eigen::MatrixXd(L), Ts);
    dobc_test::check_observer_conformance("LinearDo<2,1,2>", fx, Ts, V1(0.5), Eigen::Vector2d(0.1, -0.2));
    dobc_test::check_observer_conformance("LinearDo<>", dy, Ts, Eigen::VectorXd::Constant(1, 0.5),
                                          Eigen::VectorXd(Eigen::Vector2d(0.1, -0.2)));
    dobc_test::check_fixed_dynamic_agreement(
        "LinearDo fixed vs dynamic", fx, dy, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return Eigen::Vector2d(std::cos(0.02 * k), 0.3); },
        [](int k) { return Eigen::VectorXd::Constant(1, std::sin(0.01 * k)); },
        [](int k) { return Eigen::VectorXd(Eigen::Vector2d(std::cos(0.02 * k), 0.3)); }, 200, 1e-12);
    // run-time sizes take one packed pass over [z; d_hat] (detail::PackedProduct): up to 8
    // rows in fixed-size registers (2/1/2 above: 4 rows), more in a plain loop (5/2/5 here:
    // 10 rows); both agree with the fixed sizes and allocate nothing
    {
      Eigen::Matrix<double, 5, 5> A5;
      Eigen::Matrix<double, 5, 2> B5;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) A5(i, j) = (i == j ? -1.0 : 0.1 * std::sin(1.0 + i + 3.0 * j));
      for (int i = 0; i < 5; ++i) B5.row(i) << 0.2 * i, 1.0 - 0.1 * i;
      const Eigen::Matrix<double, 5, 5> Bd5 = Eigen::Matrix<double, 5, 5>::Identity(), L5 = 15.0 * Bd5;
      dobc::LinearDo<5, 2, 5> f5(A5, B5, Bd5, L5, Ts);
      dobc::LinearDo<> d5(Eigen::MatrixXd(A5), Eigen::MatrixXd(B5), Eigen::MatrixXd(Bd5), Eigen::MatrixXd(L5), Ts);
      using V2 = Eigen::Vector2d;
      using V5 = Eigen::Matrix<double, 5, 1>;
      auto uf = [](int k) { return V2(std::sin(0.01 * k), 0.5); };
      auto xf = [](int k) { V5 x; for (int i = 0; i < 5; ++i) x(i) = std::cos(0.02 * k + i); return x; };
      dobc_test::check_fixed_dynamic_agreement(
          "LinearDo<5,2,5> fixed vs dynamic (10 packed rows)", f5, d5, Ts, uf, xf,
          [&](int k) { return Eigen::VectorXd(uf(k)); }, [&](int k) { return Eigen::VectorXd(xf(k)); }, 300, 1e-12);
      // a non-finite x is rejected, the state and the estimate untouched (10-row path)
      const Eigen::VectorXd zs = d5.state(), es = d5.disturbance_estimate();
      Eigen::VectorXd xbad = Eigen::VectorXd(xf(0));
      xbad(4) = std::numeric_limits<double>::infinity();
      CHECK(d5.step(Ts, Eigen::VectorXd(uf(0)), xbad) == dobc::StepStatus::rejected_nonfinite);
      CHECK(d5.state() == zs);
      CHECK(d5.disturbance_estimate() == es);
      // u and x as a strided view and as an expression give the numbers of plain vectors
      dobc::LinearDo<> a = dy, b = dy;
      Eigen::MatrixXd U(3, 4), X(2, 2);
      U.setZero();
      for (int k = 0; k < 50; ++k) {
        U(0, 1) = std::sin(0.01 * k);
        X << std::cos(0.02 * k), 0.0, 0.3, 0.0;
        CHECK(a.step(Ts, U.col(1).head(1), X.col(0)) == dobc::StepStatus::ok);
        CHECK(b.step(Ts, U.row(0).segment(1, 1).transpose(), 2.0 * X.col(0) - X.col(0)) == dobc::StepStatus::ok);
      }
      CHECK(a.state() == b.state());
      CHECK(a.disturbance_estimate() == b.disturbance_estimate());
    }
    // wrong run-time sizes: rejected_size, nothing read past the buffers, state untouched
    const Eigen::VectorXd z0 = dy.state();
    CHECK(dy.step(Ts, Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Zero(1)) == dobc::StepStatus::rejected_size);
    CHECK(dy.step(Ts, Eigen::VectorXd::Constant(2, 0.5), Eigen::VectorXd::Zero(2)) == dobc::StepStatus::rejected_size);
    CHECK(dy.step(Ts, Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Zero(3)) == dobc::StepStatus::rejected_size);
    CHECK(dy.state() == z0);
    // dt rule: a jitter within 1e-6 relative uses the configured matrices, a dt that is not a
    // whole number of Ts is rejected_sample_time (never a re-discretisation, never an
    // allocation; dt = m Ts: the catch-up section below)
    {
      dobc::LinearDo<2, 1, 2> a = fx, b = fx;
      dobc::StepStatus s[4];
      Eigen::Vector2d zb1, zb2;
      long allocs = 0;
      {
        dobc_test::AllocGuard g;  // no CHECK inside: its message string allocates
        s[0] = a.step(Ts * (1 + 5e-7), V1(0.5), Eigen::Vector2d(0.1, 0.2));
        s[1] = b.step(Ts, V1(0.5), Eigen::Vector2d(0.1, 0.2));
        zb1 = b.state();
        s[2] = b.step(1.5 * Ts, V1(0.5), Eigen::Vector2d(0.1, 0.2));  // not a whole m
        s[3] = b.step(Ts * (1 + 2e-6), V1(0.5), Eigen::Vector2d(0.1, 0.2));
        zb2 = b.state();
        allocs = g.count();
      }
      CHECK(s[0] == dobc::StepStatus::ok);
      CHECK(s[1] == dobc::StepStatus::ok);
      CHECK(a.state() == zb1);
      CHECK(s[2] == dobc::StepStatus::rejected_sample_time);
      CHECK(s[3] == dobc::StepStatus::rejected_sample_time);
      CHECK(zb2 == zb1);
      CHECK(allocs == 0);
    }
    {
      dobc::LinearDo<2, 1, 2> c(A, Bu, Bd, L, 0.0);  // Ts = 0: continuous-only until discretize()
      CHECK(c.step(Ts, V1(0.5), Eigen::Vector2d(0.1, 0.2)) == dobc::StepStatus::rejected_sample_time);
      c.discretize(Ts);
      CHECK(c.step(Ts, V1(0.5), Eigen::Vector2d(0.1, 0.2)) == dobc::StepStatus::ok);
      CHECK_THROWS_NAMING(c.discretize(INFINITY), "Ts");
      CHECK_THROWS_NAMING(c.discretize(-1.0), "Ts");
      CHECK(c.sample_time() == Ts);
    }
    // reset(NaN) is refused (was accepted, then 100 "ok" steps with a NaN estimate)
    CHECK_THROWS_NAMING(fx.reset(Eigen::Vector2d(NAN, 0.0)), "z0");
    CHECK_THROWS_NAMING(dy.reset(Eigen::VectorXd::Zero(3)), "z0");
    // initialize(x0): z = -L x0, d_hat = 0; with d_hat0: z = d_hat0 - L x0
    fx.initialize(Eigen::Vector2d(0.1, 0.2), 1.0, Eigen::Vector2d(3.0, -1.0));
    CHECK_NEAR(fx.state()(0), 3.0 - 2.0, 1e-15);
    CHECK_NEAR(fx.state()(1), -1.0 - 4.0, 1e-15);
    CHECK(fx.time() == 1.0);
  }

  // ---- issue 27 items 1, 2 and 21: the run-time contract ----------------------------------
  // Ts a power of 2 (1/128 s): the clocks are sums of exact numbers, so "exactly t" is exact.
  {
    using V1 = Eigen::Matrix<double, 1, 1>;
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    const Eigen::Vector2d Bu(0, 1);
    const Eigen::Matrix2d Bd = Eigen::Matrix2d::Identity(), L = 20.0 * Eigen::Matrix2d::Identity();
    const double Ts = 1.0 / 128.0;
    dobc::LinearDo<2, 1, 2> fx(A, Bu, Bd, L, Ts);
    dobc::LinearDo<> dy(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd), Eigen::MatrixXd(L), Ts);
    fx.initialize(Eigen::Vector2d(0.3, -0.1));
    dy.initialize(Eigen::Vector2d(0.3, -0.1));
    auto uf = [](int k) { return V1(std::sin(0.05 * k)); };
    auto xf = [](int k) { return Eigen::Vector2d(std::cos(0.03 * k), 0.2 * std::sin(0.07 * k)); };
    auto ud = [&](int k) { return Eigen::VectorXd(uf(k)); };
    auto xd = [&](int k) { return Eigen::VectorXd(xf(k)); };
    // item 1: Ts is required, sample_time() reports it (0: continuous only); the message
    // says what Ts is and what 0 means
    CHECK(fx.sample_time() == Ts && dy.sample_time() == Ts);
    CHECK((dobc::LinearDo<2, 1, 2>(A, Bu, Bd, L, 0.0).sample_time() == 0.0));
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 1, 2>(A, Bu, Bd, L, -1.0)), "the loop's Ts");
    // snapshot (contract item 3) and the sample-time rule (item 4)
    dobc_test::check_snapshot("LinearDo<2,1,2>", fx, Ts, uf, xf, 6);
    dobc_test::check_snapshot("LinearDo<>", dy, Ts, ud, xd, 6);
    dobc_test::check_catch_up("LinearDo<2,1,2>", fx, Ts, uf(1), xf(1));
    dobc_test::check_catch_up("LinearDo<>", dy, Ts, ud(1), xd(1));
    {  // a non-contiguous measurement (a row of a matrix) in a run-time-sized catch-up
      Eigen::MatrixXd X(2, 2);
      X << 0.1, 0.2, 0.3, 0.4;
      dobc::LinearDo<> a = dy, b = dy;
      CHECK(a.step(3 * Ts, Eigen::VectorXd::Constant(1, 0.5), X.row(1).transpose()) == dobc::StepStatus::ok);
      for (int k = 0; k < 3; ++k) b.step(Ts, Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd(X.row(1).transpose()));
      CHECK(a.state() == b.state() && a.disturbance_estimate() == b.disturbance_estimate());
    }
    // item 2: a burst of n NaN measurements, then dt = (n + 1) Ts: the estimate rejoins the
    // observer fed every sample to 1e-6 within 100 samples (0.78 s; measured 73, 83, 93 for
    // n = 1, 3, 10: -L Bd = -20 I decays by e^{-20 Ts} = 0.855 per sample)
    for (int n : {1, 3, 10}) {
      const int kf = dobc_test::check_glitch_recovery("LinearDo<2,1,2>", fx, Ts, uf, xf, 40, n, 600, 1e-6, 100);
      const int kd = dobc_test::check_glitch_recovery("LinearDo<>", dy, Ts, ud, xd, 40, n, 600, 1e-6, 100);
      std::printf("LinearDo glitch recovery, burst of %d: %d samples (fixed), %d (dynamic)\n", n, kf, kd);
    }
    // item 21: the continuous form with pre-sized arguments and outputs, as a runner holds
    // them (blocks of one stacked state), allocates nothing for run-time sizes
    {
      Eigen::VectorXd c(5), dc = Eigen::VectorXd::Zero(5), d = Eigen::VectorXd::Zero(2);
      c << 0.1, -0.2, 0.3, 0.4, 0.5;
      const Eigen::VectorXd y = c.segment(2, 2), u = Eigen::VectorXd::Constant(1, 0.7);
      long allocs = 0;
      {
        dobc_test::AllocGuard g;
        dy.derivative(0.0, c.head(2), u, c.segment(2, 2), dc.head(2));
        dy.disturbance_output(c.head(2), c.segment(2, 2), d);
        dy.derivative(0.0, c.head(2), u, y, dc.head(2));
        allocs = g.count();
      }
      CHECK(allocs == 0);
      const Eigen::VectorXd z = c.head(2);
      CHECK(dc.head(2) == dy.derivative(0.0, z, u, y));
      CHECK(d == dy.disturbance_output(z, y));
      CHECK_NEAR(d(0), 0.1 + 20.0 * 0.3, 1e-15);  // d_hat = z + L x
    }
  }
  // ---- LinearDoHold::zoh_model (issue 25): exact on the sampled plant ---------------------
  // x_k = A_d x_{k-1} + G_u u_{k-1} + G_d d (u, d held; c2d_zoh): the estimate's error obeys
  // e_k = Phi e_{k-1} exactly, Phi = e^{-L Bd Ts}; with d = 0 the estimate is 0 to rounding,
  // while the default first-order hold sees an O(Ts^2) residual as a disturbance
  {
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -2.0, -3.0;
    const Eigen::Vector2d Bu(0.0, 1.0), Bd(0.0, 1.0);
    const Eigen::RowVector2d L(0.0, 5.0);  // -L Bd = -5
    const double Ts = 0.01;
    Eigen::Matrix<double, 2, 2> B2;
    B2 << Bu, Bd;
    const auto p = dobc::lti::c2d_zoh(A, B2, Ts);
    const double phi = std::exp(-5.0 * Ts);
    for (double d : {0.0, 0.7}) {
      dobc::LinearDo<2, 1, 1> zm(A, Bu, Bd, L, Ts, dobc::LinearDoHold::zoh_model);
      dobc::LinearDo<2, 1, 1> fo(A, Bu, Bd, L, Ts);
      dobc::LinearDo<2, 1, 1, float> zf(A, Bu, Bd, L, Ts, dobc::LinearDoHold::zoh_model);
      dobc::LinearDo<> zy(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd),
                          Eigen::MatrixXd(L), Ts, dobc::LinearDoHold::zoh_model);
      CHECK(zm.hold() == dobc::LinearDoHold::zoh_model && fo.hold() == dobc::LinearDoHold::first_order);
      Eigen::Vector2d x(0.3, -0.1);
      zm.initialize(x);
      fo.initialize(x);
      zf.initialize(x.cast<float>());
      zy.initialize(Eigen::VectorXd(x));
      double err = 0.0, fo_max = 0.0, f_err = 0.0, dyn_err = 0.0, ek = -d;
      for (int k = 1; k <= 400; ++k) {
        const double u = std::sin(0.05 * k) + 0.5;
        x = p.Ad * x + p.Bd.col(0) * u + p.Bd.col(1) * d;
        const Eigen::Matrix<double, 1, 1> uv(u);
        CHECK(zm.step(Ts, uv, x) == dobc::StepStatus::ok);
        CHECK(fo.step(Ts, uv, x) == dobc::StepStatus::ok);
        CHECK(zf.step(Ts, uv.cast<float>(), x.cast<float>()) == dobc::StepStatus::ok);
        CHECK(zy.step(Ts, Eigen::VectorXd(uv), Eigen::VectorXd(x)) == dobc::StepStatus::ok);
        ek *= phi;  // e_k = Phi e_{k-1}
        err = std::max(err, std::abs(zm.disturbance_estimate()(0) - d - ek));
        fo_max = std::max(fo_max, std::abs(fo.disturbance_estimate()(0) - d - ek));
        f_err = std::max(f_err, std::abs(double(zf.disturbance_estimate()(0)) - zm.disturbance_estimate()(0)));
        dyn_err = std::max(dyn_err, std::abs(zy.disturbance_estimate()(0) - zm.disturbance_estimate()(0)));
      }
      std::printf("LinearDoHold::zoh_model, d = %g: |e_k - Phi^k e_0| max %.2e (first-order hold "
                  "%.2e), float %.2e, run-time sizes %.2e\n", d, err, fo_max, f_err, dyn_err);
      CHECK(err < 1e-12);
      CHECK(fo_max > 1e3 * err + 1e-9);  // the default hold is not exact on the sampled plant
      CHECK(f_err < 1e-5);
      CHECK(dyn_err < 1e-12);
    }
    // G_d of a full period of an undamped mode vanishes: named, not a garbage inverse
    Eigen::Matrix2d W;
    W << 0.0, 1.0, -1.0, 0.0;
    const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
    CHECK_THROWS_NAMING((dobc::LinearDo<2, 2, 2>(W, I2, I2, I2, 2.0 * M_PI, dobc::LinearDoHold::zoh_model)), "Bd");
    CHECK_NEAR(dobc::LinearDo<2, 2, 2>(W, I2, I2, I2, 2.0 * M_PI).transition()(0, 0),
               std::exp(-2.0 * M_PI), 1e-15);  // the default hold is defined there
  }
  // ---- propose / commit (fixed sizes; issue 29): step() in two halves -------------------
  // A 3-state plant with three disturbance channels (the shape of the MAGLEV DO (12.19), L =
  // 40 I). propose() leaves the observer as it was (every accessor bit for bit); commit() of
  // its candidate is what step() does; the written-out products (core/entries.hpp) against the
  // run-time-sized observer (Eigen's kernels, another code path) to rounding; a candidate
  // that is not committed is forgotten; the catch-up (dt = 3 Ts) and a non-finite x; float.
  {
    Eigen::Matrix3d A;
    A << 0, 1, 0, 30, 0, -2, 0, 0, -50;
    const Eigen::Vector3d Bu(0, 0, 20);
    const Eigen::Matrix3d Bd = Eigen::Vector3d(1.0, 2.0, 0.5).asDiagonal();
    const Eigen::Matrix3d L = 40.0 * Eigen::Matrix3d::Identity();
    const double Ts = 1e-3;
    dobc::LinearDo<3, 1, 3> a(A, Bu, Bd, L, Ts), b = a;
    dobc::LinearDo<> dyn(A, Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd), Eigen::MatrixXd(L), Ts);
    static_assert(dobc::LinearDo<3, 1, 3>::conditional_step, "fixed sizes offer propose/commit");
    static_assert(!dobc::LinearDo<>::conditional_step, "run-time sizes do not");
    bool unchanged = true, same = true, close = true, forgotten = true;
    for (int k = 0; k < 400; ++k) {
      const double t = Ts * k;
      const Eigen::Vector3d x(std::sin(3 * t), 0.1 * std::cos(5 * t), 0.01 * t);
      const Eigen::Matrix<double, 1, 1> u(std::sin(7 * t));
      const double dt = (k == 0) ? Ts : (k == 200 ? 3 * Ts : Ts);  // one catch-up sample
      const auto snap = a.snapshot();
      dobc::LinearDo<3, 1, 3>::Candidate c;
      const dobc::StepStatus st = a.propose(dt, u, x, c);
      const auto after = a.snapshot();
      unchanged = unchanged && after.z == snap.z && after.est == snap.est &&
                  after.x_prev == snap.x_prev && after.t == snap.t &&
                  after.have_prev == snap.have_prev && a.time() == b.time();
      if (k % 50 == 7) {  // a candidate proposed and dropped: the next sample as if never formed
        dobc::LinearDo<3, 1, 3>::Candidate drop;
        forgotten = forgotten && a.propose(dt, u, Eigen::Vector3d(9, 9, 9), drop) ==
                                     dobc::StepStatus::ok;
      }
      CHECK(st == dobc::StepStatus::ok);
      if (st == dobc::StepStatus::ok) a.commit(c);
      CHECK(b.step(dt, u, x) == dobc::StepStatus::ok);
      CHECK(dyn.step(dt, Eigen::VectorXd(u), Eigen::VectorXd(x)) == dobc::StepStatus::ok);
      same = same && a.state() == b.state() && a.disturbance_estimate() == b.disturbance_estimate() &&
             a.time() == b.time();
      for (int i = 0; i < 3; ++i)
        close = close && std::abs(a.disturbance_estimate()(i) - dyn.disturbance_estimate()(i)) <=
                             1e-12 * (1.0 + std::abs(dyn.disturbance_estimate()(i)));
    }
    CHECK(unchanged);
    CHECK(same);
    CHECK(close);
    CHECK(forgotten);
    CHECK(a.time() == dyn.time());
    // a non-finite x: rejected, the candidate not meaningful, nothing changed
    {
      const auto snap = a.snapshot();
      dobc::LinearDo<3, 1, 3>::Candidate c;
      const Eigen::Vector3d bad(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0);
      CHECK(a.propose(Ts, Eigen::Matrix<double, 1, 1>(0.0), bad, c) ==
            dobc::StepStatus::rejected_nonfinite);
      CHECK(a.propose(0.5 * Ts, Eigen::Matrix<double, 1, 1>(0.0), Eigen::Vector3d::Zero(), c) ==
            dobc::StepStatus::rejected_sample_time);
      CHECK(a.snapshot().z == snap.z && a.snapshot().est == snap.est);
    }
    // float (the increment form): propose + commit against step(), and within float rounding
    // of the double observer
    dobc::LinearDo<3, 1, 3, float> fa(A, Bu, Bd, L, Ts), fb = fa;
    bool fsame = true;
    double worst = 0.0;
    dobc::LinearDo<3, 1, 3> d2(A, Bu, Bd, L, Ts);
    for (int k = 0; k < 400; ++k) {
      const double t = Ts * k;
      const Eigen::Vector3d x(std::sin(3 * t), 0.1 * std::cos(5 * t), 0.01 * t);
      const Eigen::Vector3f xf = x.cast<float>();
      const Eigen::Matrix<float, 1, 1> uf(static_cast<float>(std::sin(7 * t)));
      const double dt = k == 200 ? 3 * Ts : Ts;
      dobc::LinearDo<3, 1, 3, float>::Candidate c;
      const dobc::StepStatus st = fa.propose(dt, uf, xf, c);
      CHECK(st == dobc::StepStatus::ok);
      if (st == dobc::StepStatus::ok) fa.commit(c);
      CHECK(fb.step(dt, uf, xf) == dobc::StepStatus::ok);
      CHECK(d2.step(dt, uf.cast<double>(), xf.cast<double>()) == dobc::StepStatus::ok);
      fsame = fsame && fa.state() == fb.state() &&
              fa.disturbance_estimate() == fb.disturbance_estimate() && fa.time() == fb.time();
      for (int i = 0; i < 3; ++i)
        worst = std::max(worst, std::abs(double(fa.disturbance_estimate()(i)) -
                                         d2.disturbance_estimate()(i)));
    }
    CHECK(fsame);
    CHECK(worst < 1e-4);
    CHECK_NEAR(fa.time(), d2.time(), 1e-12);
  }

  return dobc_test::report("test_observers_linear_do");
}
