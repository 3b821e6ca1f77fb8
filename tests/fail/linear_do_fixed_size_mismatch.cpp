// Must NOT compile: a fixed-size LinearDo<2, 1, 2> given a 3x3 A (static_assert).
// EXPECT-ERROR: A must be Nx x Nx
#include "dobc/observers/linear_do.hpp"

int main() {
  const Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  dobc::LinearDo<2, 1, 2> obs(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                              Eigen::Matrix2d::Identity(), 0.01);
  (void)obs;
  return 0;
}
