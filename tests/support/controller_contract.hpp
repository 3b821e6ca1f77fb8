#pragma once
// The run-time contract checks of a controller (docs/design.md, "The run-time contract"), run
// the same way for every controller family (tests/test_controller_contract.cpp,
// test_sliding_mode.cpp, test_ndobc.cpp, test_ndobrc.cpp):
//   - check_bad_sample_skipped: a run with one bad sample (y = DBL_MAX, NaN, ...) equals, bit
//     for bit, the run without it for every following sample (the next good sample arrives
//     with dt = 2 Ts, as after a sample the loop rejected); the bad sample itself returns the
//     previous command, leaves state() as it was, says why in status() and allocates nothing;
//   - check_save_restore: snapshot / save / updates / restore / the same updates give the same
//     commands and states bit for bit; save and restore allocate nothing.
// The samples are y_k at t_k = k Ts with the reference r; the applied input is the newest
// command (a loop without limits). Include it in the test's one translation unit after
// support/alloc_counter.hpp.
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace dobc_test {

/// Bit equality of two Eigen vectors (NaN equals NaN).
template <class A, class B>
bool same_bits_vec(const A& a, const B& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!(a(i) == b(i)) && !(std::isnan(a(i)) && std::isnan(b(i)))) return false;
  return true;
}

inline void contract_record(bool ok, const std::string& name, const char* what, int line) {
  record(ok, "tests/support/controller_contract.hpp", line, name + ": " + what);
}

/// The bad-sample check (file comment).
/// @param name     the controller's name in messages
/// @param c0       the controller (copied; started at t = 0 with u0)
/// @param u0       the input applied before the start
/// @param Ts       the sample time
/// @param ys       the good measurements y_k, k = 0 .. N-1
/// @param r        the reference of every sample
/// @param bad      the index of the sample replaced by y_bad in the second run (>= 1)
/// @param y_bad    the bad measurement
/// @param expected the status the bad sample must give
/// @param extra    when not null: a callable bool(const C&) that must hold after the bad
///                 sample (e.g. the composite's observer accepted the bad sample's step: the
///                 restore path), described by `extra_what`
template <class C, class Y, class R, class Extra = std::nullptr_t>
void check_bad_sample_skipped(const std::string& name, const C& c0, const typename C::Input& u0,
                              double Ts, const std::vector<Y>& ys, const R& r, std::size_t bad,
                              const Y& y_bad, dobc::StepStatus expected, Extra extra = nullptr,
                              const char* extra_what = "") {
  using Input = typename C::Input;
  C a = c0, b = c0;
  a.start(0.0, u0);
  b.start(0.0, u0);
  Input ua = u0, ub = u0;
  double ta = 0.0, tb = 0.0;
  bool equal_after = true, all_ok = true, first_a = true, first_b = true;
  std::size_t compared = 0;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    const double t = static_cast<double>(k) * Ts;
    if (k == bad) {
      const auto state_before = b.state();
      const Input cmd_before = ub;
      const typename C::Measurement yb = y_bad;
      long allocs = 0;
      dobc::StepStatus st = dobc::StepStatus::ok;
      bool same_cmd = false;
      {
        AllocGuard g;
        const Input& u = b.update(t, first_b ? 0.0 : t - tb, yb, r, ub);
        allocs = g.count();
        st = dobc::detail::status_of(b);
        same_cmd = same_bits_vec(u, cmd_before);
      }
      contract_record(allocs == 0, name, "the bad sample allocates nothing", __LINE__);
      contract_record(st == expected, name,
                      (std::string("the bad sample's status is ") + dobc::to_string(expected) +
                       ", got " + dobc::to_string(st))
                          .c_str(),
                      __LINE__);
      contract_record(same_cmd, name, "the bad sample returns the previous command", __LINE__);
      contract_record(same_bits_vec(b.state(), state_before), name,
                      "the bad sample leaves the state as it was", __LINE__);
      if constexpr (!std::is_same_v<Extra, std::nullptr_t>)
        contract_record(extra(b), name, extra_what, __LINE__);
      continue;  // the loop's clock stays at the last accepted sample
    }
    ua = a.update(t, first_a ? 0.0 : t - ta, typename C::Measurement(ys[k]), r, ua);
    all_ok = all_ok && dobc::detail::status_of(a) == dobc::StepStatus::ok;
    ta = t;
    first_a = false;
    ub = b.update(t, first_b ? 0.0 : t - tb, typename C::Measurement(ys[k]), r, ub);
    all_ok = all_ok && dobc::detail::status_of(b) == dobc::StepStatus::ok;
    tb = t;
    first_b = false;
    if (k > bad) {
      equal_after = equal_after && same_bits_vec(ua, ub) && same_bits_vec(a.state(), b.state());
      ++compared;
    }
  }
  contract_record(compared > 0 && equal_after, name,
                  "every sample after the bad one equals the run without it, bit for bit",
                  __LINE__);
  contract_record(all_ok, name, "every good sample is accepted", __LINE__);
}

/// The save / restore check (file comment): c is stepped through ys[0 .. split) first, then
/// saved, stepped through the rest, restored and stepped through the rest again.
template <class C, class Y, class R>
void check_save_restore(const std::string& name, const C& c0, const typename C::Input& u0,
                        double Ts, const std::vector<Y>& ys, const R& r, std::size_t split) {
  using Input = typename C::Input;
  C c = c0;
  c.start(0.0, u0);
  Input u = u0;
  for (std::size_t k = 0; k < split; ++k)
    u = c.update(k * Ts, k == 0 ? 0.0 : Ts, typename C::Measurement(ys[k]), r, u);
  auto s = c.snapshot();
  const auto state0 = c.state();
  const Input u_saved = u;
  long allocs = 0;
  {
    AllocGuard g;
    c.save(s);
    allocs = g.count();
  }
  std::vector<Input> first;
  for (std::size_t k = split; k < ys.size(); ++k) {
    u = c.update(k * Ts, Ts, typename C::Measurement(ys[k]), r, u);
    first.push_back(u);
  }
  contract_record(!same_bits_vec(c.state(), state0) || c.state().size() == 0, name,
                  "the updates after save() change the state", __LINE__);
  {
    AllocGuard g;
    c.restore(s);
    allocs += g.count();
  }
  contract_record(allocs == 0, name, "save() and restore() allocate nothing", __LINE__);
  contract_record(same_bits_vec(c.state(), state0), name, "restore() gives the saved state",
                  __LINE__);
  u = u_saved;
  bool same = true;
  for (std::size_t k = split; k < ys.size(); ++k) {
    u = c.update(k * Ts, Ts, typename C::Measurement(ys[k]), r, u);
    same = same && same_bits_vec(u, first[k - split]);
  }
  contract_record(same, name, "the updates after restore() repeat the first ones bit for bit",
                  __LINE__);
}

}  // namespace dobc_test
