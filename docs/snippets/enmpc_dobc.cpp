// ENMPC + DO (Chapter 14) for your own plant: a pendulum-like axis with a constant input
// disturbance, x1' = x2, x2' = -a sin x1 - c x2 + b (u + d), y = x1 (relative degree 2).
// The model gives the ENMPC its output derivatives; the NDO (14.47) estimates d; the
// composite law is u = u_tilde(x, d_hat) - d_hat (14.54). Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/controllers/enmpc.hpp>
#include <dobc/loop/loop.hpp>
#include <dobc/observers/ndo.hpp>
#include <dobc/sim/runner.hpp>
#include <dobc/sim/signals.hpp>

struct Axis {  // the plant concept and the ENMPC's model concept in one
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Vector2d;
  double a = 4.0, c = 0.5, b = 2.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), -a * std::sin(x(0)) - c * x(1) + b * (u(0) + d(0)));
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
  // y'' = L_f^2 h + A u_tilde with u_tilde = u + d: Y = [y, y'], b = L_f^2 h, A = b
  struct Derivatives {
    Eigen::Vector2d Y;
    Eigen::Matrix<double, 1, 1> b, A;
  };
  template <class D>
  void output_derivatives(const State& x, const Eigen::MatrixBase<D>&, Derivatives& out) const {
    out.Y = x;
    out.b(0) = -a * std::sin(x(0)) - c * x(1);
    out.A(0) = b;
  }
};

int main() {
  const Axis plant;
  // the ENMPC law: relative degree 2, control order r = 2, horizon T = 0.5 s
  dobc::EnmpcSettings s;
  s.r = 2;
  s.T = 0.5;
  dobc::EnmpcLaw<Axis> law(plant, {2}, s);  // K = [42, 10.5] / [T^2, T] = [168, 21]
  // the NDO (14.47): p(x) = lambda x2 / b, so -l g2 = -lambda
  const double lambda = 10.0;
  auto f = [a = plant.a, c = plant.c](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    using std::sin;
    return Eigen::Matrix<S, 2, 1>(x(1), -a * sin(x(0)) - c * x(1));
  };
  auto g = [b = plant.b](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    return Eigen::Matrix<S, 2, 1>(S(0.0), S(b));
  };
  auto p = [k = lambda / plant.b](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    return Eigen::Matrix<S, 1, 1>(k * x(1));
  };
  auto ndo = dobc::make_nonlinear_do<2, 1, 1>(f, g, g, p);  // l = dp/dx by AutoDiff
  ndo.initialize(Eigen::Vector2d::Zero());
  auto loop = dobc::make_loop(
      dobc::make_enmpc_dobc(ndo, law, Eigen::Matrix<double, 1, 1>(1.0)));  // u0_hat = d_hat

  // set-point y = 1 (reference [w, w', w'']), input disturbance d = 0.3 from t = 2 s
  const Eigen::Vector3d w(1.0, 0.0, 0.0);
  auto sim = dobc::sim::simulate(
      plant, loop, dobc::signals::with_breakpoints([](double t) {
        return Eigen::Matrix<double, 1, 1>(t < 2.0 ? 0.0 : 0.3);
      }, {2.0}), dobc::signals::smooth([w](double) { return w; }));
  double y_end = 0.0, dhat_end = 0.0;
  const auto res = sim.run_sampled(0.0, 8.0, 0.005, 4, Eigen::Vector2d::Zero(), [&](const auto& smp) {
    y_end = smp.x(0);
    dhat_end = smp.loop->controller().disturbance_estimate()(0);
  });
  std::printf("y(8) = %.9f, d_hat(8) = %.9f, K = [%g %g]\n", y_end, dhat_end, law.gain()(0, 0),
              law.gain()(0, 1));
  const bool ok = res.ok() && std::abs(y_end - 1.0) < 1e-6 && std::abs(dhat_end - 0.3) < 1e-6 &&
                  std::abs(law.gain()(0, 0) - 168.0) < 1e-9 && std::abs(law.gain()(0, 1) - 21.0) < 1e-9;
  return ok ? 0 : 1;
}
