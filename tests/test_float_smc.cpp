// Float run-time path, DOB-SMC (issue 29, third slice; docs/precision.md): DobSmc over a float
// NDO (make_nonlinear_do<2, 1, 1, float>, the NDO (9.10) of example (9.25)) with the model
// plants::Example9_25 evaluated in float (its a(x), b(x) take a float x).
//  1. Example (9.25), scenario 1 of Figs. 9.2-9.3 (x0 = [-1, 1], d = 0.5 from 6 s, k = 3, c = 5,
//     NDO l = 6, Ts = 1 ms, 10 s; examples/scenarios/ch09.hpp), with a boundary layer
//     phi = 0.05 (PROPOSED here: with sgn the sampled law chatters and float and double switch
//     at different samples, so their difference is the chattering band, not rounding), double
//     loop against the float loop behind dobc::DoubleBoundary: d_hat and u within the derived
//     tolerances (below); with the book's sgn law in float x1 still returns to 0 after the
//     disturbance (Remark 9.4: DOB-SMC removes the mismatched disturbance's offset).
//  2. Derived tolerances: the NDO runs z = d_hat - l x1 in float (no increment form), so each
//     sample rounds z (|.| <= eps_f |z| / 2), carried on by the NDO's pole e^{-l Ts}, and the
//     boundary rounds x1 (entering d_hat = z + l x1 directly): sigma^2 = zmax^2 / (12 (1 -
//     phi^2)) + (l x1max)^2 / 12, tolerance 6 eps_f sigma / max |d_hat|. The command
//     u = -(a(x) + c (x2 + d_hat) + k sat(s / phi)) / b: the estimate's error through
//     c + k / phi, plus 6 eps_f times its terms (|a| + c (|x2| + |d_hat|) + (k / phi)(|x2| + c |x1|
//     + |d_hat|)), relative to max |u|.
//  3. The float controller passes the controller contract and Loop::update allocates nothing.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "../examples/scenarios/ch09.hpp"
#include "dobc/controllers/sliding_mode.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

using V1f = Eigen::Matrix<float, 1, 1>;
using V2f = Eigen::Matrix<float, 2, 1>;
using P925 = dobc::plants::Example9_25;

// The NDO (9.10) of (9.25) in the scalar of x (the float instance; ch09.hpp has the double one)
struct F {
  P925 m;
  template <class S>
  Eigen::Matrix<S, 2, 1> operator()(const Eigen::Matrix<S, 2, 1>& x) const {
    return Eigen::Matrix<S, 2, 1>(x(1), m.a(x));
  }
};
struct G1 {
  P925 m;
  template <class S>
  Eigen::Matrix<S, 2, 1> operator()(const Eigen::Matrix<S, 2, 1>& x) const {
    return Eigen::Matrix<S, 2, 1>(S(0), m.b(x));
  }
};
struct G2 {
  template <class S>
  Eigen::Matrix<S, 2, 1> operator()(const Eigen::Matrix<S, 2, 1>&) const {
    return Eigen::Matrix<S, 2, 1>(S(1), S(0));
  }
};
struct P {
  double l;
  template <class S>
  Eigen::Matrix<S, 1, 1> operator()(const Eigen::Matrix<S, 2, 1>& x) const {
    return Eigen::Matrix<S, 1, 1>(S(l) * x(0));
  }
};
struct L {
  double l;
  template <class S>
  Eigen::Matrix<S, 1, 2> operator()(const Eigen::Matrix<S, 2, 1>&) const {
    return Eigen::Matrix<S, 1, 2>(S(l), S(0));
  }
};
auto float_ndo(double l, const Eigen::Vector2d& x0) {
  auto o = dobc::make_nonlinear_do<2, 1, 1, float>(F{}, G1{}, G2{}, P{l}, L{l});
  o.initialize(x0.cast<float>(), 0.0);
  return o;
}

