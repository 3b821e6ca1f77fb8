// Float run-time path of the MPC controllers (issue 29): dobc::DenseQp<N, M, float>,
// dobc::Dmc<Ny, Nu, float> (unconstrained, DmcSettings::fold_gain, constrained through the
// float QP), the adapters Decimated and OnChannel around them, and the Chapter 10 DOB-MPC
// (make_dobc(fopdt_dob<float>, Dmc<1, 1, float>, -1) in decimated(on_channel_measured_input(...),
// 10)) (docs/precision.md, "MPC in float").
//  1. DenseQp in float against double on random feasible QPs: the same status and active set
//     where the double answer is not degenerate, x within 10 n eps_f (1 + cond(S_W)) times the
//     certificate's scale.
//  2. Dmc<1, 1, float> (constrained, folded, with output bounds) and the float Chapter 10
//     cascade pass the controller contract (a rejected sample leaves every state as it was,
//     save/restore bit for bit); update() allocates nothing, the constrained path included.
//  3. The DOB-MPC of tests/test_dob_mpc.cpp with a tighter rate bound (FOPDT, |u| <= 1.5, |du| <= 0.1) in float
//     against double: the QP's active set agrees sample by sample over the run (the first
//     disagreement, if any, ends the compared segment), y and u within 6 dev of double, dev the
//     deviation of a double run whose measurement carries a rounding-size noise
//     (sigma = eps_f max|y| / sqrt 12, seeded): the loop's own sensitivity to float-size errors.
//     (6, not fewer: the float loop rounds several quantities per sample, and at a steady state
//     it rounds the same values the same way every sample, a bias that the loop integrates,
//     where the white noise averages out; the measured ratios are printed.)
//  4. The Chapter 10 loop (examples/scenarios/ch10.hpp: level tank, PI flow loop at 1 s, DMC /
//     DOB-MPC at 10 s through Decimated) in float against double, Figs. 10.5-10.8 scenarios:
//     level, flow and valve within 6 dev (as in 3; DMC there is unconstrained: no QP), and the
//     float DOB-MPC offset-free after the disturbance to that tolerance.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "../examples/scenarios/ch10.hpp"
#include "dobc/mpc/qp.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

template <class S>
using V1 = Eigen::Matrix<S, 1, 1>;
template <class S>
using V2 = Eigen::Matrix<S, 2, 1>;

using dobc_test::rel_diff;
const double eps_f = FLT_EPSILON;

// max |a - b| over [0, n) / max |ref| over the whole run
double seg_diff(const std::vector<double>& a, const std::vector<double>& b, std::size_t n,
                const std::vector<double>& ref) {
  double e = 0.0, m = 0.0;
  for (std::size_t k = 0; k < n && k < a.size() && k < b.size(); ++k) e = std::max(e, std::abs(a[k] - b[k]));
  for (double v : ref) m = std::max(m, std::abs(v));
  return m > 0.0 ? e / m : std::numeric_limits<double>::infinity();
}

