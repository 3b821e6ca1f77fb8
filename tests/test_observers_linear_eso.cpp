// Linear ESO (2.29): bandwidth gains and the error polynomial (s + w_o)^(n+1); the continuous
// error follows exp((A - beta C) t) e0 for a constant lumped disturbance; the exact-ZOH
// sampled ESO has the discrete error polynomial (z - e^{-w_o Ts})^(n+1), is exact at the
// samples for a constant disturbance, stays stable where forward Euler (rejected) diverges,
// and converges to the continuous ESO as Ts -> 0; the applied (saturated) input must be fed.
#include <climits>
#include <cfloat>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/example_2_31.hpp"
#include "dobc/sim/runner.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;

// det(sI - M) at a real s, compared with (s + w)^(n+1).
template <class M>
double char_poly_at(const M& m, double s) {
  Eigen::MatrixXd X = s * Eigen::MatrixXd::Identity(m.rows(), m.rows()) - Eigen::MatrixXd(m);
  return X.determinant();
}
}  // namespace

int main() {
  // ---- (2.31) PROPOSED tuning (parameters.md item i): n = 2, w_o = 10 -> 30, 300, 1000
  {
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.0);
    CHECK_NEAR(eso.gains()(0), 30.0, 0.0);
    CHECK_NEAR(eso.gains()(1), 300.0, 0.0);
    CHECK_NEAR(eso.gains()(2), 1000.0, 0.0);
    for (double s : {-3.0, 0.0, 1.7, 25.0})
      CHECK_REL(char_poly_at(eso.error_matrix(), s), std::pow(s + 10.0, 3), 1e-12);
    // dynamic size, n = 3, w_o = 5: error polynomial (s + 5)^4
    auto e4 = dobc::LinearEso<>::bandwidth(5.0, 2.0, 0.0, dobc::EsoDiscretization::exact_zoh, 3);
    CHECK(e4.state().size() == 4);
    for (double s : {-1.0, 0.5, 3.0}) CHECK_REL(char_poly_at(e4.error_matrix(), s), std::pow(s + 5.0, 4), 1e-12);
  }

  // ---- first-order plant (n = 1, the form of the Chapter 13 speed/current loops):
  // beta = (2 w, w^2), error polynomial (s + w)^2; sampled error exactly M^k e0
  {
    const double w = 20.0, b0 = 2.0, Ts = 0.01, f = 0.7;
    auto eso = dobc::LinearEso<1>::bandwidth(w, b0, Ts);
    CHECK_NEAR(eso.gains()(0), 40.0, 0.0);
    CHECK_NEAR(eso.gains()(1), 400.0, 0.0);
    for (double s : {-7.0, 0.0, 3.0}) CHECK_REL(char_poly_at(eso.error_matrix(), s), std::pow(s + w, 2), 1e-12);
    const Eigen::Matrix2d M = eso.discrete_error_matrix();
    Eigen::Vector2d x(0.3, f);
    const Eigen::Vector2d e0 = -x;
    Eigen::Matrix2d Mk = Eigen::Matrix2d::Identity();
    for (int k = 1; k <= 12; ++k) {
      const double u = 0.5 * std::sin(0.2 * k);
      x(0) += Ts * (f + b0 * u);
      eso.step(Ts, V1(u), V1(x(0)));
      Mk = M * Mk;
    }
    CHECK_NEAR(((eso.state() - x) - Mk * e0).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    CHECK_NEAR(char_poly_at(M, 0.3), std::pow(0.3 - std::exp(-w * Ts), 2), 1e-13);
  }

  // ---- continuous error with a constant lumped disturbance: e(t) = exp(E t) e(0)
  {
    const double b0 = 1.0, f = 0.8;
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, b0, 0.0);
    Eigen::Matrix<double, 5, 1> s;
    s << 1.0, 0.0, 0.0, 0.0, 0.0;  // x = (1, 0), z = 0
    auto rhs = [&](double t, const Eigen::Matrix<double, 5, 1>& st) {
      const V1 u(std::sin(t)), y(st(0));
      Eigen::Matrix<double, 5, 1> ds;
      ds(0) = st(1);
      ds(1) = f + b0 * u(0);
      ds.tail<3>() = eso.derivative(t, st.tail<3>(), u, y);
      return ds;
    };
    const double T = 0.4;
    dobc::integrate<dobc::Rk4>(rhs, 0.0, T, s, 1e-4);
    const Eigen::Vector3d e0(-1.0, 0.0, -f);
    const Eigen::Vector3d ref = (Eigen::Matrix3d(eso.error_matrix()) * T).exp() * e0;
    const Eigen::Vector3d e = s.tail<3>() - Eigen::Vector3d(s(0), s(1), f);
    CHECK_NEAR((e - ref).cwiseAbs().maxCoeff(), 0.0, 1e-9);
    CHECK(ref.norm() > 1e-3);  // still visibly nonzero at T
  }

  // ---- exact-ZOH sampled ESO: closed-form Ad, Bd; discrete error polynomial
  // (z - e^{-w_o Ts})^3; error exactly M^k e0 at the samples for a constant disturbance.
  {
    const double w = 10.0, Ts = 0.05, b0 = 2.0, f = -0.6;
    auto eso = dobc::LinearEso<2>::bandwidth(w, b0, Ts);
    CHECK_NEAR(eso.Ad()(0, 1), Ts, 1e-15);
    CHECK_NEAR(eso.Ad()(0, 2), Ts * Ts / 2, 1e-15);
    CHECK_NEAR(eso.Ad()(1, 2), Ts, 1e-15);
    CHECK_NEAR(eso.Bd()(0), b0 * Ts * Ts / 2, 1e-15);
    CHECK_NEAR(eso.Bd()(1), b0 * Ts, 1e-15);
    CHECK_NEAR(eso.Bd()(2), 0.0, 0.0);
    // the time-scaled chain S Ad S^-1 (S = diag(1, Ts, Ts^2)) has the entries 1/(j-i)!
    const Eigen::Matrix3d S = Eigen::Vector3d(1.0, Ts, Ts * Ts).asDiagonal();
    const Eigen::Matrix3d As = S * eso.Ad() * S.inverse();
    CHECK_NEAR(As(0, 1), 1.0, 1e-14);
    CHECK_NEAR(As(0, 2), 0.5, 1e-14);
    CHECK_NEAR(As(1, 2), 1.0, 1e-14);
    CHECK_NEAR(As(1, 0), 0.0, 0.0);
    const Eigen::Matrix3d M = eso.discrete_error_matrix();
    const double a = std::exp(-w * Ts);
    for (double z : {-0.5, 0.2, 0.9, 1.3})
      CHECK_NEAR(char_poly_at(M, z), std::pow(z - a, 3), 1e-12);
    // plant x1' = x2, x2' = f + b0 u, u held; exact sampled plant in closed form
    Eigen::Vector3d x(0.5, -0.2, f);  // extended state [x1, x2, f]
    Eigen::Vector3d e0 = -x;          // z0 = 0
    Eigen::Matrix3d Mk = Eigen::Matrix3d::Identity();
    for (int k = 1; k <= 80; ++k) {
      const double u = std::cos(0.3 * k);
      x(0) += Ts * x(1) + 0.5 * Ts * Ts * (f + b0 * u);
      x(1) += Ts * (f + b0 * u);
      eso.step(Ts, V1(u), V1(x(0)));
      Mk = M * Mk;
      if (k == 5 || k == 30) {
        const Eigen::Vector3d e = eso.state() - x;
        CHECK_NEAR((e - Mk * e0).cwiseAbs().maxCoeff(), 0.0, 1e-12);
      }
    }
    CHECK_NEAR(eso.disturbance_estimate()(0), f, 1e-6);
  }

  // ---- stability at any w_o Ts: forward Euler is rejected at w_o Ts = 2.5 (its error
  // eigenvalues are 1 - w_o Ts = -1.5), the exact form accepts it and w_o Ts = 20 (almost
  // deadbeat: error matrix eigenvalues e^{-20} ~ 2e-9, error ~0 after n + 1 = 3 samples).
  {
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(50.0, 1.0, 0.05, dobc::EsoDiscretization::forward_euler),
                        "Ts");
    auto eu = dobc::LinearEso<2>::bandwidth(30.0, 1.0, 0.05, dobc::EsoDiscretization::forward_euler);
    Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(eu.discrete_error_matrix()), false);
    CHECK_NEAR(es.eigenvalues().cwiseAbs().maxCoeff(), 0.5, 1e-4);  // |1 - 1.5|, triple root
    // a rejected re-discretisation leaves the observer as it was
    CHECK_THROWS_NAMING(eu.discretize(0.1), "Ts");  // omega_o Ts = 3
    CHECK_NEAR(eu.sample_time(), 0.05, 0.0);
    CHECK_NEAR(eu.discrete_error_matrix()(2, 0), -0.05 * 27000.0, 1e-9);  // -Ts beta3, beta3 = 30^3
    auto ex = dobc::LinearEso<2>::bandwidth(50.0, 1.0, 0.05);
    auto dead = dobc::LinearEso<2>::bandwidth(400.0, 1.0, 0.05);
    Eigen::Vector3d x(1.0, 0.0, 0.3);
    for (int k = 1; k <= 40; ++k) {
      x(0) += 0.05 * x(1) + 0.5 * 0.0025 * x(2);
      x(1) += 0.05 * x(2);
      ex.step(0.05, V1(0.0), V1(x(0)));
      dead.step(0.05, V1(0.0), V1(x(0)));
      if (k == 3) CHECK_NEAR((dead.state() - x).norm(), 0.0, 1e-5);  // |e0| = 1.04
    }
    CHECK_NEAR((ex.state() - x).norm(), 0.0, 1e-9);
    CHECK_NEAR((dead.state() - x).norm(), 0.0, 1e-9);
  }

  // ---- small w_o Ts (poles clustered near z = 1) and a higher order: the placement in the
  // time-scaled coordinates keeps det(I - M) = (1 - e^{-w_o Ts})^(n+1) accurate (a direct
  // Ackermann on (Ad, C) loses it: relative error 0.22 at n = 2, Ts = 1e-6)
  for (int n : {2, 4}) {
    for (double Ts : {1e-3, 1e-6}) {
      auto e = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, n);
      const Eigen::MatrixXd M = e.discrete_error_matrix();
      const double det = (Eigen::MatrixXd::Identity(n + 1, n + 1) - M).determinant();
      CHECK_REL(det, std::pow(-std::expm1(-10.0 * Ts), n + 1), 1e-6);
      CHECK_REL((-M).determinant() * std::pow(-1.0, n + 1), std::exp(-10.0 * Ts * (n + 1)), 1e-9);
    }
  }

  // ---- sampled -> continuous as Ts -> 0 on the PROPOSED (2.31) plant (time-varying,
  // f = -(1 + 0.5 cos t) x1 - (1 - 0.5 sin t) x2 + d, d = 0.5 sign(sin 0.5 t) replaced by a
  // smooth 0.5 sin(0.5 t) here), same ZOH input for both; measured order ~ 1.
  {
    auto run = [](double Ts, bool sampled) {
      auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
      Eigen::Matrix<double, 5, 1> s = Eigen::Matrix<double, 5, 1>::Zero();
      s(0) = 1.0;
      const int n = static_cast<int>(std::lround(3.0 / Ts));
      for (int k = 0; k < n; ++k) {
        const double tk = k * Ts;
        const V1 u(std::sin(tk));
        auto rhs = [&](double t, const Eigen::Matrix<double, 5, 1>& st) {
          Eigen::Matrix<double, 5, 1> ds;
          ds(0) = st(1);
          ds(1) = -(1 + 0.5 * std::cos(t)) * st(0) - (1 - 0.5 * std::sin(t)) * st(1) +
                  0.5 * std::sin(0.5 * t) + u(0);
          ds.tail<3>() = eso.derivative(t, st.tail<3>(), u, V1(st(0)));
          return ds;
        };
        dobc::integrate<dobc::Rk4>(rhs, tk, tk + Ts, s, 1e-3);
        if (sampled) eso.step(Ts, u, V1(s(0)));
      }
      return sampled ? Eigen::Vector3d(eso.state()) : Eigen::Vector3d(s.tail<3>());
    };
    const double e1 = (run(0.01, true) - run(0.01, false)).norm();
    const double e2 = (run(0.005, true) - run(0.005, false)).norm();
    const double e3 = (run(0.0025, true) - run(0.0025, false)).norm();
    CHECK(e1 > 1e-5);
    CHECK(e3 < e2 && e2 < e1);
    CHECK_NEAR(std::log2(e1 / e2), 1.0, 0.2);
    CHECK_NEAR(std::log2(e2 / e3), 1.0, 0.2);
  }

  // ---- the applied (saturated) input must be fed: u_cmd = 5 saturated at 1, f = 0.5.
  // Fed the applied input, f_hat -> 0.5; fed the command, f_hat -> 0.5 + b0 (1 - 5) = -3.5.
  {
    const double Ts = 0.01, f = 0.5;
    auto good = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
    auto bad = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
    Eigen::Vector2d x(0.0, 0.0);
    for (int k = 0; k < 800; ++k) {
      const double u_cmd = 5.0, u_app = std::min(1.0, u_cmd);
      x(0) += Ts * x(1) + 0.5 * Ts * Ts * (f + u_app);
      x(1) += Ts * (f + u_app);
      good.step(Ts, V1(u_app), V1(x(0)));
      bad.step(Ts, V1(u_cmd), V1(x(0)));
    }
    CHECK_NEAR(good.disturbance_estimate()(0), 0.5, 1e-6);
    CHECK_NEAR(bad.disturbance_estimate()(0), -3.5, 1e-6);
  }

  // ---- in the sampled-data runner with input saturation |u| <= 2 on the PROPOSED (2.31)
  // loop u = -4 z1 - 4 z2 - z3: the runner feeds step() the saturated input that was applied,
  // so f_hat still tracks f = x3 while the input saturates during the initial peaking
  {
    using P = dobc::plants::Example2_31;
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    eso.reset(Eigen::Vector3d::Zero(), 0.0);
    // u = -4 z1 - 4 z2 - z3: baseline on x̂ = [z1, z2], compensation -z3 (K_d = -1/b, b = 1)
    auto baseline = dobc::law<V1, Eigen::Vector2d, double>(
        [](double, const Eigen::Vector2d& xh, double) { return V1(-4.0 * xh(0) - 4.0 * xh(1)); });
    auto sim = dobc::sim::simulate(
        P{}, dobc::make_loop(dobc::make_dobc_estimated(eso, baseline, -1.0), dobc::saturation(-2.0, 2.0)),
        P::disturbance(), dobc::signals::constant(0.0));
    double worst = 0.0;
    int saturated = 0;
    sim.run_sampled(0.0, 6.0, 0.01, 10, P::State(1.0, 0.0), [&](const auto& s) {
      if (s.t > 3.0)
        worst = std::max(worst, std::abs(P::lumped(s.t, s.x, s.d(0)) -
                                         s.loop->controller().disturbance_estimate()(0)));
      if (std::abs(s.u(0)) >= 2.0 - 1e-12) ++saturated;
    });
    CHECK(saturated >= 5);
    CHECK(worst < 0.05);
  }

  // ---- explicit gains: continuous poles mapped to e^{p Ts} (complex pair + real pole):
  // beta from (s + 4)(s^2 + 4 s + 13) = s^3 + 8 s^2 + 29 s + 52, poles -4, -2 +- 3j
  {
    const double Ts = 0.1;
    dobc::LinearEso<2> eso(Eigen::Vector3d(8, 29, 52), 1.0, Ts);
    const Eigen::Matrix3d M = eso.discrete_error_matrix();
    const std::complex<double> p1 = std::exp(std::complex<double>(-2, 3) * Ts);
    for (double z : {0.0, 0.5, 1.1}) {
      const std::complex<double> ref = (z - std::exp(-4 * Ts)) * (z - p1) * (z - std::conj(p1));
      CHECK_NEAR(char_poly_at(M, z), ref.real(), 1e-12);
    }
  }

  // ---- non-finite data rejected, state held; bad parameters rejected naming the parameter
  {
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    eso.step(0.01, V1(0.1), V1(0.2));
    const Eigen::Vector3d z = eso.state();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(eso.step(0.01, V1(0.1), V1(nan)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(eso.step(0.01, V1(INFINITY), V1(0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(eso.step(-0.01, V1(0.1), V1(0.2)) == dobc::StepStatus::rejected_nonfinite);
    CHECK(eso.state() == z);
    CHECK(eso.step(0.01, V1(0.1), V1(0.2)) == dobc::StepStatus::ok);
    CHECK(eso.state() != z);
    CHECK_THROWS_NAMING((dobc::LinearEso<2>(Eigen::Vector3d(30, 300, -1000), 1.0, 0.0)), "beta");
    CHECK_THROWS_NAMING((dobc::LinearEso<2>(Eigen::Vector3d(30, 300, 1000), 0.0, 0.0)), "b0");
    CHECK_THROWS_NAMING((dobc::LinearEso<2>(Eigen::Vector4d(1, 2, 3, 4), 1.0, 0.0)), "beta");
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(-1.0, 1.0, 0.0), "omega_o");
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(10.0, 1.0, -0.1), "Ts");
    CHECK_THROWS_NAMING(dobc::LinearEso<>::bandwidth(10.0, 1.0, 0.0), "n");
  }

  // ---- step() and derivative() allocate nothing (fixed, and dynamic in-place)
  {
    auto fx = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    auto dy = dobc::LinearEso<>::bandwidth(10.0, 1.0, 0.01, dobc::EsoDiscretization::exact_zoh, 2);
    auto eu = dobc::LinearEso<>::bandwidth(10.0, 1.0, 0.01, dobc::EsoDiscretization::forward_euler, 2);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(3), dz(3);
    V1 u(0.3), y(0.1);
    Eigen::Vector3d dzf;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) {
      fx.step(0.01, u, y);
      dy.step(0.01, u, y);
      eu.step(0.01, u, y);
      dzf = fx.derivative(0.0, fx.state(), u, y);
      dy.derivative(0.0, z, u, y, dz);
    }
    CHECK(g.count() == 0);
    CHECK_NEAR((fx.state() - Eigen::Vector3d(dy.state())).norm(), 0.0, 1e-12);
  }
  // ---- issue 8 reliability rows and the conformance suite --------------------------------
  {
    using V1 = Eigen::Matrix<double, 1, 1>;
    const double Ts = 0.01;
    auto fx = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
    auto dy = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, 2);
    auto eu = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler);
    dobc_test::check_observer_conformance("LinearEso<2>", fx, Ts, V1(0.5), V1(0.2));
    dobc_test::check_observer_conformance("LinearEso<>", dy, Ts, V1(0.5), V1(0.2));
    dobc_test::check_observer_conformance("LinearEso<2> forward_euler", eu, Ts, V1(0.5), V1(0.2));
    dobc_test::check_fixed_dynamic_agreement(
        "LinearEso fixed vs dynamic", fx, dy, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return V1(std::cos(0.02 * k)); }, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return V1(std::cos(0.02 * k)); }, 300, 1e-9);
    // a run-time n takes one packed pass (detail::PackedProduct): n = 2 above (3 rows, fixed-size
    // registers), n = 8 here (9 rows, the plain loop); both agree with the fixed sizes
    {
      auto f8 = dobc::LinearEso<8>::bandwidth(10.0, 1.0, Ts);
      auto d8 = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, 8);
      dobc_test::check_fixed_dynamic_agreement(
          "LinearEso<8> fixed vs dynamic (9 packed rows)", f8, d8, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
          [](int k) { return V1(std::cos(0.02 * k)); }, [](int k) { return V1(std::sin(0.01 * k)); },
          [](int k) { return V1(std::cos(0.02 * k)); }, 300, 1e-9);
      CHECK(f8.state() == d8.state());  // the same two stages in the same order: bitwise
      CHECK(d8.state_estimate() == d8.state().head(8));
      const Eigen::VectorXd z8 = d8.state();
      CHECK(d8.step(Ts, V1(0.0), V1(std::numeric_limits<double>::quiet_NaN())) == dobc::StepStatus::rejected_nonfinite);
      CHECK(d8.state() == z8);
    }
    // step(1e-300) / step(1e300) returned ok and NaN for good: now rejected_sample_time
    {
      auto e = fx;
      const Eigen::Vector3d z = e.state();
      CHECK(e.step(1e-300, V1(0.0), V1(1.0)) == dobc::StepStatus::rejected_sample_time);
      CHECK(e.step(1e300, V1(0.0), V1(1.0)) == dobc::StepStatus::rejected_sample_time);
      CHECK(e.state() == z);
      // y = DBL_MAX gave [8e307, inf, inf] with status ok: now rejected, state untouched
      CHECK(e.step(Ts, V1(0.0), V1(DBL_MAX)) == dobc::StepStatus::rejected_nonfinite);
      CHECK(e.state() == z);
      CHECK(e.step(Ts, V1(0.0), V1(1.0)) == dobc::StepStatus::ok);
      CHECK(e.state().allFinite());
    }
    // Ts = 1e-300 was accepted with a NaN discrete gain
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(10.0, 1.0, 1e-300), "Ts");
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(10.0, 1.0, 1e300), "Ts");
    // forward Euler built with Ts = 0 and stepped at omega_o dt = 3 (f_hat reached 3e67 with
    // status ok): now rejected_sample_time, and discretize() validates the bound
    {
      auto e = dobc::LinearEso<2>::bandwidth(20.0, 1.0, 0.0, dobc::EsoDiscretization::forward_euler);
      CHECK(e.step(0.15, V1(0.0), V1(1.0)) == dobc::StepStatus::rejected_sample_time);
      CHECK(e.state().norm() == 0.0);
      CHECK_THROWS_NAMING(e.discretize(0.15), "Ts");
      e.discretize(0.01);
      for (int k = 0; k < 500; ++k) CHECK(e.step(0.01, V1(0.0), V1(1.0)) == dobc::StepStatus::ok);
      CHECK_NEAR(e.state()(0), 1.0, 1e-6);
    }
    // wrong run-time sizes of the templated step(): rejected_size (element 0 was read)
    {
      auto e = dy;
      CHECK(e.step(Ts, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)) == dobc::StepStatus::rejected_size);
      CHECK(e.step(Ts, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(0)) == dobc::StepStatus::rejected_size);
      CHECK(e.step(Ts, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)) == dobc::StepStatus::ok);
    }
    CHECK_THROWS_NAMING(fx.reset(Eigen::Vector3d(NAN, 0, 0)), "z0");
    CHECK_THROWS_NAMING(dy.reset(Eigen::VectorXd::Zero(2)), "z0");
    // integer edge: n = INT_MAX overflowed n + 1
    CHECK_THROWS_NAMING(dobc::LinearEso<>::bandwidth(10.0, 1.0, 0.0, dobc::EsoDiscretization::exact_zoh, INT_MAX), "n");
    // initialize(y0): x1_hat = y0, rest 0; the estimates are stored members
    fx.initialize(V1(0.7), 2.0);
    CHECK(fx.state() == Eigen::Vector3d(0.7, 0, 0));
    CHECK(fx.state_estimate() == Eigen::Vector2d(0.7, 0));
    CHECK(fx.disturbance_estimate()(0) == 0.0);
    CHECK(fx.time() == 2.0);
  }

  // ---- issue 27 items 1, 2, 18 and 21: the run-time contract ------------------------------
  // Ts a power of 2 (1/128 s): the clocks are sums of exact numbers, so "exactly t" is exact.
  {
    const double Ts = 1.0 / 128.0;
    auto fx = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
    auto dy = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, 2);
    auto eu = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler);
    auto eud = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler, 2);
    fx.initialize(V1(0.2));
    dy.initialize(V1(0.2));
    eu.initialize(V1(0.2));
    eud.initialize(V1(0.2));
    auto uf = [](int k) { return V1(std::sin(0.05 * k)); };
    auto yf = [](int k) { return V1(0.2 + 0.5 * std::sin(0.02 * k)); };
    // item 1: Ts is required, sample_time() reports it (0: continuous only)
    CHECK(fx.sample_time() == Ts && dy.sample_time() == Ts);
    CHECK(dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.0).sample_time() == 0.0);
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(10.0, 1.0, -1.0), "the loop's Ts");
    // item 18: the size messages say what was expected and what was got
    CHECK_THROWS_NAMING((dobc::LinearEso<2>(Eigen::Vector2d(30, 300), 1.0, 0.0)),
                        "beta: must have N + 1 = 3 entries");
    CHECK_THROWS_NAMING((dobc::LinearEso<2>(Eigen::Vector2d(30, 300), 1.0, 0.0)), "got 2");
    CHECK_THROWS_NAMING((dobc::LinearEso<>(Eigen::VectorXd::Ones(1), 1.0, 0.0)),
                        "beta: must have at least 2 entries");
    CHECK_THROWS_NAMING((dobc::LinearEso<>(Eigen::VectorXd::Ones(1), 1.0, 0.0)), "got 1");
    CHECK_THROWS_NAMING(dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.0, dobc::EsoDiscretization::exact_zoh, 3),
                        "N = 2 (got 3)");
    // snapshot (contract item 3) and the sample-time rule (item 4), both methods
    dobc_test::check_snapshot("LinearEso<2>", fx, Ts, uf, yf, 6);
    dobc_test::check_snapshot("LinearEso<>", dy, Ts, uf, yf, 6);
    dobc_test::check_snapshot("LinearEso<2> forward_euler", eu, Ts, uf, yf, 6);
    dobc_test::check_catch_up("LinearEso<2>", fx, Ts, uf(1), yf(1));
    dobc_test::check_catch_up("LinearEso<>", dy, Ts, uf(1), yf(1));
    dobc_test::check_catch_up("LinearEso<2> forward_euler", eu, Ts, uf(1), yf(1));
    dobc_test::check_catch_up("LinearEso<> forward_euler", eud, Ts, uf(1), yf(1));
    // item 2: a burst of n NaN measurements, then dt = (n + 1) Ts: f_hat rejoins the ESO fed
    // every sample to 1e-6 within 260 samples (2.03 s; measured 196, 221, 247 for n = 1, 3,
    // 10: the triple discrete error pole e^{-w_o Ts} = 0.925 per sample)
    for (int n : {1, 3, 10}) {
      const int kf = dobc_test::check_glitch_recovery("LinearEso<2>", fx, Ts, uf, yf, 40, n, 1200, 1e-6, 260);
      const int kd = dobc_test::check_glitch_recovery("LinearEso<>", dy, Ts, uf, yf, 40, n, 1200, 1e-6, 260);
      std::printf("LinearEso glitch recovery, burst of %d: %d samples (fixed), %d (dynamic)\n", n, kf, kd);
    }
    // item 21: the continuous form with pre-sized arguments and outputs (blocks of a stacked
    // state, as a runner holds them) allocates nothing for a run-time n
    {
      Eigen::VectorXd c(5), dc = Eigen::VectorXd::Zero(5), xh = Eigen::VectorXd::Zero(2);
      c << 0.1, -0.2, 0.3, 0.4, 0.5;
      const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.7), y = Eigen::VectorXd::Constant(1, 0.15);
      Eigen::VectorXd fh = Eigen::VectorXd::Zero(1);
      long allocs = 0;
      {
        dobc_test::AllocGuard g;
        dy.derivative(0.0, c.head(3), u, y, dc.head(3));
        dy.state_output(c.head(3), y, xh);
        dy.disturbance_output(c.head(3), y, fh);
        allocs = g.count();
      }
      CHECK(allocs == 0);
      const Eigen::VectorXd z = c.head(3);
      CHECK(dc.head(3) == dy.derivative(0.0, z, u, y));
      CHECK(xh == dy.state_output(z, y));
      CHECK(fh(0) == 0.3);
    }
  }
  return dobc_test::report("test_observers_linear_eso");
}
