// Must NOT compile: a SISO law that returns a 2-vector for a single input (one readable
// static_assert in dobc::Law).
// EXPECT-ERROR: the law must return the plant input
#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"

int main() {
  auto c = dobc::siso_law([](double, double y, double r) { return Eigen::Vector2d(r - y, 0.0); });
  (void)c;
  return 0;
}
