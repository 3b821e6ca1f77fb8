// ns per step of the simulator's continuous mode (sim::Simulation::run_continuous, RK4,
// h = 0.1 ms, t in [0, 2] s, recording every 100th step) beside a hand-written RK4 loop over
// the same closed-loop right-hand side and boost odeint's runge_kutta4 over std::array (when
// its headers are available), in the same binary; the ratio is the figure to report
// (docs/benchmarks.md keeps the table):
//  - the Chapter 1 DOBC closed loop: plant (1.1) + linear DO (2.22) l = 10 (PROPOSED) + basic
//    DOBC (1.16) k = 6, a = 0.7, r = 2, state [x; z], d = 2 from 1 s;
//  - the MAGLEV DOBC closed loop of Chapter 12 on the linear model (12.4): plant + DO (12.19)
//    L = 40 I3 + u = Kx x + Kd d_hat (Kx, Kd from design::lqr and design::compensation_gain),
//    |u| <= 400 V, the full state measured, state [x; z] (6 entries), rail velocity 0.05 m/s
//    from 0.5 s.
// The hand-written right-hand sides are the closed loops written out by hand (Ch.1: the book's
// formulas with u = k (r - x) + a r - d_hat; MAGLEV: the same matrices). Both sides print a
// state entry at tf: the runner lands a step on the disturbance's jump and evaluates it with
// the left limit, the hand loop and odeint do not, so they differ by O(h) there (4e-8 relative
// for Ch.1).
//
// Usage: bench_runner [--repeats N] [--scale S]
#include <array>
#include <cstdio>
#include <string>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/plants/maglev.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#if defined(DOBC_BENCH_HAVE_ODEINT)
#include <boost/numeric/odeint.hpp>
#endif

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
// ns per step of sim::Simulation::run_continuous (RK4, h, recording every 100th step; run()
// builds the simulation and returns the state entry `entry` at tf) beside a hand-written RK4 loop over
// the closed loop's right-hand side rhs(t, s) (a fixed-size Eigen vector), and odeint's
// runge_kutta4 over std::array calling the same rhs (when its headers are available).
template <class Run, class Rhs, class S>
void time_continuous(const std::string& name, const Run& run, const Rhs& rhs, const S& s0, int entry,
                     double h, long steps, int repeats) {
  constexpr int N = S::SizeAtCompileTime;
  double x_sim = 0.0, x_hand = 0.0;
  const auto rd = dobc_bench::measure([&] { x_sim = run(); }, steps, repeats);
  const auto rh = dobc_bench::measure(
      [&] {
        S st = s0;
        for (long i = 0; i < steps; ++i) {
          const double t = h * static_cast<double>(i);
          const S k1 = rhs(t, st), k2 = rhs(t + 0.5 * h, (st + 0.5 * h * k1).eval()),
                  k3 = rhs(t + 0.5 * h, (st + 0.5 * h * k2).eval()), k4 = rhs(t + h, (st + h * k3).eval());
          st += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        dobc_bench::do_not_optimize(st);
        x_hand = st(entry);
      },
      steps, repeats);
  dobc_bench::print(name + ", sim::run_continuous (RK4)", rd, "step");
  dobc_bench::print(name + ", hand-written RK4 loop", rh, "step");
  std::printf("ratio dobc / hand-written: %.2f   (state entry %d at tf: %.12g vs %.12g; the runner lands "
              "on the step of d with the left limit, the hand loop does not)\n",
              rd.median_ns / rh.median_ns, entry, x_sim, x_hand);
#if defined(DOBC_BENCH_HAVE_ODEINT)
  using St = std::array<double, N>;
  boost::numeric::odeint::runge_kutta4<St> rk;
  auto sys = [&](const St& sa, St& da, double t) {
    const S dd = rhs(t, Eigen::Map<const S>(sa.data()));
    for (int i = 0; i < N; ++i) da[i] = dd(i);
  };
  double x_odeint = 0.0;
  const auto ro = dobc_bench::measure(
      [&] {
        St sa{};
        for (int i = 0; i < N; ++i) sa[i] = s0(i);
        for (long i = 0; i < steps; ++i) rk.do_step(sys, sa, h * static_cast<double>(i), h);
        dobc_bench::do_not_optimize(sa);
        x_odeint = sa[static_cast<std::size_t>(entry)];
      },
      steps, repeats);
  dobc_bench::print(name + ", odeint runge_kutta4 (std::array)", ro, "step");
  std::printf("ratio dobc / odeint: %.2f   (state entry %d at tf: %.12g)\n", rd.median_ns / ro.median_ns, entry,
              x_odeint);
#endif
  std::printf("\n");
}
}  // namespace

