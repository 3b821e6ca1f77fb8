// IntegralControl (controllers/setpoint_control.hpp), its sampled form and its run-time
// contract (docs/design.md, "The run-time contract"; issue 27 items 3 and 17):
//  - the sampled form is the trapezoidal rule on e = r - y with the previous error taken with
//    the previous reference, plus the exact (held) integral of the anti-windup term:
//    eta_k = eta_{k-1} + dt [ (e_{k-1} + e_k)/2 + kt (u_applied - u_{k-1}) ],
//    u_k = k1 e_k + k0 eta_k + a r_k (exact numbers below);
//  - a rejected sample (y = DBL_MAX, NaN, Inf; r, u_applied or dt not finite) leaves every
//    state as it was: the next good sample gives the command of the run that never saw it,
//    bit for bit; status() says rejected_nonfinite, then ok;
//  - Snapshot / save / restore roll back everything; update(), save() and restore()
//    allocate nothing.
#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/loop/loop.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Sample {
  double t, y, r;
};
// a test signal: y drifting, the reference stepping (as an outer loop's output does)
std::vector<Sample> samples(double Ts, int n) {
  std::vector<Sample> s;
  for (int k = 0; k < n; ++k)
    s.push_back({k * Ts, 0.3 * std::sin(0.7 * k) + 0.05 * k, k < 7 ? 1.0 : 2.5});
  return s;
}
// drives c over the samples with a saturated applied input (anti-windup active), skipping
// sample `skip` (-1: none) and replacing the measurement of sample `bad` (-1: none) by y_bad;
// returns the commands of the accepted samples (the bad one: what update() returned)
std::vector<double> drive(dobc::IntegralControl& c, const std::vector<Sample>& s, int skip,
                          int bad, double y_bad) {
  std::vector<double> out;
  c.start(0.0, V1::Zero());
  double t_last = 0.0, u_app = 0.0;
  bool first = true;
  for (int k = 0; k < static_cast<int>(s.size()); ++k) {
    if (k == skip) continue;
    const double y = k == bad ? y_bad : s[k].y;
    const double dt = first ? 0.0 : s[k].t - t_last;
    const double u = c.update(s[k].t, dt, V1(y), s[k].r, V1(u_app))(0);
    out.push_back(u);
    if (c.status() != dobc::StepStatus::ok) continue;  // as the loop: clock and input held
    t_last = s[k].t;
    first = false;
    u_app = std::max(-2.0, std::min(2.0, u));
  }
  return out;
}
}  // namespace

