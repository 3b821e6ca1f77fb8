// Must NOT compile: a law that cannot be called as f(t, y, r) (one readable static_assert).
// EXPECT-ERROR: the law must be callable as f
#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"

int main() {
  auto c = dobc::siso_law([](const Eigen::Vector3d& x) { return x(0); });
  (void)c;
  return 0;
}
