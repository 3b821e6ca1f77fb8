// Issue 29: the ENMPC law of Chapter 14 in float (EnmpcLaw<Model, float>, Enmpc, EnmpcKappa,
// make_enmpc_dobc over a float NDO; docs/precision.md "The ENMPC law in float").
//  1. The design numbers in double, cast once: the float law's K is the double K cast to float,
//     entry for entry; the double law is unchanged (tests/test_ch14.cpp, the bench's hand-written
//     comparison).
//  2. The float ENMPC + DO (the helicopter's output derivatives, A(x, d̂) and its solve, the NDO
//     (14.47) in float) passes the controller contract (a NaN and an overflowing sample rejected
//     and skipped bit for bit, save / restore), and Loop::update allocates nothing.
//  3. The Chapter 14 hover (ch14::Setup: ENMPC + DO, the trim-attitude forces and trims of
//     (14.75), the wind ramped in from 10 s) in float behind dobc::DoubleBoundary against the
//     double loop. The tolerance is the loop's measured sensitivity to float-size rounding: a
//     third, double loop whose measurement is perturbed at every sample by the largest rounding
//     of a float store, a relative ε_f/2 with random sign per entry; its deviation from the
//     double run, dev (per output), is the loop's response to rounding of that size. The float
//     update rounds each measured entry once on the boundary (as the perturbed run does) and the
//     quantities derived from it (Ȳ, the errors M_ρ, K M_ρ, b, A, the solve, the NDO's stages) a
//     few times more, each rounding of at most the same relative size; fewer than 9 such
//     roundings per entry adding like a random walk give at most √9 = 3 times dev, so the float
//     loop must stay within 3 dev (position, yaw, commands, estimates); and it must differ from
//     the double loop at all (it really runs in float).
//  4. The float loop keeps the DO's property: zero steady-state position and yaw error under the
//     constant disturbance, within the float loop's own rounding (3 dev of the final sample),
//     and the estimates reach the (14.75) trim-attitude forces.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "../examples/scenarios/ch14.hpp"
#include "dobc/controllers/enmpc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

using ch14::D;
using ch14::Plant;
using ch14::Ref;
using ch14::U;
using ch14::X;
using Xf = Eigen::Matrix<float, 14, 1>;
using Uf = Eigen::Matrix<float, 4, 1>;
using Reff = Eigen::Matrix<float, 18, 1>;
using Mat6x14f = Eigen::Matrix<float, 6, 14>;
constexpr double eps_f = std::numeric_limits<float>::epsilon();

// The NDO (14.47) in float: p(x) = l x, l constant (ch14::Pfun / Lfun in float)
struct Pf {
  Mat6x14f l;
  Eigen::Matrix<float, 6, 1> operator()(const Xf& x) const { return l * x; }
};
struct Lf {
  Mat6x14f l;
  Mat6x14f operator()(const Xf&) const { return l; }
};
auto float_ndo(const ch14::Setup& su, const X& x0) {
  const Plant plant(su.params);
  const Mat6x14f l = ch14::ndo_gain(su).cast<float>();
  auto o = dobc::make_nonlinear_do<14, 4, 6, float>(plant.f(), plant.g1(), plant.g2(), Pf{l}, Lf{l});
  o.initialize(x0.cast<float>(), 0.0);
  return o;
}
Plant plant_of(const ch14::Setup& su) { return Plant(su.params); }
dobc::EnmpcLaw<Plant, float> float_law(const ch14::Setup& su) {
  dobc::EnmpcSettings s;
  s.r = su.r;
  s.T = su.T;
  return dobc::EnmpcLaw<Plant, float>(Plant(su.params), {4, 4, 4, 2}, s);
}
auto float_enmpc_dobc(const ch14::Setup& su, const X& x0) {
  return dobc::make_enmpc_dobc(float_ndo(su, x0), float_law(su), ch14::trim_gain());
}