struct Run {
  std::vector<double> x1, x2, u, dh;
  bool ok = false;
};
template <class LoopT>
Run run(LoopT loop, const ch09::Scenario& sc, const ch09::Setup& su) {
  auto sim = dobc::sim::simulate(P925{}, std::move(loop), dobc::signals::step(sc.t_d, sc.d),
                                 dobc::signals::constant(0.0));
  Run r;
  const auto res = sim.run_sampled(0.0, sc.T, su.Ts, su.substeps, sc.x0, [&](const auto& s) {
    r.x1.push_back(s.x(0));
    r.x2.push_back(s.x(1));
    r.u.push_back(s.u(0));
    r.dh.push_back(static_cast<double>(s.loop->controller().disturbance_estimate()));
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}
using dobc_test::rel_diff;
double amax(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

int main() {
  const ch09::Setup su;
  const ch09::Scenario sc = ch09::scenario1();
  const double phi = 0.05;  // PROPOSED boundary layer of this comparison (file comment)
  using FloatSmc = decltype(dobc::make_dob_smc(float_ndo(su.l, sc.x0), P925{}, su.c, sc.k, phi));
  static_assert(std::is_same<FloatSmc::Input, V1f>::value, "the float DOB-SMC");
  static_assert(std::is_same<FloatSmc::Scalar, float>::value, "the observer's scalar");

  // ---- 1 + 2: example (9.25), scenario 1, boundary layer --------------------------------------
  {
    const Run d = run(dobc::make_loop(dobc::make_dob_smc(ch09::make_ndo(su.l, sc.x0), P925{}, su.c, sc.k, phi)), sc,
                      su);
    const Run f = run(dobc::double_boundary(
                          dobc::make_loop(dobc::make_dob_smc(float_ndo(su.l, sc.x0), P925{}, su.c, sc.k, phi))),
                      sc, su);
    CHECK(d.ok && f.ok);
    const double ex1 = rel_diff(f.x1, d.x1), ex2 = rel_diff(f.x2, d.x2), eu = rel_diff(f.u, d.u),
                 ed = rel_diff(f.dh, d.dh);
    // sizes on the double run
    double zmax = 0.0, terms = 0.0;
    const P925 m;
    for (std::size_t k = 0; k < d.x1.size(); ++k) {
      zmax = std::max(zmax, std::abs(d.dh[k] - su.l * d.x1[k]));
      const Eigen::Vector2d x(d.x1[k], d.x2[k]);
      terms = std::max(terms, std::abs(m.a(x)) + su.c * (std::abs(x(1)) + std::abs(d.dh[k])) +
                                  sc.k / phi * (std::abs(x(1)) + su.c * std::abs(x(0)) + std::abs(d.dh[k])));
    }
    const double pole = std::exp(-su.l * su.Ts);
    const double sigma = std::sqrt(zmax * zmax / (12.0 * (1.0 - pole * pole)) +
                                   std::pow(su.l * amax(d.x1), 2) / 12.0);
    const double dmax = amax(d.dh), umax = amax(d.u);
    const double tol_d = 6.0 * FLT_EPSILON * sigma / dmax;
    const double tol_u = ((su.c + sc.k / phi) * 6.0 * FLT_EPSILON * sigma + 6.0 * FLT_EPSILON * terms) / umax;
    std::printf("DOB-SMC (9.25) scenario 1, phi = %g: float vs double, relative max error: x1 %.3g, x2 %.3g, u %.3g, "
                "d_hat %.3g\n",
                phi, ex1, ex2, eu, ed);
    std::printf("  derived: sigma %.4g (d_hat tolerance %.3g, measured %.3g eps_f sigma), u tolerance %.3g "
                "(measured %.3g of it)\n",
                sigma, tol_d, ed * dmax / (FLT_EPSILON * sigma), tol_u, eu / tol_u);
    CHECK_LT(ed, tol_d);
    CHECK_LT(eu, tol_u);
    CHECK_LT(ex1, tol_u);  // the plant's states: at the command's tolerance (not derived separately)
    CHECK_LT(ex2, tol_u);
    // d_hat -> d = 0.5 and x1 -> 0 in float as in double
    CHECK(std::abs(f.dh.back() - 0.5) < 1e-3);
    CHECK(std::abs(f.x1.back()) < 1e-3);
  }
  // the book's sgn law in float: offset-free after the disturbance
  {
    const Run f = run(dobc::double_boundary(dobc::make_loop(dobc::make_dob_smc(float_ndo(su.l, sc.x0), P925{}, su.c,
                                                                               sc.k))),
                      sc, su);
    const Run d = run(ch09::dobsmc(su, sc.k, sc.x0), sc, su);
    CHECK(f.ok && d.ok);
    std::printf("DOB-SMC (9.25) scenario 1, sgn: x1(T) double %.3g, float %.3g; d_hat(T) double %.6f, float %.6f\n",
                d.x1.back(), f.x1.back(), d.dh.back(), f.dh.back());
    CHECK(std::abs(f.x1.back()) < 2.0 * std::abs(d.x1.back()) + 1e-4);
    CHECK(std::abs(f.dh.back() - 0.5) < 1e-2);
  }

  // ---- 3: contract and allocations -----------------------------------------------------------
  {
    const double Ts = su.Ts;
    std::vector<V2f> xs;
    for (int k = 0; k < 40; ++k) xs.push_back(V2f(0.1f * std::sin(0.2f * k) - 0.5f, 0.2f * std::cos(0.3f * k)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto c = dobc::make_dob_smc(float_ndo(su.l, sc.x0), P925{}, su.c, sc.k, phi);
    dobc_test::check_bad_sample_skipped("DobSmc<NonlinearDo<..., float>>, NaN", c, V1f::Zero(), Ts, xs, 0.0f, 11,
                                        V2f(nan, 0.0f), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("DobSmc<NonlinearDo<..., float>>, FLT_MAX", c, V1f::Zero(), Ts, xs, 0.0f,
                                        11, V2f(FLT_MAX, 0.0f), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("DobSmc<NonlinearDo<..., float>>", c, V1f::Zero(), Ts, xs, 0.0f, 20);
    auto loop = dobc::make_loop(dobc::make_dob_smc(float_ndo(su.l, sc.x0), P925{}, su.c, sc.k, phi));
    loop.start(0.0);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int k = 0; k < 4000; ++k) sink += loop.update(k * Ts, xs[static_cast<std::size_t>(k % 40)], 0.0f)(0);
      allocs = guard.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(allocs == 0);
  }
  return dobc_test::report("test_float_smc");
}
