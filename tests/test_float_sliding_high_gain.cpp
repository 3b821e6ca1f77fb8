// Float run-time path of the Chapter 1 high-gain law (1.3), `HighGainControlOf<float>` /
// `high_gain_control<float>(k, a)`, and of `basic_dobc` over a float observer (issue 29;
// docs/precision.md, "The sliding-mode laws in float", the high-gain paragraph).
//  1. The Chapter 1 loop (1.1), a = 0.7, y_r = 2, sampled at Ts = 1 ms (PROPOSED for this test:
//     the example runs the continuous form), float loop behind dobc::DoubleBoundary against the
//     double loop: Fig. 1.2 (d = 2 from 0, k = 6, 20, 200, 2.5 s) and Fig. 1.4 (k = 6, the
//     book's disturbance, 40 s). Tolerance derived, worst case: the float command at a sample
//     is u_f = k (r - y_f) + a r + δ with |δ| <= k u |y| (y rounded at the boundary) +
//     2 u k |r - y| (the difference and the product) + |a_f - a| |r| + u |a r| + u |u_f|
//     (u = FLT_EPSILON / 2; a_f = a rounded to float); the plant error e = x_f - x_d then obeys
//     e_{k+1} = λ e_k + Γ δ_k with λ = Φ - k Γ (Φ = e^{-a Ts}, Γ = (1 - Φ)/a: the ZOH of (1.1)),
//     so |e| <= Γ/(1 - λ) max|δ| and |u_f - u_d| <= k |e| + max|δ|. The sizes are those of the
//     double run (first order; 1 % margin for that and the RK4 plant).
//  2. basic_dobc(k, a, LinearDo<1, 1, 1, float>) is a float Dobc whose loop is, bit for bit, the
//     float Chapter 1 DOBC of tests/test_float_loops.cpp (u = k (r - y) + a r - d_hat composed
//     by hand with dobc::law and make_dobc; that loop is compared with double there), and in
//     float it still removes the constant disturbance's offset (1.16): y -> y_r.
//  3. The float law passes the controller contract; Loop::update allocates nothing.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

constexpr double uf = std::numeric_limits<float>::epsilon() / 2.0;  // float's unit roundoff
template <class S>
using V1 = Eigen::Matrix<S, 1, 1>;
using dobc_test::rel_diff;