// The perturbed double controller of item 3: the rounding a float update makes, injected into
// a double ENMPC + DO at its size. A float evaluation rounds each sum to a relative eps_f/2 of
// its largest term: in the helicopter's acceleration rows (the NDO's f for u, v, w; the law's
// ẍ, ÿ, z̈ and their derivatives) the largest term is g (gravity against the hover thrust T ~ -g,
// cancelling to ~0), so those entries get an absolute eps_f/2 g of random sign at every
// evaluation; every other entry of f, Ȳ, b and A a relative eps_f/2; the measurement a relative
// eps_f/2 (the float store on the boundary); the observer's new state z a relative eps_f/2
// (its float store).
struct Noise {
  std::mt19937_64 g{2026};
  double sign() { return (g() & 1u) ? 0.5 * eps_f : -0.5 * eps_f; }
};
Noise& noise() {
  static Noise n;
  return n;
}
struct PerturbedF {
  Plant::F f;
  double g;
  X operator()(const X& x) const {
    X r = f(x);
    for (int i = 0; i < 14; ++i) r(i) += (i >= Plant::U && i <= Plant::W ? g : std::abs(r(i))) * noise().sign();
    return r;
  }
};
struct PerturbedModel {
  using State = Plant::State;
  using Disturbance = Plant::Disturbance;
  using Derivatives = Plant::Derivatives;
  Plant plant;
  template <class Dv>
  void output_derivatives(const X& x, const Eigen::MatrixBase<Dv>& d, Derivatives& out) const {
    X xp = x;
    for (int i = 0; i < 14; ++i) xp(i) += std::abs(x(i)) * noise().sign();
    plant.output_derivatives(xp, d, out);
    const double g = plant.p.g;
    for (int i = 0; i < 14; ++i) out.Y(i) += ((i % 4 >= 2 && i < 12) ? g : std::abs(out.Y(i))) * noise().sign();
    for (int i = 0; i < 4; ++i) out.b(i) += (i < 3 ? g : std::abs(out.b(i))) * noise().sign();
    for (int i = 0; i < 16; ++i) out.A(i) += std::abs(out.A(i)) * noise().sign();
  }
};
// the observer's new state z stored with a relative eps_f/2 (the float store of z)
using PNdo = dobc::NonlinearDo<14, 4, 6, PerturbedF, Plant::G1, Plant::G2, ch14::Pfun, ch14::Lfun>;
struct PerturbedNdo : PNdo {
  using PNdo::PNdo;
  dobc::StepStatus step(double dt, const U& u, const X& x) noexcept {
    const dobc::StepStatus st = PNdo::step(dt, u, x);
    if (st == dobc::StepStatus::ok) {
      D z = state();
      for (int i = 0; i < 6; ++i) z(i) += std::abs(z(i)) * noise().sign();
      set_state(time(), z, x);
    }
    return st;
  }
};
auto perturbed_loop(const ch14::Setup& su, const X& x0) {
  const Plant plant(su.params);
  const ch14::Mat6x14 l = ch14::ndo_gain(su);
  PerturbedNdo ndo(PerturbedF{plant.f(), su.params.g}, plant.g1(), plant.g2(), ch14::Pfun{l}, ch14::Lfun{l});
  ndo.initialize(x0);
  dobc::EnmpcSettings s;
  s.r = su.r;
  s.T = su.T;
  dobc::EnmpcLaw<PerturbedModel> law(PerturbedModel{plant}, {4, 4, 4, 2}, s);
  return dobc::make_loop(dobc::make_enmpc_dobc(std::move(ndo), std::move(law), ch14::trim_gain()));
}

struct Run {
  std::vector<std::array<double, 14>> v;  // x y z psi | u(4) | d_hat(6)
  bool ok = false;
};
template <class PlantT, class LoopT, class DistT>
Run run(const PlantT& plant, LoopT loop, DistT dist, const Ref& w, const X& x0, const ch14::Setup& su,
        double t_end) {
  auto sim = dobc::sim::simulate(plant, std::move(loop), std::move(dist), dobc::signals::smooth([w](double) { return w; }));
  Run r;
  const auto res = sim.run_sampled(0.0, t_end, su.Ts, su.substeps, x0, [&](const auto& s) {
    const auto dh = s.loop->controller().disturbance_estimate();
    std::array<double, 14> e{};
    e[0] = s.x(Plant::X);
    e[1] = s.x(Plant::Y);
    e[2] = s.x(Plant::Z);
    e[3] = s.x(Plant::PSI);
    for (int i = 0; i < 4; ++i) e[4 + i] = static_cast<double>(s.u(i));
    for (int i = 0; i < 6; ++i) e[8 + i] = static_cast<double>(dh(i));
    r.v.push_back(e);
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}
// max over the run of |a - b| in entry i
double dev(const Run& a, const Run& b, int i) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.v.size() && k < b.v.size(); ++k) m = std::max(m, std::abs(a.v[k][i] - b.v[k][i]));
  return m;
}

}  // namespace

