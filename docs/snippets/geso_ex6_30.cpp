// GESOBC (6.14) on example (6.30): generalized ESO on the extended pair, compensation gain
// (6.15) from the library, composite controller, deployable loop, simulator. Built and run by
// ctest.
#include <cmath>
#include <cstdio>

#include <dobc/controllers/composite.hpp>
#include <dobc/controllers/state_feedback.hpp>
#include <dobc/design/compensation_gain.hpp>
#include <dobc/design/geso.hpp>
#include <dobc/dobc.hpp>
#include <dobc/observers/geso.hpp>
#include <dobc/plants/example_6_30.hpp>

int main() {
  using P = dobc::plants::Example6_30;  // x1' = x2 + e^x1 + w, x2' = -2 x1 - x2 + u, y = x1
  const double Ts = 1e-3;
  const Eigen::RowVector2d Kx(-23.0, -5.0);  // u = Kx x: closed-loop poles -3 +/- 4i
  // (6.15): Kd = -[C (A + bu Kx)^-1 bu]^-1 C (A + bu Kx)^-1 bd  (= k2 - 1 = -6 here)
  const double Kd = dobc::design::compensation_gain(P::A(), P::bu(), P::C(), Kx, P::bd())(0, 0);
  // GESO (6.12) on Abar = [A bd; 0 0], Cbar = [C 0], all three poles at -5
  const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P::A(), P::bd(), P::C(), 5.0);
  dobc::GeneralizedEso<2, 1, 1, 1> geso(P::A(), P::bu(), P::bd(), P::C(), L, Ts);
  geso.initialize(Eigen::Matrix<double, 1, 1>(0.0));  // x_hat(0) = C^+ y(0), d_hat(0) = 0
  // (6.14): u = Kx x_hat + Kd d_hat, the baseline reads the GESO's state estimate
  auto loop = dobc::make_loop(dobc::make_dobc_estimated(geso, dobc::state_feedback(Kx), Kd));

  struct Zero {
    Eigen::Vector2d operator()(double) const { return Eigen::Vector2d::Zero(); }
  };
  // w = 1 from t = 6 s; the lumped disturbance f = e^x1 + w is mismatched (bd != bu)
  auto sim = dobc::sim::simulate(P{}, loop, dobc::signals::step(6.0, 1.0), dobc::signals::smooth(Zero{}));
  double y_end = 0.0, f_hat = 0.0, peak = 0.0;
  const auto res = sim.run_sampled(0.0, 12.0, Ts, 4, Eigen::Vector2d::Zero(), [&](const auto& s) {
    y_end = s.y(0);
    if (s.t >= 6.0) peak = std::max(peak, std::abs(s.y(0)));
    f_hat = s.loop->controller().disturbance_estimate()(0);
  });
  // the output returns to 0 although f acts on x1, not on the input channel; f_hat -> e^0 + 1
  std::printf("Kd = %g, L = [%g %g %g], y(12) = %.2e (peak after the step %.3f), f_hat = %.4f\n",
              Kd, L(0), L(1), L(2), y_end, peak, f_hat);
  const bool ok = res.ok() && std::abs(Kd + 6.0) < 1e-12 && std::abs(y_end) < 1e-3 * peak &&
                  std::abs(f_hat - 2.0) < 1e-3;
  return ok ? 0 : 1;
}
