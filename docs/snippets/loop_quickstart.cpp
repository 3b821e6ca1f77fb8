// ADRC (ESO-based disturbance rejection) of a mass-spring-damper: the deployable loop from one
// set of settings, run by the simulator. Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

// m x'' + c x' + k x = u + d: the plant concept (sizes, types, derivative, output)
struct MassSpringDamper {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Matrix<double, 1, 1>;
  double m = 2.0, c = 0.5, k = 3.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), (-k * x(0) - c * x(1) + u(0) + d(0)) / m);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(x(0));
  }
};

int main() {
  // second-order linear ADRC, each setting once (docs/controllers/adrc.md): the linear ESO
  // (2.29) with all poles at -omega_o, u = (kp (r - x1_hat) - kd x2_hat - f_hat) / b0 with
  // kp = omega_c^2, kd = 2 omega_c, saturated to [u_min, u_max]
  dobc::AdrcSettings s;
  s.b0 = 1.0 / 2.0;   // nominal input gain 1/m
  s.omega_c = 10.0;   // controller bandwidth [rad/s]
  s.omega_o = 40.0;   // observer bandwidth [rad/s]
  s.Ts = 1e-3;        // sample time [s]
  s.u_min = -50.0;
  s.u_max = 50.0;
  auto loop = dobc::make_adrc_loop<2>(s);

  // the same loop object runs on a target (loop.update(t, y, r) once per sample) or in the
  // simulator: here a set-point of 1 and a load step d = 2 at t = 2 s
  auto sim = dobc::sim::simulate(MassSpringDamper{}, loop, dobc::signals::step(2.0, 2.0),
                                 dobc::signals::constant(1.0));
  double y_end = 0.0, fhat_end = 0.0;
  const auto res =
      sim.run_sampled(0.0, 5.0, s.Ts, 4, Eigen::Vector2d::Zero(), [&](const auto& smp) {
        y_end = smp.y(0);
        fhat_end = smp.loop->controller().disturbance_estimate()(0);
      });
  // the ESO's lumped disturbance f = (-k x1 - c x2 + d)/m + (1/m - b0) u -> (-3 + 2)/2 = -0.5
  std::printf("y(5) = %.6f, f_hat(5) = %.6f, rejected samples = %ld\n", y_end, fhat_end,
              res.rejected_samples);
  const bool ok = res.ok() && std::abs(y_end - 1.0) < 1e-6 && std::abs(fhat_end + 0.5) < 1e-6;
  return ok ? 0 : 1;
}
