// Integrate any callable f(t, x) with a fixed-step stepper (README "Using dobc").
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

int main() {
  Eigen::Vector2d x(1, 0);  // x'' = -x from x(0) = 1, x'(0) = 0: x(t) = (cos t, -sin t)
  dobc::integrate<dobc::Rk4>([](double, const Eigen::Vector2d& s) {
    return Eigen::Vector2d(s(1), -s(0)); }, 0.0, 1.0, x, 1e-3);
  const double err = (x - Eigen::Vector2d(std::cos(1.0), -std::sin(1.0))).norm();
  std::printf("x(1) = (%.12f, %.12f), error %.1e\n", x(0), x(1), err);
  return err < 1e-12 ? 0 : 1;  // RK4, h = 1e-3: global error ~1e-14
}
