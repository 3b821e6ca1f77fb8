// Chapter 13: the current ESOC of a surface PMSM (speed ESO (13.8)-(13.9) at 10 kHz, q-axis
// current ESO (13.11)-(13.12) and d-axis PI at 20 kHz, |(ud, uq)| <= V_dc/sqrt(3)), started
// at rest with a 1000 rpm reference and a 2 N m load step at 0.1 s. Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/controllers/pmsm.hpp>
#include <dobc/plants/pmsm.hpp>
#include <dobc/sim/runner.hpp>
#include <dobc/sim/signals.hpp>

int main() {
  const dobc::plants::Pmsm motor{};  // PROPOSED motor (docs/parameters.md, Chapter 13)
  dobc::PmsmEsocGains gains;         // kq = 25, pq = 870, k = 1.2, p = 330 (book)
  auto loop = dobc::make_current_esoc(motor, gains);
  const double w_ref = dobc::plants::rpm_to_rad_s(1000.0);
  auto sim = dobc::sim::simulate(motor, loop, dobc::signals::step(0.1, 2.0),
                                 dobc::signals::constant(w_ref));
  double dip = 0.0, err_a = 0.0, u_max = 0.0;
  const auto res = sim.run_sampled(0.0, 0.15, gains.Ts, 1, Eigen::Vector3d::Zero(),
                                   [&](const auto& s) {
    const double rpm = dobc::plants::rad_s_to_rpm(s.x(2));
    if (s.t >= 0.1) dip = std::max(dip, 1000.0 - rpm);
    u_max = std::max(u_max, s.u.norm());
    // the speed ESO's z2 against the true lumped disturbance a(t) of (13.7)
    const auto& c = s.loop->controller();
    const double a = motor.lumped_speed_disturbance(s.t, s.x, dobc::iq_reference(c), s.d(0));
    if (s.t > 0.13) err_a = std::max(err_a, std::abs(dobc::speed_observer(c).state()(1) - a));
  });
  std::printf("load dip %.2f rpm, |z2 - a| %.3f rad/s^2, max |u| %.1f V (limit %.1f V)\n", dip,
              err_a, u_max, motor.voltage_limit());
  const bool ok = res.ok() && dip > 10.0 && dip < 20.0 && err_a < 2.0 &&
                  u_max <= motor.voltage_limit() * (1.0 + 1e-12);
  return ok ? 0 : 1;
}
