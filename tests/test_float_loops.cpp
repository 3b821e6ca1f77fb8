// Float run-time path (issue 29, first slice): LinearEso<N, float>, LinearDo<..., float>,
// StateFeedback<..., float> and the composites and Loop built on them (docs/precision.md).
//  1. The three loops of the issue, each run in double and in float (the float loop behind
//     dobc::DoubleBoundary in the same double simulator; the plant stays double): the Chapter 1
//     loop (1.1) with the linear DO (2.22) (l = 10) and u = k (y_r - y) + a y_r - d_hat, sampled
//     at Ts = 1 ms; the Chapter 2 ESO loop of Fig. 2.9 ((2.31), omega_o = 10, sampled exact ZOH
//     at Ts = 1 ms); the Chapter 13 q-axis current loop (13.11)-(13.12) (ESO double pole
//     pq = 870, kq = 25, Ts = 50 us) with the back-EMF as its disturbance. The float trajectory
//     (y, u, d_hat) stays within the stated tolerance of the double one.
//  2. The tolerance is one the naive float form fails: the double run's (u, y) sequence fed to
//     the library's float observer and to the direct form z = A_d z + B_d u + L_c (y - ...)
//     in float (the same matrices, cast): the naive f_hat error is above the tolerance, the
//     library's below it.
//  3. Float and double instances pass the conformance checks of tests/support (observers:
//     conformance.hpp; controllers: controller_contract.hpp) and Loop::update allocates
//     nothing per sample in float.
//  4. LinearEso's construction checks (two findings of the loop-analysis work): forward Euler
//     accepted at omega_o Ts = 1.999 (true radius 0.999; the eigenvalue solver on the unscaled
//     matrix reported 1.00116) and rejected at 2 and 2.001; the exact-ZOH placement check
//     accepts omega_o = 691 at Ts = 1 ms (it refused with "relative error 2.04e-8").
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "dobc/controllers/adrc.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/delay_line.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/example_2_31.hpp"
#include "dobc/plants/first_order.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/plants/pmsm.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/readme_adrc.hpp"
#include "support/conformance.hpp"
#include "support/controller_contract.hpp"

