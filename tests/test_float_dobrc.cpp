// Float run-time path, the Chapter 15 linear DOBRC (issue 29, third slice; docs/precision.md):
// make_linear_dobrc<4, 2, 2, float> (LinearDo<4, 2, 4, float> with LinearDoHold::zoh_model,
// OutputDo<4, 2, 2, float>, StateFeedbackOutputReference<2, 6, 2, float>; the design in double).
//  1. The Chapter 15 loop (examples/scenarios/ch15.hpp: the BTT missile at the FITTED nominal
//     point, LQR of (15.15), L = 20 I4, Ts = 1 ms, the side-overload command at 1 s and the
//     PROPOSED disturbance steps at 2 s, 4 s, |delta| <= 21 deg) in double and in float (the
//     float loop behind dobc::DoubleBoundary in the same double simulator): the float
//     trajectory within the derived tolerance of the double one (below), and the outputs at
//     the command at 4 s (Theorem 15.1: no offset) in float as in double.
//  2. The derived tolerances: the state DO's d_hat_lx is read off the sampled model,
//     d_k = G_d^+ (x_k - A_d x_{k-1} - G_u u_{k-1}) (G_d^+ ~ 1/Ts) and filtered by Phi = e^{-L Ts}:
//     the measured x rounded to float at the boundary (|dx| <= eps_f |x| / 2, independent per
//     sample) reaches d_hat through the observer's impulse response h_j (computed here on the
//     double observer), the float recursion's own rounding (|.| <= eps_f |d_hat| / 2 per sample)
//     through Phi^j. The standard deviation is eps_f sigma, sigma^2 = sum_j sum_i
//     (h_j,i xmax_i)^2 / 12 + sum_j (phi^j d_hat_max)^2 / 12; the tolerance is 6 eps_f sigma.
//     The output estimate d_hat_ly = y - C x - D u cancels terms of the size of y: its
//     tolerance is 6 eps_f times max(|y| + |C||x| + |D||u|) / max |d_hat_ly|.
//  3. The float controller passes the controller contract (a NaN / FLT_MAX sample leaves every
//     state as it was, save/restore bit for bit) and Loop::update allocates nothing.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "../examples/scenarios/ch15.hpp"
#include "dobc/controllers/linear_dobrc.hpp"
#include "dobc/loop/loop.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

using V2f = Eigen::Matrix<float, 2, 1>;
using V6f = Eigen::Matrix<float, 6, 1>;
using V6 = Eigen::Matrix<double, 6, 1>;

// One run: per sample the outputs y (2), applied u (2), measured x (4), the estimate (6).
struct Run {
  std::vector<Eigen::Matrix<double, 14, 1>> s;
  bool ok = false;
};

template <class LoopT>
Run run(const ch15::Setup& su, LoopT loop, double T) {
  const dobc::plants::BttMissile plant = ch15::plant_for(su, ch15::Case::external);
  auto sim = dobc::sim::simulate(plant, std::move(loop), ch15::disturbance(su, true), ch15::reference(su),
                                 dobc::plants::BttSensor{plant});
  Run out;
  out.s.reserve(static_cast<std::size_t>(T / su.Ts) + 2);
  const auto res = sim.run_sampled(0.0, T, su.Ts, su.substeps, Eigen::Vector4d::Zero(), [&](const auto& smp) {
    Eigen::Matrix<double, 14, 1> v;
    v << smp.y(0), smp.y(1), smp.u(0), smp.u(1), smp.x, smp.loop->controller().disturbance_estimate().template cast<double>();
    out.s.push_back(v);
  });
  out.ok = res.ok() && res.rejected_samples == 0;
  return out;
}

// max over samples and over the rows [r0, r0 + n) of |a - b|, and of |b|
double rel_diff(const Run& a, const Run& b, int r0, int n) {
  double e = 0.0, m = 0.0;
  for (std::size_t k = 0; k < a.s.size() && k < b.s.size(); ++k) {
    e = std::max(e, (a.s[k].segment(r0, n) - b.s[k].segment(r0, n)).cwiseAbs().maxCoeff());
    m = std::max(m, b.s[k].segment(r0, n).cwiseAbs().maxCoeff());
  }
  return (a.s.size() == b.s.size() && m > 0.0) ? e / m : std::numeric_limits<double>::infinity();
}

