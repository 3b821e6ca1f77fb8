// Dynamic matrix control of a first-order-plus-dead-time process 2 e^{-1.3s}/(5s + 1) with
// input magnitude and rate limits, inside the deployable loop, simulated with the dead time.
// Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

struct Fopdt {  // 5 x' = -x + 2 (u + d), the dead time is the simulator's input delay
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 1, 1>;
  using Input = State;
  using Disturbance = State;
  using Output = State;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State((-x(0) + 2.0 * (u(0) + d(0))) / 5.0);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

int main() {
  using V1 = Eigen::Matrix<double, 1, 1>;
  const double Ts = 0.5;
  // the step-response model, 80 samples (40 s), the 1.3 s delay exact (2.6 samples)
  const auto model = dobc::lti::step_response_model(dobc::lti::make_tf({2.0}, {5.0, 1.0}, 1.3),
                                                    Ts, 80);
  dobc::DmcSettings s;
  s.P = 15;                 // prediction horizon
  s.M = 2;                  // control horizon
  s.Wu = Eigen::MatrixXd::Constant(1, 1, 0.5);    // move weight (We defaults to I)
  s.u_min = Eigen::VectorXd::Constant(1, -1.0);
  s.u_max = Eigen::VectorXd::Constant(1, 1.0);
  s.du_max = Eigen::VectorXd::Constant(1, 0.2);   // |Δu| <= 0.2 per sample
  auto loop = dobc::make_loop(dobc::Dmc<1, 1>(model, s));

  auto sim = dobc::sim::simulate(Fopdt{}, loop, dobc::signals::step(40.0, 0.3),
                                 dobc::signals::constant(1.0));
  sim.input_delay(V1(1.3));
  double y = 0.0, max_rate = 0.0, u_prev = 0.0;
  sim.run_sampled(0.0, 150.0, Ts, 10, V1::Zero(), [&](const auto& smp) {
    y = smp.y(0);
    max_rate = std::max(max_rate, std::abs(smp.u(0) - u_prev));
    u_prev = smp.u(0);
  });
  std::printf("y(150) = %.8f, max |du| = %.3f\n", y, max_rate);
  return std::abs(y - 1.0) < 1e-6 && max_rate <= 0.2 + 1e-12 ? 0 : 1;
}