namespace {

template <class S>
using V1 = Eigen::Matrix<S, 1, 1>;
template <class S>
using V2 = Eigen::Matrix<S, 2, 1>;

// ---- the three loops, for a scalar S ---------------------------------------------------------

// Chapter 1: x' = -a x + u + d, LinearDo (2.22) with L = l, u = k (r - y) + a r - d_hat.
struct Ch1 {
  double a = 0.7, k = 6.0, l = 10.0, yr = 2.0, Ts = 1e-3, T = 30.0;
};
template <class S>
auto ch1_loop(const Ch1& c) {
  dobc::LinearDo<1, 1, 1, S> obs(V1<double>(-c.a), V1<double>(1.0), V1<double>(1.0), V1<double>(c.l),
                                 c.Ts);
  obs.initialize(V1<S>::Zero());
  const S k = static_cast<S>(c.k), a = static_cast<S>(c.a);
  auto law = dobc::law<V1<S>, V1<S>, S>(
      [k, a](double, const V1<S>& y, S r) { return V1<S>(k * (r - y(0)) + a * r); });
  return dobc::make_loop(dobc::make_dobc(std::move(obs), std::move(law), -1.0));
}

// Chapter 2, Fig. 2.9: Example 2.31 with the ESO (omega_o = 10, b = 1) and u = -4 z1 - 4 z2 - z3.
struct Ch2 {
  double omega_o = 10.0, Ts = 1e-3, T = 15.0;
};
template <class S>
auto ch2_loop(const Ch2& c) {
  auto eso = dobc::LinearEso<2, S>::bandwidth(c.omega_o, 1.0, c.Ts);
  eso.initialize(V1<S>(S(1)));  // z(0) = [y(0), 0, 0], x(0) = [1, 0]
  auto law = dobc::law<V1<S>, V2<S>, S>(
      [](double, const V2<S>& xh, S) { return V1<S>(S(-4) * xh(0) - S(4) * xh(1)); });
  return dobc::make_loop(dobc::make_dobc_estimated(std::move(eso), std::move(law), -1.0));
}

// Chapter 13, q axis: L di/dt = u - Rs i - e, e the back-EMF np psi_f omega (a disturbance: the
// speed is held); ESO (13.11) with the double pole pq and b0 = 1/L, u = kq (i* - i) - L f_hat.
struct Ch13 {
  dobc::plants::PmsmParams m;
  double pq = 870.0, kq = 25.0, Ts = 5e-5, T = 0.05;
  double emf() const { return m.np * m.psi_f * dobc::plants::rpm_to_rad_s(1000.0); }
};
template <class S>
auto ch13_loop(const Ch13& c) {
  auto eso = dobc::LinearEso<1, S>::bandwidth(c.pq, 1.0 / c.m.L, c.Ts);
  eso.initialize(V1<S>::Zero());
  const S kq = static_cast<S>(c.kq);
  auto law = dobc::law<V1<S>, V1<S>, S>(
      [kq](double, const V1<S>& y, S r) { return V1<S>(kq * (r - y(0))); });
  return dobc::make_loop(dobc::make_dobc(std::move(eso), std::move(law), -c.m.L));
}
dobc::plants::LinearPlant<1, 1, 1, 1> ch13_plant(const Ch13& c) {
  return dobc::plants::LinearPlant<1, 1, 1, 1>(V1<double>(-c.m.Rs / c.m.L), V1<double>(1.0 / c.m.L),
                                       V1<double>(-1.0 / c.m.L), V1<double>(1.0));
}

// d_hat of a loop's composite (the float loop behind DoubleBoundary: its controller()).
template <class L>
double dhat_of(const L& l) {
  return static_cast<double>(l.controller().disturbance_estimate()(0));
}

// One recorded run: the measured y, the applied u and d_hat at every sample.
struct Run {
  std::vector<double> y, u, dh;
  bool ok = false;
};
template <class Plant, class LoopT, class D, class R, class X>
Run run(const Plant& p, LoopT loop, D d, R r, double Ts, double T, int substeps, const X& x0) {
  auto sim = dobc::sim::simulate(p, std::move(loop), std::move(d), std::move(r));
  Run out;
  const auto res = sim.run_sampled(0.0, T, Ts, substeps, x0, [&](const auto& s) {
    out.y.push_back(s.y_meas(0));
    out.u.push_back(s.u(0));
    out.dh.push_back(dhat_of(*s.loop));
  });
  out.ok = res.ok() && res.rejected_samples == 0;
  return out;
}

using dobc_test::rel_diff;

struct Errors {
  double y = 0, u = 0, dh = 0;
};
Errors compare(const Run& f, const Run& d) { return Errors{rel_diff(f.y, d.y), rel_diff(f.u, d.u), rel_diff(f.dh, d.dh)}; }

// The observer replayed on a run's (u, y): step k = 1.. with the input applied at k - 1 and y_k
// (what the composite does), the inputs rounded to float for every replay, so that the three
// replays differ only by the observer's own arithmetic. Returns d_hat at every sample.
template <class Obs>
std::vector<double> replay(Obs obs, const Run& r, double Ts, bool round = true) {
  using S = typename Obs::Scalar;
  std::vector<double> out{static_cast<double>(obs.disturbance_estimate()(0))};
  auto in = [round](double v) { return static_cast<S>(round ? static_cast<double>(static_cast<float>(v)) : v); };
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    const S u = in(r.u[k - 1]);
    const S y = in(r.y[k]);
    if (obs.step(Ts, V1<S>(u), V1<S>(y)) != dobc::StepStatus::ok) out.push_back(NAN);
    else out.push_back(static_cast<double>(obs.disturbance_estimate()(0)));
  }
  return out;
}
// The naive float ESO: the direct form z = A_d z + B_d u + L_c (y - (A_d z + B_d u)_1) with the
// double design's matrices cast to float (what storing the double form in float gives).
template <int N>
std::vector<double> replay_naive_eso(const dobc::LinearEso<N>& d, double z1, const Run& r) {
  using M = Eigen::Matrix<float, N + 1, N + 1>;
  using V = Eigen::Matrix<float, N + 1, 1>;
  const M Ad = d.Ad().template cast<float>();
  const V Bd = d.Bd().template cast<float>(), Lc = d.discrete_gain().template cast<float>();
  V z = V::Zero();
  z(0) = static_cast<float>(z1);
  std::vector<double> out{0.0};
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    V p = Ad * z;
    p += Bd * static_cast<float>(r.u[k - 1]);
    const float e = static_cast<float>(r.y[k]) - p(0);
    z = p + Lc * e;
    out.push_back(z(N));
  }
  return out;
}
// The naive float linear DO: z = Phi z + Gu u + G0 x_prev + Lx x, d_hat = z + L x in float.
std::vector<double> replay_naive_do(const dobc::LinearDo<1, 1, 1>& d, const Run& r) {
  const float Phi = static_cast<float>(d.transition()(0, 0));
  const float Gu = static_cast<float>(d.sampled_input_gain()(0, 0));
  const float G0 = static_cast<float>(d.sampled_previous_gain()(0, 0));
  const float Lx = static_cast<float>(d.sampled_measurement_gain()(0, 0));
  const float L = static_cast<float>(d.gain()(0, 0));
  float z = 0.0f, xp = static_cast<float>(r.y[0]);  // initialize(x0 = 0): z = 0
  std::vector<double> out{0.0};
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    const float x = static_cast<float>(r.y[k]);
    z = Phi * z + Gu * static_cast<float>(r.u[k - 1]) + G0 * xp + Lx * x;
    xp = x;
    out.push_back(z + L * x);
  }
  return out;
}

