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
// Then the Chapter 1 loop with a callback at every step (record_every = 1), the way a user logs a
// run: sim::run_continuous calling on_sample(Sample) after each RK4 step beside a hand-written
// RK4 loop that forms the same sample (t, x and the input u at the new state) and calls the same
// kind of callback, each run through a function that is not inlined (run_ch1_callback_dobc /
// run_ch1_callback_hand, for benchmarks/count_instructions.sh). The hand loop's last stage of
// the step that ends on the jump of d takes the left limit, as the runner does, so that both
// compute the same run: the final x and the sums of the logged x and u are compared (to 1e-12
// relative: the same operations, not necessarily in the same order) and the binary exits with
// status 1 if they differ.
//
// Usage: bench_runner [--repeats N] [--scale S]
#include <algorithm>
#include <array>
#include <cmath>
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
// The per-step callback of both sides: accumulates the logged x and u.
struct Logged {
  double sx = 0.0, su = 0.0;
  long n = 0;
};
constexpr double ch1_a = 0.7, ch1_k = 6.0, ch1_l = 10.0, ch1_r = 2.0;

__attribute__((noinline)) double run_ch1_callback_dobc(double tf, double h, Logged& log) {
  dobc::LinearDo<1, 1, 1> obs(V1(-ch1_a), V1(1.0), V1(1.0), V1(ch1_l), 0.0);  // continuous form
  obs.initialize(V1::Zero());
  auto sim = dobc::sim::simulate(dobc::plants::FirstOrder(),
                                 dobc::make_loop(dobc::basic_dobc(ch1_k, ch1_a, obs)),
                                 dobc::signals::step(1.0, 2.0), dobc::signals::constant(ch1_r));
  return sim
      .run_continuous(0.0, tf, h, V1::Zero(),
                      [&log](const auto& smp) {
                        log.sx += smp.x(0);
                        log.su += smp.u(0);
                        ++log.n;
                      })
      .x(0);
}
__attribute__((noinline)) double run_ch1_callback_hand(double tf, double h, Logged& log) {
  const double a = ch1_a, k = ch1_k, l = ch1_l, r = ch1_r;
  // left: the limit from the left at the jump (the last stage of the step that ends on it)
  auto rhs = [&](double t, const Eigen::Vector2d& s2, bool left) {
    const double x = s2(0), z = s2(1), dh = z + l * x;
    const double u = k * (r - x) + a * r - dh;
    const double d = (left ? t > 1.0 : t >= 1.0) ? 2.0 : 0.0;
    return Eigen::Vector2d(-a * x + u + d, -l * z - l * ((l - a) * x + u));
  };
  auto log_sample = [&log](double, double x, double u) {
    log.sx += x;
    log.su += u;
    ++log.n;
  };
  const long n = static_cast<long>(std::ceil(tf / h - 1e-9));
  const double hk = tf / static_cast<double>(n);
  Eigen::Vector2d st = Eigen::Vector2d::Zero();
  log_sample(0.0, st(0), k * (r - st(0)) + a * r - (st(1) + l * st(0)));
  for (long i = 0; i < n; ++i) {
    const double t = hk * static_cast<double>(i), tb = i + 1 == n ? tf : hk * static_cast<double>(i + 1);
    const double hs = tb - t;
    const Eigen::Vector2d k1 = rhs(t, st, false), k2 = rhs(t + 0.5 * hs, (st + 0.5 * hs * k1).eval(), false),
                          k3 = rhs(t + 0.5 * hs, (st + 0.5 * hs * k2).eval(), false),
                          k4 = rhs(tb, (st + hs * k3).eval(), true);
    st += (hs / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    log_sample(tb, st(0), k * (r - st(0)) + a * r - (st(1) + l * st(0)));
  }
  return st(0);
}

// run_continuous with a callback at every step against the hand-written loop (file comment)
bool time_callback(double tf, double h, long steps, int repeats) {
  Logged ld, lh;
  const double xd = run_ch1_callback_dobc(tf, h, ld), xh = run_ch1_callback_hand(tf, h, lh);
  const auto close = [](double p, double q) { return std::abs(p - q) <= 1e-12 * std::max(1.0, std::abs(q)); };
  const bool agree = ld.n == lh.n && close(xd, xh) && close(ld.sx, lh.sx) && close(ld.su, lh.su);
  std::printf("Ch1 DOBC, callback at every step: x(tf) %.15g vs %.15g, sums of logged x %.15g vs %.15g, "
              "of u %.15g vs %.15g (%ld vs %ld samples)\n", xd, xh, ld.sx, lh.sx, ld.su, lh.su, ld.n, lh.n);
  if (!agree) {
    std::printf("the runner and the hand-written loop do not agree\n");
    return false;
  }
  Logged sink;
  const auto rd = dobc_bench::measure([&] { dobc_bench::do_not_optimize(run_ch1_callback_dobc(tf, h, sink)); },
                                      steps, repeats);
  const auto rh = dobc_bench::measure([&] { dobc_bench::do_not_optimize(run_ch1_callback_hand(tf, h, sink)); },
                                      steps, repeats);
  dobc_bench::do_not_optimize(sink);
  dobc_bench::print("Ch1 DOBC, run_continuous, callback every step", rd, "step");
  dobc_bench::print("Ch1 DOBC, hand-written RK4, callback every step", rh, "step");
  std::printf("ratio dobc / hand-written: %.2f (medians), %.2f (minima)\n\n", rd.median_ns / rh.median_ns,
              rd.min_ns / rh.min_ns);
  return true;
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

  if (!time_callback(tf, h, steps, args.repeats)) return 1;
  return 0;
}
