// DelayLine (include/dobc/lti/delay_line.hpp): y_k = u_{k-n} with n = round(theta/Ts) and the
// initial fill, for fixed and dynamic capacity; the rounding (incl. the book's Chapter 10
// theta = 1.8 min at Ts = 1/6 min -> n = 11); n = 0 passes through; capacity and parameter
// validation; reset(); a sampled sine delayed exactly by n Ts; push() allocates nothing; a
// sampled FOPDT plant (realize + c2d_zoh + DelayLine) against its closed-form step response.
#include <climits>
#include <cmath>

#include <Eigen/Core>

#include "dobc/lti/c2d.hpp"
#include "dobc/lti/delay_line.hpp"
#include "dobc/lti/realization.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

using dobc::lti::DelayLine;

namespace {
template <class Line>
bool delays_by(Line& line, long n, double initial) {
  bool ok = true;
  for (int k = 0; k < 40; ++k) {
    const double out = line.push(static_cast<double>(k + 1));
    const double expect = (k < n) ? initial : static_cast<double>(k + 1 - n);
    ok = ok && (out == expect);
  }
  return ok;
}
}  // namespace

int main() {
  // ---- y_k = u_{k-n}, pre-filled with the initial value ----------------------------------------
  {
    DelayLine<> d(0.3, 0.1);
    CHECK(d.delay_samples() == 3);
    CHECK(delays_by(d, 3, 0.0));
    DelayLine<8> f(0.3, 0.1, 5.0);
    CHECK(f.delay_samples() == 3 && DelayLine<8>::capacity() == 8 && DelayLine<>::capacity() == -1);
    CHECK(delays_by(f, 3, 5.0));
    DelayLine<> one(0.1, 0.1, -2.0);
    CHECK(one.delay_samples() == 1);
    CHECK(delays_by(one, 1, -2.0));
    // exactly at capacity
    DelayLine<7> full(0.7, 0.1);
    CHECK(full.delay_samples() == 7);
    CHECK(delays_by(full, 7, 0.0));
  }
  // ---- rounding: n = round(theta/Ts) -------------------------------------------------------
  {
    CHECK(DelayLine<>(0.26, 0.1).delay_samples() == 3);
    CHECK(DelayLine<>(0.24, 0.1).delay_samples() == 2);
    CHECK(DelayLine<>(0.04, 0.1).delay_samples() == 0);
    CHECK(DelayLine<>(0.06, 0.1).delay_samples() == 1);
    // book (10.29): theta = 1.8 min, Ts = 1/6 min (book-printed): 10.8 samples -> 11
    const DelayLine<> ch10(1.8, 1.0 / 6.0);
    CHECK(ch10.delay_samples() == 11);
    CHECK_NEAR(ch10.effective_delay(), 11.0 / 6.0, 1e-15);
    CHECK(std::abs(ch10.effective_delay() - 1.8) <= 0.5 / 6.0);
    // Ch. 11 delays at Ts = 0.02 are whole multiples: 0.68/0.02 = 34
    CHECK(DelayLine<64>(0.68, 0.02).delay_samples() == 34);
    CHECK(DelayLine<>(1.8, 0.1).sample_time() == 0.1);
  }
  // ---- n = 0 passes through ----------------------------------------------------------------
  {
    DelayLine<> z(0.0, 0.01, 3.0);
    CHECK(z.delay_samples() == 0);
    CHECK(z.push(1.5) == 1.5 && z.push(-7.0) == -7.0);
    CHECK(z.next_output() == 3.0);
    DelayLine<0> z0(0.001, 0.01);
    CHECK(z0.push(2.5) == 2.5);
  }
  // ---- reset() and next_output() --------------------------------------------------------------
  {
    DelayLine<4> d(0.2, 0.1);  // n = 2
    d.push(10);
    d.push(11);
    CHECK(d.next_output() == 10.0);
    d.reset(2.0);
    CHECK(d.next_output() == 2.0);
    CHECK(d.push(20) == 2.0 && d.push(21) == 2.0 && d.push(22) == 20.0);
    CHECK(d.next_output() == 21.0);
    // a copy continues independently
    DelayLine<4> c = d;
    CHECK(c.push(1) == 21.0 && d.push(2) == 21.0 && c.push(3) == 22.0 && d.push(4) == 22.0);
  }
  // ---- a sampled sine delayed by n Ts exactly: y_k = sin(w (k - n) Ts) ------------------------
  {
    const double Ts = 0.01, w = 3.0;
    DelayLine<> d(0.25, Ts);  // n = 25
    double e = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const double y = d.push(std::sin(w * k * Ts));
      if (k >= 25) e = std::max(e, std::abs(y - std::sin(w * (k - 25) * Ts)));
    }
    CHECK(e == 0.0);  // the values are moved, not recomputed
  }
  // ---- push() and reset() allocate nothing; a fixed-capacity line not even when built ------
  {
    DelayLine<> d(5.0, 0.01);  // 500 samples on the heap, allocated here
    DelayLine<512> f(5.0, 0.01);
    double accd = 0.0, accf = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 2000; ++k) {
      accd += d.push(k);
      accf += f.push(-k);
    }
    d.reset(1.0);
    f.reset(1.0);
    CHECK(g.count() == 0);
    // outputs are u_{k-500}: the sum is 0 + ... + 1499 = 1499 * 1500 / 2
    CHECK(accd == 1124250.0 && accf == -1124250.0);
    dobc_test::AllocGuard g2;
    DelayLine<512> f2(4.0, 0.01);
    const double out = f2.push(1.0);
    const long allocs = g2.count();  // (a CHECK's message string may allocate itself)
    CHECK(allocs == 0);
    CHECK(out == 0.0);
  }
  // ---- a sampled FOPDT plant (the book's (10.29) Gn = 9.98 e^{-1.8 s}/(11.965 s + 1)) --------
  // realize<1>(rational part) + c2d_zoh + DelayLine: with Ts = 0.1 the delay is 18 samples
  // exactly, and the ZOH model is exact for the step, so y(kTs) = 9.98 (1 - e^{-(kTs-1.8)/11.965})
  // for kTs >= 1.8 and 0 before. The loop allocates nothing (fixed sizes). (docs/lti.md example)
  {
    const auto gn = dobc::lti::make_tf({9.98}, {11.965, 1}, 1.8);
    const double Ts = 0.1;
    const auto plant = dobc::lti::c2d_zoh(dobc::lti::realize<1>(gn.rational_part()), Ts);
    DelayLine<32> dead(gn.delay, Ts);
    CHECK(dead.delay_samples() == 18);
    Eigen::Matrix<double, 1, 1> x = Eigen::Matrix<double, 1, 1>::Zero();
    double err = 0.0;
    long allocs = 0;
    for (int k = 0; k <= 600; ++k) {
      dobc_test::AllocGuard g;
      const double u = 1.0;                        // unit step applied from t = 0
      const double ud = dead.push(u);              // u(t - 1.8)
      const double y = (plant.C * x)(0, 0) + plant.D(0, 0) * ud;
      x = plant.A * x + plant.B * ud;
      allocs += g.count();
      const double t = k * Ts;
      const double ref = (k < 18) ? 0.0 : 9.98 * (1.0 - std::exp(-(t - 1.8) / 11.965));
      err = std::max(err, std::abs(y - ref));
    }
    CHECK(allocs == 0);
    CHECK_NEAR(err, 0.0, 1e-12);
  }

  // ---- validation ----------------------------------------------------------------------------
  {
    CHECK_THROWS_NAMING(DelayLine<>(-0.1, 0.1), "theta");
    CHECK_THROWS_NAMING(DelayLine<>(std::nan(""), 0.1), "theta");
    CHECK_THROWS_NAMING(DelayLine<>(0.1, 0.0), "Ts");
    CHECK_THROWS_NAMING(DelayLine<>(0.1, -0.1), "Ts");
    CHECK_THROWS_NAMING(DelayLine<>(0.1, INFINITY), "Ts");
    CHECK_THROWS_NAMING(DelayLine<>(0.1, 0.1, std::nan("")), "initial");
    CHECK_THROWS_NAMING(DelayLine<4>(0.5, 0.1), "theta");  // 5 samples > capacity 4
    CHECK_THROWS_NAMING(DelayLine<>(1e6, 1e-6), "theta");  // 1e12 samples
  }
  // 5e8 samples threw std::bad_alloc: bounded at 1e7 samples, named "theta"
  CHECK_THROWS_NAMING(dobc::lti::DelayLine<>(5e8, 1.0), "theta");
  return dobc_test::report("test_lti_delay_line");
}