// ---- 1: random QPs ----------------------------------------------------------------------------
void qp_float_vs_double() {
  std::mt19937 gen(20261225);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int compared = 0, degenerate = 0, same_status = 0, same_set = 0, with_active = 0, float_opt = 0;
  double worst_ratio = 0.0, worst_err = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 4, m = 1 + (trial / 4) % 7;
    Eigen::MatrixXd A(n, n), C(m, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = U(gen);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) C(i, j) = U(gen);
    const Eigen::MatrixXd H = A * A.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd xf(n), g(n), d(m);
    for (int j = 0; j < n; ++j) xf(j) = U(gen), g(j) = 3.0 * U(gen);
    for (int i = 0; i < m; ++i) d(i) = C.row(i).dot(xf) + 0.5 * (1.0 + U(gen));  // x_f feasible
    dobc::DenseQp<> qd(H, C);
    dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float> qf(H, C);
    static_assert(std::is_same<dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>::Vector::Scalar, float>::value,
                  "the float QP iterates in float");
    const dobc::QpStatus sd = qd.solve(g, d);
    const Eigen::VectorXf gf = g.cast<float>(), dfl = d.cast<float>();
    const dobc::QpStatus sf = qf.solve(gf, dfl);
    CHECK(sd == dobc::QpStatus::optimal);
    if (sf == dobc::QpStatus::optimal) ++float_opt;
    // degenerate (an active row with a tiny multiplier, an inactive row nearly active): float
    // rounding may pick the other active set; not compared
    const Eigen::VectorXd x = qd.solution(), lam = qd.multipliers();
    bool degen = false;
    std::vector<int> wd, wf;
    for (Eigen::Index a = 0; a < qd.active_count(); ++a) wd.push_back(qd.active(a));
    for (Eigen::Index a = 0; a < qf.active_count(); ++a) wf.push_back(qf.active(a));
    std::sort(wd.begin(), wd.end());
    std::sort(wf.begin(), wf.end());
    const double lmax = lam.size() ? lam.cwiseAbs().maxCoeff() : 0.0;
    for (int i = 0; i < m; ++i) {
      const bool act = std::find(wd.begin(), wd.end(), i) != wd.end();
      if (act && lam(i) < 1e-3 * std::max(1.0, lmax)) degen = true;
      if (!act && d(i) - C.row(i).dot(x) < 1e-3 * (1.0 + std::abs(d(i)))) degen = true;
    }
    if (degen) {
      ++degenerate;
      continue;
    }
    ++compared;
    if (sf == sd) ++same_status;
    if (wf == wd) ++same_set;
    if (!wd.empty()) ++with_active;
    // the tolerance: the certificate's scale (|x| + |H^-1 g| + sum lambda_i |H^-1 c_i|) times
    // 10 n eps_f (1 + cond(S_W)), S_W = C_W H^-1 C_W^T
    const Eigen::MatrixXd Hinv = H.inverse();
    double scale = x.cwiseAbs().maxCoeff() + (Hinv * g).cwiseAbs().maxCoeff();
    for (int i = 0; i < m; ++i) scale += std::abs(lam(i)) * (Hinv * C.row(i).transpose()).cwiseAbs().maxCoeff();
    double cond = 1.0;
    if (!wd.empty()) {
      Eigen::MatrixXd CW(wd.size(), n);
      for (std::size_t a = 0; a < wd.size(); ++a) CW.row(static_cast<Eigen::Index>(a)) = C.row(wd[a]);
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(CW * Hinv * CW.transpose()).eigenvalues();
      cond = ev.maxCoeff() / ev.minCoeff();
    }
    const double tol = 10.0 * n * eps_f * (1.0 + cond) * scale;
    const double err = (qf.solution().cast<double>() - x).cwiseAbs().maxCoeff();
    worst_ratio = std::max(worst_ratio, err / tol);
    worst_err = std::max(worst_err, err / std::max(1.0, x.cwiseAbs().maxCoeff()));
    CHECK(err <= tol);
  }
  std::printf("DenseQp float vs double, 300 random QPs: %d degenerate (not compared), %d compared (%d with "
              "active rows): same status %d, same active set %d; float optimal %d/300; max |x_f - x_d| %.3g "
              "(relative to max(1, |x|)), %.3g of the tolerance\n",
              degenerate, compared, with_active, same_status, same_set, float_opt, worst_err, worst_ratio);
  CHECK(compared >= 200 && with_active >= 100);
  CHECK(same_status == compared && same_set == compared);
  CHECK(float_opt >= 290);
  // the float defaults: 100 eps_f and 1000 eps_f; double's unchanged
  CHECK(dobc::DenseQp<>::default_feasibility_tolerance == 1e-10);
  CHECK(dobc::DenseQp<>::default_optimality_tolerance == 1e-9);
  CHECK(dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>::default_feasibility_tolerance == 100.0 * eps_f);
  CHECK(dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>::default_optimality_tolerance == 1000.0 * eps_f);
  const Eigen::Matrix2d H2 = Eigen::Matrix2d::Identity();
  CHECK_THROWS_NAMING((dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>(H2, dobc::box_rows(2), 0, 1e-10)),
                      "feasibility_tolerance");
  CHECK_THROWS_NAMING((dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>(H2, dobc::box_rows(2), 0, 1e-5, 1e-9)),
                      "optimality_tolerance");
  CHECK_THROWS_NAMING((dobc::DenseQp<Eigen::Dynamic, Eigen::Dynamic, float>(1e39 * H2, dobc::box_rows(2))), "H");
}

