// The generalized ESO (6.12) of observers/geso.hpp and its design (design/geso.hpp):
//   - the extended model (6.7) of example (6.30) and the closed-form bandwidth gains
//     l1 = 3w - 1, l2 = 3w^2 - 3w - 1 - w^3, l3 = w^3 (characteristic polynomial of A_e);
//   - the sampled step() is the exact solution of the continuous observer with u held and y
//     linear between samples (against a fine RK4 of derivative());
//   - constant d: d_hat -> d and x_hat -> x, single- and multi-output (MIMO, q = 2, r = 2);
//   - MIMO GESOBC (6.14) with the 2 x 2 gain (6.15): offset-free, the Kd = 0 loop keeps
//     -C Af^-1 Bd d;
//   - conformance suite, fixed = dynamic sizes, named errors.
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/geso.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/observers/geso.hpp"
#include "dobc/plants/example_6_30.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using P = dobc::plants::Example6_30;
using V1 = Eigen::Matrix<double, 1, 1>;
using Geso = dobc::GeneralizedEso<2, 1, 1, 1>;
using GesoD = dobc::GeneralizedEso<>;

// |det(sI - M) - prod(s - p_i)| relative, at a few points s
double charpoly_error(const Eigen::MatrixXd& M, const Eigen::VectorXcd& p) {
  double worst = 0.0;
  for (double s : {-1.0, 0.5, 2.0, 7.0}) {
    std::complex<double> ref(1.0, 0.0);
    for (Eigen::Index i = 0; i < p.size(); ++i) ref *= (s - p(i));
    const double got = (s * Eigen::MatrixXd::Identity(M.rows(), M.cols()) - M).determinant();
    worst = std::max(worst, std::abs(got - ref.real()) / std::max(1.0, std::abs(ref)));
  }
  return worst;
}
// The GESO gain of the MIMO example below without the multi-output placement (design::geso_gain
// with several outputs instantiates design::place_observer, about 80 s of compile time; that
// path is tested in tests/test_design_place.cpp): x3 and d2 only see y2 = x3, so with
// L(x3, y1) = L(d2, y1) = 0 the error matrix is block triangular and its eigenvalues are those of
// the two single-output GESOs on (A1 = [0 1; -1 -2], bd1 = [1; 0], c1 = [1 0]) (poles p1) and
// (A2 = -3, bd2 = 1, c2 = 1) (poles p2), each placed by design::geso_gain (Ackermann).
Eigen::Matrix<double, 5, 2> mimo_gain(const Eigen::Vector3d& p1, const Eigen::Vector2d& p2) {
  Eigen::Matrix2d A1;
  A1 << 0, 1, -1, -2;
  const Eigen::VectorXd l1 =
      dobc::design::geso_gain(A1, Eigen::Vector2d(1, 0), Eigen::RowVector2d(1, 0), p1);
  const Eigen::VectorXd l2 = dobc::design::geso_gain(Eigen::Matrix<double, 1, 1>(-3.0),
                                                     Eigen::Matrix<double, 1, 1>(1.0),
                                                     Eigen::Matrix<double, 1, 1>(1.0), p2);
  Eigen::Matrix<double, 5, 2> L = Eigen::Matrix<double, 5, 2>::Zero();  // rows x1 x2 x3 d1 d2
  L(0, 0) = l1(0);
  L(1, 0) = l1(1);
  L(3, 0) = l1(2);
  L(2, 1) = l2(0);
  L(4, 1) = l2(1);
  return L;
}
}  // namespace

