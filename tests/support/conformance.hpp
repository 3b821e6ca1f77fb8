#pragma once
// The observer conformance suite (issue 9): the checks of the observer concept (docs/design.md)
// that every observer runs the same way, instead of a copy per test file:
//   - step() is allocation-free, accepted steps advance the clock by dt;
//   - non-finite u, y or dt (and dt <= 0) are rejected and leave the state, the estimates and
//     the clock bit-for-bit untouched, also without allocating;
//   - a huge finite measurement (DBL_MAX) never yields "ok" with a non-finite state;
//   - reset / initialize / set_state / set_time: the clock, d̂(t0) = 0 after initialize,
//     set_state's write-back semantics, and validation naming "z0", "t", "z", "y";
//   - the stored estimates equal the continuous outputs of the stored state;
//   - fixed and dynamic sizes agree (check_fixed_dynamic_agreement).
// Include it in the test's one translation unit (it includes the allocation counter).
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace dobc_test {

/// The state an observer starts from after initialize(y0) (d̂ = 0 at the first measurement),
/// e.g. to stack it beside the plant state in a hand-written continuous loop.
template <class Obs, class Y>
typename Obs::State initial_state(const Obs& obs, const Y& y0) {
  Obs o = obs;
  o.initialize(y0);
  return o.state();
}

namespace detail {
template <class Obs, class = void>
struct has_initialize : std::false_type {};
template <class Obs>
struct has_initialize<Obs, std::void_t<decltype(std::declval<Obs&>().initialize(
                               std::declval<const typename Obs::Measurement&>(), 0.0))>>
    : std::true_type {};
template <class Obs, class = void>
struct has_state_estimate : std::false_type {};
template <class Obs>
struct has_state_estimate<Obs, std::void_t<typename Obs::StateEstimate>> : std::true_type {};

template <class A, class B>
bool same_bits(const A& a, const B& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!(a(i) == b(i)) && !(std::isnan(a(i)) && std::isnan(b(i)))) return false;
  return true;
}
inline void rec(bool ok, const std::string& name, const std::string& what, int line) {
  record(ok, "tests/support/conformance.hpp", line, name + ": " + what);
}
}  // namespace detail

