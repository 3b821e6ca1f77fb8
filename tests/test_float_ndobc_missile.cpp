// Issue 29: the Chapter 7 NDOBRC in float (docs/precision.md, "The nonlinear DOBC laws in
// float"): the loop of examples/scenarios/ch07.hpp (prefilter ωn = 6, ζ = 0.8 -> NDIC (7.31),
// k1 = 100, k2 = 20, + β(x) d̂ with β of (7.19) on line; NDO (7.2) with p = 20 x; ω_cmd = 10
// deg; the PROPOSED disturbance steps d1 = 1 at 1 s, d2 = 20 at 2 s, d3 = -10 at 3 s; 4 s) with
// plants::MissilePitchModelOf<float>, NonlinearDo<3, 1, 3, ..., float>, Ndic / NdobrcLaw /
// SecondOrderPrefilter in float.
//  1. The float loop (behind dobc::DoubleBoundary, Ts = 1 ms) against the double one within
//     2 dev (tests/support/float_loop.hpp: dev the deviation of a double run perturbed at every
//     sample by float-size roundings), for x, u and d̂; the float error nonzero; y returns to
//     the command (Theorem 7.1: no offset under constant disturbances) in float as in double.
//  2. β(x) (ndobrc_gain) in float on the double trajectory within 2 dev_β of the double β,
//     dev_β the deviation of a double β whose inputs are rounded by ±ε_f/2 (its conditioning,
//     measured); M(x) = f̄ + g1 ᾱ stays above the float rcond floor on the run.
//  3. The float controller passes the controller contract and Loop::update allocates nothing;
//     the float NdicIntegral and the prefilter the contract too.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/ndobc.hpp"
#include "dobc/controllers/ndobrc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/missile_pitch.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"
#include "support/float_loop.hpp"

namespace {
namespace pl = dobc::plants;

// The NDO (7.2) on the nominal model in the scalar S: p(x) = L x, l = L I, g2 = I
template <class S>
struct Fm {
  pl::MissilePitchModelOf<S> m;
  Eigen::Matrix<S, 3, 1> operator()(const Eigen::Matrix<S, 3, 1>& x) const { return m.f(x); }
};
template <class S>
struct G1m {
  pl::MissilePitchModelOf<S> m;
  Eigen::Matrix<S, 3, 1> operator()(const Eigen::Matrix<S, 3, 1>& x) const { return m.g1(x); }
};
template <class S>
struct G2m {
  pl::MissilePitchModelOf<S> m;
  Eigen::Matrix<S, 3, 3> operator()(const Eigen::Matrix<S, 3, 1>& x) const { return m.g2(x); }
};
template <class S>
struct Pm {
  S L;
  Eigen::Matrix<S, 3, 1> operator()(const Eigen::Matrix<S, 3, 1>& x) const { return L * x; }
};
template <class S>
struct Lm {
  S L;
  Eigen::Matrix<S, 3, 3> operator()(const Eigen::Matrix<S, 3, 1>&) const {
    return L * Eigen::Matrix<S, 3, 3>::Identity();
  }
};

template <class S>
auto make_ndobrc() {
  using Model = pl::MissilePitchModelOf<S>;
  const Model m{pl::MissilePitchParams{}};  // FOUND data, nominal
  dobc::NonlinearDo<3, 1, 3, Fm<S>, G1m<S>, G2m<S>, Pm<S>, Lm<S>, S> ndo(Fm<S>{m}, G1m<S>{m}, G2m<S>{m},
                                                                         Pm<S>{S(20)}, Lm<S>{S(20)});
  ndo.initialize(Eigen::Matrix<S, 3, 1>::Zero());  // d̂(0) = 0
  const dobc::Ndic<Model> ndic(m, 100.0, 20.0);    // k1, k2 (PROPOSED, ch07)
  return dobc::cascade(dobc::SecondOrderPrefilter<Eigen::Matrix<S, 3, 1>>(6.0, 0.8),
                       dobc::make_ndobc<dobc::ReferenceTripleOf<S>>(
                           ndo, dobc::NdobrcLaw<Model>(ndic, Eigen::Vector3d::Zero())));
}

struct Steps {  // the PROPOSED disturbance steps of ch07 (on samples)
  Eigen::Vector3d operator()(double t) const {
    return Eigen::Vector3d(t >= 1.0 ? 1.0 : 0.0, t >= 2.0 ? 20.0 : 0.0, t >= 3.0 ? -10.0 : 0.0);
  }
};

void check_signal(const char* what, double err, double dev_r, double dev_b, double size) {
  const double dev = std::max(dev_r, dev_b);  // new signs per sample / one sign per entry
  std::printf("  %-4s float - double %.3g (relative %.3g), dev %.3g / %.3g (varying / bias), tolerance 2 dev = "
              "%.3g (ratio %.2f)\n",
              what, err, err / size, dev_r, dev_b, 2.0 * dev, err / (2.0 * dev));
  CHECK_LT(err, 2.0 * dev);
  CHECK(err > 0.0);
}
}  // namespace

