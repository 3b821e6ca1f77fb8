// Downstream use of the installed package: integrate x' = -x with RK4 and check x(1) = e^-1.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

int main() {
  double x = 1.0;
  dobc::integrate<dobc::Rk4>([](double, double v) { return -v; }, 0.0, 1.0, x, 0.01);
  const double err = std::abs(x - std::exp(-1.0));
  std::printf("dobc consumer: x(1) = %.12f, error %.3e\n", x, err);
  return err < 1e-9 ? 0 : 1;
}
