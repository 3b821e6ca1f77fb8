// A translation unit of benchmarks/compile_times.sh (issue 28; not a benchmark binary): the
// "LinearDo + place + compensation_gain + StateFeedback + Loop" program of the issue. A
// third-order plant with a matched input disturbance: the gain by pole placement, the
// compensation gain, the state disturbance observer and the composite law in a deployable
// loop, stepped for one second. Exits 0 when the loop rejects the constant disturbance.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

int main() {
  Eigen::Matrix3d A;
  A << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -2.0, -3.0;
  const Eigen::Vector3d Bu(0.0, 0.0, 1.0), Bd = Bu;
  const Eigen::RowVector3d C(1.0, 0.0, 0.0);
  const Eigen::RowVector3d Kx = -dobc::design::place(A, Bu, Eigen::Vector3d(-2.0, -3.0, -4.0));
  const Eigen::Matrix<double, 1, 1> Kd = dobc::design::compensation_gain(A, Bu, C, Kx, Bd);
  const double Ts = 1e-3, d = 1.0;  // sample time, the constant disturbance
  dobc::LinearDo<3, 1, 1> obs(A, Bu, Bd, Eigen::RowVector3d(0.0, 0.0, 20.0), Ts);
  obs.initialize(Eigen::Vector3d::Zero());
  auto loop = dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(Kx), Kd));
  // explicit Euler plant with d = 1, 1 ms steps (the loop's state measured)
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double u = 0.0;
  for (int k = 0; k <= 5000; ++k) {
    const double t = k * Ts;
    u = loop.update(t, x, Eigen::Vector3d::Zero())(0);
    x += Ts * (A * x + Bu * u + Bd * d);
  }
  std::printf("Kx = [%.1f %.1f %.1f], Kd = %.3f, x1(5) = %.2e, u(5) = %.4f\n", Kx(0), Kx(1), Kx(2),
              Kd(0), x(0), u);
  return std::abs(x(0)) < 1e-2 ? 0 : 1;
}