/// Runs the conformance checks on a copy of `obs` (any state), stepping with dt, the applied
/// input u and the measurement y (finite, representative values).
template <class Obs, class U, class Y>
void check_observer_conformance(const std::string& name, const Obs& obs0, double dt, const U& u_in,
                                const Y& y_in) {
  using detail::rec;
  using U_ = typename Obs::Input;
  using Y_ = typename Obs::Measurement;
  const U_ u = u_in;
  const Y_ y = y_in;
  using State = typename Obs::State;
  Obs obs = obs0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  // positive control: the counter sees a heap allocation (else "allocates nothing" is void)
  {
    long allocs = 0;
    {
      AllocGuard g;
      Eigen::VectorXd v = Eigen::VectorXd::Constant(64, 1.0);
      volatile double sink = v.sum();
      (void)sink;
      allocs = g.count();
    }
    rec(allocs >= 1, name, "the allocation counter counts a VectorXd(64)", __LINE__);
  }

  // reset + clock
  obs.reset(State(obs.state()).setZero(), 2.5);
  rec(obs.time() == 2.5, name, "reset(z0, 2.5) sets the clock to 2.5", __LINE__);
  rec(obs.step(dt, u, y) == dobc::StepStatus::ok, name, "a finite step is ok", __LINE__);
  rec(std::abs(obs.time() - (2.5 + dt)) <= 1e-15 * (2.5 + dt), name, "step advances the clock by dt", __LINE__);

  // allocation-free accepted steps
  {
    long allocs = 0;
    bool ok = true;
    {
      AllocGuard g;
      for (int k = 0; k < 10; ++k) ok = ok && obs.step(dt, u, y) == dobc::StepStatus::ok;
      allocs = g.count();
    }
    rec(ok, name, "10 finite steps are ok", __LINE__);
    rec(allocs == 0, name, "step() allocates nothing (got " + std::to_string(allocs) + ")", __LINE__);
  }
  rec((obs.state()).allFinite(), name, "the state is finite after finite steps", __LINE__);

  // rejections leave everything untouched, without allocating
  {
    const State z = obs.state();
    const typename Obs::Disturbance d = obs.disturbance_estimate();
    const double t = obs.time();
    U_ un = u;
    un(0) = nan;
    Y_ yn = y;
    yn(0) = nan;
    Y_ yi = y;
    yi(0) = -inf;
    long allocs = 0;
    dobc::StepStatus s[8];
    {
      AllocGuard g;
      s[0] = obs.step(dt, un, y);
      s[1] = obs.step(dt, u, yn);
      s[2] = obs.step(dt, u, yi);
      s[3] = obs.step(nan, u, y);
      s[4] = obs.step(inf, u, y);
      s[5] = obs.step(0.0, u, y);
      s[6] = obs.step(-dt, u, y);
      s[7] = obs.step(-inf, u, y);
      allocs = g.count();
    }
    for (int i = 0; i < 8; ++i)
      rec(s[i] == dobc::StepStatus::rejected_nonfinite, name,
          "bad step " + std::to_string(i) + " is rejected_nonfinite (got " +
              std::to_string(static_cast<int>(s[i])) + ")",
          __LINE__);
    rec(allocs == 0, name, "rejected steps allocate nothing", __LINE__);
    rec(detail::same_bits(obs.state(), z), name, "rejected steps leave z untouched", __LINE__);
    rec(detail::same_bits(obs.disturbance_estimate(), d), name, "rejected steps leave d_hat untouched", __LINE__);
    rec(obs.time() == t, name, "rejected steps leave the clock untouched", __LINE__);
  }

  // a huge finite measurement never yields ok with a non-finite state
  {
    Obs o = obs;
    Y_ yb = y;
    for (Eigen::Index i = 0; i < yb.size(); ++i) yb(i) = DBL_MAX;
    const State z = o.state();
    const dobc::StepStatus s = o.step(dt, u, yb);
    if (s == dobc::StepStatus::ok)
      rec((o.state()).allFinite() && (o.disturbance_estimate()).allFinite(), name,
          "y = DBL_MAX: ok only with a finite state", __LINE__);
    else
      rec(s == dobc::StepStatus::rejected_nonfinite && detail::same_bits(o.state(), z), name,
          "y = DBL_MAX: rejected_nonfinite, state untouched", __LINE__);
  }

  // stored estimates = continuous outputs of the stored state
  {
    const typename Obs::Disturbance d = obs.disturbance_output(obs.state(), y);
    rec((obs.disturbance_estimate() - d).norm() <= 1e-12 * (1.0 + d.norm()), name,
        "disturbance_estimate() == disturbance_output(state(), y)", __LINE__);
    if constexpr (detail::has_state_estimate<Obs>::value) {
      const typename Obs::StateEstimate x = obs.state_output(obs.state(), y);
      rec((obs.state_estimate() - x).norm() <= 1e-12 * (1.0 + x.norm()), name,
          "state_estimate() == state_output(state(), y)", __LINE__);
    }
  }

  // lifecycle validation
  {
    State zn = obs.state();
    zn(0) = nan;
    rec(throws_naming([&] { obs.reset(zn); }, "z0"), name, "reset(NaN) throws naming z0", __LINE__);
    rec(throws_naming([&] { obs.reset(State(zn).setZero(), nan); }, "t0"), name, "reset(z0, NaN) names t0", __LINE__);
    rec(throws_naming([&] { obs.set_time(inf); }, "t"), name, "set_time(Inf) throws naming t", __LINE__);
    obs.set_time(7.0);
    rec(obs.time() == 7.0, name, "set_time(7)", __LINE__);
    const State z = obs.state();
    rec(throws_naming([&] { obs.set_state(1.0, zn, y); }, "z"), name, "set_state(NaN z) names z", __LINE__);
    Y_ yn = y;
    yn(0) = nan;
    rec(throws_naming([&] { obs.set_state(1.0, z, yn); }, "y"), name, "set_state(NaN y) names y", __LINE__);
    rec(throws_naming([&] { obs.set_state(nan, z, y); }, "t"), name, "set_state(NaN t) names t", __LINE__);
    rec(detail::same_bits(obs.state(), z) && obs.time() == 7.0, name,
        "a throwing set_state/reset leaves the observer untouched", __LINE__);
    State z2 = z;
    for (Eigen::Index i = 0; i < z2.size(); ++i) z2(i) = 0.01 * static_cast<double>(i + 1);
    obs.set_state(3.0, z2, y);
    rec(obs.time() == 3.0 && detail::same_bits(obs.state(), z2), name, "set_state sets z and the clock", __LINE__);
    const typename Obs::Disturbance d = obs.disturbance_output(z2, y);
    rec((obs.disturbance_estimate() - d).norm() <= 1e-12 * (1.0 + d.norm()), name,
        "set_state: disturbance_estimate() == disturbance_output(z, y)", __LINE__);
  }

  // initialize: d̂(t0) = 0 at the first measurement, clock t0
  if constexpr (detail::has_initialize<Obs>::value) {
    Obs o = obs;
    o.initialize(y, 0.5);
    rec(o.time() == 0.5, name, "initialize(y0, 0.5) sets the clock", __LINE__);
    rec(o.disturbance_estimate().norm() <= 1e-12, name, "initialize(y0): d_hat(t0) = 0", __LINE__);
    rec((o.disturbance_output(o.state(), y)).norm() <= 1e-9 * (1.0 + y.norm()), name,
        "initialize(y0): disturbance_output(state(), y0) = 0", __LINE__);
    Y_ yn = y;
    yn(0) = nan;
    rec(throws_naming([&] { o.initialize(yn); }, "0"), name, "initialize(NaN) throws naming x0/y0", __LINE__);
  }
}