int main() {
  const double k0 = 6.0, k1 = 15.0, a = 0.7, kt = 0.5, Ts = 0.01;

  // ---- 1. the sampled form, number by number --------------------------------------------
  {
    dobc::IntegralControl c(k0, k1, a, kt);
    c.set_integral(0.2);
    c.start(0.0, V1::Zero());
    CHECK(c.status() == dobc::StepStatus::ok);
    // first sample: no integration, u0 = k1 e0 + k0 eta + a r0
    const double y0 = 0.4, r0 = 1.0;
    const double u0 = c.update(0.0, 0.0, V1(y0), r0, V1(0.0))(0);
    CHECK(c.integral() == 0.2);
    CHECK_NEAR(u0, k1 * (r0 - y0) + k0 * 0.2 + a * r0, 1e-15);
    // a reference step at the second sample and a saturated applied input: the previous error
    // with its own reference r0 (the trapezoid of e, not of r1 - y), the anti-windup with the
    // previous command u0
    const double y1 = 0.5, r1 = 3.0, ua = 1.0;
    const double u1 = c.update(Ts, Ts, V1(y1), r1, V1(ua))(0);
    const double eta1 = 0.2 + Ts * (0.5 * ((r0 - y0) + (r1 - y1)) + kt * (ua - u0));
    CHECK_NEAR(c.integral(), eta1, 1e-15);
    CHECK_NEAR(u1, k1 * (r1 - y1) + k0 * eta1 + a * r1, 1e-13);
    // the form that re-evaluated e_{k-1} with r_k differs by Ts (r1 - r0)/2 = 0.01
    CHECK(std::abs(c.integral() - (eta1 + 0.5 * Ts * (r1 - r0))) > 9e-3);
    // dt = 0 after the first sample: no integration, the command from the new error
    const double eta_before = c.integral();
    const double u2 = c.update(Ts, 0.0, V1(0.6), r1, V1(ua))(0);
    CHECK(c.integral() == eta_before);
    CHECK_NEAR(u2, k1 * (r1 - 0.6) + k0 * c.integral() + a * r1, 1e-13);
    // after set_state() (no reference carried) the previous error uses the new reference
    c.set_state(0.0, V1(0.1), V1(0.7));
    c.update(2 * Ts, Ts, V1(0.8), 2.0, c.command());
    CHECK_NEAR(c.integral(), 0.1 + Ts * 0.5 * ((2.0 - 0.7) + (2.0 - 0.8)), 1e-15);
  }

  // ---- 2. y = DBL_MAX then a good sample: the command of the run without the bad sample --
  {
    const auto s = samples(Ts, 20);
    dobc::IntegralControl ref(k0, k1, a, kt), hit(k0, k1, a, kt);
    const std::vector<double> u_ref = drive(ref, s, 9, -1, 0.0);
    const std::vector<double> u_hit = drive(hit, s, -1, 9, DBL_MAX);
    CHECK(u_hit.size() == u_ref.size() + 1);
    bool same = true;
    for (std::size_t k = 0; k < u_ref.size(); ++k)
      same = same && u_ref[k] == u_hit[k < 9 ? k : k + 1];
    CHECK(same);                    // bit for bit, before and after the bad sample
    CHECK(u_hit[9] == u_hit[8]);    // the bad sample returned the previous command
    CHECK(ref.integral() == hit.integral());
    CHECK(std::isfinite(hit.integral()) && std::abs(hit.integral()) < 10.0);  // not -9e305
    CHECK(hit.status() == dobc::StepStatus::ok);
    // the same with the bad sample first after start(): -DBL_MAX * k1 overflows the command
    dobc::IntegralControl ref0(k0, k1, a, kt), hit0(k0, k1, a, kt);
    const std::vector<double> v_ref = drive(ref0, s, 0, -1, 0.0);
    const std::vector<double> v_hit = drive(hit0, s, -1, 0, DBL_MAX);
    bool same0 = v_hit.size() == v_ref.size() + 1;
    for (std::size_t k = 0; same0 && k < v_ref.size(); ++k) same0 = v_ref[k] == v_hit[k + 1];
    CHECK(same0);
    CHECK(v_hit[0] == 0.0);  // nothing was committed: the held (initial) command
  }

  // ---- 3. every non-finite input: rejected, every state kept, then ok -----------------------
  {
    dobc::IntegralControl c(k0, k1, a, kt);
    c.start(0.0, V1::Zero());
    c.update(0.0, 0.0, V1(0.1), 1.0, V1(0.0));
    c.update(Ts, Ts, V1(0.2), 1.0, V1(0.5));
    const auto before = c.snapshot();
    struct Bad {
      double dt, y, r, ua;
    };
    const Bad bad[] = {{Ts, kNaN, 1.0, 0.5},     {Ts, kInf, 1.0, 0.5},  {Ts, -DBL_MAX, 1.0, 0.5},
                       {Ts, 0.3, kNaN, 0.5},     {Ts, 0.3, -kInf, 0.5}, {Ts, 0.3, 1.0, kNaN},
                       {kNaN, 0.3, 1.0, 0.5},    {kInf, 0.3, 1.0, 0.5}, {-Ts, 0.3, 1.0, 0.5},
                       {DBL_MAX, 0.3, 1.0, 0.5}, {Ts, 0.3, DBL_MAX, 0.5}};
    int n_rejected = 0;
    for (const Bad& b : bad) {
      const double u = c.update(2 * Ts, b.dt, V1(b.y), b.r, V1(b.ua))(0);
      const auto now = c.snapshot();
      n_rejected += c.status() == dobc::StepStatus::rejected_nonfinite;
      CHECK(u == before.u(0));
      CHECK(now.eta(0) == before.eta(0) && now.u(0) == before.u(0) &&
            now.y_prev == before.y_prev && now.r_prev == before.r_prev &&
            now.first == before.first && now.have_r_prev == before.have_r_prev);
    }
    CHECK(n_rejected == static_cast<int>(sizeof(bad) / sizeof(bad[0])));
    c.update(2 * Ts, Ts, V1(0.3), 1.0, V1(0.5));
    CHECK(c.status() == dobc::StepStatus::ok);
    CHECK_NEAR(c.integral(), before.eta(0) + Ts * (0.5 * ((1.0 - 0.2) + (1.0 - 0.3)) +
                                                   kt * (0.5 - before.u(0))), 1e-15);
  }

  // ---- 4. Snapshot / save / restore: a rollback; allocation-free ----------------------------
  {
    const auto s = samples(Ts, 20);
    dobc::IntegralControl c(k0, k1, a, kt), twin(k0, k1, a, kt);
    c.start(0.0, V1::Zero());
    twin.start(0.0, V1::Zero());
    for (int k = 0; k < 5; ++k) {
      c.update(s[k].t, k ? Ts : 0.0, V1(s[k].y), s[k].r, V1(0.1 * k));
      twin.update(s[k].t, k ? Ts : 0.0, V1(s[k].y), s[k].r, V1(0.1 * k));
    }
    auto snap = c.snapshot();
    dobc::detail::Checkpoint<dobc::IntegralControl> cp(c);
    double sink = 0.0;
    dobc_test::AllocGuard g;
    c.save(snap);
    cp.save(c);
    for (int k = 5; k < 12; ++k) sink += c.update(s[k].t, Ts, V1(s[k].y), s[k].r, V1(0.3))(0);
    sink += c.update(s[12].t, Ts, V1(DBL_MAX), s[12].r, V1(0.3))(0);  // rejected
    CHECK(c.status() == dobc::StepStatus::rejected_nonfinite);
    c.restore(snap);
    CHECK(c.status() == dobc::StepStatus::ok);
    CHECK(c.integral() == twin.integral() && c.command()(0) == twin.command()(0));
    // the next samples equal those of the twin that never ran the rolled-back ones
    bool same = true;
    for (int k = 5; k < 20; ++k) {
      const double u = c.update(s[k].t, Ts, V1(s[k].y), s[k].r, V1(0.2))(0);
      same = same && u == twin.update(s[k].t, Ts, V1(s[k].y), s[k].r, V1(0.2))(0);
    }
    cp.restore(c);  // Checkpoint<IntegralControl> uses the Snapshot
    same = same && c.integral() == snap.eta(0);
    const long allocs = g.count();
    CHECK(same);
    CHECK(allocs == 0);
    CHECK(std::isfinite(sink));
    static_assert(dobc::detail::has_snapshot<dobc::IntegralControl>::value, "Snapshot");
    static_assert(dobc::detail::has_status<dobc::IntegralControl>::value, "status()");
    static_assert(noexcept(std::declval<const dobc::IntegralControl&>().status()), "noexcept");
  }

  // ---- 5. in the loop: y = DBL_MAX once does not kill the integral (it was -9e305, then NaN)
  {
    auto loop = dobc::make_loop(dobc::IntegralControl(k0, k1, a, kt), dobc::saturation(-5.0, 5.0));
    loop.start(0.0, V1::Zero());
    for (int k = 0; k < 10; ++k) loop.update(k * Ts, V1(0.1), 1.0);
    const double eta = loop.controller().integral();
    const double u_held = loop.update(10 * Ts, V1(DBL_MAX), 1.0)(0);
    CHECK(loop.controller().integral() == eta);
    CHECK(loop.controller().status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(std::abs(u_held) <= 5.0);
    bool all_ok = true;
    for (int k = 11; k < 30; ++k) {
      loop.update(k * Ts, V1(0.1), 1.0);
      all_ok = all_ok && loop.status() == dobc::StepStatus::ok &&
               loop.controller().status() == dobc::StepStatus::ok;
    }
    CHECK(all_ok);
    CHECK(std::isfinite(loop.controller().integral()) && std::abs(loop.controller().integral()) < 10.0);
  }
  return dobc_test::report("test_integral_control");
}
