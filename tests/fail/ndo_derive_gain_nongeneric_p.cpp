// Must NOT compile: l(x) = dp/dx requested by AutoDiff but p only accepts doubles.
// EXPECT-ERROR: p must be a generic callable
#include "dobc/observers/ndo.hpp"

int main() {
  using V2 = Eigen::Vector2d;
  auto f = [](const V2& x) { return x; };
  auto g = [](const V2&) { return V2(0.0, 1.0); };
  auto p = [](const V2& x) { return Eigen::Matrix<double, 1, 1>(x(1)); };
  auto obs = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p);
  return static_cast<int>(obs.gain(V2::Zero())(0));
}