int main(int argc, char** argv) {
  dobc_bench::Args args(argc, argv);
  const double a = 0.7, k = 6.0, l = 10.0, r = 2.0;
  const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
  const Eigen::RowVector3d Kx =
      dobc::design::lqr(m.A, m.Bu, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Constant(1, 1, 0.1)).book_gain();
  const Eigen::RowVector3d Kd = dobc::design::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bld);
  const Eigen::Matrix3d L = 40.0 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d F = -L * m.Bld;

  // ---- the simulator's continuous mode ------------------------------------------------------
  const double h = 1e-4;
  const long steps = static_cast<long>(20000 * args.scale);
  const double tf = h * static_cast<double>(steps);
  // Ch.1: plant (1.1) + DO (2.22) + law (1.16), state [x; z], d = 2 from 1 s
  auto run1 = [&] {
    dobc::LinearDo<1, 1, 1> obs(V1(-a), V1(1.0), V1(1.0), V1(l), 0.0);  // continuous form
    obs.initialize(V1::Zero());
    auto sim = dobc::sim::simulate(dobc::plants::FirstOrder(), dobc::make_loop(dobc::basic_dobc(k, a, obs)),
                                   dobc::signals::step(1.0, 2.0), dobc::signals::constant(r));
    return sim.run_continuous(0.0, tf, h, V1::Zero(), [](const auto&) {}, 100).x(0);
  };
  auto rhs1 = [&](double t, const Eigen::Vector2d& s2) {
    const double x = s2(0), z = s2(1), dh = z + l * x;
    const double u = k * (r - x) + a * r - dh;
    return Eigen::Vector2d(-a * x + u + (t >= 1.0 ? 2.0 : 0.0), -l * z - l * ((l - a) * x + u));
  };
  time_continuous("Ch1 DOBC", run1, rhs1, Eigen::Vector2d::Zero().eval(), 0, h, steps, args.repeats);  // x

  // MAGLEV (Chapter 12, the linear model (12.4)): plant + DO (12.19), L = 40 I3, + law (12.20)
  // u = Kx x + Kd d_hat, |u| <= 400, the full state measured (a sensor map), state [x; z]
  // (6 entries), the rail velocity d = 0.05 m/s from 0.5 s.
  const dobc::plants::MaglevLinear mplant;
  auto runm = [&] {
    dobc::LinearDo<3, 1, 3> obs(m.A, m.Bu, m.Bld, L, 0.0);  // continuous form
    obs.initialize(Eigen::Vector3d::Zero());
    auto loop = dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(Kx), Kd),
                                dobc::saturation(-400.0, 400.0));
    auto sim = dobc::sim::simulate(mplant, loop, dobc::signals::step(0.5, 0.05),
                                   dobc::signals::smooth([](double) { return Eigen::Vector3d::Zero().eval(); }),
                                   [](double, const Eigen::Vector3d& x, const V1&, const V1&) { return x; });
    return sim.run_continuous(0.0, tf, h, Eigen::Vector3d::Zero(), [](const auto&) {}, 100).x(2);
  };
  const Eigen::Matrix3d Gxm = -L * (m.Bld * L + m.A);
  const Eigen::Vector3d Gum = -L * m.Bu;
  using V6 = Eigen::Matrix<double, 6, 1>;
  auto rhsm = [&](double t, const V6& s6) {
    const Eigen::Vector3d x = s6.head<3>(), z = s6.tail<3>();
    const Eigen::Vector3d dh = z + L * x;
    double u = Kx.dot(x) + Kd.dot(dh);
    u = u < -400.0 ? -400.0 : (u > 400.0 ? 400.0 : u);
    V6 ds;
    ds.head<3>() = m.A * x + m.Bu * u + m.Bd * (t >= 0.5 ? 0.05 : 0.0);
    ds.tail<3>() = F * z + Gxm * x + Gum * u;
    return ds;
  };
  time_continuous("MAGLEV DOBC", runm, rhsm, V6::Zero().eval(), 2, h, steps, args.repeats);  // G - Go
  return 0;
}