struct Run {
  std::vector<double> y, u;
  bool ok = false;
};
template <class LoopT, class Dist>
Run run(LoopT loop, Dist dist, double a, double yr, double Ts, double T) {
  auto sim = dobc::sim::simulate(dobc::plants::FirstOrder(dobc::plants::FirstOrder::Params{a}), std::move(loop),
                                 std::move(dist), dobc::signals::constant(yr));
  Run r;
  const auto res = sim.run_sampled(0.0, T, Ts, 1, V1<double>::Zero(), [&](const auto& s) {
    r.y.push_back(s.y(0));
    r.u.push_back(s.u(0));
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}

// the float DOBC of tests/test_float_loops.cpp (ch1_loop<float>), composed by hand
auto hand_dobc(double a, double k, double l, double Ts) {
  dobc::LinearDo<1, 1, 1, float> obs(V1<double>(-a), V1<double>(1.0), V1<double>(1.0), V1<double>(l), Ts);
  obs.initialize(V1<float>::Zero());
  const float kf = static_cast<float>(k), af = static_cast<float>(a);
  auto law = dobc::law<V1<float>, V1<float>, float>(
      [kf, af](double, const V1<float>& y, float r) { return V1<float>(kf * (r - y(0)) + af * r); });
  return dobc::make_loop(dobc::make_dobc(std::move(obs), std::move(law), -1.0));
}

}  // namespace

int main() {
  namespace sig = dobc::signals;
  const double a = 0.7, yr = 2.0, Ts = 1e-3;
  static_assert(std::is_same<decltype(dobc::high_gain_control<float>(6.0, a))::Input, V1<float>>::value,
                "the float high-gain law");
  static_assert(std::is_same<decltype(dobc::high_gain_control(6.0, a)),
                             decltype(dobc::siso_law(dobc::HighGainControl(6.0, a)))>::value,
                "the double law is the type it was");

  // ---- 1: the Chapter 1 loop, derived worst-case tolerance ---------------------------------
  const double da = std::abs(static_cast<double>(static_cast<float>(a)) - a);
  auto check_loop = [&](const char* what, double k, auto dist, double T) {
    const Run d = run(dobc::make_loop(dobc::high_gain_control(k, a)), dist, a, yr, Ts, T);
    const Run f = run(dobc::double_boundary(dobc::make_loop(dobc::high_gain_control<float>(k, a))), dist, a, yr,
                      Ts, T);
    CHECK(d.ok && f.ok);
    double dmax = 0.0, ymax = 0.0, umax = 0.0;
    for (std::size_t i = 0; i < d.y.size(); ++i) {
      const double y = std::abs(d.y[i]), e = std::abs(yr - d.y[i]);
      dmax = std::max(dmax, k * uf * y + 2.0 * uf * k * e + da * yr + uf * a * yr + uf * std::abs(d.u[i]));
      ymax = std::max(ymax, y);
      umax = std::max(umax, std::abs(d.u[i]));
    }
    dmax *= 1.01;
    const double Phi = std::exp(-a * Ts), Gam = (1.0 - Phi) / a, lam = Phi - k * Gam;
    CHECK(std::abs(lam) < 1.0);
    const double emax = 1.01 * Gam / (1.0 - std::abs(lam)) * dmax;
    const double tol_y = emax / ymax, tol_u = (k * emax + dmax) / umax;
    const double ey = rel_diff(f.y, d.y), eu = rel_diff(f.u, d.u);
    std::printf("%s, k = %g: float - double: y %.3g (derived bound %.3g, %.0f %%), u %.3g (bound %.3g, %.0f %%)\n",
                what, k, ey, tol_y, 100.0 * ey / tol_y, eu, tol_u, 100.0 * eu / tol_u);
    CHECK(ey > 0.0);  // the float loop does round
    CHECK_LT(ey, tol_y);
    CHECK_LT(eu, tol_u);
    // the offset (1.9) of the float loop under the constant d = 2 (Fig. 1.2)
    return f;
  };
  for (double k : {6.0, 20.0, 200.0}) {
    const Run f = check_loop("Fig. 1.2 (d = 2)", k, sig::constant(2.0), 2.5);
    const double y_inf = yr + 2.0 / (a + k);  // y - y_r = -offset = d/(a + k), (1.9)
    if (k > 6.0) CHECK_NEAR(f.y.back(), y_inf, 1e-5);  // settled by 2.5 s (pole a + k >= 20.7)
  }
  check_loop("Fig. 1.4 (the book's d)", 6.0, sig::step(10.0, 2.0) + sig::after(20.0, sig::sine(2.0, 1.0)), 40.0);

  // ---- 2: basic_dobc over a float LinearDo -------------------------------------------------
  {
    const double k = 6.0, l = 10.0;
    dobc::LinearDo<1, 1, 1, float> obs(V1<double>(-a), V1<double>(1.0), V1<double>(1.0), V1<double>(l), Ts);
    obs.initialize(V1<float>::Zero());
    auto c = dobc::basic_dobc(k, a, obs);
    static_assert(std::is_same<decltype(c)::Scalar, float>::value, "basic_dobc follows the observer's scalar");
    const auto dist = sig::step(10.0, 2.0) + sig::after(20.0, sig::sine(2.0, 1.0));
    const Run f = run(dobc::double_boundary(dobc::make_loop(c)), dist, a, yr, Ts, 30.0);
    const Run h = run(dobc::double_boundary(hand_dobc(a, k, l, Ts)), dist, a, yr, Ts, 30.0);
    CHECK(f.ok && h.ok && f.y.size() == h.y.size());
    bool same = f.y.size() == h.y.size();
    for (std::size_t i = 0; same && i < f.y.size(); ++i) same = f.y[i] == h.y[i] && f.u[i] == h.u[i];
    CHECK(same);
    const Run s = run(dobc::double_boundary(dobc::make_loop(c)), sig::constant(2.0), a, yr, Ts, 5.0);
    std::printf("basic_dobc<float>: y(5 s) - y_r = %.3g under d = 2 (offset-free; high gain: %.3g)\n",
                s.y.back() - yr, 2.0 / (a + k));
    CHECK(std::abs(s.y.back() - yr) < 1e-4);
  }

  // ---- 3: contract and allocations -----------------------------------------------------------
  {
    std::vector<V1<float>> ys;
    for (int i = 0; i < 40; ++i) ys.push_back(V1<float>(1.5f + 0.3f * std::sin(0.1f * i)));
    const auto hg = dobc::high_gain_control<float>(6.0, a);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    dobc_test::check_bad_sample_skipped("high_gain_control<float> NaN", hg, V1<float>::Zero(), Ts, ys, 2.0f, 11,
                                        V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    // y = FLT_MAX: k (r - y) overflows float
    dobc_test::check_bad_sample_skipped("high_gain_control<float> FLT_MAX", hg, V1<float>::Zero(), Ts, ys, 2.0f,
                                        11, V1<float>(FLT_MAX), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("high_gain_control<float>", hg, V1<float>::Zero(), Ts, ys, 2.0f, 20);
    CHECK_THROWS_NAMING(dobc::HighGainControlOf<float>(-1.0, 0.7), "k");
    CHECK_THROWS_NAMING(dobc::HighGainControlOf<float>(6.0, NAN), "a");
    CHECK(dobc::HighGainControlOf<float>(6.0, a).offset(2.0f) == -2.0f / (static_cast<float>(a) + 6.0f));
    auto loop = dobc::make_loop(hg);
    loop.start(0.0, V1<float>::Zero(), Ts);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int i = 0; i < 4000; ++i) sink += loop.update(i * Ts, ys[static_cast<std::size_t>(i % 40)], 2.0f)(0);
      allocs = guard.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(allocs == 0);
  }
  // a gain the float law cannot hold is a named error (validate::representable)
  CHECK_THROWS_NAMING(dobc::high_gain_control<float>(1e39, 1.0), "k");
  CHECK_THROWS_NAMING(dobc::high_gain_control<float>(10.0, 1e39), "a");
  bool accepted = true;
  try {
    (void)dobc::high_gain_control<double>(1e39, 1.0);  // double holds it
  } catch (const dobc::invalid_argument&) {
    accepted = false;
  }
  CHECK(accepted);

  return dobc_test::report("test_float_sliding_high_gain");
}
