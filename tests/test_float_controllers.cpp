// Float run-time path, the controllers of the second slice (issue 29): the Chapter 13 PMSM
// cascade (controllers/pmsm.hpp: make_speed_esoc<float>, make_current_esoc<float>), the
// integral controller IntegralControlOf<float> (its PI), Clamped and InputCopies in float,
// StateFeedbackIntegral<..., float> and StateFeedbackOutputReference<..., float>
// (docs/precision.md).
//  1. The Chapter 13 loops (Figs. 13.4-13.6: 1000 rpm, load step TL = 2 N m at 0.1 s, 0..0.15 s,
//     current loop 20 kHz, speed loop 10 kHz), each run in double and in float (the float loop
//     behind dobc::DoubleBoundary in the same double simulator): speed, q current, iq*, uq and
//     the speed ESO's disturbance estimate z2 of the float loop within the stated tolerance of
//     the double loop, and the speed back at the reference after the load (the ESO removes the
//     offset) in float as in double.
//  2. The float controllers pass the controller contract (tests/support/controller_contract.hpp:
//     a rejected sample leaves every state as it was, save/restore bit for bit) and the float
//     PMSM loop allocates nothing per sample.
//  3. StateFeedbackIntegral / StateFeedbackOutputReference in float agree with double on the
//     same input sequence to float resolution.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

#include "dobc/controllers/adapters.hpp"
#include "dobc/controllers/pmsm.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/plants/pmsm.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

template <class S>
using V1 = Eigen::Matrix<S, 1, 1>;
template <class S>
using V2 = Eigen::Matrix<S, 2, 1>;
template <class S>
using V3 = Eigen::Matrix<S, 3, 1>;

using dobc_test::rel_diff;

