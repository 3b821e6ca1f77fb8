// The NDO (3.5)-(3.6) on the book's example (3.8) with p(x) = lambda x2 (l = [0, lambda]
// derived by AutoDiff), sampled at dt = 1e-3 s inside the book's composite control loop;
// d = 5 from t = 1 s. The estimate error decays like e^{-lambda t}.
#include <cmath>
#include <cstdio>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_3_8.hpp"

struct P {  // p(x) = lambda x2, generic in the scalar type (AutoDiff derives l(x) = dp/dx)
  double lambda;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 1, 1> r;
    r(0) = lambda * x(1);
    return r;
  }
};

int main() {
  using Plant = dobc::plants::Example3_8;
  const Plant plant;
  // the book's composite law u = (-k1 x1 - k2 x2 - x1 x2 - d_hat)/(1 + sin^2 x1), k1 = 10, k2 = 30
  auto law = [](const Eigen::Vector2d& x, double d_hat) {
    const double s = std::sin(x(0));
    return Plant::Input((-10.0 * x(0) - 30.0 * x(1) - x(0) * x(1) - d_hat) / (1.0 + s * s));
  };
  auto f = [](const Eigen::Vector2d& x) { return Plant::f(x); };
  auto g1 = [](const Eigen::Vector2d& x) { return Plant::g1(x); };
  auto g2 = [](const Eigen::Vector2d& x) { return Plant::g2(x); };
  auto ndo = dobc::make_nonlinear_do<2, 1, 1>(f, g1, g2, P{10.0});

  Eigen::Vector2d x(1.0, 0.0);
  ndo.require_hurwitz_at(x);  // -l(x) g2(x) = -10: throws naming "p" otherwise
  ndo.initialize(x);          // d_hat(0) = 0
  const double dt = 1e-3;
  Plant::Input u = law(x, 0.0);
  for (int k = 0; k < 3000; ++k) {  // 0 .. 3 s
    const double t = k * dt;
    const Plant::Disturbance d = Plant::Disturbance::Constant(t >= 1.0 ? 5.0 : 0.0);
    x = dobc::Rk4::step([&](double tt, const Eigen::Vector2d& s) {
          return plant.derivative(tt, s, u, d); }, t, x, dt);   // u held over the sample
    ndo.step(dt, u, x);                  // the input that was applied, the newest state
    u = law(x, ndo.disturbance_estimate()(0));
  }
  const double err = std::abs(ndo.disturbance_estimate()(0) - 5.0);
  std::printf("d_hat(3 s) = %.9f (d = 5), x(3 s) = (%.4f, %.4f)\n", ndo.disturbance_estimate()(0), x(0),
              x(1));
  return err < 1e-3 ? 0 : 1;  // after 2 s at rate 10 the error is far below 1e-3
}