// ---- the FOPDT process of tests/test_dob_mpc.cpp -----------------------------------------------
struct Fopdt {  // tau x' = -x + K (u(t - theta) + d); the dead time is the runner's input delay
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = V1<double>;
  using Input = V1<double>;
  using Disturbance = V1<double>;
  using Output = V1<double>;
  double K = 2.0, tau = 5.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State((-x(0) + K * (u(0) + d(0))) / tau);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};
const double fTs = 0.5, fK = 2.0, fT = 5.0, ftheta = 1.3, flambda = 1.0;

dobc::DmcSettings constrained_settings(double du_max = 0.3) {
  dobc::DmcSettings s;
  s.P = 15;
  s.M = 2;
  s.Wu = V1<double>(0.5);
  s.u_min = V1<double>(-1.5);
  s.u_max = V1<double>(1.5);
  s.du_max = V1<double>(du_max);
  return s;
}
template <class S>
dobc::Dmc<1, 1, S> fopdt_dmc(const dobc::DmcSettings& s) {
  return dobc::Dmc<1, 1, S>(dobc::lti::step_response_model(dobc::lti::make_tf({fK}, {fT, 1.0}, ftheta), fTs, 80),
                            s);
}
template <class S>
auto fopdt_dob_mpc_loop() {
  return dobc::make_loop(dobc::make_dobc(dobc::fopdt_dob<S>(fK, fT, ftheta, flambda, fTs),
                                         fopdt_dmc<S>(constrained_settings(0.1)), -1.0),
                         dobc::saturation(V1<S>(S(-1.5)), V1<S>(S(1.5))));
}
struct FRun {
  std::vector<double> y, u;
  std::vector<long> set;  // the DMC QP's active set per sample (a bit mask of the rows)
  long active_samples = 0;
  bool ok = false;
};
template <class LoopT, class GetDmc>
FRun run_fopdt(LoopT loop, GetDmc dmc_of, double noise) {
  const Fopdt plant;
  auto sim = dobc::sim::simulate(plant, std::move(loop), dobc::signals::step(40.0, -0.4), dobc::signals::constant(1.0));
  sim.input_delay(V1<double>(ftheta));
  if (noise > 0.0) sim.measurement_noise(V1<double>(noise), 7);
  FRun r;
  const auto res = sim.run_sampled(0.0, 160.0, fTs, 20, V1<double>::Zero(), [&](const auto& s) {
    r.y.push_back(s.y(0));
    r.u.push_back(s.u(0));
    const auto& q = *dmc_of(*s.loop).qp();
    long mask = 0;
    for (Eigen::Index a = 0; a < q.active_count(); ++a) mask |= 1L << q.active(a);
    r.set.push_back(mask);
    if (mask) ++r.active_samples;
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}
std::size_t first_difference(const std::vector<long>& a, const std::vector<long>& b) {
  std::size_t k = 0;
  while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
  return k;
}

// ---- 3: the constrained DOB-MPC -------------------------------------------------------------
void constrained_dob_mpc() {
  const auto dmc_d = [](const auto& loop) -> const auto& { return loop.controller().baseline(); };
  const auto dmc_f = [](const auto& b) -> const auto& { return b.inner().controller().baseline(); };
  const FRun d = run_fopdt(fopdt_dob_mpc_loop<double>(), dmc_d, 0.0);
  const FRun f = run_fopdt(dobc::double_boundary(fopdt_dob_mpc_loop<float>()), dmc_f, 0.0);
  double ymax = 0.0;
  for (double v : d.y) ymax = std::max(ymax, std::abs(v));
  const FRun nz = run_fopdt(fopdt_dob_mpc_loop<double>(), dmc_d, eps_f * ymax / std::sqrt(12.0));
  CHECK(d.ok && f.ok && nz.ok);
  const std::size_t kf = first_difference(f.set, d.set), kn = first_difference(nz.set, d.set);
  const std::size_t n = std::min(kf, kn);
  long active_in_segment = 0;
  for (std::size_t k = 0; k < n; ++k) active_in_segment += d.set[k] ? 1 : 0;
  const double ey = seg_diff(f.y, d.y, n, d.y), eu = seg_diff(f.u, d.u, n, d.u);
  const double dy = seg_diff(nz.y, d.y, n, d.y), du = seg_diff(nz.u, d.u, n, d.u);
  std::printf("constrained DOB-MPC (FOPDT, |u| <= 1.5, |du| <= 0.1), float vs double: active sets agree on %zu of "
              "%zu samples (noisy double: %zu), %ld of them with active rows (double run: %ld); relative max "
              "error y %.3g, u %.3g; dev (rounding-size noise) y %.3g, u %.3g: %.2f dev, %.2f dev\n",
              kf, d.set.size(), kn, active_in_segment, d.active_samples, ey, eu, dy, du, ey / dy, eu / du);
  CHECK(kf == d.set.size());  // no switch at another sample in float
  CHECK(active_in_segment >= 10);
  CHECK(ey > 0.0 && eu > 0.0);  // the float loop is a float loop
  CHECK_LT(ey, 6.0 * dy);
  CHECK_LT(eu, 6.0 * du);
  for (double u : f.u) CHECK(std::abs(u) <= 1.5 + 1e-6);
  CHECK(std::abs(f.y.back() - 1.0) < 1e-5);  // offset-free in float
}

// ---- 2: contract and allocations --------------------------------------------------------------
void contract() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<V1<float>> ys;
  for (int k = 0; k < 40; ++k) ys.push_back(V1<float>(0.8f * (1.0f - std::exp(-0.1f * k)) + 0.05f * std::sin(0.7f * k)));
  {
    auto dmc = fopdt_dmc<float>(constrained_settings());
    static_assert(std::is_same<decltype(dmc)::Input, V1<float>>::value, "the float Dmc");
    dobc_test::check_bad_sample_skipped("Dmc<1, 1, float> constrained, NaN", dmc, V1<float>::Zero(), fTs, ys,
                                        V1<float>(1.0f), 12, V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Dmc<1, 1, float> constrained, FLT_MAX", dmc, V1<float>::Zero(), fTs, ys,
                                        V1<float>(1.0f), 12, V1<float>(FLT_MAX), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Dmc<1, 1, float> constrained", dmc, V1<float>::Zero(), fTs, ys, V1<float>(1.0f), 20);
    dobc::DmcSettings so = constrained_settings();
    so.y_max = V1<double>(0.9);
    auto dmc_y = fopdt_dmc<float>(so);
    dobc_test::check_bad_sample_skipped("Dmc<1, 1, float> output bound, NaN", dmc_y, V1<float>::Zero(), fTs, ys,
                                        V1<float>(1.0f), 12, V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Dmc<1, 1, float> output bound", dmc_y, V1<float>::Zero(), fTs, ys, V1<float>(1.0f),
                                  20);
    dobc::DmcSettings sf;
    sf.P = 15;
    sf.M = 2;
    sf.fold_gain = true;
    auto dmc_fold = fopdt_dmc<float>(sf);
    CHECK(dmc_fold.folded());
    dobc_test::check_bad_sample_skipped("Dmc<1, 1, float> folded, NaN", dmc_fold, V1<float>::Zero(), fTs, ys,
                                        V1<float>(1.0f), 12, V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Dmc<1, 1, float> folded", dmc_fold, V1<float>::Zero(), fTs, ys, V1<float>(1.0f),
                                  20);
    // the folded move equals the unfolded one to float rounding (the same design, sums taken in
    // another order), and the unconstrained float move the double one
    dobc::DmcSettings su = sf;
    su.fold_gain = false;
    auto a = fopdt_dmc<float>(su);
    auto b = fopdt_dmc<float>(sf);
    auto c = fopdt_dmc<double>(su);
    a.start(0.0, V1<float>::Zero());
    b.start(0.0, V1<float>::Zero());
    c.start(0.0, V1<double>::Zero());
    V1<float> ua = V1<float>::Zero(), ub = ua;
    V1<double> uc = V1<double>::Zero();
    double e_fold = 0.0, e_dbl = 0.0, umax = 0.0;
    for (std::size_t k = 0; k < ys.size(); ++k) {
      const double dt = k ? fTs : 0.0;
      const V1<double> ua_applied = ua.cast<double>();  // the same applied inputs for both
      ua = a.update(k * fTs, dt, ys[k], V1<float>(1.0f), ua);
      ub = b.update(k * fTs, dt, ys[k], V1<float>(1.0f), ub);
      uc = c.update(k * fTs, dt, ys[k].cast<double>(), V1<double>(1.0), ua_applied);
      e_fold = std::max(e_fold, double(std::abs(ua(0) - ub(0))));
      e_dbl = std::max(e_dbl, std::abs(double(ua(0)) - uc(0)));
      umax = std::max(umax, std::abs(uc(0)));
    }
    std::printf("Dmc<1, 1, float> unconstrained: folded vs unfolded %.3g, float vs double (same applied inputs) %.3g "
                "relative\n",
                e_fold / umax, e_dbl / umax);
    // bound: the move K (R - Y_f) sums P + (N - 1) terms of size |K| (|r| + |y| + |F| |dU|): a
    // few ulp of u per sample; 100 eps_f of max |u| over 40 samples
    CHECK_LT(e_fold / umax, 100.0 * eps_f);
    CHECK_LT(e_dbl / umax, 100.0 * eps_f);
    // 0 allocations per update, the constrained path (QP iterations) included
    auto q = fopdt_dmc<float>(constrained_settings());
    q.start(0.0, V1<float>::Zero());
    V1<float> u = V1<float>::Zero();
    float y = 0.0f;
    long active = 0, allocs = 0;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 200; ++k) {
        u = q.update(k * fTs, k ? fTs : 0.0, V1<float>(y), V1<float>((k / 20) % 2 ? -1.0f : 1.0f), u);
        y += 0.1f * (2.0f * u(0) - y);
        active += q.qp()->active_count() > 0 ? 1 : 0;
      }
      allocs = guard.count();
    }
    CHECK(allocs == 0);
    CHECK(active >= 20 && q.rejected_samples() == 0 && q.holds() == 0 && q.fallbacks() == 0);
    std::printf("Dmc<1, 1, float> constrained: %ld of 200 samples with active rows, %ld allocations\n", active,
                allocs);
  }
  // the float Chapter 10 cascade (Decimated, OnChannel, Dobc, Dmc, FrequencyDob, PI in float)
  {
    const ch10::Setup su;
    auto loop = ch10::make_dob_mpc_loop<float>(su);
    auto c = loop.controller();
    using C = decltype(c);
    static_assert(std::is_same<C::Input, V1<float>>::value && std::is_same<C::Measurement, V2<float>>::value,
                  "the float cascade");
    using Dec = std::decay_t<decltype(c.outer())>;
    using Onc = std::decay_t<decltype(c.outer().inner())>;
    static_assert(std::is_same<Dec::Scalar, float>::value, "Decimated in float");
    static_assert(std::is_same<Onc::Scalar, float>::value, "OnChannel in float");
    static_assert(std::is_same<std::decay_t<decltype(c.outer().inner().inner().baseline())>::Scalar, float>::value,
                  "Dmc in float");
    const double Ts = su.Ts_inner();
    c.check_sample_time(Ts);
    std::vector<V2<float>> y2;
    for (int k = 0; k < 60; ++k)
      y2.push_back(V2<float>(200.0f + 3.0f * std::sin(0.1f * k), 327.0f + 0.5f * std::cos(0.05f * k)));
    dobc_test::check_bad_sample_skipped("Chapter 10 DOB-MPC cascade<float>, NaN level", c, V1<float>(200.0f), Ts, y2,
                                        V1<float>(327.0f), 20, V2<float>(200.0f, nan),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Chapter 10 DOB-MPC cascade<float>, NaN flow (a PI sample)", c,
                                        V1<float>(200.0f), Ts, y2, V1<float>(327.0f), 23, V2<float>(nan, 327.0f),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Chapter 10 DOB-MPC cascade<float>", c, V1<float>(200.0f), Ts, y2, V1<float>(327.0f),
                                  40);
    loop.start(0.0, V1<float>(200.0f), Ts);
    long allocs = 0;
    float sink = 0.0f;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 600; ++k) sink += loop.update(k * Ts, y2[static_cast<std::size_t>(k % 60)], V1<float>(330.0f))(0);
      allocs = guard.count();
    }
    CHECK(std::isfinite(sink) && loop.rejected_samples() == 0);
    CHECK(allocs == 0);
  }
}

