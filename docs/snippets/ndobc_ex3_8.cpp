// The NDOBC procedure of Chapter 5 on example (3.8): write the law with the disturbance as an
// argument, kappa(t, x, r, d), and let dobc::Ndobc replace d by the NDO's estimate. d = 5 acts
// from t = 1 s; the composite loop is offset-free (x1 -> 0), the baseline kappa(., 0) would
// settle at x1 = d/k1 = 0.5. Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>
#include <dobc/plants/example_3_8.hpp>

struct P {  // p(x) = lambda x2, generic in the scalar type (AutoDiff derives l(x) = dp/dx)
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 1, 1> r;
    r(0) = 10.0 * x(1);
    return r;
  }
};

int main() {
  using Plant = dobc::plants::Example3_8;
  auto f = [](const Eigen::Vector2d& x) { return Plant::f(x); };
  auto g1 = [](const Eigen::Vector2d& x) { return Plant::g1(x); };
  auto g2 = [](const Eigen::Vector2d& x) { return Plant::g2(x); };
  auto ndo = dobc::make_nonlinear_do<2, 1, 1>(f, g1, g2, P{});
  const Eigen::Vector2d x0(1.0, 0.0);
  ndo.initialize(x0);  // d_hat(0) = 0: nominal performance recovery

  // kappa(t, x, r, d) = (-k1 x1 - k2 x2 - x1 x2 - d)/(1 + sin^2 x1), k1 = 10, k2 = 30
  auto kappa = [](double, const Eigen::Vector2d& x, double, const Eigen::Matrix<double, 1, 1>& d) {
    const double s = std::sin(x(0));
    return (-10.0 * x(0) - 30.0 * x(1) - x(0) * x(1) - d(0)) / (1.0 + s * s);
  };
  auto loop = dobc::make_loop(dobc::make_ndobc<double>(ndo, kappa));

  auto sim = dobc::sim::simulate(Plant{}, loop, dobc::signals::step(1.0, 5.0),
                                 dobc::signals::constant(0.0));
  double x1 = 0.0, d_hat = 0.0;
  const auto res = sim.run_sampled(0.0, 30.0, 1e-3, 2, x0, [&](const auto& s) {
    x1 = s.x(0);
    d_hat = s.loop->controller().disturbance_estimate()(0);
  });
  std::printf("x1(30) = %.2e, d_hat(30) = %.6f\n", x1, d_hat);
  return res.ok() && std::abs(x1) < 1e-3 && std::abs(d_hat - 5.0) < 1e-6 ? 0 : 1;
}
