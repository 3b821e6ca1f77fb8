// docs/plants/two_link_manipulator.md: the arm, its energy, and computed torque with a known
// disturbance torque (u = J(θ)(θ̈d − Kp e − Kv ė) + G − c2 d gives θ̈ = θ̈d − Kp e − Kv ė).
#include <cmath>
#include <cstdio>

#include "dobc/plants/two_link_manipulator.hpp"

int main() {
  using Arm = dobc::plants::TwoLinkManipulator;
  const Arm arm;  // PROPOSED point-mass arm: m1 = 10 kg, m2 = 2 kg, l1 = l2 = 1 m
  const Arm::State x(0.3, 1.0, 0.5, -0.2);  // [θ1, θ2, θ̇1, θ̇2]
  Arm::Disturbance d;
  d << 10.0;  // torque on link 2 [N m]

  const double kp = 30.0, kv = 7.5;  // the book's CTC gains (5.23)
  const Eigen::Vector2d e = x.head<2>() - Eigen::Vector2d(0.25, 1.0);  // θ − θd, θ̇d = θ̈d = 0
  const Eigen::Vector2d a = -kp * e - kv * x.tail<2>();
  Arm::Input u = arm.inertia(x(1)) * a + arm.bias(x);
  u(1) -= d(0);  // the NDOBC uses d̂ here

  const Arm::State dx = arm.derivative(0.0, x, u, d);
  const double err = (dx.tail<2>() - a).norm();
  std::printf("theta'' = [%.4f, %.4f], |theta'' - (-Kp e - Kv e')| = %.2g, E = %.4f J\n", dx(2),
              dx(3), err, arm.energy(x));
  return err < 1e-12 ? 0 : 1;
}
