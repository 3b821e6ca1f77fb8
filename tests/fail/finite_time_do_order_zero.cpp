// Must NOT compile: a finite-time DO with differentiator order l = 0 (static_assert).
// EXPECT-ERROR: the differentiator order l must be >= 1
#include "dobc/observers/finite_time.hpp"

int main() {
  auto f = [](double, const Eigen::Vector2d& x, const Eigen::Matrix<double, 1, 1>&) { return x; };
  auto obs = dobc::make_finite_time_do<2, 1, 1, 0>(Eigen::Matrix<double, 2, 1>(0.0, 1.0),
                                                   Eigen::Matrix<double, 1, 1>(1.0), 5.0, f);
  (void)obs;
  return 0;
}