int main() {
  const ch14::Setup su;
  using FloatCtl = decltype(float_enmpc_dobc(su, X::Zero()));
  static_assert(std::is_same<FloatCtl::Input, Uf>::value, "the float ENMPC + DO's input");
  static_assert(std::is_same<FloatCtl::Scalar, float>::value, "the float ENMPC + DO's scalar");
  static_assert(std::is_same<dobc::Enmpc<Plant, float>::Measurement, Xf>::value, "the float ENMPC");

  // ---- 1: the design numbers in double, cast once -------------------------------------------
  {
    const auto lf = float_law(su);
    const auto ld = ch14::make_law(su);
    const Eigen::Matrix<float, 4, 14> Kc = ld.gain().cast<float>();
    CHECK(lf.gain() == Kc);
    CHECK(std::abs(double(lf.gain()(0, 0)) - 1697.0) < 1.0);  // parameters.md g: K_x = [1697 707 141 16.5]
    // one command, float against double at the same (float-representable) point
    X x = ch14::hover_state(0.05, -0.03, -1.02, 0.01, -0.02, 0.01);
    x(Plant::U) = 0.1;
    x(Plant::R) = 0.2;
    x = x.cast<float>().cast<double>();
    const Ref w = ch14::hover_reference(0.0, 0.0, -1.0);
    U ud;
    Uf uf;
    CHECK(ld.control(x, w, D::Zero(), ud) == dobc::StepStatus::ok);
    CHECK(lf.control(x.cast<float>(), w.cast<float>(), Eigen::Matrix<float, 6, 1>::Zero(), uf) == dobc::StepStatus::ok);
    const double e = (uf.cast<double>() - ud).cwiseAbs().maxCoeff() / ud.cwiseAbs().maxCoeff();
    std::printf("one ENMPC command, float vs double: relative %.3g (%.1f eps_f)\n", e, e / eps_f);
    CHECK(e > 0.0);
    // singular A (zero thrust): named in float as in double
    X x0 = x;
    x0(Plant::COL) = -su.params.g / su.params.Z_col * -1.0;  // T = -g + Z_col δ_col = 0
    x0(Plant::W) = 0.0;
    CHECK(ld.control(x0, w, D::Zero(), ud) == dobc::StepStatus::rejected_singular);
    CHECK(lf.control(x0.cast<float>(), w.cast<float>(), Eigen::Matrix<float, 6, 1>::Zero(), uf) ==
          dobc::StepStatus::rejected_singular);
    // the float floor of the pivot tolerance (√ε_f): 1 % of the hover thrust is not singular, and
    // its command agrees with double
    CHECK(double(lf.pivot_tolerance()) == double(std::sqrt(FLT_EPSILON)));
    X x1 = x0;
    x1(Plant::COL) += 0.01 * su.params.g / -su.params.Z_col * -1.0;  // T = -0.01 g
    x1 = x1.cast<float>().cast<double>();
    CHECK(ld.control(x1, w, D::Zero(), ud) == dobc::StepStatus::ok);
    CHECK(lf.control(x1.cast<float>(), w.cast<float>(), Eigen::Matrix<float, 6, 1>::Zero(), uf) ==
          dobc::StepStatus::ok);
    const double e1 = (uf.cast<double>() - ud).cwiseAbs().maxCoeff() / ud.cwiseAbs().maxCoeff();
    // tolerance: A's x, y rows carry T, whose float sum -g + Z_col δ_col rounds to ε_f g
    // absolute (a relative 2 ε_f g / |T| of T with the two roundings), the rest a few ε_f,
    // amplified by cond_1(A)
    Plant::Derivatives der;
    plant_of(su).output_derivatives(x1, D::Zero(), der);
    const Eigen::Matrix4d Ai = der.A.fullPivLu().inverse();
    const double cond = der.A.cwiseAbs().colwise().sum().maxCoeff() * Ai.cwiseAbs().colwise().sum().maxCoeff();
    const double T1 = -su.params.g + su.params.Z_col * x1(Plant::COL);
    const double tol1 = (2.0 * eps_f * su.params.g / std::abs(T1) + 8.0 * eps_f) * cond;
    std::printf("1 %% of the hover thrust (T = %.4g): float vs double command, relative %.3g (tolerance %.3g, "
                "cond_1(A) %.3g)\n", T1, e1, tol1, cond);
    CHECK_LT(e1, tol1);
  }

  // ---- 3 + 4: the hover in float against double, the tolerance from the perturbed run --------
  ch14::Hover hv;
  hv.t_wind = 10.0;
  const double t_end = 20.0;
  const X xh = ch14::hover_state(0.0, 0.0, -1.0);
  const Ref wh = ch14::hover_reference(0.0, 0.0, -1.0);
  const Plant plant(su.params);
  const Run d = run(plant, ch14::make_enmpc_do_loop(su, xh), ch14::hover_disturbance(su, hv), wh, xh, su, t_end);
  const Run p = run(plant, perturbed_loop(su, xh), ch14::hover_disturbance(su, hv), wh, xh, su, t_end);
  const Run f = run(plant, dobc::double_boundary(dobc::make_loop(float_enmpc_dobc(su, xh))),
                    ch14::hover_disturbance(su, hv), wh, xh, su, t_end);
  CHECK(d.ok && p.ok && f.ok);
  CHECK(d.v.size() == f.v.size() && d.v.size() == p.v.size());
  const char* names[14] = {"x", "y", "z", "psi", "lat", "lon", "col_dd", "ped",
                           "dhx", "dhy", "dhz", "dhlat", "dhlon", "dhped"};
  double worst = 0.0;
  for (int i = 0; i < 14; ++i) {
    const double ef = dev(f, d, i), ep = dev(p, d, i);
    std::printf("hover, %-6s float - double %.3g, perturbed double - double (dev) %.3g: %.2f dev\n", names[i], ef, ep,
                ef / ep);
    CHECK(ep > 0.0);
    CHECK(ef > 0.0);
    CHECK_LT(ef, 3.0 * ep);
    worst = std::max(worst, ef / ep);
  }
  std::printf("hover: worst float error %.2f dev (tolerance 3 dev)\n", worst);
  {
    const auto& last = f.v.back();
    const auto& lastd = d.v.back();
    // zero steady-state offset in float (the DO), within the float loop's rounding
    for (int i = 0; i < 4; ++i) {
      const double target = i == 2 ? -1.0 : 0.0;
      CHECK_LT(std::abs(last[i] - target), std::abs(lastd[i] - target) + 3.0 * dev(p, d, i));
    }
    // (14.75): d_x = g sin θ0, d_y = -g cos θ0 sin φ0 plus the wind on d_x
    const double g = su.params.g;
    const double dx = g * std::sin(hv.theta0) + hv.wind, dy = -g * std::cos(hv.theta0) * std::sin(hv.phi0);
    std::printf("hover, t = %g s: d_hat_x %.6f (%.6f), d_hat_y %.6f (%.6f), float\n", t_end, last[8], dx, last[9], dy);
    CHECK(std::abs(last[8] - dx) < 1e-3);
    CHECK(std::abs(last[9] - dy) < 1e-3);
  }

  // ---- 2: contract and allocations -----------------------------------------------------------
  {
    std::vector<Xf> xs;
    for (int k = 0; k < 40; ++k) {
      Xf x = ch14::hover_state(0.02 * std::sin(0.2 * k), 0.01 * std::cos(0.3 * k), -1.0 + 0.01 * std::sin(0.1 * k))
                 .cast<float>();
      x(Plant::U) = 0.05f * std::cos(0.25f * k);
      x(Plant::THETA) = 0.01f * std::sin(0.15f * k);
      xs.push_back(x);
    }
    const Reff r = wh.cast<float>();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Xf bad = xs[0];
    bad(Plant::Z) = nan;
    Xf big = xs[0];
    big(Plant::U) = FLT_MAX;
    const auto c = float_enmpc_dobc(su, xh);
    dobc_test::check_bad_sample_skipped("ENMPC + DO <float>, NaN", c, Uf::Zero(), su.Ts, xs, r, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("ENMPC + DO <float>, FLT_MAX", c, Uf::Zero(), su.Ts, xs, r, 11, big,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("ENMPC + DO <float>", c, Uf::Zero(), su.Ts, xs, r, 20);
    const dobc::Enmpc<Plant, float> nom(float_law(su));
    dobc_test::check_bad_sample_skipped("Enmpc<float>, NaN", nom, Uf::Zero(), su.Ts, xs, r, 11, bad,
                                        dobc::StepStatus::rejected_nonfinite);
    auto loop = dobc::make_loop(float_enmpc_dobc(su, xh));
    loop.start(0.0);
    long allocs = 0;
    {
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int k = 0; k < 2000; ++k) sink += loop.update(k * su.Ts, xs[static_cast<std::size_t>(k % 40)], r)(0);
      allocs = guard.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(allocs == 0);
  }
  return dobc_test::report("test_float_enmpc");
}
