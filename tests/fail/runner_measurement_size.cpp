// Must NOT compile: the loop's controller measures 2 signals, the plant outputs 1 and no sensor
// map is given (static_assert in dobc::sim::Simulation).
// EXPECT-ERROR: Measurement size must equal the plant output size ny
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

int main() {
  using P = dobc::plants::FirstOrder;
  dobc::LinearDo<2, 1, 1> obs(Eigen::Matrix2d::Identity() * -1.0, Eigen::Vector2d(0, 1),
                              Eigen::Vector2d(0, 1), Eigen::RowVector2d(0, 10), 0.0);
  auto ctrl = dobc::make_dobc(obs, dobc::StateFeedback<1, 2>(Eigen::RowVector2d(-1, -1)), -1.0);
  auto sim = dobc::sim::simulate(P{}, dobc::make_loop(ctrl), dobc::signals::constant(0.0),
                                 dobc::signals::smooth([](double) { return Eigen::Vector2d::Zero().eval(); }));
  (void)sim;
  return 0;
}
