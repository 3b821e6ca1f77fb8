// A sampled first-order-plus-dead-time plant: the book's (10.29) Gn = 9.98 e^{-1.8s}/(11.965s+1)
// at Ts = 0.1, driven by a unit step; checked against 9.98 (1 - e^{-(t - 1.8)/11.965}).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dobc/lti/lti.hpp"

int main() {
  using namespace dobc::lti;
  const TransferFunction gn = make_tf({9.98}, {11.965, 1}, 1.8);
  const double Ts = 0.1;
  const auto plant = c2d_zoh(realize<1>(gn.rational_part()), Ts);   // StateSpace<1,1,1>
  DelayLine<32> dead(gn.delay, Ts);                                   // 18 samples
  Eigen::Matrix<double, 1, 1> x = Eigen::Matrix<double, 1, 1>::Zero();
  double worst = 0.0;
  for (int k = 0; k <= 600; ++k) {
    const double u = 1.0;                              // unit step from t = 0
    const double ud = dead.push(u);                    // u(t - 1.8)
    const double y = (plant.C * x)(0, 0) + plant.D(0, 0) * ud;
    x = plant.A * x + plant.B * ud;
    const double t = k * Ts;
    const double exact = k < 18 ? 0.0 : 9.98 * (1.0 - std::exp(-(t - 1.8) / 11.965));
    worst = std::max(worst, std::abs(y - exact));
  }
  std::printf("delay %ld samples, max |y - exact| = %.1e\n", dead.delay_samples(), worst);
  return dead.delay_samples() == 18 && worst < 1e-12 ? 0 : 1;
}
