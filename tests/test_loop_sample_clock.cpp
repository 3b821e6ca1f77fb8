// Loop::update_sample(k, y, r): the loop's clock as a sample number (t = t0 + k Ts), issue 29's
// float clock (docs/embedded.md). On the README's ADRC loop (make_adrc_loop<2>, LinearEso<2>
// exact ZOH, omega_o = 40, b0 = 0.5, omega_c = 10, saturation +-50, Ts = 1 ms) in double and
// in float, closed around the quickstart's mass-spring-damper (m = 2, c = 0.5, k = 3, load
// d = 2 from 1 s): update_sample(k) must give every command of update(t0 + k Ts) bit for bit
// (the same ESO steps: dt is exactly Ts, the law ignores t), through NaN bursts (the held
// input and the catch-up dt = m Ts), with the same clocks; and its own rejections (a sample
// number that does not advance, a loop started without Ts, update_sample after update) change
// nothing.
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/controllers/adrc.hpp"
#include "dobc/observers/linear_do.hpp"
#include "support/check.hpp"
#include "support/readme_adrc.hpp"

namespace {

dobc::AdrcSettings settings() { return dobc_test::readme_adrc_settings(); }

// The plant over one sample (explicit Euler, 10 sub-steps), x = (position, velocity).
void advance(double& x, double& v, double u, double t) {
  const double d = t >= 1.0 ? 2.0 : 0.0;
  for (int j = 0; j < 10; ++j) {
    const double a = (-3.0 * x - 0.5 * v + u + d) / 2.0;
    x += 1e-4 * v;
    v += 1e-4 * a;
  }
}

// NaN measurements at these samples (rejected; the next good sample brings dt = m Ts)
bool glitch(long k) { return (k >= 500 && k < 503) || k == 1700 || (k >= 2500 && k < 2510); }

template <class S>
void compare_forms(const char* name, double t0) {
  using Y = Eigen::Matrix<S, 1, 1>;
  const dobc::AdrcSettings s = settings();
  auto a = dobc::make_adrc_loop<2, S>(s);  // driven by update(t)
  auto b = a;                              // driven by update_sample(k)
  a.start(t0, Y::Zero(), s.Ts);
  b.start(t0, Y::Zero(), s.Ts);
  double x = 0.0, v = 0.0;
  long differ = 0, status_differ = 0;
  const long n = 3000;
  for (long k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * s.Ts;
    const Y y(glitch(k) ? std::numeric_limits<S>::quiet_NaN() : static_cast<S>(x));
    const S r = static_cast<S>(1.0);
    const S ua = a.update(t, y, r)(0);
    const S ub = b.update_sample(k, y, r)(0);
    if (ua != ub) ++differ;
    if (a.status() != b.status()) ++status_differ;
    advance(x, v, static_cast<double>(ua), t);
  }
  std::printf("%s (t0 = %g): %ld of %ld commands differ, %ld rejected\n", name, t0, differ, n,
              b.rejected_samples());
  CHECK(differ == 0);
  CHECK(status_differ == 0);
  CHECK(a.rejected_samples() == 14 && b.rejected_samples() == 14);
  CHECK(a.samples() == n - 14 && b.samples() == n - 14);
  // the observers' states and estimates to the bit, and the clocks
  const auto& ea = a.controller().observer();
  const auto& eb = b.controller().observer();
  CHECK((ea.state().array() == eb.state().array()).all());
  CHECK(ea.disturbance_estimate()(0) == eb.disturbance_estimate()(0));
  const double t_last = t0 + static_cast<double>(n - 1) * s.Ts;
  CHECK(b.time() == t_last);  // t0 + k Ts, formed on request
  CHECK_NEAR(a.time(), t_last, 1e-12);
  CHECK_NEAR(ea.time(), t_last, 1e-9);
  CHECK_NEAR(eb.time(), t_last, 1e-9);
  // the steady state theory gives: y -> 1, f_hat -> (-k y + d)/m + (1/m - b0) u = -0.5
  CHECK_NEAR(x, 1.0, 1e-3);
  CHECK_NEAR(static_cast<double>(eb.disturbance_estimate()(0)), -0.5, 1e-3);
}

template <class S>
void rejections(const char* name) {
  using Y = Eigen::Matrix<S, 1, 1>;
  const dobc::AdrcSettings s = settings();
  const Y y(static_cast<S>(0.01));
  const S r = static_cast<S>(1.0);
  {  // a sample number that does not advance changes nothing
    auto a = dobc::make_adrc_loop<2, S>(s);
    a.start(0.0, Y::Zero(), s.Ts);
    for (long k = 0; k < 5; ++k) a.update_sample(k, y, r);
    auto ref = a;
    const S u0 = a.applied()(0);
    const S u1 = a.update_sample(4, y, r)(0);  // k = 4 again
    CHECK(a.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(u1 == u0);
    CHECK(a.rejected_samples() == 1 && a.samples() == 5);
    CHECK(a.update_sample(2, y, r)(0) == u0);  // backwards
    CHECK(a.time() == 4 * s.Ts);
    // the next sample continues exactly as without the two rejected calls
    const S ua = a.update_sample(5, y, r)(0);
    const S ub = ref.update_sample(5, y, r)(0);
    CHECK(ua == ub && a.status() == dobc::StepStatus::ok);
    CHECK((a.controller().observer().state().array() ==
           ref.controller().observer().state().array()).all());
    // update(t) after update_sample continues from t0 + k Ts: dt = Ts
    const S uc = a.update(6 * s.Ts, y, r)(0);
    const S ud = ref.update_sample(6, y, r)(0);
    CHECK(uc == ud && a.status() == dobc::StepStatus::ok);
    // update_sample after update(t): no sample number to continue from
    const S ue = a.update_sample(7, y, r)(0);
    CHECK(a.status() == dobc::StepStatus::rejected_sample_time);
    CHECK(ue == uc);
  }
  {  // started without Ts: update_sample has no clock
    auto a = dobc::make_adrc_loop<2, S>(s);
    a.start(0.0, Y::Zero());
    a.update_sample(0, y, r);
    CHECK(a.status() == dobc::StepStatus::rejected_sample_time);
    CHECK(a.samples() == 0 && a.rejected_samples() == 1);
    CHECK(a.sample_time() == 0.0);
    a.start(0.0, Y::Zero(), s.Ts);
    CHECK(a.sample_time() == s.Ts);
    a.update_sample(0, y, r);
    CHECK(a.status() == dobc::StepStatus::ok);
    a.update_sample(1, Y(std::numeric_limits<S>::infinity()), r);  // non-finite y
    CHECK(a.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(a.time() == 0.0);
  }
  {  // a gap longer than the catch-up bound is the observer's rejected_sample_time
    auto a = dobc::make_adrc_loop<2, S>(s);
    a.start(0.0, Y::Zero(), s.Ts);
    a.update_sample(0, y, r);
    const S u0 = a.applied()(0);
    a.update_sample(dobc::max_catch_up_samples + 1, y, r);
    CHECK(a.status() == dobc::StepStatus::rejected_sample_time);
    CHECK(a.applied()(0) == u0);
  }
  std::printf("%s: rejections checked\n", name);
}

// A float observer counts samples of exactly Ts: its clock is t0 + n Ts, rounded once (the float
// LinearEso and LinearDo: their step does no double arithmetic); the double one sums dt as
// before. e and d: the float and the double observer, initialised at t0, discretised for ts;
// u, y: a float sample for e (cast for d). (The expected values at run time, through volatile:
// a constant-folded expression of literals need not round as the same operations at run time.)
template <class F, class D, class U, class Y>
void counted_clock(const char* name, F e, D d, const U& u, const Y& y, const Y& y_bad, double t0) {
  volatile double tsv = e.sample_time(), dt3v = 3.0 * e.sample_time(), dt2v = 2e-3;
  const double ts = tsv, dt3 = dt3v, dt2 = dt2v;
  double t = t0;
  for (int k = 0; k < 1000; ++k) {
    e.step(ts, u, y);
    d.step(ts, u.template cast<double>(), y.template cast<double>());
    t += ts;
  }
  const double t1 = t0 + 1000.0 * ts;
  CHECK(e.time() == t1);  // t0 + n Ts, rounded once
  CHECK(d.time() == t);   // the double observer sums dt as before
  // the float estimate follows the double one: the clock changed nothing of it
  CHECK_NEAR(static_cast<double>(e.disturbance_estimate()(0)), d.disturbance_estimate()(0), 1e-4);
  const auto snap = e.snapshot();
  CHECK(e.step(dt3, u, y) == dobc::StepStatus::ok);  // catch-up: dt added, the count kept
  CHECK(e.time() == (t0 + dt3) + 1000.0 * ts);     // t0 + (the other dt) + n Ts
  e.restore(snap);
  CHECK(e.time() == t1);
  e.discretize(dt2);  // the counted samples are folded into the clock first
  CHECK(e.time() == t1);
  CHECK(e.step(dt2, u, y) == dobc::StepStatus::ok);
  CHECK(e.time() == t1 + 1.0 * dt2);
  // a rejected sample moves no clock
  CHECK(e.step(dt2, u, y_bad) == dobc::StepStatus::rejected_nonfinite);
  CHECK(e.time() == t1 + 1.0 * dt2);
  e.set_time(3.0);
  CHECK(e.time() == 3.0);
  e.reset();
  CHECK(e.time() == 0.0);
  std::printf("%s: the counted clock checked\n", name);
}

void float_clocks() {
  volatile double t0v = 0.25;
  const double t0 = t0v;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  {  // LinearEso<2>, the README's observer (omega_o = 40, b0 = 0.5, Ts = 1 ms)
    auto e = dobc::LinearEso<2, float>::bandwidth(40.0, 0.5, 1e-3);
    auto d = dobc::LinearEso<2>::bandwidth(40.0, 0.5, 1e-3);
    e.initialize(Eigen::Matrix<float, 1, 1>(0.0f), t0);
    d.initialize(Eigen::Matrix<double, 1, 1>(0.0), t0);
    counted_clock("LinearEso<2, float>", e, d, Eigen::Matrix<float, 1, 1>(1.0f),
                  Eigen::Matrix<float, 1, 1>(0.0f), Eigen::Matrix<float, 1, 1>(nan), t0);
  }
  {  // LinearDo<2, 1, 1> on the quickstart's mass-spring-damper (m = 2, c = 0.5, k = 3), L = [0 20]
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -1.5, -0.25;
    const Eigen::Vector2d B(0.0, 0.5);
    const Eigen::RowVector2d L(0.0, 20.0);
    dobc::LinearDo<2, 1, 1, float> e(A, B, B, L, 1e-3);
    dobc::LinearDo<2, 1, 1> d(A, B, B, L, 1e-3);
    e.initialize(Eigen::Vector2f(1.0f, 0.0f), t0);
    d.initialize(Eigen::Vector2d(1.0, 0.0), t0);
    counted_clock("LinearDo<2, 1, 1, float>", e, d, Eigen::Matrix<float, 1, 1>(1.0f),
                  Eigen::Vector2f(1.0f, -0.5f), Eigen::Vector2f(nan, 0.0f), t0);
  }
}

}  // namespace

int main() {
  compare_forms<double>("double", 0.0);
  compare_forms<double>("double", 12.5);
  compare_forms<float>("float", 0.0);
  compare_forms<float>("float", 12.5);
  rejections<double>("double");
  rejections<float>("float");
  float_clocks();
  return dobc_test::report("test_loop_sample_clock");
}
