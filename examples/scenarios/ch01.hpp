#pragma once
// Chapter 1 scenarios (system (1.1), a = 0.7, y_r = 2), shared by the example binary
// examples/ch01_motivation.cpp and the test tests/test_ch01.cpp, so that the figures and the
// asserted numbers come from the same code.
//
// Values: a = 0.7, y_r = 2, k in {6, 20, 200}, k0 = 6, k1 = 15, the disturbance of Figs 1.4
// and 1.6 (d = 2 from 10 s, 2 + 2 sin t from 20 s): book, Chapter 1.
// PROPOSED (not printed in the book):
//  - Fig. 1.2 uses d = 2 from t = 0 (consistent with its 0..2.5 output axis:
//    y(inf) = y_r + d/(a+k) = 2.30 for k = 6);
//  - Fig. 1.6 uses k = 6 for both DOBC and the high-gain baseline;
//  - the linear DO (2.22) of the DOBC has gain l = 10 (error pole at -10, about 1.5x faster
//    than the closed loop pole a + k = 6.7).
#include <cmath>
#include <type_traits>
#include <utility>

#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch01 {

using Plant = dobc::plants::FirstOrder;
using V1 = Eigen::Matrix<double, 1, 1>;
using Do = dobc::LinearDo<1, 1, 1>;

struct Setup {
  double a = 0.7, yr = 2.0;
  double l = 10.0;  // PROPOSED observer gain
  double h = 1e-3;  // RK4 step [s]
};

/// d = 2 from t = 10 s, d = 2 + 2 sin t from t = 20 s (Figs 1.4, 1.6).
inline auto book_disturbance() {
  namespace s = dobc::signals;
  return s::step(10.0, 2.0) + s::after(20.0, s::sine(2.0, 1.0));
}

/// The linear DO (2.22) for x' = -a x + u + d: A = -a, Bu = Bd = 1, gain L = l, started at
/// the plant's initial state x0 = 0 with d_hat(0) = 0.
inline Do make_observer(const Setup& su) {
  Do obs(V1(-su.a), V1(1.0), V1(1.0), V1(su.l), 0.0);  // continuous form
  obs.initialize(V1::Zero());
  return obs;
}

/// The three controllers of the chapter, all of the controller concept.
inline auto high_gain(const Setup& su, double k) { return dobc::high_gain_control(k, su.a); }
inline dobc::IntegralControl integral(const Setup& su, double k0, double k1) {
  return dobc::IntegralControl(k0, k1, su.a);
}
inline auto dobc_controller(const Setup& su, double k) {
  return dobc::basic_dobc(k, su.a, make_observer(su));
}

struct Trace {
  dobc::sim::Log log{"y", "u", "d", "dhat"};
};

template <class C, class = void>
struct has_dhat : std::false_type {};
template <class C>
struct has_dhat<C, std::void_t<decltype(std::declval<const C&>().disturbance_estimate())>>
    : std::true_type {};

/// Any controller in the deployable loop, on plant (1.1) with set-point y_r, continuous mode.
template <class Controller, class Dist>
Trace run(const Setup& su, Controller c, Dist d, double tf) {
  auto sim = dobc::sim::simulate(Plant(Plant::Params{su.a}), dobc::make_loop(std::move(c)),
                                 std::move(d), dobc::signals::constant(su.yr));
  Trace tr;
  sim.run_continuous(0.0, tf, su.h, V1::Zero(), [&](const auto& s) {
    double dhat = 0.0;
    if constexpr (has_dhat<Controller>::value)
      dhat = s.loop->controller().disturbance_estimate()(0);
    tr.log.record(s.t, {s.y(0), s.u(0), s.d(0), dhat});
  });
  return tr;
}

/// High-gain control (1.3) with gain k.
template <class Dist>
Trace run_high_gain(const Setup& su, double k, Dist d, double tf) {
  return run(su, high_gain(su, k), std::move(d), tf);
}
/// Integral control (1.4) with k0, k1 (the integral is the controller's state).
template <class Dist>
Trace run_integral(const Setup& su, double k0, double k1, Dist d, double tf) {
  return run(su, integral(su, k0, k1), std::move(d), tf);
}
/// DOBC (1.16) with gain k and the linear DO of make_observer().
template <class Dist>
Trace run_dobc(const Setup& su, double k, Dist d, double tf) {
  return run(su, dobc_controller(su, k), std::move(d), tf);
}

/// The sample of column `col` nearest to time t.
inline double value_at(const dobc::sim::Log& log, const std::string& col, double t) {
  const auto& tt = log.time();
  std::size_t best = 0;
  for (std::size_t i = 0; i < tt.size(); ++i)
    if (std::abs(tt[i] - t) < std::abs(tt[best] - t)) best = i;
  return log.column(col)[best];
}

/// Amplitude of e_y = y_r - y over [t_from, t_to] (half the peak-to-peak).
inline double half_peak_to_peak(const dobc::sim::Log& log, const std::string& col, double t_from,
                                double t_to) {
  double lo = 1e300, hi = -1e300;
  const auto& t = log.time();
  const auto& v = log.column(col);
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from && t[i] <= t_to) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
  return 0.5 * (hi - lo);
}

/// Analytic steady-state amplitudes of y for d = A sin(w t) (frequency responses):
/// integral control: E/D = -s/(s^2 + (a+k1)s + k0)  ((1.11) in the Laplace domain);
/// DOBC with the linear DO: E/D = -[s/(s+l)] / (s + a + k)  (e_d/d = -s/(s+l)).
inline double integral_harmonic_amplitude(double a, double k0, double k1, double A, double w) {
  return A * w / std::hypot(k0 - w * w, (a + k1) * w);
}
inline double dobc_harmonic_amplitude(double a, double k, double l, double A, double w) {
  return A * (w / std::hypot(w, l)) / std::hypot(w, a + k);
}

}  // namespace ch01
