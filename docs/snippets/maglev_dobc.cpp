// The DOBC of Chapter 12 on the nonlinear MAGLEV suspension (12.1)-(12.5): LQR gain Kx
// (Q = I3, R = 0.1), compensation gain Kd (12.26), the state DO (12.19) with L = 40 I3, the
// law u = Kx x + Kd d_hat (12.20), under the track input of Fig. 12.3 (15 m/s, 5 % gradient).
// The air gap returns to zero; built and run by ctest.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/maglev.hpp"
#include "dobc/sim/runner.hpp"

int main() {
  namespace pl = dobc::plants;
  const pl::MaglevLinearModel m = pl::linear_model(pl::MaglevParams{});  // nominal model
  const Eigen::RowVector3d Kx =
      dobc::design::lqr(m.A, m.Bu, Eigen::Matrix3d::Identity(),
                        Eigen::Matrix<double, 1, 1>::Constant(0.1))
          .book_gain();                                       // [-60.58 591.18 40061.27]
  const Eigen::RowVector3d Kd = dobc::design::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bld);
  dobc::LinearDo<3, 1, 3> obs(m.A, m.Bu, m.Bld, 40.0 * Eigen::Matrix3d::Identity(), 0.0);
  obs.initialize(Eigen::Vector3d::Zero());                    // d_hat(0) = 0
  auto loop = dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(Kx), Kd));

  // the whole state is measured (sensor map); the air gap zt - z is the plant's output
  auto full_state = [](double, const Eigen::Vector3d& x, const auto&, const auto&) { return x; };
  auto zero_ref = dobc::signals::smooth([](double) { return Eigen::Vector3d::Zero().eval(); });
  auto sim = dobc::sim::simulate(pl::MaglevNonlinear{}, loop, pl::maglev_track_input(), zero_ref,
                                 full_state);
  double peak = 0.0, late = 0.0;
  const auto res = sim.run_continuous(0.0, 8.0, 1e-4, Eigen::Vector3d::Zero(), [&](const auto& s) {
    peak = std::max(peak, std::abs(s.y(0)));
    if (s.t >= 7.0) late = std::max(late, std::abs(s.y(0)));
  }, 10);
  std::printf("Kd = [%.1f %.1f %.1f], peak air gap %.2f mm, |gap| after 7 s < %.1e m\n", Kd(0),
              Kd(1), Kd(2), 1e3 * peak, late);
  return res.ok() && peak < 7.5e-3 && late < 1e-5 ? 0 : 1;
}