int main() {
  const double Ts = 1e-3;
  using Cf = decltype(make_ndobrc<float>());
  using Cd = decltype(make_ndobrc<double>());
  static_assert(std::is_same<Cf::Input, Eigen::Matrix<float, 1, 1>>::value &&
                    std::is_same<Cf::Reference, float>::value,
                "the float NDOBRC");
  static_assert(std::is_same<Cd::Input, Eigen::Matrix<double, 1, 1>>::value &&
                    std::is_same<pl::MissilePitchModel::State, Eigen::Vector3d>::value &&
                    std::is_same<dobc::Ndic<pl::MissilePitchModel>::Triple, dobc::ReferenceTriple>::value,
                "double by default");

  // ---- 1. the loop ---------------------------------------------------------------------------
  const pl::MissilePitch plant;
  const Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  const long n = 4000;
  auto dhat = [](const auto& l) { return l.controller().inner().disturbance_estimate(); };
  dobc_test::FloatRounding pert, bias;
  bias.fixed = true;
  const auto d = dobc_test::run_float_loop(plant, dobc::make_loop(make_ndobrc<double>()), Steps{}, 10.0, x0, Ts, 10,
                                           n, dhat);
  const auto f = dobc_test::run_float_loop(plant, dobc::double_boundary(dobc::make_loop(make_ndobrc<float>())),
                                           Steps{}, 10.0, x0, Ts, 10, n, dhat);
  const auto p = dobc_test::run_float_loop(plant, dobc::make_loop(make_ndobrc<double>()), Steps{}, 10.0, x0, Ts, 10,
                                           n, dhat, &pert);
  const auto q = dobc_test::run_float_loop(plant, dobc::make_loop(make_ndobrc<double>()), Steps{}, 10.0, x0, Ts, 10,
                                           n, dhat, &bias);
  std::printf("Ch. 7 NDOBRC (7.50) on the missile, float vs double, Ts = 1 ms, 4 s\n");
  using dobc_test::max_abs;
  using dobc_test::max_abs_diff;
  CHECK(d.rejected == 0 && f.rejected == 0 && p.rejected == 0 && q.rejected == 0);
  check_signal("x", max_abs_diff(f.x, d.x), max_abs_diff(p.x, d.x), max_abs_diff(q.x, d.x), max_abs(d.x));
  check_signal("u", max_abs_diff(f.u, d.u), max_abs_diff(p.u, d.u), max_abs_diff(q.u, d.u), max_abs(d.u));
  check_signal("dhat", max_abs_diff(f.d, d.d), max_abs_diff(p.d, d.d), max_abs_diff(q.d, d.d), max_abs(d.d));
  // y = α + kq q at 4 s (constant disturbances since 3 s): at the command
  const double kq = pl::MissilePitchParams{}.kq;
  const double yd = d.x[0].back() + kq * d.x[1].back(), yf = f.x[0].back() + kq * f.x[1].back();
  std::printf("  y(4 s): double %.6f, float %.6f (command 10)\n", yd, yf);
  CHECK(std::abs(yd - 10.0) < 1e-2 && std::abs(yf - 10.0) < 1e-2);
  CHECK(std::abs(yf - yd) < 1e-4);

  // ---- 2. β(x) in float on the double trajectory ---------------------------------------------
  // the float β against the double β at the same (rounded) states, within 2 dev_β: dev_β the
  // deviation of a double β whose inputs (x, and f̄, g1, g2, h̄, ᾱ entry by entry) are rounded
  // by ±ε_f/2 (random sign), the conditioning of (7.19) measured at each state
  {
    const pl::MissilePitchModel md;
    const pl::MissilePitchModelOf<float> mf;
    const dobc::NdobrcLaw<pl::MissilePitchModel> ld(dobc::Ndic<pl::MissilePitchModel>(md, 100.0, 20.0));
    const dobc::NdobrcLaw<pl::MissilePitchModelOf<float>> lf(dobc::Ndic<pl::MissilePitchModelOf<float>>(mf, 100.0, 20.0));
    dobc_test::FloatRounding pr;
    auto round_all = [&](auto m) {
      for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = pr(m.data()[i]);
      return m;
    };
    double err = 0.0, dev = 0.0, kmax = 0.0, rmin = 1.0;
    for (std::size_t k = 0; k < d.x[0].size(); k += 10) {
      const Eigen::Vector3d x = Eigen::Vector3d(d.x[0][k], d.x[1][k], d.x[2][k]).cast<float>().cast<double>();
      bool okd = false, okf = false, okp = false;
      const Eigen::RowVector3d bd = ld.beta(x, okd);
      const Eigen::RowVector3d bf = lf.beta(x.cast<float>(), okf).cast<double>();
      const Eigen::Vector3d xp = pr.vec(x);
      Eigen::RowVector3d bp;
      okp = dobc::ndobrc_gain(round_all(md.fbar(xp)), round_all(md.g1(xp)), round_all(md.g2(xp)),
                              round_all(md.hbar(xp)), round_all(ld.ndic().alpha_bar(xp)), bp);
      CHECK(okd && okf && okp);
      err = std::max(err, (bf - bd).cwiseAbs().maxCoeff());
      dev = std::max(dev, (bp - bd).cwiseAbs().maxCoeff());
      const Eigen::Matrix3d M = md.fbar(x) + md.g1(x) * ld.ndic().alpha_bar(x);
      const double rc = Eigen::PartialPivLU<Eigen::Matrix3d>(M).rcond();
      rmin = std::min(rmin, rc);
      kmax = std::max(kmax, 1.0 / rc);
    }
    std::printf("  beta(x) float vs double on the run: %.3g, tolerance 2 dev = %.3g (ratio %.2f); kappa(M) <= %.4g, "
                "rcond >= %.3g (the float floor %.3g)\n",
                err, 2.0 * dev, err / (2.0 * dev), kmax, rmin, double(dobc::detail::ndobrc_rcond_floor<float>()));
    CHECK_LT(err, 2.0 * dev);
    CHECK(err > 0.0);
    CHECK(rmin > double(dobc::detail::ndobrc_rcond_floor<float>()));  // float regular on the run
  }

  // ---- 3. contract and allocations -------------------------------------------------------------
  {
    std::vector<Eigen::Vector3f> ys;
    for (int k = 0; k < 40; ++k)
      ys.emplace_back(2.0f + 0.1f * k, 0.5f * std::sin(0.3f * k), -1.0f + 0.05f * k);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const Cf c = make_ndobrc<float>();
    Eigen::Vector3f bad = ys[11];
    bad(1) = nan;
    dobc_test::check_bad_sample_skipped("NDOBRC float, NaN x", c, Eigen::Matrix<float, 1, 1>::Zero(), Ts, ys, 10.0f,
                                        11, bad, dobc::StepStatus::rejected_nonfinite);
    bad = ys[11];
    bad(0) = FLT_MAX;  // the aerodynamic cubic overflows
    dobc_test::check_bad_sample_skipped("NDOBRC float, FLT_MAX alpha", c, Eigen::Matrix<float, 1, 1>::Zero(), Ts, ys,
                                        10.0f, 11, bad, dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("NDOBRC float", c, Eigen::Matrix<float, 1, 1>::Zero(), Ts, ys, 10.0f, 20);
    const pl::MissilePitchModelOf<float> mf;
    const auto ici = dobc::cascade(dobc::SecondOrderPrefilter<Eigen::Vector3f>(6.0, 0.8),
                                   dobc::NdicIntegral<pl::MissilePitchModelOf<float>>(mf, 20.0, 100.0, 20.0));
    dobc_test::check_bad_sample_skipped("NDIC+I float, FLT_MAX alpha", ici, Eigen::Matrix<float, 1, 1>::Zero(), Ts, ys,
                                        10.0f, 11, bad, dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("NDIC+I float", ici, Eigen::Matrix<float, 1, 1>::Zero(), Ts, ys, 10.0f, 20);
    auto loop = dobc::make_loop(make_ndobrc<float>());
    loop.start(0.0);
    long allocs = -1;
    float sink = 0.0f;
    {
      dobc_test::AllocGuard guard;
      for (int k = 0; k < 4000; ++k) sink += loop.update(k * Ts, ys[static_cast<std::size_t>(k % 40)], 10.0f)(0);
      allocs = guard.count();
    }
    CHECK(std::isfinite(sink));
    CHECK(allocs == 0);
  }
  return dobc_test::report("test_float_ndobc_missile");
}