void print(const char* name, const Errors& e) {
  std::printf("%s: float vs double, relative max error: y %.3g, u %.3g, d_hat %.3g\n", name, e.y,
              e.u, e.dh);
}

// Loop::update of a loop over n samples with y = 1 + 0.1 sin(t): allocations counted.
template <class L, class YF>
long allocations(L loop, double Ts, int n, YF yof) {
  loop.start(0.0);
  dobc_test::AllocGuard g;
  float sink = 0.0f;
  for (int k = 0; k < n; ++k) sink += loop.update(k * Ts, yof(k * Ts), 1.0f)(0);
  const long c = g.count();
  std::printf("  (sink %g)\n", static_cast<double>(sink));
  return c;
}

}  // namespace

// The stated tolerances (docs/precision.md): relative max error of the float observer's d_hat
// against the double one (the replay: the same float-rounded inputs), about 3x the measured.
constexpr double kTolCh1 = 4e-6;
constexpr double kTolCh2 = 1.5e-5;
constexpr double kTolCh13 = 3e-6;
constexpr double kTolAdrc = 3e-5;

int main() {
  using dobc::EsoDiscretization;
  namespace sig = dobc::signals;

  // ---- 1 + 2: the three loops ------------------------------------------------------------
  // Tolerances (docs/precision.md): the float trajectory's relative max error vs double.
  // Measured: see the printed values; the bounds are about 3x the measured ones.
  {  // Chapter 1
    const Ch1 c;
    const auto dist = sig::step(10.0, 2.0) + sig::after(20.0, sig::sine(2.0, 1.0));
    const Run d = run(dobc::plants::FirstOrder(), ch1_loop<double>(c), dist, sig::constant(c.yr), c.Ts,
                      c.T, 1, V1<double>::Zero());
    const Run f = run(dobc::plants::FirstOrder(), dobc::double_boundary(ch1_loop<float>(c)), dist,
                      sig::constant(c.yr), c.Ts, c.T, 1, V1<double>::Zero());
    CHECK(d.ok && f.ok);
    const Errors e = compare(f, d);
    print("Chapter 1 (LinearDo, Ts = 1 ms)", e);
    CHECK_LT(e.y, 1e-6);
    CHECK_LT(e.u, 1e-6);
    CHECK_LT(e.dh, kTolCh1);
    // replays
    auto od = ch1_loop<double>(c).controller().observer();
    CHECK(rel_diff(replay(od, d, c.Ts, false), d.dh) == 0.0);  // the replay is the loop's observer
    const std::vector<double> rd = replay(od, d, c.Ts);
    const double e_lib = rel_diff(replay(ch1_loop<float>(c).controller().observer(), d, c.Ts), rd);
    const double e_naive = rel_diff(replay_naive_do(od, d), rd);
    std::printf("Chapter 1 replay: d_hat error, increment form %.3g, direct form %.3g\n", e_lib, e_naive);
    CHECK_LT(e_lib, kTolCh1);
    CHECK_LT(kTolCh1, e_naive);  // the naive float form (z = d_hat - L x recursed) fails it
  }
  {  // Chapter 2, Fig. 2.9
    const Ch2 c;
    using P = dobc::plants::Example2_31;
    const Run d = run(P(), ch2_loop<double>(c), P::disturbance(), sig::constant(0.0), c.Ts, c.T, 1,
                      P::State(1.0, 0.0));
    const Run f = run(P(), dobc::double_boundary(ch2_loop<float>(c)), P::disturbance(),
                      sig::constant(0.0), c.Ts, c.T, 1, P::State(1.0, 0.0));
    CHECK(d.ok && f.ok);
    const Errors e = compare(f, d);
    print("Chapter 2 Fig. 2.9 (LinearEso<2>, omega_o = 10, Ts = 1 ms)", e);
    CHECK_LT(e.y, 2e-6);
    CHECK_LT(e.u, 2e-6);
    CHECK_LT(e.dh, kTolCh2);
    auto od = ch2_loop<double>(c).controller().observer();
    const std::vector<double> rd = replay(od, d, c.Ts);
    const double e_lib = rel_diff(replay(ch2_loop<float>(c).controller().observer(), d, c.Ts), rd);
    const double e_naive = rel_diff(replay_naive_eso(od, 1.0, d), rd);
    std::printf("Chapter 2 replay: f_hat error, increment form %.3g, direct form %.3g\n", e_lib, e_naive);
    CHECK_LT(e_lib, kTolCh2);
    CHECK_LT(kTolCh2, e_naive);  // the naive float form fails the tolerance
  }
  {  // Chapter 13, q-axis current loop
    const Ch13 c;
    const auto emf = sig::constant(c.emf()) + sig::step(0.025, -0.2 * c.emf());
    const auto iref = sig::step(0.0, 5.0);
    const Run d = run(ch13_plant(c), ch13_loop<double>(c), emf, iref, c.Ts, c.T, 1, V1<double>::Zero());
    const Run f = run(ch13_plant(c), dobc::double_boundary(ch13_loop<float>(c)), emf, iref, c.Ts, c.T,
                      1, V1<double>::Zero());
    CHECK(d.ok && f.ok);
    const Errors e = compare(f, d);
    print("Chapter 13 current loop (LinearEso<1>, pq = 870, Ts = 50 us)", e);
    CHECK_LT(e.y, kTolCh13);
    CHECK_LT(e.u, kTolCh13);
    CHECK_LT(e.dh, kTolCh13);
    auto od = ch13_loop<double>(c).controller().observer();
    const std::vector<double> rd = replay(od, d, c.Ts);
    const double e_lib = rel_diff(replay(ch13_loop<float>(c).controller().observer(), d, c.Ts), rd);
    const double e_naive = rel_diff(replay_naive_eso(od, 0.0, d), rd);
    std::printf("Chapter 13 replay: f_hat error, increment form %.3g, direct form %.3g\n", e_lib, e_naive);
    CHECK_LT(e_lib, kTolCh13);
    // (the direct form is as accurate here: f_hat ~ 4e4 A/s is rounded to its own float
    // resolution either way, and the cancellation error ulp(i_q) L_c2 is below it;
    // docs/precision.md)
  }
  {  // the README's ADRC loop (docs/snippets/loop_quickstart.cpp) in float
    const dobc::AdrcSettings s = dobc_test::readme_adrc_settings();
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -1.5, -0.25;  // m = 2, c = 0.5, k = 3
    const dobc::plants::LinearPlant<2, 1, 1, 1> msd(A, Eigen::Vector2d(0.0, 0.5), Eigen::Vector2d(0.0, 0.5),
                                            Eigen::RowVector2d(1.0, 0.0));
    const Run d = run(msd, dobc::make_adrc_loop<2>(s), sig::step(2.0, 2.0), sig::constant(1.0), s.Ts,
                      5.0, 4, Eigen::Vector2d::Zero());
    const Run f = run(msd, dobc::double_boundary(dobc::make_adrc_loop<2, float>(s)), sig::step(2.0, 2.0),
                      sig::constant(1.0), s.Ts, 5.0, 4, Eigen::Vector2d::Zero());
    CHECK(d.ok && f.ok);
    const Errors e = compare(f, d);
    print("README ADRC loop (LinearEso<2>, omega_o = 40, Ts = 1 ms)", e);
    CHECK_LT(e.y, 1e-6);
    CHECK_LT(e.u, 1.5e-5);
    CHECK_LT(e.dh, 1e-4);  // (the closed loop: y rounded to float drives f_hat through L_c)
    auto od = dobc::make_adrc<2>(s).observer();
    const std::vector<double> rd = replay(od, d, s.Ts);
    const double e_lib = rel_diff(replay(dobc::make_adrc<2, float>(s).observer(), d, s.Ts), rd);
    const double e_naive = rel_diff(replay_naive_eso(od, 0.0, d), rd);
    std::printf("README ADRC replay: f_hat error, increment form %.3g, direct form %.3g\n", e_lib, e_naive);
    CHECK_LT(e_lib, kTolAdrc);
    CHECK_LT(kTolAdrc, e_naive);
    CHECK(std::abs(f.y.back() - 1.0) < 1e-5 && std::abs(f.dh.back() + 0.5) < 1e-5);
  }

  // ---- 3: conformance, contract, allocations -----------------------------------------------
  {
    auto ef = dobc::LinearEso<2, float>::bandwidth(40.0, 0.5, 1e-3);
    ef.initialize(V1<float>(1.0f));
    dobc_test::check_observer_conformance("LinearEso<2, float>", ef, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_catch_up("LinearEso<2, float>", ef, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_snapshot("LinearEso<2, float>", ef, 1e-3, [](int k) { return V1<float>(0.1f * k); },
                              [](int k) { return V1<float>(1.0f + 0.01f * k); }, 20);
    auto eu = dobc::LinearEso<2, float>::bandwidth(40.0, 0.5, 1e-3, EsoDiscretization::forward_euler);
    dobc_test::check_observer_conformance("LinearEso<2, float> Euler", eu, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_catch_up("LinearEso<2, float> Euler", eu, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    auto e1 = dobc::LinearEso<1, float>::bandwidth(870.0, 1.0 / 1.8e-3, 5e-5);
    dobc_test::check_observer_conformance("LinearEso<1, float>", e1, 5e-5, V1<float>(3.0f), V1<float>(0.5f));
    dobc_test::check_catch_up("LinearEso<1, float>", e1, 5e-5, V1<float>(3.0f), V1<float>(0.5f));
    auto ed = dobc::LinearEso<2>::bandwidth(40.0, 0.5, 1e-3);
    dobc_test::check_observer_conformance("LinearEso<2>", ed, 1e-3, V1<double>(0.3), V1<double>(1.1));
    const Ch1 c;
    auto df = ch1_loop<float>(c).controller().observer();
    dobc_test::check_observer_conformance("LinearDo<1, 1, 1, float>", df, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_catch_up("LinearDo<1, 1, 1, float>", df, 1e-3, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_snapshot("LinearDo<1, 1, 1, float>", df, 1e-3, [](int k) { return V1<float>(0.1f * k); },
                              [](int k) { return V1<float>(1.0f + 0.01f * k); }, 20);
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -2.0, -3.0;
    dobc::LinearDo<2, 1, 1, float> d2(A, Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(0.0, 1.0),
                                      Eigen::RowVector2d(0.0, 10.0), 1e-3);
    dobc_test::check_observer_conformance("LinearDo<2, 1, 1, float>", d2, 1e-3, V1<float>(0.3f),
                                          V2<float>(1.1f, -0.2f));

    // run-time sizes in float (the generic path: no packed product): conformance, and the
    // same estimates as the fixed-size float observers (within float rounding), no allocation
    using VXf = Eigen::VectorXf;
    auto edyn = dobc::LinearEso<Eigen::Dynamic, float>::bandwidth(40.0, 0.5, 1e-3,
                                                                  EsoDiscretization::exact_zoh, 2);
    edyn.initialize(VXf::Constant(1, 1.0f));
    dobc_test::check_observer_conformance("LinearEso<Dynamic, float>", edyn, 1e-3, VXf::Constant(1, 0.3f),
                                          VXf::Constant(1, 1.1f));
    dobc_test::check_fixed_dynamic_agreement(
        "LinearEso<2 / Dynamic, float>", ef, edyn, 1e-3, [](int k) { return V1<float>(0.01f * k); },
        [](int k) { return V1<float>(1.0f + 0.001f * k); }, [](int k) { return VXf::Constant(1, 0.01f * k); },
        [](int k) { return VXf::Constant(1, 1.0f + 0.001f * k); }, 200, 1e-4);
    dobc::LinearDo<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, float> ddyn(
        A, Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(0.0, 10.0), 1e-3);
    dobc_test::check_observer_conformance("LinearDo<Dynamic, float>", ddyn, 1e-3, VXf::Constant(1, 0.3f),
                                          Eigen::Vector2f(1.1f, -0.2f).eval());
    dobc_test::check_fixed_dynamic_agreement(
        "LinearDo<2, 1, 1 / Dynamic, float>", d2, ddyn, 1e-3, [](int k) { return V1<float>(0.01f * k); },
        [](int k) { return V2<float>(0.1f, 0.001f * k); }, [](int k) { return VXf::Constant(1, 0.01f * k); },
        [](int k) { return VXf(V2<float>(0.1f, 0.001f * k)); }, 200, 1e-5);

    // controllers: the float composites and StateFeedback
    const double Ts = 1e-3;
    std::vector<V1<float>> ys;
    for (int k = 0; k < 40; ++k) ys.push_back(V1<float>(1.0f + 0.05f * std::sin(0.3f * k)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto adrc = dobc::make_adrc<2, float>([] {
      dobc::AdrcSettings s;
      s.b0 = 0.5;
      s.omega_c = 10.0;
      s.omega_o = 40.0;
      s.Ts = 1e-3;
      return s;
    }());
    dobc_test::check_bad_sample_skipped("Adrc<2, float> NaN", adrc, V1<float>::Zero(), Ts, ys, 1.0f, 10,
                                        V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Adrc<2, float> FLT_MAX", adrc, V1<float>::Zero(), Ts, ys, 1.0f,
                                        10, V1<float>(FLT_MAX), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Adrc<2, float>", adrc, V1<float>::Zero(), Ts, ys, 1.0f, 20);
    auto sf = dobc::state_feedback<float>(Eigen::RowVector2d(-4.0, -2.0));
    auto dsf = dobc::make_dobc(d2, sf, -1.0);
    std::vector<V2<float>> xs;
    for (int k = 0; k < 40; ++k) xs.push_back(V2<float>(0.1f * std::sin(0.2f * k), 0.02f * std::cos(0.2f * k)));
    dobc_test::check_bad_sample_skipped("LinearDo + StateFeedback, float, NaN", dsf, V1<float>::Zero(), Ts,
                                        xs, V2<float>::Zero().eval(), 10, V2<float>(nan, 0.0f),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("LinearDo + StateFeedback, float", dsf, V1<float>::Zero(), Ts, xs,
                                  V2<float>::Zero().eval(), 20);
    dobc_test::check_bad_sample_skipped("StateFeedback<1, 2, float> NaN", sf, V1<float>::Zero(), Ts, xs,
                                        V2<float>::Zero().eval(), 10, V2<float>(nan, 0.0f),
                                        dobc::StepStatus::rejected_nonfinite);

    // allocations per sample in float: the README's ADRC loop and LinearDo + StateFeedback
    const dobc::AdrcSettings s = dobc_test::readme_adrc_settings();
    const long a1 = allocations(dobc::make_adrc_loop<2, float>(s), 1e-3, 2000, [](double t) {
      return V1<float>(static_cast<float>(1.0 + 0.1 * std::sin(t)));
    });
    CHECK(a1 == 0);
    auto l2 = dobc::make_loop(dsf, dobc::saturation(V1<float>(-5.0f), V1<float>(5.0f)));
    l2.start(0.0);
    long a2 = 0;
    {
      dobc_test::AllocGuard g;
      float sink = 0.0f;
      for (int k = 0; k < 2000; ++k)
        sink += l2.update(k * 1e-3, V2<float>(0.1f * std::sin(1e-3f * k), 0.0f), V2<float>::Zero())(0);
      a2 = g.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(a2 == 0);
    // the delay line in float: y_k = u_{k-n}
    dobc::lti::DelayLine<8, float> dl(3e-3, 1e-3, 0.5);
    bool delayed = true;
    for (int k = 0; k < 10; ++k) {
      const float out = dl.push(static_cast<float>(k));
      delayed = delayed && out == (k < 3 ? 0.5f : static_cast<float>(k - 3));
    }
    CHECK(delayed);
  }

  // ---- 4: LinearEso's construction checks ------------------------------------------------
  {
    // forward Euler: radius |1 - omega_o Ts| (bandwidth tuning), or the time-scaled matrix's
    const double Ts = 1e-3;
    bool ok1999 = true;
    try {
      (void)dobc::LinearEso<2>::bandwidth(1999.0, 1.0, Ts, EsoDiscretization::forward_euler);
      (void)dobc::LinearEso<2>(dobc::design::bandwidth_gains(3, 1999.0), 1.0, Ts,
                               EsoDiscretization::forward_euler);
      (void)dobc::LinearEso<3>(dobc::design::bandwidth_gains(4, 1990.0), 1.0, Ts,
                               EsoDiscretization::forward_euler);
    } catch (const std::exception& e) {
      std::printf("%s\n", e.what());
      ok1999 = false;
    }
    CHECK(ok1999);
    CHECK_THROWS_NAMING((void)dobc::LinearEso<2>::bandwidth(2000.0, 1.0, Ts, EsoDiscretization::forward_euler),
                        "Ts");
    CHECK_THROWS_NAMING((void)dobc::LinearEso<2>::bandwidth(2001.0, 1.0, Ts, EsoDiscretization::forward_euler),
                        "Ts");
    CHECK_THROWS_NAMING((void)dobc::LinearEso<2>(dobc::design::bandwidth_gains(3, 2001.0), 1.0, Ts,
                                                 EsoDiscretization::forward_euler),
                        "spectral radius");
    // the cause: the unscaled error matrix's eigenvalues (a 3-fold, defective eigenvalue -0.999
    // with entries up to 8e6) against the time-scaled ones (entries <= 8)
    const auto eu = dobc::LinearEso<2>::bandwidth(1999.0, 1.0, Ts, EsoDiscretization::forward_euler);
    const Eigen::MatrixXd M = eu.discrete_error_matrix();
    Eigen::MatrixXd Ms = M;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Ms(i, j) *= std::pow(Ts, i - j);
    const double rho_unscaled = dobc::validate::detail::eigenvalues(M).cwiseAbs().maxCoeff();
    const double rho_scaled = dobc::validate::detail::eigenvalues(Ms).cwiseAbs().maxCoeff();
    std::printf("forward Euler, omega_o Ts = 1.999: radius %.6f (unscaled matrix), %.6f (scaled)\n",
                rho_unscaled, rho_scaled);
    CHECK_NEAR(rho_scaled, 0.999, 1e-4);
    // exact ZOH: the placement check relative to the size of the characteristic product
    bool all = true;
    double worst = 0.0;
    for (double w = 100.0; w <= 3000.0; w += 1.0) {
      try {
        const auto e = dobc::LinearEso<2>::bandwidth(w, 1.0, Ts);
        if (w == 691.0) {  // det(zI - M) = (z - e^{-omega_o Ts})^3 of the realised error matrix
          const Eigen::Matrix3d Me = e.discrete_error_matrix();
          for (double z : {-1.0, 2.0}) {
            const double ref = std::pow(z - std::exp(-w * Ts), 3);
            worst = std::max(worst, std::abs((z * Eigen::Matrix3d::Identity() - Me).determinant() - ref) /
                                        std::abs(ref));
          }
        }
      } catch (const std::exception& ex) {
        std::printf("omega_o = %g: %s\n", w, ex.what());
        all = false;
        break;
      }
    }
    CHECK(all);
    CHECK_LT(worst, 1e-6);
  }
  return dobc_test::report("test_float_loops");
}
