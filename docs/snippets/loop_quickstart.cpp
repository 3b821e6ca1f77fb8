// ESO-based disturbance rejection (ADRC) of a mass-spring-damper, composed from dobc parts:
// plant, observer, composite controller, deployable loop, simulator. Built and run by ctest.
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
  const double Ts = 1e-3, b0 = 1.0 / 2.0;  // sample time, nominal input gain 1/m
  // linear ESO (2.29) of the 2nd-order chain, all poles at -40, exact ZOH discretisation
  auto eso = dobc::LinearEso<2>::bandwidth(40.0, b0, Ts);
  eso.initialize(Eigen::Matrix<double, 1, 1>(0.0));
  // baseline on the estimated states: u0 = (kp (r - x1_hat) - kd x2_hat) / b0
  auto pd = dobc::law<Eigen::Matrix<double, 1, 1>, Eigen::Vector2d, double>(
      [=](double, const Eigen::Vector2d& xh, double r) {
        return (100.0 * (r - xh(0)) - 20.0 * xh(1)) / b0;
      });
  // composite law u = u0 - f_hat / b0, inside the deployable loop with |u| <= 50
  auto loop = dobc::make_loop(dobc::make_dobc_estimated(eso, pd, -1.0 / b0),
                              dobc::saturation(-50.0, 50.0));

  // the same loop object runs on a target (loop.update(t, y, r) once per sample) or in the
  // simulator: here a set-point of 1 and a load step d = 2 at t = 2 s
  auto sim = dobc::sim::simulate(MassSpringDamper{}, loop, dobc::signals::step(2.0, 2.0),
                                 dobc::signals::constant(1.0));
  double y_end = 0.0, dhat_end = 0.0;
  const auto res = sim.run_sampled(0.0, 5.0, Ts, 4, Eigen::Vector2d::Zero(), [&](const auto& s) {
    y_end = s.y(0);
    dhat_end = s.loop->controller().disturbance_estimate()(0);
  });
  // the ESO's lumped disturbance f = (-k x1 - c x2 + d)/m + (1/m - b0) u -> (-3 + 2)/2 = -0.5
  std::printf("y(5) = %.6f, f_hat(5) = %.6f, rejected samples = %ld\n", y_end, dhat_end,
              res.rejected_samples);
  const bool ok = res.ok() && std::abs(y_end - 1.0) < 1e-3 && std::abs(dhat_end + 0.5) < 1e-3;
  return ok ? 0 : 1;
}
