// The NDOBRC / NDIC family (controllers/ndobrc.hpp) on a second-order test system
//   x1' = x2,  x2' = -a sin x1 + b(x) u + g2 d,  y = x1,  b(x) = 1 + 0.5 x1^2:
//  - Remark 7.5: matched (g2 = g1) gives β(x) = -1 at every x; g2 = [0, 1] (same channel,
//    other magnitude) gives β = -1/b(x); mismatched g2 = [1, 0] gives the value the
//    steady-state algebra requires, -(k2 + ∂(L_f h)/∂x1)/b = -k2/b;
//  - NDIC's SDC form: ᾱ(x) x + γ equals the law at every state; M(x) = f̄ + g1 ᾱ is the
//    companion matrix of s^2 + k2 s + k1;
//  - the prefilter against the closed-form step response of ωn^2/(s^2 + 2ζωn s + ωn^2) (sampled
//    RK4 form);
//  - named errors for bad gains and singular conditions; a singular β at run time gives β = 0
//    and a finite command; update() of every controller allocates nothing;
//  - the run-time contract (issue 27 item 3; tests/support/controller_contract.hpp): NDIC+I
//    with x = DBL_MAX (the command is NaN: η must not take the sample), the prefilter with a
//    NaN command, the NDOBRC composite (dobc::Ndobc over the missile NDO with NdobrcLaw) with
//    x = DBL_MAX and NaN; each run with the bad sample equals the run without it bit for bit,
//    snapshot / save / restore repeat a run bit for bit.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dobc/controllers/ndobc.hpp"
#include "dobc/controllers/ndobrc.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/missile_pitch.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {
using V2 = Eigen::Vector2d;
using R2 = Eigen::RowVector2d;
using V3 = Eigen::Vector3d;

// the NDO (7.2) of Chapter 7 on the nominal missile model: p(x) = L x, l = L I, g2 = I
using MissileModel = dobc::plants::MissilePitchModel;
struct MF {
  MissileModel m;
  V3 operator()(const V3& x) const { return m.f(x); }
};
struct MG1 {
  MissileModel m;
  V3 operator()(const V3& x) const { return m.g1(x); }
};
struct MG2 {
  MissileModel m;
  Eigen::Matrix3d operator()(const V3& x) const { return m.g2(x); }
};
struct MP {
  double L = 20.0;
  V3 operator()(const V3& x) const { return L * x; }
};
struct ML {
  double L = 20.0;
  Eigen::Matrix3d operator()(const V3&) const { return L * Eigen::Matrix3d::Identity(); }
};
using MissileNdo = dobc::NonlinearDo<3, 1, 3, MF, MG1, MG2, MP, ML>;

// the test system; `g2_kind`: 0 matched (g2 = g1), 1 g2 = [0, 1], 2 g2 = [1, 0];
// `shift` makes the SDC of L_f^2 h inconsistent (to provoke a singular M); `gain0` scales b
struct ToyModel {
  static constexpr int nx = 2, nu = 1, nd = 1;
  using State = V2;
  double a = 2.0, gain0 = 1.0, shift = 0.0;
  int g2_kind = 0;
  double b(const V2& x) const { return gain0 * (1.0 + 0.5 * x(0) * x(0)); }
  static double sinc(double v) { return std::abs(v) < 1e-8 ? 1.0 - v * v / 6.0 : std::sin(v) / v; }
  double h(const V2& x) const { return x(0); }
  double lfh(const V2& x) const { return x(1); }
  double lf2h(const V2& x) const { return -a * std::sin(x(0)); }
  double lglfh(const V2& x) const { return b(x); }
  R2 hbar(const V2&) const { return R2(1.0, 0.0); }
  R2 lfh_bar(const V2&) const { return R2(0.0, 1.0); }
  R2 lf2h_bar(const V2& x) const { return R2(-a * sinc(x(0)) + shift, 0.0); }
  Eigen::Matrix2d fbar(const V2& x) const {
    Eigen::Matrix2d F;
    F << 0.0, 1.0, -a * sinc(x(0)), 0.0;
    return F;
  }
  V2 g1(const V2& x) const { return V2(0.0, b(x)); }
  V2 g2(const V2& x) const {
    return g2_kind == 0 ? g1(x) : g2_kind == 1 ? V2(0.0, 1.0) : V2(1.0, 0.0);
  }
  double min_input_gain() const { return std::abs(gain0); }
};
}  // namespace