/// Steps a fixed-size and a dynamic-size observer with the same data (u(k), y(k) give the
/// input and measurement of sample k) and checks that their estimates agree to `tol`.
template <class Fixed, class Dyn, class UF, class YF, class UD, class YD>
void check_fixed_dynamic_agreement(const std::string& name, Fixed a, Dyn b, double dt, UF uf,
                                   YF yf, UD ud, YD yd, int steps, double tol) {
  double worst = 0.0;
  bool ok = true;
  long allocs = 0;
  for (int k = 0; k < steps; ++k) {
    const auto ua = uf(k);
    const auto ya = yf(k);
    const auto ub = ud(k);
    const auto yb = yd(k);
    AllocGuard g;
    ok = ok && a.step(dt, ua, ya) == dobc::StepStatus::ok && b.step(dt, ub, yb) == dobc::StepStatus::ok;
    allocs += g.count();
    for (Eigen::Index i = 0; i < a.disturbance_estimate().size(); ++i)
      worst = std::max(worst, static_cast<double>(std::abs(a.disturbance_estimate()(i) -
                                                            b.disturbance_estimate()(i))));
  }
  detail::rec(ok, name, "fixed and dynamic steps are ok", __LINE__);
  detail::rec(allocs == 0, name, "fixed and dynamic step() allocate nothing", __LINE__);
  detail::rec(worst <= tol, name, "fixed and dynamic estimates agree (worst " + std::to_string(worst) + ")",
              __LINE__);
}

// ---- the run-time contract of a discretised observer (docs/design.md, "The run-time
// contract", items 3 and 4; issue 27 items 1 and 2) -------------------------------------------
namespace detail {
/// Every public accessor of the run-time state bit for bit equal (state, estimates, clock).
template <class Obs>
bool same_public_state(const Obs& a, const Obs& b) {
  bool ok = same_bits(a.state(), b.state()) &&
            same_bits(a.disturbance_estimate(), b.disturbance_estimate()) && a.time() == b.time();
  if constexpr (has_state_estimate<Obs>::value) ok = ok && same_bits(a.state_estimate(), b.state_estimate());
  return ok;
}
}  // namespace detail

