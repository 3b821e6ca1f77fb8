// Issue 29: the nonlinear DOBC laws in float (docs/precision.md, "The nonlinear DOBC laws in
// float"): dobc::Ndobc over a float NDO (Example 3.8) and the arbitrary-relative-degree NDOBC
// of Chapter 8 (ArbitraryDegreeDesign<..., float>, example (8.64)); the Chapter 7 NDOBRC is
// tests/test_float_ndobc_missile.cpp (one translation unit each, for the compile time).
//  1. Each float loop (behind dobc::DoubleBoundary) against its double run within 2 dev, dev
//     the deviation of a double run perturbed at every sample by float-size roundings (the
//     loop's measured sensitivity; tests/support/float_loop.hpp), for x, u and d̂; the float
//     error nonzero; the double runs reach the book's offset-free steady states.
//  2. The float controllers pass the controller contract (a NaN or FLT_MAX sample rejected
//     whole, every state as it was; save / restore bit for bit) and Loop::update allocates
//     nothing.
//  3. The double instances are the types they were (the default scalar).
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_3_8.hpp"
#include "dobc/plants/example_8_64.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/example_3_8_ndo.hpp"
#include "support/controller_contract.hpp"
#include "support/float_loop.hpp"

namespace {
template <class S, int N>
using Vec = Eigen::Matrix<S, N, 1>;
template <class X>
using ScalarOf = typename std::decay_t<X>::Scalar;
template <class S>
using RealOf = typename Eigen::NumTraits<S>::Real;

using dobc_test::ex38::F38;  // (3.8): f, g1, g2 of plants::Example3_8; p = λ x2
using dobc_test::ex38::G138;
using dobc_test::ex38::G238;
using dobc_test::ex38::P38;
// the book's law of (3.8), u = (-k1 x1 - k2 x2 - x1 x2 - d̂)/(1 + sin^2 x1), k1 = 10, k2 = 30
// (FOUND), in the scalar of x
struct Kappa38 {
  template <class X, class R, class D>
  ScalarOf<X> operator()(double, const X& x, const R&, const D& d) const noexcept {
    using S = ScalarOf<X>;
    using std::sin;
    const S s = sin(x(0));
    return (S(-10) * x(0) - S(30) * x(1) - x(0) * x(1) - d(0)) / (S(1) + s * s);
  }
};
struct Step38 {  // d = 5 from 1 s
  double operator()(double t) const { return t >= 1.0 ? 5.0 : 0.0; }
};

// ---- (8.64): the NDO's λ(x) = 10 (x1, x2) in the scalar (AutoDiff: its Real)
struct Lambda864 {
  double k = 10.0;
  template <class X>
  Vec<ScalarOf<X>, 2> operator()(const X& x) const {
    const auto kk = static_cast<RealOf<ScalarOf<X>>>(k);
    return Vec<ScalarOf<X>, 2>(x(0) * kk, x(1) * kk);
  }
};
struct W867 {  // (8.67) (FOUND), with the jumps at 4 s and 8 s on samples
  Eigen::Vector2d operator()(double t) const {
    const double pi = 3.14159265358979323846;
    if (t < 4.0) return Eigen::Vector2d::Zero();
    if (t < 8.0) return Eigen::Vector2d(2.0, -3.0);
    return Eigen::Vector2d(0.6 * std::sin(pi * t / 2.0) + 2.0, -0.8 * std::sin(pi * t + pi / 2.0) - 3.0);
  }
};

// err (float - double) and dev (perturbed double - double: new signs per sample / one sign per
// entry) of one signal: err <= 2 max(dev)
void check_signal(const char* what, double err, double dev_r, double dev_b, double size) {
  const double dev = std::max(dev_r, dev_b);
  std::printf("  %-4s float - double %.3g (relative %.3g), dev %.3g / %.3g (varying / bias), tolerance 2 dev = "
              "%.3g (ratio %.2f)\n",
              what, err, err / size, dev_r, dev_b, 2.0 * dev, err / (2.0 * dev));
  CHECK_LT(err, 2.0 * dev);
  CHECK(err > 0.0);
}
template <class S>
void check_run(const char* name, const S& d, const S& f, const S& p, const S& q) {
  using dobc_test::max_abs;
  using dobc_test::max_abs_diff;
  std::printf("%s\n", name);
  CHECK(d.rejected == 0 && f.rejected == 0 && p.rejected == 0 && q.rejected == 0);
  check_signal("x", max_abs_diff(f.x, d.x), max_abs_diff(p.x, d.x), max_abs_diff(q.x, d.x), max_abs(d.x));
  check_signal("u", max_abs_diff(f.u, d.u), max_abs_diff(p.u, d.u), max_abs_diff(q.u, d.u), max_abs(d.u));
  check_signal("dhat", max_abs_diff(f.d, d.d), max_abs_diff(p.d, d.d), max_abs_diff(q.d, d.d), max_abs(d.d));
}
}  // namespace