double col_max(const Run& r, int row) {
  double m = 0.0;
  for (const auto& v : r.s) m = std::max(m, std::abs(v(row)));
  return m;
}

}  // namespace

int main() {
  const ch15::Setup su;
  const dobc::LinearDobrcGains g = ch15::design_gains();
  const dobc::plants::BttLinearModel m = dobc::plants::btt_linear_model(su.nominal);
  const Eigen::Matrix4d L = su.L * Eigen::Matrix4d::Identity();
  const double T = ch15::duration(ch15::Case::external);
  auto make_float = [&] {
    return dobc::make_linear_dobrc<4, 2, 2, float>(m.A, m.Bu, m.C, m.Du, g, L, su.Ts);
  };
  auto float_limits = [&] {
    const float um = static_cast<float>(su.umax);
    return dobc::saturation(V2f(-um, -um), V2f(um, um));
  };
  static_assert(std::is_same<dobc::LinearDobrc<4, 2, 2, float>::Input, V2f>::value, "the float DOBRC");
  static_assert(std::is_same<dobc::LinearDobrc<4, 2, 2>, ch15::Dobrc>::value, "double by default");

  // ---- 1 + 2: the Chapter 15 loop in float ---------------------------------------------------
  {
    const Run d = run(su, dobc::make_loop(ch15::make_dobrc(su, g), ch15::limits(su)), T);
    const Run f = run(su, dobc::double_boundary(dobc::make_loop(make_float(), float_limits())), T);
    CHECK(d.ok && f.ok);
    CHECK(d.s.size() == f.s.size());
    const double ey = rel_diff(f, d, 0, 2), eu = rel_diff(f, d, 2, 2), ex = rel_diff(f, d, 4, 4),
                 edx = rel_diff(f, d, 8, 4), edy = rel_diff(f, d, 12, 2);

    // sigma of the state DO's d_hat_lx (file comment), per estimate row r
    dobc::LinearDo<4, 2, 4> obs(m.A, m.Bu, Eigen::Matrix4d::Identity(), L, su.Ts, dobc::LinearDoHold::zoh_model);
    Eigen::Vector4d xmax;
    for (int i = 0; i < 4; ++i) xmax(i) = col_max(d, 4 + i);
    Eigen::Vector4d s2 = Eigen::Vector4d::Zero();
    for (int i = 0; i < 4; ++i) {  // the response of d_hat to a unit error in x_i at one sample
      dobc::LinearDo<4, 2, 4> o = obs;
      o.initialize(Eigen::Vector4d::Zero());
      for (int k = 1; k < 2000; ++k) {
        const Eigen::Vector4d x = k == 1 ? Eigen::Vector4d(Eigen::Vector4d::Unit(i)) : Eigen::Vector4d(Eigen::Vector4d::Zero());
        o.step(su.Ts, Eigen::Vector2d::Zero(), x);
        s2 += (o.disturbance_estimate() * xmax(i)).cwiseAbs2() / 12.0;
      }
    }
    const double phi = std::exp(-su.L * su.Ts);  // Phi = e^{-L Ts} I (B_d = I, L = l I)
    double sigma_dx = 0.0, dmax_x = 0.0;
    for (int r = 0; r < 4; ++r) {
      const double dm = col_max(d, 8 + r);
      dmax_x = std::max(dmax_x, dm);
      sigma_dx = std::max(sigma_dx, std::sqrt(s2(r) + dm * dm / (12.0 * (1.0 - phi * phi))));
    }
    // the output estimate's cancelling terms
    double terms = 0.0;
    for (const auto& v : d.s)
      terms = std::max(terms, (v.head<2>().cwiseAbs() + m.C.cwiseAbs() * v.segment<4>(4).cwiseAbs() +
                               m.Du.cwiseAbs() * v.segment<2>(2).cwiseAbs())
                                  .maxCoeff());
    const double kappa_dx = sigma_dx / dmax_x;
    const double kappa_dy = terms / std::max(col_max(d, 12), col_max(d, 13));
    const double tol_dx = 6.0 * FLT_EPSILON * kappa_dx, tol_dy = 6.0 * FLT_EPSILON * kappa_dy;
    std::printf("Chapter 15 DOBRC, float vs double, relative max error: y %.3g, u %.3g, x %.3g, d_hat_lx %.3g, "
                "d_hat_ly %.3g\n",
                ey, eu, ex, edx, edy);
    std::printf("  conditioning: d_hat_lx sigma %.4g (tolerance %.3g; measured %.3g eps_f sigma), d_hat_ly %.4g "
                "(tolerance %.3g; measured %.3g eps_f kappa)\n",
                kappa_dx, tol_dx, edx / (FLT_EPSILON * kappa_dx), kappa_dy, tol_dy, edy / (FLT_EPSILON * kappa_dy));
    CHECK_LT(edx, tol_dx);
    CHECK_LT(edy, tol_dy);
    // the command: u = K_x x + K_dx d_hat_lx + K_dy (d_hat_ly - r); its error is the estimates'
    // through the compensation gains (relative to max |u|), plus the float evaluation of its terms
    double umax = std::max(col_max(d, 2), col_max(d, 3)), uterms = 0.0;
    for (const auto& v : d.s)
      uterms = std::max(uterms, (g.Kx.cwiseAbs() * v.segment<4>(4).cwiseAbs() +
                                 g.Kdx.cwiseAbs() * v.segment<4>(8).cwiseAbs() +
                                 g.Kdy.cwiseAbs() * (v.segment<2>(12).cwiseAbs() + Eigen::Vector2d(0.0, su.ny_cmd)))
                                    .maxCoeff());
    const double tol_u = (g.Kdx.cwiseAbs().rowwise().sum().maxCoeff() * tol_dx * dmax_x +
                          g.Kdy.cwiseAbs().rowwise().sum().maxCoeff() * tol_dy * std::max(col_max(d, 12), col_max(d, 13)) +
                          6.0 * FLT_EPSILON * uterms) /
                         umax;
    std::printf("  u tolerance %.3g (terms %.4g x max |u|)\n", tol_u, uterms / umax);
    CHECK_LT(eu, tol_u);
    // y, x: the plant's response to the command error (a low-pass; asserted at the u tolerance)
    CHECK_LT(ey, tol_u);
    CHECK_LT(ex, tol_u);
    // Theorem 15.1 in float: no offset at 4 s (constant disturbances since 2 s)
    const auto& yf = f.s.back();
    CHECK(std::abs(yf(0) - 0.0) < 0.05 && std::abs(yf(1) - su.ny_cmd) < 0.05);
    CHECK(std::abs(yf(1) - d.s.back()(1)) < 1e-4);
  }

  // ---- 3: contract and allocations -----------------------------------------------------------
  {
    const double Ts = su.Ts;
    std::vector<V6f> ys;
    for (int k = 0; k < 40; ++k) {
      V6f y;
      y << 0.01f * std::sin(0.3f * k), 0.02f * std::cos(0.2f * k), -0.01f * k, 0.005f * k, 1.0f + 0.1f * std::sin(0.1f * k),
          0.2f * k;
      ys.push_back(y);
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const V2f r(0.0f, 10.0f);
    auto c = make_float();
    V6f bad = ys[11];
    bad(2) = nan;
    dobc_test::check_bad_sample_skipped("LinearDobrc<4, 2, 2, float>, NaN x", c, V2f::Zero(), Ts, ys, r, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    bad = ys[11];
    bad(5) = nan;
    dobc_test::check_bad_sample_skipped("LinearDobrc<4, 2, 2, float>, NaN y", c, V2f::Zero(), Ts, ys, r, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    // FLT_MAX in x: the state DO's increment H (x_k - x_{k-1}) (|H| ~ 1/Ts) overflows
    bad = ys[11];
    bad(1) = FLT_MAX;
    dobc_test::check_bad_sample_skipped("LinearDobrc<4, 2, 2, float>, FLT_MAX x", c, V2f::Zero(), Ts, ys, r, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("LinearDobrc<4, 2, 2, float>", c, V2f::Zero(), Ts, ys, r, 20);

    auto loop = dobc::make_loop(make_float(), float_limits());
    loop.start(0.0);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int k = 0; k < 4000; ++k) sink += loop.update(k * Ts, ys[static_cast<std::size_t>(k % 40)], r)(1);
      allocs = guard.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(allocs == 0);
  }
  return dobc_test::report("test_float_dobrc");
}
