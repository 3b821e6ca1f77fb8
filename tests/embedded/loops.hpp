#pragma once
// The two loops of the embedded check (issue 29, docs/embedded.md), one source for the
// Cortex-M4F build run under QEMU (tests/embedded/target_main.cpp) and the host reference
// (tests/embedded/host_check.cpp), both compiled with -fno-exceptions -fno-rtti:
//
//  1. the README's ADRC loop (docs/snippets/loop_quickstart.cpp): make_adrc_loop<2> with
//     LinearEso<2> exact ZOH, omega_o = 40, b0 = 0.5, the PD law with omega_c = 10, the
//     saturation [-50, 50], Ts = 1 ms, on the mass-spring-damper m = 2, c = 0.5, k = 3;
//     set-point 1, load step d = 2 at t = 2 s;
//  2. a LinearDo + state-feedback DOBC (Chapter 2 (2.22) with the law u = Kx x + Kd d_hat) on
//     the same plant with the whole state measured: Kx by Ackermann's formula (poles -4, -5), Kd by
//     design::compensation_gain for the output x1, L = [0 20] (error pole -L Bd = -10), the
//     observer discretised for Ts = 1 ms; from x(0) = (1, 0), load step d = 2 at t = 1 s.
//
// Every design step (the ESO's gains and exact ZOH, the placement, the compensation gain, the
// observer's discretisation) runs where the program runs: on the target under QEMU too.
// The plant is integrated with dobc::Rk4 (4 steps per sample). Each loop records a row every
// kEvery samples into a fixed array (nothing is printed, nothing allocated inside the loop).
#include <cmath>

#include <Eigen/Core>

#include "dobc/controllers/adrc.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/ackermann.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"

