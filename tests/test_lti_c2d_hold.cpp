// lti::c2d_hold (ZOH + first-order hold) and lti::c2d_zoh_delayed (fractional input delay)
// against closed forms: the scalar system x' = a x + b u + c w and the double integrator.
#include <cmath>

#include <Eigen/Core>

#include "dobc/lti/c2d_hold.hpp"
#include "support/check.hpp"

int main() {
  const double a = -1.7, b = 0.6, c = 2.5, T = 0.3;
  const double eaT = std::exp(a * T);
  // scalar: Phi = e^{aT}, Gamma = (e^{aT}-1)/a b, Lambda = (e^{aT} - 1 - aT)/(a^2 T) c
  {
    Eigen::MatrixXd A(1, 1), Bu(1, 1), Bw(1, 1);
    A << a;
    Bu << b;
    Bw << c;
    const dobc::lti::HoldDiscretization h = dobc::lti::c2d_hold(A, Bu, Bw, T);
    CHECK_NEAR(h.Phi(0, 0), eaT, 1e-15);
    CHECK_NEAR(h.Gamma_u(0, 0), b * (eaT - 1.0) / a, 1e-15);
    CHECK_NEAR(h.Gamma_w(0, 0), c * (eaT - 1.0) / a, 1e-15);
    CHECK_NEAR(h.Lambda_w(0, 0), c * (eaT - 1.0 - a * T) / (a * a * T), 1e-14);
    // exactness: w linear over the sample, x(T) from the closed-form solution
    // x(T) = e^{aT} x0 + b u (e^{aT}-1)/a + c [w0 (e^{aT}-1)/a + s (e^{aT}-1-aT)/a^2], s = slope
    const double x0 = 0.4, u = -0.8, w0 = 1.1, w1 = 0.2, s = (w1 - w0) / T;
    const double exact = eaT * x0 + b * u * (eaT - 1) / a +
                         c * (w0 * (eaT - 1) / a + s * (eaT - 1 - a * T) / (a * a));
    const double step = h.Phi(0, 0) * x0 + h.Gamma_u(0, 0) * u + h.Gamma_w(0, 0) * w0 +
                        h.Lambda_w(0, 0) * (w1 - w0);
    CHECK_NEAR(step, exact, 1e-14);
    // the same update on the two samples, as the sampled observers store it:
    // x_k = Phi x + Gamma_u u + (Gamma_w - Lambda_w) w0 + Lambda_w w1
    CHECK_NEAR(h.Gamma_w_previous()(0, 0), c * ((eaT - 1.0) / a - (eaT - 1.0 - a * T) / (a * a * T)), 1e-14);
    const double step2 = h.Phi(0, 0) * x0 + h.Gamma_u(0, 0) * u + h.Gamma_w_previous()(0, 0) * w0 +
                         h.Lambda_w(0, 0) * w1;
    CHECK_NEAR(step2, exact, 1e-14);
  }
  // double integrator with a first-order-held input: Gamma = [T^2/2; T], Lambda = [T^2/6; T/2]
  {
    Eigen::MatrixXd A(2, 2), Bw(2, 1), Bu(2, 0);
    A << 0, 1, 0, 0;
    Bw << 0, 1;
    const auto h = dobc::lti::c2d_hold(A, Bu, Bw, T);
    CHECK_NEAR(h.Phi(0, 1), T, 1e-15);
    CHECK_NEAR(h.Gamma_w(0, 0), T * T / 2, 1e-15);
    CHECK_NEAR(h.Gamma_w(1, 0), T, 1e-15);
    CHECK_NEAR(h.Lambda_w(0, 0), T * T / 6, 1e-15);
    CHECK_NEAR(h.Lambda_w(1, 0), T / 2, 1e-15);
    CHECK(h.Gamma_u.cols() == 0);
  }
  // fractional delay: theta = 1.8, T = 1/6 (Chapter 10) -> m = 10, theta_f = 1.8 - 10/6
  {
    Eigen::MatrixXd A(1, 1), B(1, 1);
    A << a;
    B << b;
    const double Ts = 1.0 / 6.0, theta = 1.8;
    const auto r = dobc::lti::c2d_zoh_delayed(A, B, Ts, theta);
    const double f = theta - 10.0 * Ts;
    CHECK(r.m == 10);
    CHECK_NEAR(r.theta_frac, f, 1e-14);
    CHECK_NEAR(r.Phi(0, 0), std::exp(a * Ts), 1e-15);
    CHECK_NEAR(r.Gamma_late(0, 0), b * (std::exp(a * (Ts - f)) - 1) / a, 1e-15);
    CHECK_NEAR(r.Gamma_early(0, 0), std::exp(a * (Ts - f)) * b * (std::exp(a * f) - 1) / a, 1e-15);
    // the two parts add up to the undelayed ZOH gain
    CHECK_NEAR(r.Gamma_late(0, 0) + r.Gamma_early(0, 0), b * (std::exp(a * Ts) - 1) / a, 1e-15);
    // an integer number of samples despite floating-point 0.3/0.1 = 2.999...
    const auto q = dobc::lti::c2d_zoh_delayed(A, B, 0.1, 0.3);
    CHECK(q.m == 3);
    CHECK(q.theta_frac == 0.0);
    CHECK_NEAR(q.Gamma_early(0, 0), 0.0, 0.0);
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh_delayed(A, B, 0.1, -1.0), "theta");
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh_delayed(A, B, 0.0, 1.0), "Ts");
    CHECK_THROWS_NAMING(dobc::lti::c2d_hold(A, Eigen::MatrixXd::Zero(2, 1), B, 0.1), "Bu");
  }
  {
    // the bounds of the exponential (issue 8: c2d_hold had none). An integrator x' = u + w:
    // exactly Phi = 1, Gamma_u = T, Gamma_w = T, Lambda_w = T/2. Scaling and squaring loses
    // accuracy in proportion to ||M||_1 T (measured: relative error 2.3e-13 at T = 1e4, 3.0e-8
    // at 1e9, 2.4e-7 at 1e10, about 2.4e-17 ||M||_1 T): the call is accepted up to
    // ||M||_1 T = 1e10 and throws naming "Ts" beyond, where the result would be garbage
    const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 1), B = Eigen::MatrixXd::Ones(1, 1);
    for (const double T : {1e4, 1e9}) {
      const double tol = T < 1e5 ? 1e-12 : 1e-7;
      const auto h = dobc::lti::c2d_hold(A, B, B, T);
      CHECK_NEAR(h.Phi(0, 0), 1.0, tol);
      CHECK_NEAR(h.Gamma_u(0, 0) / T, 1.0, tol);
      CHECK_NEAR(h.Gamma_w(0, 0) / T, 1.0, tol);
      CHECK_NEAR(h.Lambda_w(0, 0) / T, 0.5, tol);
    }
    CHECK_THROWS_NAMING(dobc::lti::c2d_hold(A, B, B, 1e11), "Ts");
    CHECK_THROWS_NAMING(dobc::lti::c2d_hold(A, B, B, 1e20), "Ts");
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh_delayed(A, B, 1e20, 0.0), "Ts");
    // an unstable A over a long sample overflows: exp(1000) = Inf
    const Eigen::MatrixXd U = Eigen::MatrixXd::Ones(1, 1);
    CHECK_THROWS_NAMING(dobc::lti::c2d_hold(U, B, B, 1e3), "Ts");
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh_delayed(U, B, 1e3, 0.5), "Ts");
    // ... and a moderate one is exact: Phi = e^T, Gamma_u = e^T - 1, Lambda_w = (e^T - 1 - T)/T
    const auto g = dobc::lti::c2d_hold(U, B, B, 2.0);
    CHECK_NEAR(g.Phi(0, 0), std::exp(2.0), 1e-13);
    CHECK_NEAR(g.Gamma_u(0, 0), std::exp(2.0) - 1.0, 1e-13);
    CHECK_NEAR(g.Lambda_w(0, 0), (std::exp(2.0) - 3.0) / 2.0, 1e-13);
  }
  return dobc_test::report("test_lti_c2d_hold");
}
