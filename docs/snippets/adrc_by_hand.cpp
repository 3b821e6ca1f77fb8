// The loop dobc::make_adrc_loop<2> builds is the loop composed from the parts by hand: the same
// commands, bit for bit. Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

int main() {
  using V1 = Eigen::Matrix<double, 1, 1>;
  dobc::AdrcSettings s;
  s.b0 = 0.5;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = 1e-3;
  s.u_min = -50.0;
  s.u_max = 50.0;
  auto built = dobc::make_adrc_loop<2>(s);

  // by hand: b0 goes to the ESO, the law and K_d; Ts to the ESO
  auto eso = dobc::LinearEso<2>::bandwidth(s.omega_o, s.b0, s.Ts);  // poles at -omega_o
  eso.initialize(V1(0.0));
  const double kp = s.omega_c * s.omega_c, kd = 2.0 * s.omega_c, b0 = s.b0;
  auto pd = dobc::law<V1, Eigen::Vector2d, double>(
      [=](double, const Eigen::Vector2d& xh, double r) {
        return (kp * (r - xh(0)) - kd * xh(1)) / b0;  // u0 / b0
      });
  auto hand = dobc::make_loop(dobc::make_dobc_estimated(eso, pd, -1.0 / b0),  // - f_hat / b0
                              dobc::saturation(s.u_min, s.u_max));

  built.start(0.0, V1(0.0), s.Ts);
  hand.start(0.0, V1(0.0), s.Ts);
  int differ = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * s.Ts;
    const V1 y(1.0 - std::exp(-10.0 * t) * (1.0 + 10.0 * t));  // a recorded measurement
    const double u_built = built.update(t, y, 1.0)(0), u_hand = hand.update(t, y, 1.0)(0);
    if (u_built != u_hand || built.command()(0) != hand.command()(0)) ++differ;
  }
  std::printf("%d of 2001 samples differ; command at 2 s = %.6f\n", differ, built.command()(0));
  return differ == 0 && built.status() == dobc::StepStatus::ok ? 0 : 1;
}