namespace embedded_check {

constexpr double kTs = 1e-3;      // sample time [s]
constexpr int kSamples = 5000;    // 5 s
constexpr int kEvery = 25;        // a row every 25 samples
constexpr int kRows = kSamples / kEvery;
constexpr int kSubsteps = 4;      // RK4 steps per sample for the plant

/// One recorded sample: time, output y = x1, applied input u, disturbance estimate.
struct Row {
  double t, y, u, dhat;
};

/// What a loop run gives: the rows, the number of rejected samples, the final status.
struct Run {
  Row rows[kRows];
  long rejected = 0;
  bool ok = false;
};

/// m x'' + c x' + k x = u + d (docs/snippets/loop_quickstart.cpp's plant).
struct MassSpringDamper {
  double m = 2.0, c = 0.5, k = 3.0;
  Eigen::Vector2d derivative(const Eigen::Vector2d& x, double u, double d) const {
    return Eigen::Vector2d(x(1), (-k * x(0) - c * x(1) + u + d) / m);
  }
  /// x after one sample with u and d held (dobc::Rk4, kSubsteps steps)
  void advance(Eigen::Vector2d& x, double u, double d, double t,
               dobc::StepScratch<Eigen::Vector2d>& s) const {
    const double h = kTs / kSubsteps;
    auto f = [&](double, const Eigen::Vector2d& xx) { return derivative(xx, u, d); };
    for (int i = 0; i < kSubsteps; ++i) dobc::Rk4::step(f, t + i * h, x, h, s);
  }
};

/// The ADRC settings of the README's loop.
inline dobc::AdrcSettings adrc_settings() {
  dobc::AdrcSettings s;
  s.b0 = 1.0 / 2.0;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = kTs;
  s.u_min = -50.0;
  s.u_max = 50.0;
  return s;
}

#ifndef DOBC_EMBEDDED_FLOAT
#define DOBC_EMBEDDED_FLOAT 0
#endif
/// The run-time scalar of the loops: double, or float with -DDOBC_EMBEDDED_FLOAT=1 (the
/// Cortex-M4F's single-precision FPU; the designs stay in double and are stored in float).
#if DOBC_EMBEDDED_FLOAT
using Real = float;
#else
using Real = double;
#endif

/// The README's ADRC loop in the run-time scalar Real (its construction runs here).
inline auto make_adrc() {
#if DOBC_EMBEDDED_FLOAT
  return dobc::make_adrc_loop<2, float>(adrc_settings());
#else
  return dobc::make_adrc_loop<2>(adrc_settings());
#endif
}

/// 1 while loop_update() runs the loop (the float image counts the soft-double calls made then:
/// target_main.cpp); nothing reads it on the host.
inline volatile int in_update = 0;

/// One sample of a loop, not inlined into the caller: the update's code, its size
/// (arm-none-eabi-nm --size-sort) and its stack (-fstack-usage) are this function's
/// (docs/embedded.md). The float image drives the loop by its sample number k
/// (Loop::update_sample: t = k Ts formed only where it is used, no double arithmetic for the
/// clock), the double image by the time t = k Ts.
template <class LoopT>
__attribute__((noinline)) const typename LoopT::Input& loop_update(
    LoopT& loop, long k, double t, const typename LoopT::Measurement& y,
    const typename LoopT::Reference& r) noexcept {
  in_update = 1;
#if DOBC_EMBEDDED_FLOAT
  (void)t;
  const typename LoopT::Input& u = loop.update_sample(k, y, r);
#else
  (void)k;
  const typename LoopT::Input& u = loop.update(t, y, r);
#endif
  in_update = 0;
  return u;
}

/// Runs a constructed ADRC loop (the loop type: AdrcLoop<2> or its float form).
template <class LoopT>
void run_adrc(LoopT& loop, Run& out) {
  using In = typename LoopT::Input;
  using Y = typename LoopT::Measurement;
  using Sc = typename In::Scalar;
  const MassSpringDamper plant;
  dobc::StepScratch<Eigen::Vector2d> scratch;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  loop.start(0.0, In::Zero(), kTs);
  for (int k = 0; k < kSamples; ++k) {
    const double t = k * kTs;
    const double d = t >= 2.0 ? 2.0 : 0.0;
    const Y y = Y::Constant(static_cast<Sc>(x(0)));
    const In& u = loop_update(loop, k, t, y, static_cast<typename LoopT::Reference>(1.0));
    const double uk = static_cast<double>(u(0));
    if (k % kEvery == 0) {
      Row& r = out.rows[k / kEvery];
      r.t = t;
      r.y = x(0);
      r.u = uk;
      r.dhat = static_cast<double>(loop.controller().disturbance_estimate()(0));
    }
    plant.advance(x, uk, d, t, scratch);
  }
  out.rejected = loop.rejected_samples();
  out.ok = loop.status() == dobc::StepStatus::ok;
}

/// The plant's model for the DOBC design: x' = A x + Bu u + Bd d.
struct DobcModel {
  Eigen::Matrix2d A;
  Eigen::Vector2d Bu, Bd;
  Eigen::RowVector2d C;
  DobcModel() {
    const MassSpringDamper p;
    A << 0.0, 1.0, -p.k / p.m, -p.c / p.m;
    Bu << 0.0, 1.0 / p.m;
    Bd = Bu;
    C << 1.0, 0.0;
  }
};

/// The DOBC of the file comment, designed here (placement, compensation gain, discretisation).
inline auto make_dobc_loop() {
  const DobcModel m;
  // Ackermann's formula (design/ackermann.hpp; u = -k x, so Kx = -k): a single-input placement
  // light enough to compile for the target (design::place's verified multi-input placement,
  // with its eigen-solvers and long-double Newton refinement, costs a minute more to compile)
  const Eigen::RowVector2d Kx =
      -dobc::design::ackermann(m.A, m.Bu, Eigen::Vector2cd(-4.0, -5.0));
  const Eigen::Matrix<double, 1, 1> Kd = dobc::design::compensation_gain(m.A, m.Bu, m.C, Kx, m.Bd);
#if DOBC_EMBEDDED_FLOAT
  dobc::LinearDo<2, 1, 1, float> obs(m.A, m.Bu, m.Bd, Eigen::RowVector2d(0.0, 20.0), kTs);
  obs.initialize(Eigen::Vector2f(1.0f, 0.0f));
  return dobc::make_loop(dobc::make_dobc(obs, dobc::state_feedback<float>(Kx), Kd));
#else
  dobc::LinearDo<2, 1, 1> obs(m.A, m.Bu, m.Bd, Eigen::RowVector2d(0.0, 20.0), kTs);
  obs.initialize(Eigen::Vector2d(1.0, 0.0));
  return dobc::make_loop(dobc::make_dobc(obs, dobc::StateFeedback<1, 2>(Kx), Kd));
#endif
}

/// Runs a constructed DOBC loop.
template <class LoopT>
void run_dobc(LoopT& loop, Run& out) {
  using In = typename LoopT::Input;
  using Y = typename LoopT::Measurement;
  using Sc = typename In::Scalar;
  const MassSpringDamper plant;
  dobc::StepScratch<Eigen::Vector2d> scratch;
  Eigen::Vector2d x(1.0, 0.0);
  loop.start(0.0, In::Zero(), kTs);
  for (int k = 0; k < kSamples; ++k) {
    const double t = k * kTs;
    const double d = t >= 1.0 ? 2.0 : 0.0;
    const Y y = x.cast<Sc>();
    const In& u = loop_update(loop, k, t, y, LoopT::Reference::Zero());
    const double uk = static_cast<double>(u(0));
    if (k % kEvery == 0) {
      Row& r = out.rows[k / kEvery];
      r.t = t;
      r.y = x(0);
      r.u = uk;
      r.dhat = static_cast<double>(loop.controller().disturbance_estimate()(0));
    }
    plant.advance(x, uk, d, t, scratch);
  }
  out.rejected = loop.rejected_samples();
  out.ok = loop.status() == dobc::StepStatus::ok;
}

}  // namespace embedded_check

#include <cstdio>

namespace embedded_check {

/// Prints a run, one line per row: "<name> <i> <t> <y> <u> <dhat>" (%.17g: the double exactly),
/// then "<name>_status <rejected samples> <1 if the final status is ok>".
inline void print_run(const char* name, const Run& r) {
  for (int i = 0; i < kRows; ++i)
    std::printf("%s %d %.17g %.17g %.17g %.17g\n", name, i, r.rows[i].t, r.rows[i].y, r.rows[i].u,
                r.rows[i].dhat);
  std::printf("%s_status %ld %d\n", name, r.rejected, r.ok ? 1 : 0);
}

}  // namespace embedded_check