/// Snapshot (contract item 3): save, step `steps` samples, restore gives every public accessor
/// bit for bit as at save(), and the next step from the restored observer equals the next step
/// of a copy taken at save(); save() and restore() allocate nothing (fixed and dynamic sizes).
/// u(k), y(k): the input and measurement of sample k.
template <class Obs, class UF, class YF>
void check_snapshot(const std::string& name, const Obs& obs0, double Ts, UF u, YF y, int steps) {
  using detail::rec;
  Obs obs = obs0;
  for (int k = 0; k < 3; ++k) obs.step(Ts, u(k), y(k));  // some history (hold, delay line)
  typename Obs::Snapshot snap = obs.snapshot();  // sized here (may allocate: construction time)
  const Obs at_save = obs;
  long allocs = 0;
  {
    AllocGuard g;
    obs.save(snap);
    allocs = g.count();
  }
  rec(allocs == 0, name, "save() allocates nothing (got " + std::to_string(allocs) + ")", __LINE__);
  bool all_ok = true;
  for (int k = 3; k < 3 + steps; ++k) all_ok = all_ok && obs.step(Ts, u(k), y(k)) == dobc::StepStatus::ok;
  rec(all_ok, name, "the steps after save() are ok", __LINE__);
  rec(!detail::same_bits(obs.state(), at_save.state()), name, "the steps after save() changed z", __LINE__);
  {
    AllocGuard g;
    obs.restore(snap);
    allocs = g.count();
  }
  rec(allocs == 0, name, "restore() allocates nothing (got " + std::to_string(allocs) + ")", __LINE__);
  rec(detail::same_public_state(obs, at_save), name,
      "restore(): state, estimates and clock bit for bit as at save()", __LINE__);
  Obs copy = at_save;
  bool same = true;
  for (int k = 3; k < 3 + steps; ++k) {
    const dobc::StepStatus a = obs.step(Ts, u(k), y(k)), b = copy.step(Ts, u(k), y(k));
    same = same && a == b && detail::same_public_state(obs, copy);
  }
  rec(same, name, "after restore() the steps repeat bit for bit (hold, history restored)", __LINE__);
}

/// The sample-time rule (contract item 4): sample_time() == Ts; dt = m Ts (m = 2, 7, and
/// max_catch_up_samples) is bit for bit m steps of Ts with u and y held, allocation-free, the
/// clock advanced by dt; dt = (max_catch_up_samples + 1) Ts, 1.5 Ts and 2.5 Ts are
/// rejected_sample_time and a catch-up with a NaN y rejected_nonfinite, each with every
/// accessor bit for bit untouched.
template <class Obs, class U, class Y>
void check_catch_up(const std::string& name, const Obs& obs0, double Ts, const U& u_in, const Y& y_in) {
  using detail::rec;
  const typename Obs::Input u = u_in;
  const typename Obs::Measurement y = y_in;
  rec(obs0.sample_time() == Ts, name, "sample_time() is the configured Ts", __LINE__);
  static_assert(noexcept(obs0.sample_time()), "sample_time() is noexcept");
  Obs base = obs0;
  base.step(Ts, u, y);  // a held previous sample
  for (long m : {2L, 7L, dobc::max_catch_up_samples}) {
    Obs a = base, b = base;
    dobc::StepStatus sa;
    long allocs = 0;
    {
      AllocGuard g;
      sa = a.step(static_cast<double>(m) * Ts, u, y);
      allocs = g.count();
    }
    bool ok = true;
    for (long k = 0; k < m; ++k) ok = ok && b.step(Ts, u, y) == dobc::StepStatus::ok;
    rec(sa == dobc::StepStatus::ok && ok, name, "dt = " + std::to_string(m) + " Ts is accepted", __LINE__);
    rec(allocs == 0, name, "a catch-up step allocates nothing", __LINE__);
    rec(detail::same_bits(a.state(), b.state()) &&
            detail::same_bits(a.disturbance_estimate(), b.disturbance_estimate()),
        name, "dt = " + std::to_string(m) + " Ts is bit for bit " + std::to_string(m) + " steps of Ts", __LINE__);
    rec(a.time() == base.time() + static_cast<double>(m) * Ts, name, "the clock advances by dt", __LINE__);
    // the next sample continues identically (the hold and the history were committed)
    rec(a.step(Ts, u, y) == dobc::StepStatus::ok && b.step(Ts, u, y) == dobc::StepStatus::ok &&
            detail::same_bits(a.state(), b.state()),
        name, "the sample after a catch-up equals the sample after m steps", __LINE__);
  }
  {
    Obs a = base;
    typename Obs::Measurement yn = y;
    yn(0) = std::numeric_limits<double>::quiet_NaN();
    dobc::StepStatus s[4];
    long allocs = 0;
    {
      AllocGuard g;
      s[0] = a.step(static_cast<double>(dobc::max_catch_up_samples + 1) * Ts, u, y);
      s[1] = a.step(1.5 * Ts, u, y);
      s[2] = a.step(2.5 * Ts, u, y);
      s[3] = a.step(3.0 * Ts, u, yn);
      allocs = g.count();
    }
    rec(s[0] == dobc::StepStatus::rejected_sample_time, name, "dt = 1001 Ts is rejected_sample_time", __LINE__);
    rec(s[1] == dobc::StepStatus::rejected_sample_time, name, "dt = 1.5 Ts is rejected_sample_time", __LINE__);
    rec(s[2] == dobc::StepStatus::rejected_sample_time, name, "dt = 2.5 Ts is rejected_sample_time", __LINE__);
    rec(s[3] == dobc::StepStatus::rejected_nonfinite, name, "dt = 3 Ts with a NaN y is rejected_nonfinite", __LINE__);
    rec(allocs == 0, name, "rejected catch-up steps allocate nothing", __LINE__);
    rec(detail::same_public_state(a, base), name, "rejected catch-up steps leave every accessor untouched", __LINE__);
  }
}

