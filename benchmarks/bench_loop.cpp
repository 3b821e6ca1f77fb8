// ns per update() of the deployable dobc::Loop, beside a hand-written plain-C++ equivalent in
// the same binary (the ratio is the figure to report; docs/benchmarks.md keeps the table):
//  - the Chapter 1 DOBC loop: basic DOBC (1.16), k = 6, a = 0.7, r = 2, with the linear DO
//    (2.22) l = 10 (PROPOSED) at Ts = 1 ms, saturation |u| <= 50;
//  - the MAGLEV DOBC loop of Chapter 12: the DO (12.19) with L = 40 I3 at Ts = 1 ms and
//    u = Kx x + Kd d_hat (Kx, Kd from design::lqr and design::compensation_gain), saturation
//    |u| <= 400 V.
// The hand-written versions use the same exact discretisation (lti::c2d_hold, computed once
// outside the timed region) and the same arithmetic, on doubles / fixed Eigen matrices. A
// consistency line prints the last command of both, which must agree. Each loop is timed
// twice: inlined into the loop over the samples (the hand-written state is then a local the
// compiler keeps in registers), and one update per call through a function that is not
// inlined (update_call: the state lives in the object between samples, as it does when an
// interrupt handler runs the loop). The Ch.1 measurements come from the plant in closed loop,
// recorded before the timed regions (see main).
//
// The simulator's continuous mode is timed in bench_runner.cpp (its own translation unit:
// what else a translation unit holds changes what GCC inlines, see docs/benchmarks.md).
//
// Usage: bench_loop [--repeats N] [--scale S]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/maglev.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;

// sin(1e-3 k), tabulated before the timed regions so that the timings are the updates, not
// std::sin (the Ch.1 disturbance and the MAGLEV measurement sequence)
std::vector<double> sine_table(long n) {
  std::vector<double> s(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) s[static_cast<std::size_t>(k)] = std::sin(1e-3 * static_cast<double>(k));
  return s;
}

// The hand-written Chapter 1 DOBC update: z' = -l z - l((l - a) x + u), d_hat = z + l x, the
// exact mixed ZOH/FOH update (coefficients from lti::c2d_hold), u = k (r - x) + a r - d_hat,
// |u| <= 50. A non-finite measurement holds the last input.
struct HandCh1 {
  double phi, gu, gx0, lx, l, k, a, r;
  double z = 0.0, x_prev = 0.0, u_prev = 0.0;
  bool first = true;
  DOBC_ALWAYS_INLINE double update(double x) {
    if (!std::isfinite(x)) return u_prev;
    if (!first) z = phi * z + gu * u_prev + gx0 * x_prev + lx * x;
    first = false;
    const double dh = z + l * x;
    double u = k * (r - x) + a * r - dh;
    u = u < -50.0 ? -50.0 : (u > 50.0 ? 50.0 : u);
    x_prev = x;
    u_prev = u;
    return u;
  }
};

// The hand-written MAGLEV DOBC update: the DO (12.19) discretised exactly (Phi, Gam_u, Gx0,
// Lx), d_hat = z + L x, u = Kx x + Kd d_hat, |u| <= 400.
struct HandMaglev {
  Eigen::Matrix3d Phi, Gx0, Lx, L;
  Eigen::Vector3d Gam_u;
  Eigen::RowVector3d Kx, Kd;
  Eigen::Vector3d z = Eigen::Vector3d::Zero(), x_prev = Eigen::Vector3d::Zero();
  double u_prev = 0.0;
  bool first = true;
  DOBC_ALWAYS_INLINE double update(const Eigen::Vector3d& x) {
    if (!x.allFinite()) return u_prev;
    if (!first) z = Phi * z + Gam_u * u_prev + Gx0 * x_prev + Lx * x;
    first = false;
    const Eigen::Vector3d dh = z + L * x;
    double u = Kx.dot(x) + Kd.dot(dh);
    u = u < -400.0 ? -400.0 : (u > 400.0 ? 400.0 : u);
    x_prev = x;
    u_prev = u;
    return u;
  }
};

// One sample per call, the way an interrupt handler runs a loop: the state lives in the object
// between calls (in memory), for dobc and for the hand-written code alike.
template <class L, class Y, class R>
__attribute__((noinline)) double update_call(L& loop, double t, const Y& y, const R& r) {
  return loop.update(t, y, r)(0);
}
template <class H, class Y>
__attribute__((noinline)) double update_call(H& hand, const Y& y) {
  return hand.update(y);
}

