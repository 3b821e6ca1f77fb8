// CVODE across a discontinuity: stop exactly at the switching time, change the right-hand
// side's data, reinit() there. x' = -x + d with d = 0 before t = 6 and d = 5 after.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dobc/sundials/cvode.hpp"

int main() {
  using X = Eigen::Matrix<double, 1, 1>;
  double d = 0.0;      // the rhs reads d by reference
  double t_max = 0.0;  // the latest time f was evaluated at
  auto f = [&](double t, const X& s, X& ds) {
    t_max = std::max(t_max, t);
    ds(0) = -s(0) + d;
  };
  dobc::sundials::Options o;
  o.stop_time = 6.0;
  dobc::sundials::Cvode<X> cv(f, 0.0, X(1.0), o);
  cv.advance_to(12.0);            // returns at the stop time: cv.time() == 6, f never saw t > 6
  const double t_stop = cv.time(), t_seen = t_max;
  d = 5.0;
  cv.reinit(6.0, cv.state());     // new piece, fresh multistep history (stop time 6 dropped)
  const X x12 = cv.advance_to(12.0);
  const double e6 = std::exp(-6.0);
  const double exact = 5.0 + (e6 - 5.0) * e6;  // x(12) of the piecewise solution
  std::printf("stopped at t = %g (f saw t <= %g); x(12) = %.10f, exact %.10f\n", t_stop,
              t_seen, x12(0), exact);
  return t_stop == 6.0 && t_seen <= 6.0 && std::abs(x12(0) - exact) < 1e-6 ? 0 : 1;
}