/// Glitch recovery (issue 27 item 2): observer `ref` is fed every sample k = 1..steps (input
/// ua(k) applied over ((k-1)Ts, kTs], measurement y(k)); observer `obs` the same, except that
/// the n samples k0..k0+n-1 bring a NaN measurement (each rejected_nonfinite, every accessor
/// bit for bit untouched) and sample k0+n comes with dt = (n + 1) Ts. The loop held its input
/// over the rejected samples, so ua(k) = ua(k0) for k0 <= k <= k0 + n for both observers.
/// Checks: the catch-up sample is ok, the clock equals ref's clock exactly (Ts a power of 2
/// makes both sums exact), and |d̂ - d̂_ref| < tol at every sample from k0 + n + k_max on.
/// @return the measured number of samples after the catch-up sample until |d̂ - d̂_ref| < tol
///         holds for good (to state in the docs)
template <class Obs, class UF, class YF>
int check_glitch_recovery(const std::string& name, const Obs& obs0, double Ts, UF ua_normal, YF y,
                          int k0, int n, int steps, double tol, int k_max) {
  using detail::rec;
  Obs ref = obs0, obs = obs0;
  auto ua = [&](int k) { return (k >= k0 && k <= k0 + n) ? ua_normal(k0) : ua_normal(k); };
  bool ok = true, untouched = true;
  int last_bad = -1;
  double t_ref = 0.0, t_obs = 0.0;
  bool catch_up_ok = false;
  for (int k = 1; k <= steps; ++k) {
    const auto u = ua(k);
    const typename Obs::Measurement yk = y(k);
    ok = ok && ref.step(Ts, u, yk) == dobc::StepStatus::ok;
    if (k >= k0 && k < k0 + n) {
      const Obs before = obs;
      typename Obs::Measurement yn = yk;
      yn(0) = std::numeric_limits<double>::quiet_NaN();
      ok = ok && obs.step(Ts, u, yn) == dobc::StepStatus::rejected_nonfinite;
      untouched = untouched && detail::same_public_state(obs, before);
      continue;
    }
    if (k == k0 + n) {
      catch_up_ok = obs.step(static_cast<double>(n + 1) * Ts, u, yk) == dobc::StepStatus::ok;
      t_ref = ref.time();
      t_obs = obs.time();
    } else {
      ok = ok && obs.step(Ts, u, yk) == dobc::StepStatus::ok;
    }
    if (k >= k0 + n) {
      const double e = (obs.disturbance_estimate() - ref.disturbance_estimate()).cwiseAbs().maxCoeff();
      if (!(e < tol)) last_bad = k;
    }
  }
  const int k_meas = last_bad < 0 ? 0 : last_bad - (k0 + n) + 1;
  const std::string burst = " (burst of " + std::to_string(n) + ")";
  rec(ok, name, "every other sample is ok, every burst sample rejected_nonfinite" + burst, __LINE__);
  rec(untouched, name, "a rejected burst sample leaves every accessor untouched" + burst, __LINE__);
  rec(catch_up_ok, name, "the sample after the burst (dt = (n + 1) Ts) is accepted" + burst, __LINE__);
  rec(t_obs == t_ref, name, "after the catch-up the clock is exactly t" + burst, __LINE__);
  rec(last_bad < steps, name, "the estimate rejoins the undisturbed one before the end" + burst, __LINE__);
  rec(k_meas <= k_max, name,
      "|d_hat - d_hat_ref| < tol within " + std::to_string(k_max) + " samples after the catch-up (measured " +
          std::to_string(k_meas) + ")" + burst,
      __LINE__);
  return k_meas;
}

}  // namespace dobc_test
