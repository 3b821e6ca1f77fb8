// Chapter 1 end to end (system (1.1), a = 0.7, y_r = 2): the numbers behind Figures 1.2, 1.4
// and 1.6, against the book's formula (1.9), analytic frequency responses and the exact
// piecewise solution of the closed loop across the disturbance jumps.
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "../examples/scenarios/ch01.hpp"
#include "support/check.hpp"

using ch01::value_at;

int main() {
  const ch01::Setup su;
  // (1.9): P control leaves e_y(inf) = -d/(a+k) under a constant disturbance, k = 6, 20, 200.
  for (double k : {6.0, 20.0, 200.0}) {
    const auto tr = ch01::run_high_gain(su, k, dobc::signals::constant(2.0), 4.0);
    CHECK_NEAR(su.yr - tr.log.column("y").back(), -2.0 / (su.a + k), 1e-9);
    // u(0) = k y_r + a y_r (y(0) = 0), the peak of Fig. 1.2(b): 401.4 for k = 200
    CHECK_NEAR(tr.log.column("u").front(), (k + su.a) * su.yr, 1e-12);
  }

  const auto dist = ch01::book_disturbance();
  // Integral control (k0 = 6, k1 = 15) removes the step...
  const auto pi = ch01::run_integral(su, 6.0, 15.0, dist, 80.0);
  {
    // error after the step at 10 s decays with the slow pole of s^2 + 15.7 s + 6 (-0.395):
    // the residual at 19.99 s is small but not zero; with the step alone it vanishes.
    const auto pi_step = ch01::run_integral(su, 6.0, 15.0, dobc::signals::step(10.0, 2.0), 60.0);
    CHECK(std::abs(su.yr - pi_step.log.column("y").back()) < 1e-6);
    // ... but leaves a harmonic error whose amplitude equals |E/D(j1)| * 2 = 0.121378
    const double amp = ch01::half_peak_to_peak(pi.log, "y", 60.0, 80.0);
    const double amp_analytic = ch01::integral_harmonic_amplitude(su.a, 6.0, 15.0, 2.0, 1.0);
    CHECK_NEAR(amp_analytic, 2.0 / std::hypot(5.0, 15.7), 1e-15);
    CHECK_REL(amp, amp_analytic, 1e-4);
    CHECK(amp > 0.1);  // not removed
  }
  // High-gain control leaves the (1.9) offset during the step phase of the book scenario.
  const auto hg = ch01::run_high_gain(su, 6.0, dist, 40.0);
  CHECK_NEAR(su.yr - value_at(hg.log, "y", 19.9), -2.0 / (su.a + 6.0), 1e-6);
  // DOBC (1.16) with the linear DO (l = 10): removes the step exactly...
  const auto ob = ch01::run_dobc(su, 6.0, dist, 40.0);
  CHECK(std::abs(su.yr - value_at(ob.log, "y", 19.99)) < 1e-6);
  CHECK(std::abs(value_at(ob.log, "dhat", 19.99) - 2.0) < 1e-6);
  // ... and the harmonic to the level its observer bandwidth predicts:
  // |E/D(j1)| = |j/(j+l)| / |j + a + k| -> amplitude 0.029375 (vs 0.1214 for integral control).
  {
    const double amp = ch01::half_peak_to_peak(ob.log, "y", 30.0, 40.0);
    const double amp_analytic = ch01::dobc_harmonic_amplitude(su.a, 6.0, su.l, 2.0, 1.0);
    CHECK_NEAR(amp_analytic, 2.0 / (std::sqrt(101.0) * std::sqrt(1.0 + 6.7 * 6.7)), 1e-15);
    CHECK_REL(amp, amp_analytic, 1e-4);
    // a faster observer (l = 50) predicts and achieves a smaller residual
    ch01::Setup fast = su;
    fast.l = 50.0;
    const auto ob50 = ch01::run_dobc(fast, 6.0, dist, 40.0);
    CHECK_REL(ch01::half_peak_to_peak(ob50.log, "y", 30.0, 40.0),
              ch01::dobc_harmonic_amplitude(su.a, 6.0, 50.0, 2.0, 1.0), 1e-3);
    CHECK(ch01::half_peak_to_peak(ob50.log, "y", 30.0, 40.0) < 0.25 * amp);
  }
  // Nominal performance recovery: before the disturbance (t < 10 s) DOBC equals high-gain
  // control with the same k (the estimate stays exactly zero when d = 0 and z(0) = 0).
  {
    double worst = 0.0, worst_dhat = 0.0;
    const auto& t = ob.log.time();
    for (std::size_t i = 0; i < t.size() && t[i] < 10.0; ++i) {
      worst = std::max(worst, std::abs(ob.log.column("y")[i] - hg.log.column("y")[i]));
      worst_dhat = std::max(worst_dhat, std::abs(ob.log.column("dhat")[i]));
    }
    CHECK(worst < 1e-12);
    CHECK(worst_dhat < 1e-12);
    // and they differ after it
    CHECK(std::abs(value_at(ob.log, "y", 15.0) - value_at(hg.log, "y", 15.0)) > 0.2);
  }
  // Jumps: the DOBC loop of Fig. 1.6 is linear, s = [x; z] with s' = M s + b_r y_r + b_d d,
  // u = k(y_r - x) - (z + l x) + a y_r, z' = -l z - l(l x - a x + u). Its exact solution at
  // t = 10 s (end of the nominal phase, where d jumps 0 -> 2) and t = 20 s (where the sine
  // starts) by the matrix exponential of the augmented system; the runner lands a step on each
  // jump and evaluates the step that ends there with the left limit, so RK4 (h = 1e-3) agrees
  // to 1e-9 (without that, the jump at 10 s would add h*2/6 = 3.3e-4 to the state).
  {
    const double a = su.a, k = 6.0, l = su.l, r = su.yr;
    // u = -(k + l) x - z + (k + a) r
    Eigen::Matrix<double, 4, 4> M = Eigen::Matrix<double, 4, 4>::Zero();
    // x' = -a x + u + d
    M(0, 0) = -a - (k + l);
    M(0, 1) = -1.0;
    M(0, 2) = (k + a) * r;  // times the constant state 1
    M(0, 3) = 1.0;          // times d (held constant on the interval)
    // z' = -l z - l(l x - a x + u)
    M(1, 0) = -l * (l - a - (k + l));
    M(1, 1) = -l + l;
    M(1, 2) = -l * (k + a) * r;
    Eigen::Vector4d s0(0.0, 0.0, 1.0, 0.0);  // x(0) = 0, z(0) = -l x(0) = 0
    const Eigen::Vector4d s10 = (M * 10.0).exp() * s0;
    Eigen::Vector4d s10d = s10;
    s10d(3) = 2.0;  // d = 2 on [10, 20)
    const Eigen::Vector4d s20 = (M * 10.0).exp() * s10d;
    CHECK_NEAR(value_at(ob.log, "y", 10.0), s10(0), 1e-9);
    CHECK_NEAR(value_at(ob.log, "y", 20.0), s20(0), 1e-9);
    CHECK_NEAR(value_at(ob.log, "dhat", 20.0), s20(1) + l * s20(0), 1e-9);
    const Eigen::Vector4d s105 = (M * 0.5).exp() * s10d;  // mid-transient after the jump
    CHECK_NEAR(value_at(ob.log, "y", 10.5), s105(0), 1e-9);
    CHECK(std::abs(s105(0) - r) > 1e-2);  // the step moved the output
    // the same with the jump between two grid points (10.0004 s): the step is split there
    auto d_off = dobc::signals::step(10.0004, 2.0);
    const auto off = ch01::run_dobc(su, 6.0, d_off, 20.0004);
    Eigen::Vector4d s1 = (M * 10.0004).exp() * s0;
    s1(3) = 2.0;
    const Eigen::Vector4d s2 = (M * 10.0).exp() * s1;
    CHECK_NEAR(off.log.column("y").back(), s2(0), 1e-9);
  }
  // Bad parameters are rejected, naming them.
  CHECK_THROWS_NAMING(dobc::HighGainControl(-1.0, 0.7), "k");
  CHECK_THROWS_NAMING(dobc::IntegralControl(0.0, 15.0, 0.7), "k0");
  CHECK_THROWS_NAMING(dobc::IntegralControl(6.0, -1.0, 0.7), "k1");
  CHECK_THROWS_NAMING(dobc::basic_dobc(NAN, 0.7, ch01::make_observer(su)), "k");
  CHECK_THROWS_NAMING(dobc::plants::FirstOrder(dobc::plants::FirstOrder::Params{INFINITY}), "a");
  return dobc_test::report("test_ch01");
}
