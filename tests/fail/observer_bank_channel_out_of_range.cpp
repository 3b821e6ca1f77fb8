// Must NOT compile: an ObserverBank whose channel selector reads entry 5 of a 2-vector (issue 27
// item 9: it compiled and read out of bounds, returning ok).
// EXPECT-ERROR: a measurement selector does not fit the loop's Measurement
#include "dobc/observers/bank.hpp"
#include "dobc/observers/ndo.hpp"

int main() {
  using V1 = Eigen::Matrix<double, 1, 1>;
  auto f = [](const V1& x) { return V1(-x(0)); };
  auto g = [](const V1&) { return V1(1.0); };
  auto p = [](const auto& x) { return x; };
  auto obs = dobc::make_nonlinear_do<1, 1, 1>(f, g, g, p);
  auto bank = dobc::make_observer_bank<Eigen::Vector2d, Eigen::Vector2d>(
      dobc::channel(obs, dobc::Channels<0>{}, dobc::Channels<5>{}));
  return bank.step(0.01, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()) == dobc::StepStatus::ok;
}
