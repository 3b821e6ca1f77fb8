// Must NOT compile: step() of a fixed-size LinearDo<2, 1, 2> given a 3-vector measurement
// (static_assert; a dynamic LinearDo<> returns StepStatus::rejected_size instead of reading
// past the buffer).
// EXPECT-ERROR: x must be an Nx-vector
#include "dobc/observers/linear_do.hpp"

int main() {
  Eigen::Matrix2d A;
  A << 0, 1, -1, -2;
  dobc::LinearDo<2, 1, 2> obs(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                              20.0 * Eigen::Matrix2d::Identity(), 0.01);
  (void)obs.step(0.01, Eigen::Matrix<double, 1, 1>(0.0), Eigen::Vector3d(1.0, 2.0, 3.0));
  return 0;
}
