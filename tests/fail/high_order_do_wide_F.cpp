// Must NOT compile: a high-order DO with more disturbances than states (F must be tall).
// EXPECT-ERROR: F must be tall
#include "dobc/observers/high_order.hpp"

int main() {
  using V1 = Eigen::Matrix<double, 1, 1>;
  auto f = [](double, const V1& x, const V1&) { return x; };
  dobc::HighOrderDo<1, 1, 2, 0, decltype(f)> obs(Eigen::Matrix<double, 1, 2>(1.0, 1.0),
                                                 Eigen::Matrix<double, 2, 1>(1.0, 1.0), f);
  (void)obs;
  return 0;
}
