// Must NOT compile: the templated step() of a LinearEso given a fixed-size 2-vector measurement
// (static_assert; a run-time-sized vector of the wrong size returns StepStatus::rejected_size).
// EXPECT-ERROR: y must be a 1-vector
#include "dobc/observers/linear_eso.hpp"

int main() {
  auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
  (void)eso.step(0.01, Eigen::Matrix<double, 1, 1>(0.0), Eigen::Vector2d(1.0, 2.0));
  return 0;
}
