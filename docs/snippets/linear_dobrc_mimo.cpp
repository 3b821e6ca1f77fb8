// DOBRC (Chapter 15) for your own MIMO plant with state and output disturbances: two states,
// two inputs, two outputs with a direct feedthrough, x and y measured. The gains K_dx, K_dy
// (15.22)-(15.23) from the library, the state DO (15.12) and the output estimate (15.10) in
// one observer bank, u = Kx x + Kdx d_hat_x + Kdy (d_hat_y - r). Constant disturbances on
// both the states and the outputs: the outputs return to the command; built and run by ctest.
#include <cmath>
#include <cstdio>

#include "dobc/controllers/linear_dobrc.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

int main() {
  namespace sg = dobc::signals;
  // x' = A x + B u + d_x, y = C x + D u + d_y: d = [d_x (2); d_y (2)]
  Eigen::Matrix2d A, B, C, D;
  A << -1.0, 2.0, -3.0, -0.5;
  B << 1.0, 0.2, 0.0, 1.5;
  C << 1.0, 0.0, 0.5, 1.0;
  D << 0.1, 0.0, 0.0, 0.2;
  Eigen::Matrix<double, 2, 4> Bd = Eigen::Matrix<double, 2, 4>::Zero(), Dd = Bd;
  Bd.leftCols<2>().setIdentity();
  Dd.rightCols<2>().setIdentity();
  const dobc::plants::LinearPlant<2, 2, 4, 2> plant(A, B, Bd, C, D, Dd);

  // design: LQR (u = Kx x), then Kdx, Kdy and the reference feedforward N = -Kdy
  const Eigen::MatrixXd Kx =
      dobc::design::lqr(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()).book_gain();
  const dobc::LinearDobrcGains g = dobc::linear_dobrc_gains(A, B, C, D, Kx);
  const double Ts = 1e-3;
  auto loop = dobc::make_loop(
      dobc::make_linear_dobrc<2, 2, 2>(A, B, C, D, g, Eigen::Matrix2d(10.0 * Eigen::Matrix2d::Identity()), Ts));

  // the sensor measures [x; y]; disturbances from t = 1 s, command y = [1, -0.5]
  auto sensor = [&](double t, const Eigen::Vector2d& x, const Eigen::Vector2d& u,
                    const Eigen::Vector4d& d) {
    Eigen::Matrix<double, 4, 1> m;
    m << x, plant.output(t, x, u, d);
    return m;
  };
  auto dist = sg::stacked(sg::step(1.0, 0.5), sg::step(1.0, -0.3), sg::step(1.0, 0.2),
                          sg::step(1.0, 0.1));
  auto ref = sg::stacked(sg::constant(1.0), sg::constant(-0.5));
  auto sim = dobc::sim::simulate(plant, loop, dist, ref, sensor);
  Eigen::Vector2d y_end = Eigen::Vector2d::Zero();
  const auto res = sim.run_sampled(0.0, 15.0, Ts, 4, Eigen::Vector2d::Zero(),
                                   [&](const auto& s) { y_end = s.y; });
  std::printf("Kdx = [%.4f %.4f; %.4f %.4f], Kdy = [%.4f %.4f; %.4f %.4f], y(15) = [%.8f %.8f]\n",
              g.Kdx(0, 0), g.Kdx(0, 1), g.Kdx(1, 0), g.Kdx(1, 1), g.Kdy(0, 0), g.Kdy(0, 1),
              g.Kdy(1, 0), g.Kdy(1, 1), y_end(0), y_end(1));
  // Kdx B + I + Kdy D = 0 (the gains' identity), and the outputs back on the command
  const double id = (g.Kdx * B + Eigen::MatrixXd::Identity(2, 2) + g.Kdy * D).cwiseAbs().maxCoeff();
  const bool ok = res.ok() && id < 1e-12 && std::abs(y_end(0) - 1.0) < 1e-6 &&
                  std::abs(y_end(1) + 0.5) < 1e-6;
  return ok ? 0 : 1;
}
