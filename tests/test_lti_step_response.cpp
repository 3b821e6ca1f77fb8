// lti::step_response / step_response_model (lti/step_response.hpp) against closed-form step
// responses y(iTs - θ) with fractional and whole-sample delays:
//   K e^{-θs}/(τs + 1):           K (1 - e^{-(t-θ)/τ})
//   1/((s + 1)(s + 2)):           1/2 - e^{-t} + e^{-2t}/2
//   (s + 3)/((s + 1)(s + 2)):     3/2 - 2 e^{-t} + e^{-2t}/2
//   (2s + 1)/(s + 1) (D != 0):    1 + e^{-t}
//   1/s (an integrator):          t
// and the MIMO assembly, the level-tank model (10.29) 9.98 e^{-1.8s}/(11.965 s + 1) at
// Ts = 1/6 min (the delay is 10.8 samples: exact, not rounded), validation.
#include <cmath>
#include <functional>

#include "dobc/lti/step_response.hpp"
#include "support/check.hpp"

namespace {
using dobc::lti::TransferFunction;
TransferFunction tf(std::initializer_list<double> num, std::initializer_list<double> den,
                    double delay = 0.0) {
  return dobc::lti::make_tf(num, den, delay);
}
double worst(const Eigen::VectorXd& a, double Ts, double delay,
             const std::function<double(double)>& y) {
  double w = 0.0;
  for (Eigen::Index i = 1; i <= a.size(); ++i) {
    const double t = i * Ts - delay;
    w = std::max(w, std::abs(a(i - 1) - (t < 0.0 ? 0.0 : y(t))));
  }
  return w;
}
}  // namespace

int main() {
  // first order plus dead time, the delay a fraction of a sample and whole samples
  for (double delay : {0.0, 0.25, 1.0, 1.8, 2.37}) {
    const double K = 2.5, tau = 3.0, Ts = 0.5;
    const Eigen::VectorXd a = dobc::lti::step_response(tf({K}, {tau, 1.0}, delay), Ts, 60);
    CHECK(a.size() == 60);
    CHECK(worst(a, Ts, delay, [&](double t) { return K * (1.0 - std::exp(-t / tau)); }) < 1e-13);
  }
  {
    const double Ts = 0.1;
    CHECK(worst(dobc::lti::step_response(tf({1.0}, {1.0, 3.0, 2.0}, 0.33), Ts, 80), Ts, 0.33,
                [](double t) { return 0.5 - std::exp(-t) + 0.5 * std::exp(-2.0 * t); }) < 1e-13);
    CHECK(worst(dobc::lti::step_response(tf({1.0, 3.0}, {1.0, 3.0, 2.0}), Ts, 80), Ts, 0.0,
                [](double t) { return 1.5 - 2.0 * std::exp(-t) + 0.5 * std::exp(-2.0 * t); }) <
          1e-13);
    CHECK(worst(dobc::lti::step_response(tf({2.0, 1.0}, {1.0, 1.0}, 0.05), Ts, 50), Ts, 0.05,
                [](double t) { return 1.0 + std::exp(-t); }) < 1e-13);
    CHECK(worst(dobc::lti::step_response(tf({1.0}, {1.0, 0.0}, 0.2), Ts, 50), Ts, 0.2,
                [](double t) { return t; }) < 1e-12);
  }
  {
    // level tank (10.29): θ/Ts = 10.8, so a_10 = 0 and a_11 = 9.98 (1 - e^{-(1/30)/11.965})
    const double Ts = 1.0 / 6.0;
    const Eigen::VectorXd a =
        dobc::lti::step_response(tf({9.98}, {11.965, 1.0}, 1.8), Ts, 600);
    CHECK(a(9) == 0.0);
    CHECK_NEAR(a(10), 9.98 * (1.0 - std::exp(-(11.0 / 6.0 - 1.8) / 11.965)), 1e-13);
    CHECK_NEAR(a(599), 9.98 * (1.0 - std::exp(-(100.0 - 1.8) / 11.965)), 1e-12);
    CHECK(std::abs(a(599) - 9.98) < 3e-3);  // settled to 0.03 % after N Ts = 100 min
  }
  {
    // MIMO: 2 x 2 with different delays; at() holds the last coefficient
    const std::vector<std::vector<TransferFunction>> G = {
        {tf({1.0}, {2.0, 1.0}, 0.5), tf({-0.5}, {1.0, 1.0})},
        {tf({0.8}, {4.0, 1.0}, 1.0), tf({1.2}, {3.0, 1.0}, 0.2)}};
    const auto m = dobc::lti::step_response_model(G, 0.25, 40);
    CHECK(m.horizon() == 40 && m.outputs() == 2 && m.inputs() == 2 && m.Ts == 0.25);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        const Eigen::VectorXd s = dobc::lti::step_response(G[i][j], 0.25, 40);
        for (int k = 1; k <= 40; ++k) CHECK(m.at(k)(i, j) == s(k - 1));
        CHECK(m.at(1000)(i, j) == s(39));
      }
    CHECK(m.at(2)(1, 0) == 0.0 && m.at(5)(1, 0) > 0.0);  // the 1-unit delay: 4 samples
  }
  CHECK_THROWS_NAMING(dobc::lti::step_response(tf({1.0}, {1.0, 1.0}), 0.0, 10), "Ts");
  CHECK_THROWS_NAMING(dobc::lti::step_response(tf({1.0}, {1.0, 1.0}), 0.1, 0), "N");
  CHECK_THROWS_NAMING(dobc::lti::step_response(tf({1.0, 0.0, 0.0}, {1.0, 1.0}), 0.1, 10), "tf");
  CHECK_THROWS_NAMING(dobc::lti::step_response_model(
                          std::vector<std::vector<TransferFunction>>{{tf({1.0}, {1.0, 1.0})}, {}},
                          0.1, 10),
                      "G");
  return dobc_test::report("test_lti_step_response");
}