int main() {
  const double k1 = 16.0, k2 = 8.0;
  const V2 xs[4] = {V2(0.0, 0.0), V2(0.7, -1.0), V2(-2.0, 3.0), V2(3.0, 0.5)};

  // Remark 7.5 and the other two cases
  for (int kind = 0; kind < 3; ++kind) {
    ToyModel m;
    m.g2_kind = kind;
    const dobc::NdobrcLaw<ToyModel> law(dobc::Ndic<ToyModel>(m, k1, k2), V2::Zero());
    for (const V2& x : xs) {
      bool ok = false;
      const double beta = law.beta(x, ok)(0);
      CHECK(ok);
      const double expect = kind == 0 ? -1.0 : kind == 1 ? -1.0 / m.b(x) : -k2 / m.b(x);
      CHECK_NEAR(beta, expect, 1e-12);
    }
  }
  // the free function on its own (matched, two inputs): β = -I
  {
    Eigen::Matrix3d F;
    F << -1, 2, 0, 0.5, -3, 1, 1, 1, -2;
    Eigen::Matrix<double, 3, 2> G;
    G << 1, 0, 0.3, 2, 0, 1;
    Eigen::Matrix<double, 2, 3> H, A;
    H << 1, 0, 0, 0, 1, 1;
    A << -0.5, 0.2, 0.1, 0.3, -1.0, 0.4;
    Eigen::Matrix2d B;
    CHECK(dobc::ndobrc_gain(F, G, G, H, A, B));
    CHECK((B + Eigen::Matrix2d::Identity()).norm() < 1e-12);
  }

  // NDIC: SDC form equals the law; M(x) is the companion matrix of s^2 + k2 s + k1
  {
    ToyModel m;
    const dobc::Ndic<ToyModel> nd(m, k1, k2);
    const V3 r(0.4, -0.2, 1.5);
    for (const V2& x : xs) {
      CHECK_NEAR(nd(0.0, x, r), (nd.alpha_bar(x) * x)(0) + nd.gamma(x, r), 1e-12);
      const Eigen::Matrix2d M = m.fbar(x) + m.g1(x) * nd.alpha_bar(x);
      CHECK_NEAR(M(1, 0), -k1, 1e-12);
      CHECK_NEAR(M(1, 1), -k2, 1e-12);
    }
  }

  // prefilter, sampled form (RK4 per sample, ω_cmd held) against the closed-form step response
  {
    const double wn = 6.0, z = 0.8, wd = wn * std::sqrt(1.0 - z * z);
    dobc::SecondOrderPrefilter<V2> pf(wn, z);
    pf.start(0.0, V3::Zero());
    const double Ts = 0.01;
    double worst = 0.0, worst_d = 0.0;
    for (int k = 0; k <= 300; ++k) {
      const double t = k * Ts;
      const V3 w = pf.update(t, k ? Ts : 0.0, V2::Zero(), 10.0, V3::Zero());
      const double e = std::exp(-z * wn * t);
      const double ref = 10.0 * (1.0 - e * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
      const double dref = 10.0 * wn / std::sqrt(1 - z * z) * e * std::sin(wd * t);
      worst = std::max(worst, std::abs(w(0) - ref));
      worst_d = std::max(worst_d, std::abs(w(1) - dref));
      // ω̈ is the filter's own equation at the sample
      CHECK_NEAR(w(2), wn * wn * (10.0 - w(0)) - 2.0 * z * wn * w(1), 1e-12);
    }
    CHECK(worst < 1e-5);
    CHECK(worst_d < 1e-4);
    // a non-finite command is not integrated (held)
    const V2 c = pf.state();
    pf.update(3.01, Ts, V2::Zero(), std::nan(""), V3::Zero());
    CHECK(pf.state().allFinite());
    CHECK((pf.state() - c).norm() < 1e-3);
  }

  // named errors
  {
    ToyModel m;
    CHECK_THROWS_NAMING(dobc::Ndic<ToyModel>(m, 0.0, k2), "k1");
    CHECK_THROWS_NAMING(dobc::Ndic<ToyModel>(m, k1, std::nan("")), "k2");
    CHECK_THROWS_NAMING(dobc::Ndic<ToyModel>(m, k1, k2, -1.0), "gain_floor");
    CHECK_THROWS_NAMING(dobc::NdicIntegral<ToyModel>(m, 0.0, k1, k2), "k0");
    CHECK_THROWS_NAMING(dobc::NdicIntegral<ToyModel>(m, 200.0, k1, k2), "k0");  // k1 k2 = 128
    CHECK_THROWS_NAMING(dobc::SecondOrderPrefilter<V2>(0.0, 0.8), "wn");
    CHECK_THROWS_NAMING(dobc::SecondOrderPrefilter<V2>(6.0, -1.0), "zeta");
    ToyModel zero_gain = m;
    zero_gain.gain0 = 1e-9;  // the input gain of the inversion near zero
    CHECK_THROWS_NAMING(dobc::Ndic<ToyModel>(zero_gain, k1, k2), "model");
    ToyModel bad_sdc = m;
    bad_sdc.shift = -k1;  // M(x) = [0 1; 0 -k2]: singular
    const dobc::Ndic<ToyModel> nd_bad(bad_sdc, k1, k2);
    CHECK_THROWS_NAMING(dobc::NdobrcLaw<ToyModel>(nd_bad, V2(0.3, 0.0)), "alpha_bar");
    CHECK_THROWS_NAMING(dobc::NdobrcLaw<ToyModel>(dobc::Ndic<ToyModel>(m, k1, k2),
                                                  V2(std::nan(""), 0.0)),
                        "x_check");
    // at run time the singular gain falls back to β = 0: the command is the baseline's
    const dobc::NdobrcLaw<ToyModel> law(nd_bad);
    bool ok = true;
    CHECK(law.beta(V2(0.3, 0.0), ok)(0) == 0.0);
    CHECK(!ok);
    const V3 r(0.1, 0.0, 0.0);
    Eigen::Matrix<double, 1, 1> dh(5.0);
    CHECK_NEAR(law(0.0, V2(0.3, 0.0), r, dh), nd_bad(0.0, V2(0.3, 0.0), r), 1e-15);
  }

  // update() allocates nothing: NDIC law, NDIC+I, prefilter; NDOBRC's κ
  {
    ToyModel m;
    m.g2_kind = 2;
    auto ndic = dobc::ndic_control(m, k1, k2);
    dobc::NdicIntegral<ToyModel> ndici(m, 20.0, k1, k2);
    dobc::SecondOrderPrefilter<V2> pf(6.0, 0.8);
    const dobc::NdobrcLaw<ToyModel> law(dobc::Ndic<ToyModel>(m, k1, k2));
    const Eigen::Matrix<double, 1, 1> u0 = Eigen::Matrix<double, 1, 1>::Zero();
    ndic.start(0.0, u0);
    ndici.start(0.0, u0);
    pf.start(0.0, V3::Zero());
    double acc = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 200; ++k) {
      const V2 x(0.01 * k, -0.02 * k);
      const double dt = k ? 1e-3 : 0.0;
      const V3 r = pf.update(1e-3 * k, dt, x, 1.0, V3::Zero());
      acc += ndic.update(1e-3 * k, dt, x, r, u0)(0) + ndici.update(1e-3 * k, dt, x, r, u0)(0) +
             law(0.0, x, r, Eigen::Matrix<double, 1, 1>(0.3));
    }
    CHECK(g.count() == 0);
    CHECK(std::isfinite(acc));
    CHECK(ndici.integral() != 0.0);
  }

  // ---- the run-time contract (issue 27 item 3) ------------------------------------------
  {
    using dobc::StepStatus;
    using U1 = Eigen::Matrix<double, 1, 1>;
    const double Ts = 1e-3;
    const U1 u0 = U1::Zero();
    ToyModel m;
    m.g2_kind = 2;
    std::vector<V2> xs;
    for (int k = 0; k < 60; ++k) xs.emplace_back(0.2 * std::cos(0.04 * k), -0.1 * std::sin(0.05 * k));
    const V3 r(0.3, 0.0, 0.0);
    const dobc::NdicIntegral<ToyModel> ndici(m, 20.0, k1, k2);
    dobc_test::check_bad_sample_skipped("NdicIntegral DBL_MAX", ndici, u0, Ts, xs, r, 20,
                                        V2(DBL_MAX, 0.0), StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("NdicIntegral NaN", ndici, u0, Ts, xs, r, 20,
                                        V2(0.0, std::nan("")), StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("NdicIntegral", ndici, u0, Ts, xs, r, 30);
    {  // η: exactly the trapezoid sum of the accepted samples
      auto c = ndici;
      c.start(0.0, u0);
      U1 u = c.update(0.0, 0.0, xs[0], r, u0);
      u = c.update(Ts, Ts, xs[1], r, u);
      const double eta1 = 0.5 * Ts * ((xs[0](0) - r(0)) + (xs[1](0) - r(0)));
      CHECK(c.integral() == eta1);
      const U1 held = c.update(2 * Ts, Ts, V2(DBL_MAX, 0.0), r, u);
      CHECK(c.integral() == eta1 && held(0) == u(0));
      CHECK(c.status() == StepStatus::rejected_nonfinite);
      c.update(3 * Ts, 2 * Ts, xs[3], r, u);
      CHECK(c.status() == StepStatus::ok);
      CHECK(c.integral() == eta1 + 0.5 * (2 * Ts) * ((xs[1](0) - r(0)) + (xs[3](0) - r(0))));
    }
    // the prefilter: a NaN command is rejected whole; the run continues as without it
    {
      dobc::SecondOrderPrefilter<V2> a(6.0, 0.8), b(6.0, 0.8);
      a.start(0.0, V3::Zero());
      b.start(0.0, V3::Zero());
      bool same = true, all_ok = true;
      double ta = 0.0, tb = 0.0;
      V3 yb = V3::Zero();
      for (int k = 0; k < 40; ++k) {
        const double t = k * Ts, wcmd = k < 10 ? 0.0 : 1.0;
        if (k == 15) {  // run b only: a NaN command
          const V2 c0 = b.state();
          const V3 held = b.update(t, t - tb, xs[0], std::nan(""), V3::Zero());
          CHECK(b.status() == StepStatus::rejected_nonfinite);
          CHECK(dobc_test::same_bits_vec(b.state(), c0));
          CHECK(dobc_test::same_bits_vec(held, yb));
          continue;
        }
        const V3 ya = a.update(t, k ? t - ta : 0.0, xs[0], wcmd, V3::Zero());
        yb = b.update(t, k ? t - tb : 0.0, xs[0], wcmd, V3::Zero());
        ta = tb = t;
        all_ok = all_ok && a.status() == StepStatus::ok && b.status() == StepStatus::ok;
        if (k > 15) same = same && dobc_test::same_bits_vec(ya, yb) &&
                           dobc_test::same_bits_vec(a.state(), b.state());
      }
      CHECK(all_ok);
      CHECK(same);
      dobc_test::check_save_restore("SecondOrderPrefilter", dobc::SecondOrderPrefilter<V2>(6.0, 0.8),
                                    V3::Zero().eval(), Ts, xs, 1.0, 20);
    }
    // the NDOBRC composite of Chapter 7: Ndobc over the NDO (7.2) with NdobrcLaw (7.50), the
    // gains of examples/scenarios/ch07.hpp (k1 = 100, k2 = 20, L = 20)
    {
      const MissileModel mm;
      MissileNdo ndo(MF{mm}, MG1{mm}, MG2{mm}, MP{}, ML{});
      ndo.initialize(V3::Zero(), 0.0);
      const auto ndobrc = dobc::make_ndobc<dobc::ReferenceTriple>(
          ndo, dobc::NdobrcLaw<MissileModel>(dobc::Ndic<MissileModel>(mm, 100.0, 20.0),
                                             V3::Zero()));
      std::vector<V3> ys;
      for (int k = 0; k < 60; ++k)
        ys.emplace_back(0.01 * std::sin(0.1 * k), 0.02 * std::cos(0.08 * k), 0.001 * k);
      const V3 rt(0.1, 0.0, 0.0);
      dobc_test::check_bad_sample_skipped("NDOBRC DBL_MAX", ndobrc, u0, Ts, ys, rt, 20,
                                          V3(DBL_MAX, 0.0, 0.0), StepStatus::rejected_nonfinite);
      dobc_test::check_bad_sample_skipped("NDOBRC NaN", ndobrc, u0, Ts, ys, rt, 20,
                                          V3(0.0, std::nan(""), 0.0),
                                          StepStatus::rejected_nonfinite);
      dobc_test::check_save_restore("NDOBRC", ndobrc, u0, Ts, ys, rt, 30);
    }
  }
  return dobc_test::report("test_ndobrc");
}