// ---- 4: the Chapter 10 loops ------------------------------------------------------------------
void chapter10() {
  const ch10::Setup su;
  const ch10::Plant nominal;
  for (int scen = 0; scen < 2; ++scen) {
    const bool exp = scen == 1;
    const auto run = [&](auto loop, const Eigen::Vector2d& sigma) {
      return exp ? ch10::run_experiment(su, std::move(loop), sigma, 11)
                 : ch10::run_simulation(su, std::move(loop), sigma, 11);
    };
    const ch10::Run d = run(ch10::make_dob_mpc_loop(su), Eigen::Vector2d::Zero());
    const ch10::Run f = run(dobc::double_boundary(ch10::make_dob_mpc_loop<float>(su)), Eigen::Vector2d::Zero());
    double qmax = 0.0, hmax = 0.0;
    for (std::size_t k = 0; k < d.t.size(); ++k) qmax = std::max(qmax, std::abs(d.flow[k])), hmax = std::max(hmax, std::abs(d.level[k]));
    const ch10::Run nz = run(ch10::make_dob_mpc_loop(su), Eigen::Vector2d(qmax, hmax) * (eps_f / std::sqrt(12.0)));
    const double eh = rel_diff(f.level, d.level), eq = rel_diff(f.flow, d.flow), ev = rel_diff(f.valve, d.valve);
    const double dh = rel_diff(nz.level, d.level), dq = rel_diff(nz.flow, d.flow), dv = rel_diff(nz.valve, d.valve);
    std::printf("Chapter 10 DOB-MPC (%s), float vs double, relative max error: level %.3g, flow %.3g, valve %.3g; "
                "dev: %.3g, %.3g, %.3g (%.2f, %.2f, %.2f dev)\n",
                exp ? "Figs. 10.7-10.8, set-point step" : "Figs. 10.5-10.6, inflow +80 L/h", eh, eq, ev, dh, dq, dv,
                eh / dh, eq / dq, ev / dv);
    CHECK(f.t.size() == d.t.size());
    CHECK(eh > 0.0 && ev > 0.0);
    CHECK_LT(eh, 6.0 * dh);
    CHECK_LT(eq, 6.0 * dq);
    CHECK_LT(ev, 6.0 * dv);
    for (double v : f.valve) CHECK(v >= su.v_min && v <= su.v_max);
    if (!exp) {
      const auto rd = ch10::rejection_metrics(f, nominal.p.h0, su.t_qd);
      std::printf("  float DOB-MPC: final error %.2e mm, flow %.4f L/h (q0 - Qd = %.4f)\n", rd.final_error,
                  f.flow.back(), nominal.p.q0 - su.qd);
      // offset-free as in double (test_ch10: 1e-3), the flow to the float loop's resolution
      CHECK(std::abs(rd.final_error) < 1e-3);
      CHECK_NEAR(f.flow.back(), nominal.p.q0 - su.qd, 6.0 * dq * qmax);
    }
  }
  // the baseline DMC loop (Decimated<OnChannel<Dmc<1, 1, float>>>), Figs. 10.5-10.6
  {
    const ch10::Run d = ch10::run_simulation(su, ch10::make_mpc_loop(su));
    const ch10::Run f = ch10::run_simulation(su, dobc::double_boundary(ch10::make_mpc_loop<float>(su)));
    double qmax = 0.0, hmax = 0.0;
    for (std::size_t k = 0; k < d.t.size(); ++k) qmax = std::max(qmax, std::abs(d.flow[k])), hmax = std::max(hmax, std::abs(d.level[k]));
    const ch10::Run nz = ch10::run_simulation(su, ch10::make_mpc_loop(su), Eigen::Vector2d(qmax, hmax) * (eps_f / std::sqrt(12.0)), 11);
    const double eh = rel_diff(f.level, d.level), ev = rel_diff(f.valve, d.valve);
    const double dh = rel_diff(nz.level, d.level), dv = rel_diff(nz.valve, d.valve);
    std::printf("Chapter 10 DMC (Figs. 10.5-10.6), float vs double: level %.3g, valve %.3g; dev %.3g, %.3g (%.2f, %.2f dev)\n",
                eh, ev, dh, dv, eh / dh, ev / dv);
    CHECK_LT(eh, 6.0 * dh);
    CHECK_LT(ev, 6.0 * dv);
  }
}

}  // namespace

int main() {
  qp_float_vs_double();
  contract();
  constrained_dob_mpc();
  chapter10();
  return dobc_test::report("test_float_mpc");
}
