// Must NOT compile: a disturbance given as a raw lambda (with a jump at 1 s) does not say how
// it treats breakpoints; the runner would integrate across the jump (issue 27 item 14). Wrap
// it in signals::with_breakpoints(f, {1.0}) (or signals::smooth(f) when it is smooth).
// EXPECT-ERROR: raw callable that does not say how it treats breakpoints
#include "dobc/controllers/controller.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

int main() {
  using V1 = Eigen::Matrix<double, 1, 1>;
  auto zero = dobc::law<V1, V1, double>([](double, const V1&, double) { return V1::Zero(); });
  auto sim = dobc::sim::simulate(dobc::plants::FirstOrder{}, dobc::make_loop(zero),
                                 [](double t) { return t < 1.0 ? 0.0 : 1.0; },
                                 dobc::signals::constant(0.0));
  (void)sim;
  return 0;
}
