// Must NOT compile: the observer measures 2 signals, the plant outputs 1 (static_assert in
// dobc::sim::ClosedLoop).
// EXPECT-ERROR: observer Measurement size must equal the plant output size ny
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/runner.hpp"

int main() {
  using P = dobc::plants::FirstOrder;
  dobc::LinearDo<2, 1, 1> obs(Eigen::Matrix2d::Identity() * -1.0, Eigen::Vector2d(0, 1),
                              Eigen::Vector2d(0, 1), Eigen::RowVector2d(0, 10));
  auto law = [](double, const P::Output&, const Eigen::Matrix<double, 1, 1>&) {
    return P::Input(0.0);
  };
  auto loop = dobc::sim::make_closed_loop(P{}, obs, law, [](double) { return 0.0; });
  (void)loop;
  return 0;
}
