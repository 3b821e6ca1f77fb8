// Must NOT compile: c2d_zoh() with a fixed-size non-square A (static_assert).
// EXPECT-ERROR: A must be square
#include "dobc/lti/c2d.hpp"

int main() {
  const Eigen::Matrix<double, 2, 3> A = Eigen::Matrix<double, 2, 3>::Zero();
  const Eigen::Matrix<double, 2, 1> B = Eigen::Matrix<double, 2, 1>::Zero();
  const auto ab = dobc::lti::c2d_zoh(A, B, 0.1);
  (void)ab;
  return 0;
}