// Times the loop made by make() against the hand-written update hand0 on the measurements
// meas(i) (the hand-written input type; dobc gets them as its Measurement), i < n, at Ts, with
// the reference r, in one form: PerCall (one noinline call per sample, the state in memory
// between calls) or inlined into the timed loop. Prints both, the ratio and both last inputs.
template <bool PerCall, class MakeLoop, class Hand, class Meas, class Ref>
void time_form(const std::string& name, const MakeLoop& make, const Hand& hand0, const Meas& meas,
               const Ref r, double Ts, long n, int repeats) {
  using Y = typename std::decay_t<decltype(make())>::Measurement;
  auto loop = make();
  Hand hand = hand0;
  const auto rd = dobc_bench::measure(
      [&] {
        loop = make();
        loop.start(0.0);
        double acc = 0.0;
        for (long i = 0; i < n; ++i) {
          const double t = Ts * static_cast<double>(i);
          if constexpr (PerCall)
            acc += update_call(loop, t, Y(meas(i)), r);
          else
            acc += loop.update(t, Y(meas(i)), r)(0);
        }
        dobc_bench::do_not_optimize(acc);
      },
      n, repeats);
  const auto rh = dobc_bench::measure(
      [&] {
        double acc = 0.0;
        if constexpr (PerCall) {
          hand = hand0;  // the caller's object: its state stays in memory between calls
          for (long i = 0; i < n; ++i) acc += update_call(hand, meas(i));
        } else {
          Hand local = hand0;  // a local: the compiler keeps its state in registers
          for (long i = 0; i < n; ++i) acc += local.update(meas(i));
          hand = local;
        }
        dobc_bench::do_not_optimize(acc);
      },
      n, repeats);
  const std::string form = name + (PerCall ? ", one call per sample" : ", inlined");
  dobc_bench::print(form + ", dobc", rd, "update");
  dobc_bench::print(form + ", hand", rh, "update");
  std::printf("ratio dobc / hand-written: %.2f   (last u: %.15g vs %.15g)\n", rd.median_ns / rh.median_ns,
              loop.applied()(0), hand.u_prev);
}
template <class MakeLoop, class Hand, class Meas, class Ref>
void time_update(const char* name, const MakeLoop& make, const Hand& hand0, const Meas& meas,
                 const Ref& r, double Ts, long n, int repeats) {
  time_form<false>(name, make, hand0, meas, r, Ts, n, repeats);
  time_form<true>(name, make, hand0, meas, r, Ts, n, repeats);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(200000 * args.scale);
  const double Ts = 1e-3;
  const std::vector<double> sine = sine_table(n);

  // ---- Chapter 1 DOBC ----------------------------------------------------------------------
  const double a = 0.7, k = 6.0, l = 10.0, r = 2.0;
  // hand-written: z' = -l z - l((l - a) x + u), d_hat = z + l x, exact mixed ZOH/FOH update
  const auto h1 = dobc::lti::c2d_hold(Eigen::MatrixXd::Constant(1, 1, -l), Eigen::MatrixXd::Constant(1, 1, -l),
                                      Eigen::MatrixXd::Constant(1, 1, -l * (l - a)), Ts);
  const HandCh1 hand1{h1.Phi(0, 0), h1.Gamma_u(0, 0), h1.Gamma_w(0, 0) - h1.Lambda_w(0, 0),
                      h1.Lambda_w(0, 0), l, k, a, r};
  // The measurement: the plant (1.1), x' = -a x + u + d, discretised exactly (ZOH), in closed
  // loop with this controller under d = 2 sin(1e-3 k) + 2 (k >= 1000), recorded before the
  // timed regions and replayed to both sides: they see the measurements of a real closed loop
  // and compute its inputs again (unsaturated: a measurement that ignores u drives a DOBC
  // into its limit, where a predicted branch, not the arithmetic, sets the pace).
  std::vector<double> xs(static_cast<std::size_t>(n));
  double u_max = 0.0;
  {
    HandCh1 c = hand1;
    const double ead = std::exp(-a * Ts), bd = (1.0 - ead) / a;
    double x = 0.0;
    for (long i = 0; i < n; ++i) {
      xs[static_cast<std::size_t>(i)] = x;
      const double u = c.update(x), d = 2.0 * sine[static_cast<std::size_t>(i)] + (i >= 1000 ? 2.0 : 0.0);
      u_max = std::max(u_max, std::abs(u));
      x = ead * x + bd * (u + d);
    }
  }
  auto meas = [&](long i) { return xs[static_cast<std::size_t>(i)]; };
  auto make = [&]() {
    dobc::LinearDo<1, 1, 1> obs(V1(-a), V1(1.0), V1(1.0), V1(l), Ts);
    obs.initialize(V1::Zero());
    return dobc::make_loop(dobc::basic_dobc(k, a, obs), dobc::saturation(-50.0, 50.0));
  };
  std::printf("Ch1 DOBC loop: max |u| of the recorded closed loop %.3g (limit 50)\n", u_max);
  time_update("Ch1 DOBC loop", make, hand1, meas, r, Ts, n, args.repeats);

  // ---- MAGLEV DOBC -------------------------------------------------------------------------
  const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
  const Eigen::RowVector3d Kx =
      dobc::design::lqr(m.A, m.Bu, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Constant(1, 1, 0.1)).book_gain();
  const Eigen::RowVector3d Kd = dobc::design::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bld);
  const Eigen::Matrix3d L = 40.0 * Eigen::Matrix3d::Identity();
  auto make_m = [&]() {
    dobc::LinearDo<3, 1, 3> obs(m.A, m.Bu, m.Bld, L, Ts);
    obs.initialize(Eigen::Vector3d::Zero());
    return dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 3>(Kx), Kd),
                           dobc::saturation(-400.0, 400.0));
  };
  auto xm = [&](long i) {
    const double s = sine[static_cast<std::size_t>(i)];
    return Eigen::Vector3d(0.1 * s, 0.01 * s, 1e-3 * s);
  };
  const Eigen::Matrix3d F = -L * m.Bld;
  const Eigen::MatrixXd Gu = -L * m.Bu, Gx = -L * (m.Bld * L + m.A);
  const auto h3 = dobc::lti::c2d_hold(Eigen::MatrixXd(F), Gu, Gx, Ts);
  const HandMaglev handm{h3.Phi, h3.Gamma_w - h3.Lambda_w, h3.Lambda_w, L, h3.Gamma_u, Kx, Kd};
  time_update("MAGLEV DOBC loop", make_m, handm, xm, Eigen::Vector3d::Zero().eval(), Ts, n, args.repeats);

  return 0;
}