struct PmsmRun {
  std::vector<double> w, iq, iq_ref, uq, z2;
  bool ok = false;
};
template <class LoopT>
PmsmRun run_pmsm(const dobc::plants::Pmsm& m, LoopT loop, double rpm, double TL, double t_load, double T,
                 double Ts) {
  auto sim = dobc::sim::simulate(m, std::move(loop), dobc::signals::step(t_load, TL),
                                 dobc::signals::constant(dobc::plants::rpm_to_rad_s(rpm)));
  PmsmRun r;
  const auto res = sim.run_sampled(0.0, T, Ts, 1, Eigen::Vector3d::Zero(), [&](const auto& s) {
    const auto& c = s.loop->controller();
    r.w.push_back(dobc::plants::rad_s_to_rpm(s.x(2)));
    r.iq.push_back(s.x(1));
    r.uq.push_back(s.u(1));
    r.iq_ref.push_back(static_cast<double>(dobc::iq_reference(c)));
    r.z2.push_back(static_cast<double>(dobc::speed_observer(c).state()(1)));
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}

// The rounding model of a float ESO (docs/precision.md, as the GESO's in
// tests/test_float_observers.cpp): per sample the float loop rounds the measurement at the
// boundary (|dy| <= eps_f ymax / 2), its command (|du| <= eps_f umax / 2) and each of the ESO's
// estimates once (|dz_i| <= eps_f zmax_i / 2), independent errors of variance
// (eps_f size)^2 / 12 that the ESO carries on by its own (linear) response. The estimate row
// r's error then has the standard deviation eps_f sigma, sigma^2 = sum_j (h^y_j ymax)^2 / 12 +
// sum_j (h^u_j umax)^2 / 12 + sum_i sum_j (h^i_j zmax_i)^2 / 12, h^y (h^u) the response of z_r
// to a unit measurement (input) error at one sample, h^i its response to a unit error of z_i
// (stepped on the double ESO). Returned: sigma (absolute, in units of eps_f).
template <class Eso>
double eso_rounding_sigma(const Eso& eso0, double Ts, double ymax, double umax, const Eigen::VectorXd& zmax,
                          int r) {
  double s2 = 0.0;
  const int n = static_cast<int>(zmax.size());
  for (int src = -2; src < n; ++src) {
    Eso e = eso0;
    e.initialize(V1<double>::Zero(), 0.0);
    if (src >= 0) e.set_state(0.0, Eigen::VectorXd::Unit(n, src), V1<double>::Zero());
    const double size = src == -2 ? umax : src == -1 ? ymax : zmax(src);
    if (src >= 0) s2 += std::pow(size, 2) * (src == r ? 1.0 : 0.0) / 12.0;
    for (int k = 1; k < 200000; ++k) {
      const double y = (src == -1 && k == 1) ? 1.0 : 0.0, u = (src == -2 && k == 1) ? 1.0 : 0.0;
      e.step(Ts, V1<double>(u), V1<double>(y));
      const double h = e.state()(r);
      s2 += std::pow(h * size, 2) / 12.0;
      if (k > 1000 && std::abs(h) < 1e-12) break;
    }
  }
  return std::sqrt(s2);
}

}  // namespace

int main() {
  // ---- 1: the Chapter 13 loops in float ------------------------------------------------------
  const dobc::plants::Pmsm motor{dobc::plants::PmsmParams{}};
  const dobc::PmsmEsocGains g;  // FOUND k, p, kq, pq; PROPOSED PIs and rates
  const double rpm = 1000.0, TL = 2.0, t_load = 0.1, T = 0.15;
  for (int method = 0; method < 2; ++method) {
    const bool current = method == 1;
    const PmsmRun d = current ? run_pmsm(motor, dobc::make_current_esoc(motor, g), rpm, TL, t_load, T, g.Ts)
                              : run_pmsm(motor, dobc::make_speed_esoc(motor, g), rpm, TL, t_load, T, g.Ts);
    const PmsmRun f =
        current ? run_pmsm(motor, dobc::double_boundary(dobc::make_current_esoc<float>(motor, g)), rpm, TL, t_load,
                           T, g.Ts)
                : run_pmsm(motor, dobc::double_boundary(dobc::make_speed_esoc<float>(motor, g)), rpm, TL, t_load, T,
                           g.Ts);
    const char* name = current ? "Chapter 13 current ESOC" : "Chapter 13 speed ESOC";
    CHECK(d.ok && f.ok);
    const double ew = rel_diff(f.w, d.w), eiq = rel_diff(f.iq, d.iq), eref = rel_diff(f.iq_ref, d.iq_ref),
                 euq = rel_diff(f.uq, d.uq), ez = rel_diff(f.z2, d.z2);
    std::printf("%s, 1000 rpm, TL = 2 N m: float vs double, relative max error: w %.3g, iq %.3g, iq* %.3g, "
                "uq %.3g, z2 %.3g\n",
                name, ew, eiq, eref, euq, ez);
    std::printf("  w(T): double %.6f rpm, float %.6f rpm\n", d.w.back(), f.w.back());
    // The derived tolerances (docs/precision.md) of the speed ESO's z2 and of the speed law's
    // iq* = k (w* - w) - z2 / b: 6 standard deviations of the rounding model
    // (eso_rounding_sigma) on the sizes of this run, and for iq* the law's float evaluation
    // (6 eps_f times its terms k (|w*| + |w|) + |z2| / b).
    const double Ts_w = g.Ts * g.speed_divider, b = motor.b();
    const auto eso = dobc::LinearEso<1>::bandwidth(g.p, b, Ts_w);
    double wmax = 0.0, z1max = 0.0, z2max = 0.0, refmax = 0.0, lawterms = 0.0;
    const double wref = dobc::plants::rpm_to_rad_s(rpm);
    for (std::size_t k = 0; k < d.w.size(); ++k) {
      const double w = dobc::plants::rpm_to_rad_s(d.w[k]);
      wmax = std::max(wmax, std::abs(w));
      z2max = std::max(z2max, std::abs(d.z2[k]));
      refmax = std::max(refmax, std::abs(d.iq_ref[k]));
      lawterms = std::max(lawterms, g.k * (wref + std::abs(w)) + std::abs(d.z2[k]) / b);
    }
    z1max = wmax;
    const double sigma_z2 = eso_rounding_sigma(eso, Ts_w, wmax, refmax, Eigen::Vector2d(z1max, z2max), 1);
    const double tol_z2 = 6.0 * FLT_EPSILON * sigma_z2 / z2max;
    const double tol_ref = (6.0 * FLT_EPSILON * sigma_z2 / b + 6.0 * FLT_EPSILON * lawterms) / refmax;
    std::printf("  derived: z2 sigma %.4g eps_f (tolerance %.3g, measured %.3g sigma), iq* tolerance %.3g "
                "(measured %.3g of it)\n",
                sigma_z2, tol_z2, ez * z2max / (FLT_EPSILON * sigma_z2), tol_ref, eref / tol_ref);
    CHECK_LT(ez, tol_z2);
    CHECK_LT(eref, tol_ref);
    // the plant's states and the current loop's command: bounds of about 3-5x the measured (speed
    // ESOC / current ESOC: w 7.5e-8 / 6.1e-8, iq 5.5e-7 / 6.8e-7, uq 7.7e-7 / 1.3e-6), not
    // derived (docs/precision.md)
    CHECK_LT(ew, 3e-7);
    CHECK_LT(eiq, 3e-6);
    CHECK_LT(euq, 5e-6);
    // the book's result in float: the speed is back at 1000 rpm 50 ms after the load
    CHECK(std::abs(f.w.back() - rpm) < 0.5);
    CHECK(std::abs(f.w.back() - d.w.back()) < 0.01);
  }

  // ---- 2: contract and allocations ----------------------------------------------------------
  {
    const double Ts = g.Ts;
    std::vector<V3<float>> ys;
    for (int k = 0; k < 40; ++k)
      ys.push_back(V3<float>(0.01f * std::sin(0.3f * k), 1.0f + 0.1f * std::cos(0.2f * k), 50.0f + 0.5f * k));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto cc = dobc::make_current_esoc<float>(motor, g).controller();
    cc.check_sample_time(Ts);  // (what Loop::start does: the decimated speed loop's base rate)
    dobc_test::check_bad_sample_skipped("PmsmCurrentEsoc<float> cascade, NaN", cc, V2<float>::Zero(), Ts, ys, 100.0f,
                                        11, V3<float>(0.0f, nan, 50.0f), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("PmsmCurrentEsoc<float> cascade, FLT_MAX", cc, V2<float>::Zero(), Ts, ys,
                                        100.0f, 11, V3<float>(0.0f, FLT_MAX, 50.0f),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("PmsmCurrentEsoc<float> cascade", cc, V2<float>::Zero(), Ts, ys, 100.0f, 20);
    auto cs = dobc::make_speed_esoc<float>(motor, g).controller();
    cs.check_sample_time(Ts);
    dobc_test::check_bad_sample_skipped("PmsmSpeedEsoc<float> cascade, NaN", cs, V2<float>::Zero(), Ts, ys, 100.0f,
                                        10, V3<float>(nan, 0.0f, 50.0f), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("PmsmSpeedEsoc<float> cascade, FLT_MAX speed", cs, V2<float>::Zero(), Ts, ys,
                                        100.0f, 10, V3<float>(0.0f, 0.0f, FLT_MAX),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("PmsmSpeedEsoc<float> cascade", cs, V2<float>::Zero(), Ts, ys, 100.0f, 20);
    // the PI alone (IntegralControlOf<float>, the anti-windup form of the PMSM current loops)
    std::vector<V1<float>> y1;
    for (int k = 0; k < 40; ++k) y1.push_back(V1<float>(0.5f + 0.1f * std::sin(0.3f * k)));
    dobc::IntegralControlOf<float> pi(3000.0, 15.0, 0.0, 1.0 / 15.0);
    dobc_test::check_bad_sample_skipped("IntegralControlOf<float> NaN", pi, V1<float>::Zero(), Ts, y1, 1.0f, 10,
                                        V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("IntegralControlOf<float>", pi, V1<float>::Zero(), Ts, y1, 1.0f, 20);
    // Clamped and InputCopies in float
    auto cl = dobc::clamped(pi, -0.25, 0.25);
    static_assert(std::is_same<decltype(cl)::Input, V1<float>>::value, "Clamped keeps the scalar");
    dobc_test::check_bad_sample_skipped("Clamped<IntegralControlOf<float>> NaN", cl, V1<float>::Zero(), Ts, y1, 1.0f,
                                        10, V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    auto ic = dobc::input_copies<0, 0>(pi);
    static_assert(std::is_same<decltype(ic)::Input, V2<float>>::value, "InputCopies keeps the scalar");
    dobc_test::check_save_restore("InputCopies<IntegralControlOf<float>>", ic, V2<float>::Zero(), Ts, y1, 1.0f, 20);

    auto loop = dobc::make_current_esoc<float>(motor, g);
    loop.start(0.0);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int k = 0; k < 4000; ++k)
        sink += loop.update(k * Ts, ys[static_cast<std::size_t>(k % 40)], 100.0f)(1);
      allocs = guard.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(allocs == 0);
  }

  // ---- 3: StateFeedbackIntegral / StateFeedbackOutputReference in float vs double ----------
  {
    const Eigen::RowVector2d Kx(-4.0, -2.5);
    const Eigen::Matrix<double, 1, 1> Ki(-3.0);
    const Eigen::RowVector2d Ci(1.0, 0.0);
    auto sd = dobc::state_feedback_integral(Kx, Ki, Ci);
    auto sf = dobc::state_feedback_integral<float>(Kx, Ki, Ci);
    static_assert(std::is_same<decltype(sf)::Input, V1<float>>::value, "the float controller");
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -2.0, -3.0;
    auto od = dobc::state_feedback_output_reference(A, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(1.0, 0.0), Kx);
    auto of = dobc::state_feedback_output_reference<float>(A, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(1.0, 0.0),
                                                           Kx);
    const double Ts = 1e-3;
    sd.start(0.0, V1<double>::Zero());
    sf.start(0.0, V1<float>::Zero());
    double e_i = 0.0, m_i = 0.0, e_o = 0.0, m_o = 0.0;
    for (int k = 0; k < 5000; ++k) {
      const double t = k * Ts;
      const V2<double> x(std::sin(t), std::cos(2.0 * t));
      const V2<double> r(0.5, 0.0);
      const V2<float> xf = x.cast<float>(), rf = r.cast<float>();
      const double ui = sd.update(t, k == 0 ? 0.0 : Ts, x, r, V1<double>::Zero())(0);
      const double uif = sf.update(t, k == 0 ? 0.0 : Ts, xf, rf, V1<float>::Zero())(0);
      e_i = std::max(e_i, std::abs(uif - ui));
      m_i = std::max(m_i, std::abs(ui));
      const double uo = od.update(t, Ts, x, V1<double>(0.5), V1<double>::Zero())(0);
      const double uof = of.update(t, Ts, xf, V1<float>(0.5f), V1<float>::Zero())(0);
      e_o = std::max(e_o, std::abs(uof - uo));
      m_o = std::max(m_o, std::abs(uo));
    }
    std::printf("StateFeedbackIntegral float vs double: %.3g relative; StateFeedbackOutputReference: %.3g\n",
                e_i / m_i, e_o / m_o);
    // (inputs rounded to float: 6e-8 relative; the integral over 5000 samples sums as many
    // roundings of its increments)
    CHECK_LT(e_i / m_i, 2e-6);
    CHECK_LT(e_o / m_o, 3e-7);
    std::vector<V2<float>> xs;
    for (int k = 0; k < 40; ++k) xs.push_back(V2<float>(0.1f * std::sin(0.2f * k), 0.02f * std::cos(0.2f * k)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    dobc_test::check_bad_sample_skipped("StateFeedbackIntegral<1, 2, 1, float> NaN", sf, V1<float>::Zero(), Ts, xs,
                                        V2<float>::Zero().eval(), 10, V2<float>(nan, 0.0f),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("StateFeedbackIntegral<1, 2, 1, float>", sf, V1<float>::Zero(), Ts, xs,
                                  V2<float>::Zero().eval(), 20);
    dobc_test::check_bad_sample_skipped("StateFeedbackOutputReference<1, 2, 1, float> NaN", of, V1<float>::Zero(), Ts,
                                        xs, V1<float>(0.5f), 10, V2<float>(nan, 0.0f),
                                        dobc::StepStatus::rejected_nonfinite);
  }
  {  // siso_law<float>: a float pure law for a float loop, the contract as for the double one
    auto lf = dobc::siso_law<float>([](double, float y, float r) { return 2.0f * (r - y); });
    using L = decltype(lf);
    static_assert(std::is_same<L::Input, Eigen::Matrix<float, 1, 1>>::value &&
                      std::is_same<L::Measurement, Eigen::Matrix<float, 1, 1>>::value &&
                      std::is_same<L::Reference, float>::value,
                  "siso_law<float> is a float law");
    auto ld = dobc::siso_law([](double, double y, double) { return -y; });
    static_assert(std::is_same<decltype(ld)::Reference, double>::value, "siso_law() stays double");
    lf.start(0.0, Eigen::Matrix<float, 1, 1>::Zero());
    const float u = lf.update(0.0, 0.0, Eigen::Matrix<float, 1, 1>(0.25f), 1.0f,
                              Eigen::Matrix<float, 1, 1>::Zero())(0);
    CHECK(u == 1.5f);  // 2 (1 - 0.25), exact in float
    std::vector<Eigen::Matrix<float, 1, 1>> ys;
    for (int k = 0; k < 20; ++k) ys.push_back(Eigen::Matrix<float, 1, 1>(0.05f * k));
    dobc_test::check_bad_sample_skipped("siso_law<float>, NaN", lf, Eigen::Matrix<float, 1, 1>::Zero(), 1e-3,
                                        ys, 1.0f, 7,
                                        Eigen::Matrix<float, 1, 1>(std::numeric_limits<float>::quiet_NaN()),
                                        dobc::StepStatus::rejected_nonfinite);
  }

  return dobc_test::report("test_float_controllers");
}