int main() {
  // ---- extended model (6.7) and the bandwidth gains of (6.30) -----------------------------
  {
    const auto m = dobc::design::extended_model(P::A(), P::bu(), P::bd(), P::C());
    Eigen::Matrix3d Abar;
    Abar << 0, 1, 1, -2, -1, 0, 0, 0, 0;
    CHECK((m.A - Abar).norm() == 0.0);
    CHECK((m.Bu - Eigen::Vector3d(0, 1, 0)).norm() == 0.0);
    CHECK((m.C - Eigen::RowVector3d(1, 0, 0)).norm() == 0.0);
    for (double w : {1.0, 5.0, 10.0, 30.0}) {
      const Eigen::VectorXd L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), w);
      CHECK(L.size() == 3);
      CHECK_NEAR(L(0), 3 * w - 1, 1e-9 * w * w * w);
      CHECK_NEAR(L(1), 3 * w * w - 3 * w - 1 - w * w * w, 1e-9 * w * w * w);
      CHECK_NEAR(L(2), w * w * w, 1e-9 * w * w * w);
      const Geso g(P::A(), P::bu(), P::bd(), P::C(), L, 0.0);
      CHECK(charpoly_error(g.error_matrix(), Eigen::VectorXcd::Constant(3, -w)) < 1e-9);
    }
    // the book-map values: w = 10 -> [29, -731, 1000]; the Chapter 6 scenario: w = 5 -> [14, -66, 125]
    const Eigen::VectorXd L10 = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 10.0);
    CHECK_NEAR(L10(0), 29.0, 1e-9);
    CHECK_NEAR(L10(1), -731.0, 1e-8);
    CHECK_NEAR(L10(2), 1000.0, 1e-8);
    // distinct (complex) poles
    Eigen::VectorXcd p(3);
    p << std::complex<double>(-2, 3), std::complex<double>(-2, -3), -6.0;
    const Geso g(P::A(), P::bu(), P::bd(), P::C(), dobc::design::geso_gain(P::A(), P::bd(), P::C(), p), 0.0);
    CHECK(charpoly_error(g.error_matrix(), p) < 1e-9);
  }

  // ---- step() = exact solution of (6.12) for u held, y linear between samples --------------
  {
    const double Ts = 0.02;
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 8.0);
    Geso g(P::A(), P::bu(), P::bd(), P::C(), L, Ts);
    g.initialize(V1(0.3));
    Eigen::Vector3d z = g.state();
    double y_prev = 0.3;
    double worst = 0.0;
    for (int k = 1; k <= 50; ++k) {
      const double u = std::sin(0.3 * k), y = 0.3 + 0.2 * std::sin(0.11 * k);
      // fine RK4 of dz = Ae z + Bbar u + L y(t), y(t) linear from y_prev to y
      const int N = 200;
      const double h = Ts / N;
      auto yt = [&](double s) { return V1(y_prev + (y - y_prev) * s / Ts); };
      for (int i = 0; i < N; ++i) {
        const double s = i * h;
        const Eigen::Vector3d k1 = g.derivative(0.0, z, V1(u), yt(s));
        const Eigen::Vector3d k2 = g.derivative(0.0, Eigen::Vector3d(z + 0.5 * h * k1), V1(u), yt(s + 0.5 * h));
        const Eigen::Vector3d k3 = g.derivative(0.0, Eigen::Vector3d(z + 0.5 * h * k2), V1(u), yt(s + 0.5 * h));
        const Eigen::Vector3d k4 = g.derivative(0.0, Eigen::Vector3d(z + h * k3), V1(u), yt(s + h));
        z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      CHECK(g.step(Ts, V1(u), V1(y)) == dobc::StepStatus::ok);
      worst = std::max(worst, (g.state() - z).norm());
      y_prev = y;
    }
    CHECK(worst < 1e-10);
    CHECK(Eigen::MatrixXd(g.transition()).isApprox(Eigen::MatrixXd(Eigen::MatrixXd(g.error_matrix()) * Ts).exp(), 1e-12));
    CHECK(g.disturbance_estimate()(0) == g.state()(2));
    CHECK(g.state_estimate() == g.state().head<2>());
  }

  // ---- constant disturbance: d_hat -> d, x_hat -> x (SISO, (6.30)'s linear part) ------------
  {
    const double Ts = 0.01, d = 0.7, u = 0.3;
    Geso g(P::A(), P::bu(), P::bd(), P::C(), dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 6.0), Ts);
    g.initialize(V1(0.0));
    // exact plant samples: x_k = e^{A Ts} x_{k-1} + int e^{A s} ds (bu u + bd d)
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, 3);
    M.topLeftCorner(2, 2) = P::A();
    M.topRightCorner(2, 1) = P::bu() * u + P::bd() * d;
    const Eigen::Matrix3d E = Eigen::MatrixXd(M * Ts).exp();
    Eigen::Vector2d x(0.0, 0.0);
    for (int k = 0; k < 3000; ++k) {
      x = E.topLeftCorner<2, 2>() * x + E.topRightCorner<2, 1>();
      g.step(Ts, V1(u), V1(x(0)));
    }
    CHECK_NEAR(g.disturbance_estimate()(0), d, 1e-9);
    CHECK((g.state_estimate() - x).norm() < 1e-9);
    // the equilibrium of the plant: x = -A^{-1}(bu u + bd d)
    CHECK((x + P::A().inverse() * (P::bu() * u + P::bd() * d)).norm() < 1e-5);  // plant poles -0.5 +/- 1.32i, 30 s
  }

  // ---- multi-output, two disturbances (MIMO form): n = 3, m = 2, q = 2, r = 2 --------------
  {
    Eigen::Matrix3d A;
    A << 0, 1, 0, -1, -2, 1, 0, 0, -3;
    Eigen::Matrix<double, 3, 2> Bu, Bd;
    Bu << 0, 0, 1, 0, 0, 1;
    Bd << 1, 0, 0, 0, 0, 1;
    Eigen::Matrix<double, 2, 3> C;
    C << 1, 0, 0, 0, 0, 1;
    Eigen::VectorXd poles(5);
    poles << -4, -5, -6, -7, -8;
    const Eigen::MatrixXd L = mimo_gain(Eigen::Vector3d(-4, -5, -6), Eigen::Vector2d(-7, -8));
    using G5 = dobc::GeneralizedEso<3, 2, 2, 2>;
    const double Ts = 0.01;
    G5 g(A, Bu, Bd, C, Eigen::Matrix<double, 5, 2>(L), Ts);
    CHECK(charpoly_error(g.error_matrix(), poles.cast<std::complex<double>>()) < 1e-8);
    const Eigen::Vector2d d(0.4, -0.8), u(0.2, -0.1);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(4, 4);
    M.topLeftCorner(3, 3) = A;
    M.topRightCorner(3, 1) = Bu * u + Bd * d;
    const Eigen::Matrix<double, 4, 4> E = Eigen::MatrixXd(M * Ts).exp();
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    g.initialize(Eigen::Vector2d::Zero());
    for (int k = 0; k < 2000; ++k) {
      x = E.topLeftCorner<3, 3>() * x + E.topRightCorner<3, 1>();
      g.step(Ts, u, Eigen::Vector2d(C * x));
    }
    CHECK((g.disturbance_estimate() - d).norm() < 1e-9);
    CHECK((g.state_estimate() - x).norm() < 1e-9);
    // the dynamic-size observer equals the fixed-size one
    dobc::GeneralizedEso<> gd(Eigen::MatrixXd(A), Eigen::MatrixXd(Bu), Eigen::MatrixXd(Bd),
                              Eigen::MatrixXd(C), L, Ts);
    G5 gf(A, Bu, Bd, C, Eigen::Matrix<double, 5, 2>(L), Ts);
    gd.initialize(Eigen::VectorXd::Zero(2));
    gf.initialize(Eigen::Vector2d::Zero());
    dobc_test::check_fixed_dynamic_agreement(
        "GeneralizedEso<3,2,2,2> vs <>", gf, gd, Ts,
        [](int k) { return Eigen::Vector2d(std::sin(0.01 * k), 0.3); },
        [](int k) { return Eigen::Vector2d(std::cos(0.02 * k), 0.1 * k * 0.01); },
        [](int k) { return Eigen::VectorXd(Eigen::Vector2d(std::sin(0.01 * k), 0.3)); },
        [](int k) { return Eigen::VectorXd(Eigen::Vector2d(std::cos(0.02 * k), 0.1 * k * 0.01)); },
        400, 1e-12);
    CHECK(gd.step(Ts, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)) == dobc::StepStatus::rejected_size);
    CHECK(gd.step(Ts, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)) == dobc::StepStatus::rejected_size);
  }

  // ---- multi-input multi-output GESOBC (6.14): u = Kx x_hat + Kd d_hat, Kd (2 x 2) of (6.15) ----
  {
    Eigen::Matrix3d A;
    A << 0, 1, 0, -1, -2, 1, 0, 0, -3;
    Eigen::Matrix<double, 3, 2> Bu, Bd;
    Bu << 0, 0, 1, 0, 0, 1;
    Bd << 1, 0, 0, 0, 0, 1;  // d1 on x1: not in the input channels (mismatched)
    Eigen::Matrix<double, 2, 3> C;
    C << 1, 0, 0, 0, 0, 1;
    Eigen::Matrix<double, 2, 3> Kx;
    Kx << -2, -2, 0, 0, 0, -2;  // A + Bu Kx: eigenvalues -1, -3, -5
    const Eigen::MatrixXd Kd = dobc::design::compensation_gain(A, Bu, C, Kx, Bd);
    using G5 = dobc::GeneralizedEso<3, 2, 2, 2>;
    const double Ts = 0.01;
    const Eigen::Vector2d d(0.4, -0.8);
    Eigen::MatrixXd B(3, 4);
    B << Bu, Bd;
    const auto ab = dobc::lti::c2d_zoh(Eigen::MatrixXd(A), B, Ts);  // exact plant samples
    const Eigen::Matrix3d Af = A + Bu * Kx;
    for (int with_kd = 0; with_kd < 2; ++with_kd) {
      G5 g(A, Bu, Bd, C, mimo_gain(Eigen::Vector3d(-6, -7, -8), Eigen::Vector2d(-9, -10)), Ts);
      g.initialize(Eigen::Vector2d::Zero());
      const Eigen::Matrix2d K = with_kd ? Eigen::Matrix2d(Kd) : Eigen::Matrix2d::Zero();
      auto c = dobc::make_dobc_estimated(g, dobc::StateFeedback<2, 3>(Kx), K);
      c.start(0.0, Eigen::Vector2d::Zero());
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      Eigen::Vector2d u = Eigen::Vector2d::Zero();
      for (int k = 0; k <= 4000; ++k) {
        u = c.update(k * Ts, k == 0 ? 0.0 : Ts, Eigen::Vector2d(C * x), Eigen::Vector3d::Zero(), u);
        Eigen::Vector4d ud;
        ud << u, d;
        x = ab.Ad * x + ab.Bd * ud;
      }
      const Eigen::Vector2d y = C * x;
      if (with_kd) {
        CHECK(y.norm() < 1e-9);  // offset-free in both outputs
        CHECK((c.disturbance_estimate() - d).norm() < 1e-9);
      } else {
        // Kd = 0: the offset -C Af^-1 Bd d of the baseline (with x_hat -> x)
        CHECK((y + C * Af.inverse() * Bd * d).norm() < 1e-9);
        CHECK(y.norm() > 0.1);
      }
    }
  }

  // ---- initialize: x_hat = C^+ y0, d_hat = 0 --------------------------------------------------
  {
    Geso g(P::A(), P::bu(), P::bd(), P::C(), dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0), 0.01);
    g.initialize(V1(0.5), 2.0);
    CHECK(g.state() == Eigen::Vector3d(0.5, 0.0, 0.0));
    CHECK(g.disturbance_estimate()(0) == 0.0);
    CHECK(g.time() == 2.0);
    g.initialize(V1(0.5), 0.0, Eigen::Vector2d(0.5, -1.0));
    CHECK(g.state() == Eigen::Vector3d(0.5, -1.0, 0.0));
    CHECK(g.state_estimate() == Eigen::Vector2d(0.5, -1.0));
    CHECK_THROWS_NAMING(g.initialize(V1(0.5), 0.0, Eigen::Vector2d(std::nan(""), 0.0)), "x_hat0");
  }

  // ---- conformance suite (fixed and dynamic sizes) ------------------------------------------
  {
    const double Ts = 0.01;
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0);
    const Geso fx(P::A(), P::bu(), P::bd(), P::C(), L, Ts);
    const GesoD dy(Eigen::MatrixXd(P::A()), Eigen::MatrixXd(P::bu()), Eigen::MatrixXd(P::bd()),
                   Eigen::MatrixXd(P::C()), Eigen::MatrixXd(L), Ts);
    dobc_test::check_observer_conformance("GeneralizedEso<2,1,1,1>", fx, Ts, V1(0.5), V1(0.2));
    dobc_test::check_observer_conformance("GeneralizedEso<>", dy, Ts, Eigen::VectorXd::Constant(1, 0.5),
                                          Eigen::VectorXd::Constant(1, 0.2));
    Geso a = fx;
    GesoD b = dy;
    a.initialize(V1(0.1));
    b.initialize(Eigen::VectorXd::Constant(1, 0.1));
    dobc_test::check_fixed_dynamic_agreement(
        "GeneralizedEso fixed vs dynamic", a, b, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return V1(std::cos(0.02 * k)); },
        [](int k) { return Eigen::VectorXd::Constant(1, std::sin(0.01 * k)); },
        [](int k) { return Eigen::VectorXd::Constant(1, std::cos(0.02 * k)); }, 300, 1e-12);
    Geso c = fx;
    CHECK(c.step(0.015, V1(0.0), V1(0.0)) == dobc::StepStatus::rejected_sample_time);
    CHECK(c.step(0.02, V1(0.0), V1(0.0)) == dobc::StepStatus::ok);  // 2 Ts: a catch-up (below)
    const Geso cont(P::A(), P::bu(), P::bd(), P::C(), L, 0.0);
    Geso cc = cont;
    CHECK(cc.step(Ts, V1(0.0), V1(0.0)) == dobc::StepStatus::rejected_sample_time);
    cc.discretize(Ts);
    CHECK(cc.step(Ts, V1(0.0), V1(0.0)) == dobc::StepStatus::ok);
    // the stored estimates follow set_state
    cc.set_state(1.0, Eigen::Vector3d(0.1, 0.2, 0.3), V1(0.0));
    CHECK(cc.disturbance_estimate()(0) == 0.3 && cc.state_estimate() == Eigen::Vector2d(0.1, 0.2));
  }

  // ---- the run-time contract (issue 27 items 1, 2): snapshot, catch-up, glitch recovery ---------
  {
    const double Ts = 0.01;
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0);
    Geso fx(P::A(), P::bu(), P::bd(), P::C(), L, Ts);
    GesoD dy(Eigen::MatrixXd(P::A()), Eigen::MatrixXd(P::bu()), Eigen::MatrixXd(P::bd()),
             Eigen::MatrixXd(P::C()), Eigen::MatrixXd(L), Ts);
    fx.initialize(V1(0.1));
    dy.initialize(Eigen::VectorXd::Constant(1, 0.1));
    // snapshot: save, step, restore -> every accessor bit for bit, allocation-free (dynamic too)
    dobc_test::check_snapshot("GeneralizedEso<2,1,1,1>", fx, Ts, [](int k) { return V1(0.3 * std::sin(0.1 * k)); },
                              [](int k) { return V1(0.1 + 0.05 * k); }, 6);
    dobc_test::check_snapshot("GeneralizedEso<>", dy, Ts,
                              [](int k) { return Eigen::VectorXd::Constant(1, 0.3 * std::sin(0.1 * k)); },
                              [](int k) { return Eigen::VectorXd::Constant(1, 0.1 + 0.05 * k); }, 6);
    // dt = m Ts: bit for bit m steps of Ts (u and y held), allocation-free; other dt rejected
    dobc_test::check_catch_up("GeneralizedEso<2,1,1,1>", fx, Ts, V1(0.5), V1(0.2));
    dobc_test::check_catch_up("GeneralizedEso<>", dy, Ts, Eigen::VectorXd::Constant(1, 0.5),
                              Eigen::VectorXd::Constant(1, 0.2));
    // the old rule rejected every dt but Ts: the sample after one glitch was lost as well
    Geso g2 = fx;
    CHECK(g2.step(2.0 * Ts, V1(0.5), V1(0.2)) == dobc::StepStatus::ok);
    CHECK(g2.time() == fx.time() + 2.0 * Ts);
  }
  {
    // Glitch recovery (issue 27 item 2) on (6.30)'s linear part, exact plant samples from
    // x(0) = (1, 0) with u = 0.3, d = 0.7 (y moves: plant poles -0.5 +/- 1.32i), observer poles
    // at -5, Ts = 2^-7 s: a burst of n NaN samples at t = 1 s, then the good sample with
    // dt = (n + 1) Ts (m = n + 1 updates with y held at the newest). The estimate rejoins the
    // undisturbed one to 1e-6 within the number of samples asserted (docs/observers/geso.md).
    const double Ts = 1.0 / 128.0, u = 0.3, d = 0.7;
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0);
    Geso g(P::A(), P::bu(), P::bd(), P::C(), L, Ts);
    g.initialize(V1(1.0));
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, 3);
    M.topLeftCorner(2, 2) = P::A();
    M.topRightCorner(2, 1) = P::bu() * u + P::bd() * d;
    const Eigen::Matrix3d E = Eigen::MatrixXd(M * Ts).exp();
    std::vector<double> ys(1200);
    Eigen::Vector2d x(1.0, 0.0);
    for (std::size_t k = 1; k < ys.size(); ++k) {
      x = E.topLeftCorner<2, 2>() * x + E.topRightCorner<2, 1>();
      ys[k] = x(0);
    }
    auto uf = [&](int) { return V1(u); };
    auto yf = [&](int k) { return V1(ys[static_cast<std::size_t>(k)]); };
    const int k1 = dobc_test::check_glitch_recovery("GeneralizedEso burst 1", g, Ts, uf, yf, 128, 1, 1100, 1e-6, 320);
    const int k5 = dobc_test::check_glitch_recovery("GeneralizedEso burst 5", g, Ts, uf, yf, 128, 5, 1100, 1e-6, 400);
    std::printf("GESO glitch recovery to 1e-6: burst 1 -> %d samples, burst 5 -> %d samples\n", k1, k5);
  }

  // ---- named errors ----------------------------------------------------------------------------
  {
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0);
    const Eigen::MatrixXd A = P::A(), bu = P::bu(), bd = P::bd(), C = P::C(), Ld = L;
    CHECK_THROWS_NAMING((void)GesoD(Eigen::MatrixXd::Zero(2, 3), bu, bd, C, Ld, 0.0), "A");
    CHECK_THROWS_NAMING((void)GesoD(A, Eigen::MatrixXd::Zero(3, 1), bd, C, Ld, 0.0), "Bu");
    CHECK_THROWS_NAMING((void)GesoD(A, bu, Eigen::MatrixXd::Zero(3, 1), C, Ld, 0.0), "Bd");
    CHECK_THROWS_NAMING((void)GesoD(A, bu, bd, Eigen::MatrixXd::Zero(1, 3), Ld, 0.0), "C");
    CHECK_THROWS_NAMING((void)GesoD(A, bu, bd, C, Eigen::MatrixXd::Zero(2, 1), 0.0), "L");
    CHECK_THROWS_NAMING((void)Geso(P::A(), P::bu(), P::bd(), P::C(), Eigen::Vector3d(1.0, std::nan(""), 1.0), 0.0), "L");
    // A_e not Hurwitz: L = 0 leaves the disturbance integrator at s = 0
    CHECK_THROWS_NAMING((void)Geso(P::A(), P::bu(), P::bd(), P::C(), Eigen::Vector3d::Zero(), 0.0), "Abar - L*Cbar");
    CHECK_THROWS_NAMING((void)Geso(P::A(), P::bu(), P::bd(), P::C(), Eigen::Vector3d(-L), 0.0), "L");
    CHECK_THROWS_NAMING((void)Geso(P::A(), P::bu(), P::bd(), P::C(), L, -0.1), "Ts");
    Geso g(P::A(), P::bu(), P::bd(), P::C(), L, 0.0);
    CHECK_THROWS_NAMING(g.discretize(0.0), "Ts");
    CHECK_THROWS_NAMING(g.reset(Eigen::Vector3d(0, std::nan(""), 0)), "z0");
    // design errors: unobservable extended pair (Assumption 6.1), pole count and sign
    Eigen::Matrix2d Ad;
    Ad << -1, 0, 0, -2;
    CHECK_THROWS_NAMING((void)dobc::design::geso_gain(Ad, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0),
                                                Eigen::Vector3d(-1, -2, -3)),
                        "(Abar, Cbar)");
    CHECK_THROWS_NAMING((void)dobc::design::geso_gain(P::A(), P::bd(), P::C(), Eigen::Vector2d(-1, -2)), "poles");
    CHECK_THROWS_NAMING((void)dobc::design::geso_gain(P::A(), P::bd(), P::C(), Eigen::Vector3d(-1, -2, 3)), "poles");
    CHECK_THROWS_NAMING((void)dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 0.0), "omega_o");
    CHECK_THROWS_NAMING((void)dobc::design::geso_gain(P::A(), Eigen::Vector3d(1, 0, 0), P::C(), Eigen::Vector3d(-1, -2, -3)), "Bd");
  }
  return dobc_test::report("test_observers_geso");
}