int main() {
  const double Ts = 1e-3;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // ================= 1. Example 3.8: Ndobc over the NDO (3.5), p = 10 x2 ======================
  {
    using Plant = dobc::plants::Example3_8;
    auto make = [](auto scalar) {
      using S = decltype(scalar);
      auto ndo = dobc::make_nonlinear_do<2, 1, 1, S>(F38{}, G138{}, G238{}, P38{10.0});
      ndo.initialize(Vec<S, 2>(S(1), S(0)));  // x(0) = [1, 0] (PROPOSED, ch03), d̂(0) = 0
      return dobc::make_ndobc<S>(ndo, Kappa38{});
    };
    using Cd = decltype(make(0.0));
    using Cf = decltype(make(0.0f));
    static_assert(std::is_same<Cf::Scalar, float>::value && std::is_same<Cf::Input, Vec<float, 1>>::value,
                  "a float NDO makes a float Ndobc");
    static_assert(std::is_same<Cd::Scalar, double>::value, "double by default");
    auto dhat = [](const auto& l) { return l.controller().disturbance_estimate(); };
    const Plant plant;
    const Eigen::Vector2d x0(1.0, 0.0);
    const long n = 4000;
    dobc_test::FloatRounding pert, bias;
    bias.fixed = true;
    const auto d = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), Step38{}, 0.0, x0, Ts, 10, n, dhat);
    const auto f = dobc_test::run_float_loop(plant, dobc::double_boundary(dobc::make_loop(make(0.0f))), Step38{},
                                             0.0, x0, Ts, 10, n, dhat);
    // S_u of the law: (10 |x1| + 30 |x2| + |x1 x2| + |d̂|) / (1 + sin^2 x1)
    auto size38 = [](const auto& l, const Eigen::Vector2d& y, double, const Eigen::Matrix<double, 1, 1>&) {
      const double s = std::sin(y(0));
      return Eigen::Matrix<double, 1, 1>(
          (10.0 * std::abs(y(0)) + 30.0 * std::abs(y(1)) + std::abs(y(0) * y(1)) +
           std::abs(l.controller().disturbance_estimate()(0))) /
          (1.0 + s * s));
    };
    const auto p = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), Step38{}, 0.0, x0, Ts, 10, n, dhat,
                                             &pert, size38);
    const auto q = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), Step38{}, 0.0, x0, Ts, 10, n, dhat,
                                             &bias, size38);
    check_run("Ex. 3.8 NDOBC (Ndobc over NonlinearDo<2, 1, 1, ..., float>), Ts = 1 ms, d = 5 from 1 s, 4 s", d, f, p,
              q);
    // the NDO error dynamics e' = -l g2 e = -λ e: d̂ = 5 (1 - e^{-10 (t - 1)}) after the step
    CHECK_NEAR(d.d[0].back(), 5.0, 1e-6);  // (the sampled step's error: x held over a sample)
    CHECK_NEAR(f.d[0].back(), 5.0, 1e-4);

    // contract and allocations
    std::vector<Vec<float, 2>> ys;
    for (int k = 0; k < 40; ++k) ys.emplace_back(1.0f - 0.02f * k, 0.1f * std::sin(0.3f * k));
    const Cf c = make(0.0f);
    Vec<float, 2> bad = ys[11];
    bad(1) = nan;
    dobc_test::check_bad_sample_skipped("Ndobc (3.8) float, NaN x", c, Vec<float, 1>::Zero(), Ts, ys, 0.0f, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    bad = ys[11];
    bad(1) = FLT_MAX;  // f2 = x1 x2 and p = 10 x2 overflow in float
    dobc_test::check_bad_sample_skipped("Ndobc (3.8) float, FLT_MAX x", c, Vec<float, 1>::Zero(), Ts, ys, 0.0f, 11,
                                        bad, dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Ndobc (3.8) float", c, Vec<float, 1>::Zero(), Ts, ys, 0.0f, 20);
    auto loop = dobc::make_loop(make(0.0f));
    loop.start(0.0);
    long allocs = -1;
    float sink = 0.0f;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 4000; ++k) sink += loop.update(k * Ts, ys[static_cast<std::size_t>(k % 40)], 0.0f)(0);
      allocs = guard.count();
    }
    CHECK(std::isfinite(sink));
    CHECK(allocs == 0);
  }

  // ================= 2. Chapter 8: the NDOBC (8.51) on (8.64), r = (10, 20), w of (8.67) =======
  {
    using Plant = dobc::plants::Example8_64;
    const Plant plant;
    const Plant::State x0 = Plant::State::Zero();
    const std::vector<std::vector<double>> c = {{49.0, 14.0}, {49.0, 14.0}};  // (s + 7)^2, ch08
    auto design = [&](auto scalar) {
      using S = decltype(scalar);
      return dobc::make_arbitrary_degree_design<4, 2, 2, 2, S>(plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, x0, c);
    };
    auto ndo = [&](auto scalar) {
      using S = decltype(scalar);
      auto o = dobc::make_nonlinear_do<4, 2, 2, S>(plant.f(), Plant::G{}, Plant::P{}, Lambda864{10.0});
      o.initialize(x0.cast<S>());
      return o;
    };
    auto make = [&](auto scalar) { return dobc::make_arbitrary_degree_ndobc(ndo(scalar), design(scalar)); };
    using Df = decltype(design(0.0f));
    static_assert(std::is_same<Df::State, Vec<float, 4>>::value && std::is_same<Df::Input, Vec<float, 2>>::value,
                  "a float design");
    static_assert(std::is_same<decltype(make(0.0f))::Scalar, float>::value, "a float NDOBC");
    static_assert(std::is_same<decltype(design(0.0))::State, Eigen::Vector4d>::value, "double by default");
    // the design is double whatever the scalar: the same relative degrees, the same gains
    const auto df = design(0.0f);
    const auto dd = design(0.0);
    CHECK(df.input_relative_degrees() == dd.input_relative_degrees());
    CHECK(df.disturbance_relative_degrees() == dd.disturbance_relative_degrees());
    CHECK(df.gains() == dd.gains());
    // Γ(x0) = [-14 -1; 0 -14] (8.39): -c1 L_p h - L_p L_f h, exact in float
    const Eigen::Matrix2f G0 = df.compensation_gain(Vec<float, 4>::Zero());
    CHECK(G0(0, 0) == -14.0f && G0(0, 1) == -1.0f && G0(1, 0) == 0.0f && G0(1, 1) == -14.0f);

    auto dhat = [](const auto& l) { return l.controller().disturbance_estimate(); };
    const Eigen::Vector2d r(10.0, 20.0);  // FOUND
    const long n = 12000;                 // through both phases of (8.67)
    dobc_test::FloatRounding pert, bias;
    bias.fixed = true;
    const auto d = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), W867{}, r, x0, Ts, 5, n, dhat);
    const auto f = dobc_test::run_float_loop(plant, dobc::double_boundary(dobc::make_loop(make(0.0f))), W867{}, r,
                                             x0, Ts, 5, n, dhat);
    // S_u of (8.51), u = A^-1 (-b + v + Γ d̂), v = -c0 (h - r) - c1 L_f h: |A^-1| (|b| + c0 (|h| + |r|)
    // + c1 |L_f h| + |Γ| |d̂|), the terms at the sample (c1 L_f h read off v)
    auto size864 = [&dd](const auto& l, const Eigen::Vector4d& y, const Eigen::Vector2d& rr, const Eigen::Vector2d&) {
      const auto t = dd.terms(y, rr);
      const Eigen::Vector2d dh = l.controller().disturbance_estimate();
      const Eigen::Vector2d lfh = (t.v + 49.0 * (t.y - rr)).cwiseAbs();
      const Eigen::Vector2d S = t.b.cwiseAbs() + 49.0 * (t.y.cwiseAbs() + rr.cwiseAbs()) + lfh +
                                t.Gamma.cwiseAbs() * dh.cwiseAbs();
      return Eigen::Vector2d(t.A.inverse().cwiseAbs() * S);
    };
    const auto p = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), W867{}, r, x0, Ts, 5, n, dhat, &pert,
                                             size864);
    const auto q = dobc_test::run_float_loop(plant, dobc::make_loop(make(0.0)), W867{}, r, x0, Ts, 5, n, dhat, &bias,
                                             size864);
    check_run("Ch. 8 NDOBC (8.51) on (8.64) (ArbitraryDegreeDesign<4, 2, 2, 2, ..., float>), Ts = 1 ms, 12 s", d, f,
              p, q);
    // the constant phase (4-8 s): the outputs at r ((8.49)-(8.50): no offset under a constant w)
    const std::size_t k8 = 7999;
    CHECK(std::abs(d.x[0][k8] - 10.0) < 1e-4 && std::abs(d.x[1][k8] - 20.0) < 1e-4);
    CHECK(std::abs(f.x[0][k8] - 10.0) < 1e-4 && std::abs(f.x[1][k8] - 20.0) < 1e-4);

    // contract and allocations (the NDOBC and the integral control (8.66) in float)
    std::vector<Vec<float, 4>> xs;
    for (int k = 0; k < 50; ++k)
      xs.emplace_back(0.1f * std::sin(0.1f * k), 0.2f * std::cos(0.05f * k), 0.01f * k, -0.02f * k);
    const Vec<float, 2> rf(10.0f, 20.0f), u0 = Vec<float, 2>::Zero();
    const auto nd = make(0.0f);
    Vec<float, 4> bad = xs[20];
    bad(2) = nan;
    dobc_test::check_bad_sample_skipped("arbitrary-degree NDOBC float, NaN x", nd, u0, Ts, xs, rf, 20, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    bad = xs[20];
    bad(0) = FLT_MAX;  // f2 = b24 x4 + a21 x1^2 overflows: no command exists
    dobc_test::check_bad_sample_skipped("arbitrary-degree NDOBC float, FLT_MAX x", nd, u0, Ts, xs, rf, 20, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("arbitrary-degree NDOBC float", nd, u0, Ts, xs, rf, 30);
    const auto ic = dobc::make_decoupling_integral_control(design(0.0f), Eigen::Vector2d(25.0, 30.0));
    static_assert(std::is_same<decltype(ic)::State, Vec<float, 2>>::value, "float integral state");
    dobc_test::check_bad_sample_skipped("DecouplingIntegralControl float, FLT_MAX x", ic, u0, Ts, xs, rf, 20, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("DecouplingIntegralControl float", ic, u0, Ts, xs, rf, 30);
    auto loop = dobc::make_loop(make(0.0f));
    loop.start(0.0);
    long allocs = -1;
    float sink = 0.0f;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 4000; ++k) sink += loop.update(k * Ts, xs[static_cast<std::size_t>(k % 50)], rf)(1);
      allocs = guard.count();
    }
    CHECK(std::isfinite(sink));
    CHECK(allocs == 0);
  }
  return dobc_test::report("test_float_ndobc");
}
