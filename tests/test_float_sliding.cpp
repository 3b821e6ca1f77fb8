// Float run-time path of the sliding-mode laws Smc (9.2), IntegralSmc (9.5)-(9.6), Ntsmc
// (9.27)-(9.28) and FtdoNtsmc (9.31)-(9.34) (issue 29; docs/precision.md, "The sliding-mode laws
// in float"). DobSmc in float: tests/test_float_smc.cpp.
//  1. Replay with the book's sgn law, worst-case bounds: the double closed loop of the book
//     example is run, and each of its samples x is fed, rounded to float, to the float law and,
//     unrounded, to the double law. With u = FLT_EPSILON / 2 (the unit roundoff) every input
//     is off by at most u |x_i|, and every float operation by at most u times its result
//     (1 ulp for std::exp, std::pow in float), so first-order error analysis bounds
//     |s_f - s_d| by b_s and, while sgn(s_f) = sgn(s_d), |u_f - u_d| by b_u (the sums of the
//     terms' sizes in the comments below; the rounded exponents p/q and 2 - p/q of NTSMC add
//     |Δr| |ln|x2|| |x2|^r). A sgn flip is allowed only where |s_d| <= b_s: near the switching
//     surface the sgn law turns a rounding of s into a jump of 2k/b, and the test asserts that
//     it happens nowhere else. IntegralSmc's η is set to the double one (rounded) before each
//     sample (a one-step replay: the accumulation is the closed loop's business, item 2).
//  2. Closed loop (the float loop behind dobc::DoubleBoundary in the double simulator) against
//     the double loop: Smc, IntegralSmc on scenario 1 of (9.25) (Figs. 9.2-9.3), Ntsmc and
//     FtdoNtsmc on (9.26) (Figs. 9.7-9.8). A switching law with sgn chatters, and float and
//     double switch at different samples: their difference is the chattering band, not
//     rounding. Smc, IntegralSmc and Ntsmc are therefore compared with a boundary layer
//     φ = 0.05 (PROPOSED for this test); FTDO-NTSMC's law (9.34) is continuous and is compared
//     as the book has it. Tolerance: the loop's sensitivity to float-size rounding, measured
//     (the method of tests/test_float_nonlinear.cpp): a third, double loop whose controller
//     sees every measurement entry, its new state (η; the FTDO's z) and its command perturbed
//     by the largest rounding of a float store with random sign (relative u; the command by u
//     times the sizes of the law's terms, the terms of s multiplied by k/φ), dev = its
//     deviation from the double run; the float loop must stay within 2 dev. The book's sgn
//     laws in float are also checked against what the theory says of the loop: SMC's offset
//     x1 = d/c (9.4), I-SMC and FTDO-NTSMC offset-free.
//  3. Every float controller passes the controller contract (NaN and FLT_MAX samples rejected
//     whole, bit for bit; save / restore); Loop::update allocates nothing.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "../examples/scenarios/ch09.hpp"
#include "dobc/controllers/sliding_mode.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/finite_time.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

constexpr double eps_f = std::numeric_limits<float>::epsilon();
constexpr double uf = eps_f / 2.0;  // the unit roundoff of float
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V1f = Eigen::Matrix<float, 1, 1>;
using V2f = Eigen::Matrix<float, 2, 1>;
using P1 = ch09::Plant1;
using P2 = ch09::Plant2;
using dobc_test::rel_diff;

// The FTDO (9.31) of (9.26) in the scalar of x: f(t, x, u) = [x2, a(x) + b u] (ch09::FtdoF)
struct FtdoFS {
  P2 m;
  template <class S>
  Eigen::Matrix<S, 2, 1> operator()(double, const Eigen::Matrix<S, 2, 1>& x,
                                    const Eigen::Matrix<S, 1, 1>& u) const {
    return Eigen::Matrix<S, 2, 1>(x(1), m.a(x) + m.b(x) * u(0));
  }
};
auto float_ftdo(const ch09::Setup& su) {
  auto o = dobc::make_finite_time_do<2, 1, 1, 2, float>(Eigen::Vector2d(1.0, 0.0),
                                                      Eigen::Vector3d(3.0, 1.5, 1.1), su.L, FtdoFS{});
  o.initialize(ch09::x0_926().cast<float>(), 0.0);
  return o;
}

// the sizes of a(x) = a1 x1 + a2 x2 + a3 e^{x1} (Example9_25 and 9_26 share the PROPOSED a)
template <class M>
double a_terms(const M& m, const V2& x) {
  return std::abs(m.p.a1 * x(0)) + std::abs(m.p.a2 * x(1)) + std::abs(m.p.a3 * std::exp(x(0)));
}
// |∂a/∂x1| |x1| + |∂a/∂x2| |x2| (the first-order effect of relative input errors on a)
template <class M>
double a_sens(const M& m, const V2& x, double c1 = 0.0, double c2 = 0.0) {
  return std::abs(m.p.a1 + m.p.a3 * std::exp(x(0)) + c2) * std::abs(x(0)) +
         std::abs(m.p.a2 + c1) * std::abs(x(1));
}

// ---- the perturbed double controller (item 2) ---------------------------------------------
struct Rng {
  std::mt19937 gen{29};
  double sign() { return (gen() & 1u) ? 1.0 : -1.0; }
};
template <class C, class StatePert>
class Perturbed {  // copy-assignable (the Loop's rollback): the terms in a std::function
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using State = typename C::State;
  using Terms = std::function<double(const C&, const V2&)>;
  Perturbed(C c, Terms t, StatePert sp, Terms bias = Terms())
      : c_(std::move(c)), terms_(std::move(t)), sp_(sp), bias_(std::move(bias)) {}
  void start(double t0, const Input& u) { c_.start(t0, u); }
  const Input& update(double t, double dt, const Measurement& x, const Reference& r,
                      const Input& ua) noexcept {
    Measurement xp = x;
    for (Eigen::Index i = 0; i < xp.size(); ++i) xp(i) *= 1.0 + rng_.sign() * uf;
    u_ = c_.update(t, dt, xp, r, ua);
    if (c_.status() == dobc::StepStatus::ok) {
      sp_(c_, xp, rng_);
      u_(0) += rng_.sign() * uf * terms_(c_, xp);
      if (bias_) u_(0) += bias_(c_, xp);  // the fixed error of the constants rounded to float
    }
    return u_;
  }
  dobc::StepStatus status() const noexcept { return c_.status(); }
  State state() const { return c_.state(); }
  double disturbance_estimate() const { return ch09::dhat_of(c_); }

 private:
  C c_;
  Terms terms_;
  StatePert sp_;
  Terms bias_;
  Rng rng_;
  Input u_ = Input::Zero();
};
struct NoStatePert {
  template <class C>
  void operator()(C&, const V2&, Rng&) const {}
};
struct EtaPert {  // IntegralSmc: η rounded
  template <class C>
  void operator()(C& c, const V2&, Rng& r) const {
    auto s = c.snapshot();
    s.eta *= 1.0 + r.sign() * uf;
    c.restore(s);
  }
};
struct ObserverPert {  // the observer's new state rounded (y held)
  template <class C>
  void operator()(C& c, const V2& x, Rng& r) const {
    auto& o = c.observer();
    auto z = o.state();
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) *= 1.0 + r.sign() * uf;
    o.set_state(o.time(), z, x);
  }
};
template <class C, class T, class SP, class B = std::nullptr_t>
auto perturbed_loop(C c, T t, SP sp, B bias = nullptr) {
  using PC = Perturbed<C, SP>;
  typename PC::Terms b;
  if constexpr (!std::is_same<B, std::nullptr_t>::value) b = bias;
  return dobc::make_loop(PC(std::move(c), typename PC::Terms(t), sp, b));
}
// a constant as the float law holds it
double as_float(double v) { return static_cast<double>(static_cast<float>(v)); }
double sat(double v) { return v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v); }

// ---- runs -----------------------------------------------------------------------------------
struct Run {
  std::vector<double> x1, x2, u, dh;
  bool ok = false;
};
template <class C>
double dhat_any(const C& c) {
  if constexpr (ch09::has_dhat<C>::value) return static_cast<double>(c.disturbance_estimate());
  else return 0.0;
}
template <class Plant, class LoopT, class Dist>
Run run(LoopT loop, Dist dist, const V2& x0, double T, const ch09::Setup& su) {
  auto sim = dobc::sim::simulate(Plant{}, std::move(loop), std::move(dist), dobc::signals::constant(0.0));
  Run r;
  const auto res = sim.run_sampled(0.0, T, su.Ts, su.substeps, x0, [&](const auto& s) {
    r.x1.push_back(s.x(0));
    r.x2.push_back(s.x(1));
    r.u.push_back(s.u(0));
    r.dh.push_back(dhat_any(s.loop->controller()));
  });
  r.ok = res.ok() && res.rejected_samples == 0;
  return r;
}

// float vs double within 2 dev (dev: the perturbed double run), per signal
void compare(const char* what, const Run& d, const Run& f, const Run& p, bool with_dhat) {
  CHECK(d.ok && f.ok && p.ok);
  const double e1 = rel_diff(f.x1, d.x1), e2 = rel_diff(f.x2, d.x2), eu = rel_diff(f.u, d.u);
  const double v1 = rel_diff(p.x1, d.x1), v2 = rel_diff(p.x2, d.x2), vu = rel_diff(p.u, d.u);
  std::printf("%s: float - double (dev of the perturbed run): x1 %.3g (%.3g), x2 %.3g (%.3g), u %.3g (%.3g)",
              what, e1, v1, e2, v2, eu, vu);
  CHECK(v1 > 0.0 && v2 > 0.0 && vu > 0.0);
  CHECK_LT(e1, 2.0 * v1);
  CHECK_LT(e2, 2.0 * v2);
  CHECK_LT(eu, 2.0 * vu);
  if (with_dhat) {
    const double ed = rel_diff(f.dh, d.dh), vd = rel_diff(p.dh, d.dh);
    std::printf(", d_hat %.3g (%.3g)", ed, vd);
    CHECK(vd > 0.0);
    CHECK_LT(ed, 2.0 * vd);
  }
  std::printf("\n");
}

// ---- replay (item 1) ----------------------------------------------------------------------
struct ReplayStats {
  int flips = 0, violations = 0;
  double worst = 0.0;  // max |u_f - u_d| / b_u over the samples without a flip
};
double sgn(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }
// one sample: s and u of both laws and their bounds
void replay_sample(ReplayStats& st, double sd, double sf, double ud, double uf_, double bs, double bu,
                   double k_over_b) {
  if (sgn(sd) == sgn(sf) && sd != 0.0) {
    st.worst = std::max(st.worst, std::abs(uf_ - ud) / bu);
    if (!(std::abs(uf_ - ud) <= bu) || !(std::abs(sf - sd) <= bs)) ++st.violations;
  } else {
    ++st.flips;  // allowed only next to the surface, and then a jump of at most 2 k / b
    if (!(std::abs(sd) <= bs) || !(std::abs(uf_ - ud) <= 2.0 * k_over_b + bu)) ++st.violations;
  }
}
void report_replay(const char* what, const ReplayStats& st, std::size_t n) {
  std::printf("%s replay (sgn, %zu samples): %d sgn flips (all with |s_d| <= b_s: %s), max |u_f - u_d| / b_u "
              "%.3g\n",
              what, n, st.flips, st.violations == 0 ? "yes" : "no", st.worst);
  CHECK(st.violations == 0);
  CHECK(st.worst > 0.0 && st.worst <= 1.0);
}

}  // namespace

int main() {
  const ch09::Setup su;
  const ch09::Scenario sc = ch09::scenario1();
  const double phi = 0.05;  // PROPOSED boundary layer of the closed-loop comparisons
  const P1 m1;
  const P2 m2;
  const auto d925 = dobc::signals::step(sc.t_d, sc.d);
  static_assert(std::is_same<dobc::Smc<P1, float>::Input, V1f>::value, "the float SMC");
  static_assert(std::is_same<dobc::IntegralSmc<P1, float>::State, V1f>::value, "the float I-SMC");
  static_assert(std::is_same<dobc::Ntsmc<P2, float>::Measurement, V2f>::value, "the float NTSMC");
  using FtF = decltype(dobc::make_ftdo_ntsmc(float_ftdo(su), m2, su.ntsmc, su.alpha));
  static_assert(std::is_same<FtF::Scalar, float>::value && std::is_same<FtF::Reference, float>::value,
                "the FTDO's scalar");
  const double c = su.c, k = sc.k;

  // ---- 1: replay with sgn ------------------------------------------------------------------
  {  // SMC (9.2), scenario 1 of (9.25)
    const Run d = run<P1>(ch09::smc(su, k), d925, sc.x0, sc.T, su);
    CHECK(d.ok);
    dobc::Smc<P1> cd(m1, c, k);
    dobc::Smc<P1, float> cf(m1, c, k);
    cd.start(0.0, V1::Zero());
    cf.start(0.0, V1f::Zero());
    ReplayStats st;
    for (std::size_t i = 0; i < d.x1.size(); ++i) {
      const V2 x(d.x1[i], d.x2[i]);
      const V2f xf = x.cast<float>();
      const double ud = cd.update(0.0, i ? su.Ts : 0.0, x, 0.0, V1::Zero())(0);
      const double u_f = cf.update(0.0, i ? su.Ts : 0.0, xf, 0.0f, V1f::Zero())(0);
      // s = x2 + c x1: inputs u (|x2| + c |x1|), the product and the sum u each
      const double bs = 3.01 * uf * (std::abs(x(1)) + c * std::abs(x(0)));
      // u = -(a + c x2 + k sgn s) / b: inputs through ∂(a + c x2)/∂x, six roundings on the terms,
      // one more ulp for e^{x1}
      const double bu = 1.01 * (uf * a_sens(m1, x, c) + 6.0 * uf * (a_terms(m1, x) + c * std::abs(x(1)) + k) +
                                2.0 * uf * std::exp(x(0)));
      replay_sample(st, cd.surface(x), cf.surface(xf), ud, u_f, bs, bu, k);
    }
    report_replay("SMC (9.25) scenario 1", st, d.x1.size());
  }
  {  // I-SMC (9.6), scenario 1: one-step replay (η of the float law set to the double one)
    const Run d = run<P1>(ch09::ismc(su, k), d925, sc.x0, sc.T, su);
    CHECK(d.ok);
    const double c1 = su.c1, c2 = su.c2;
    dobc::IntegralSmc<P1> cd(m1, c1, c2, k);
    dobc::IntegralSmc<P1, float> cf(m1, c1, c2, k);
    cd.start(0.0, V1::Zero());
    cf.start(0.0, V1f::Zero());
    const double h = 0.5 * su.Ts, dh = std::abs(static_cast<double>(static_cast<float>(h)) - h);
    ReplayStats st;
    for (std::size_t i = 0; i < d.x1.size(); ++i) {
      const V2 x(d.x1[i], d.x2[i]);
      const V2f xf = x.cast<float>();
      const double eta_prev = cd.integral(), x1p = i ? d.x1[i - 1] : 0.0;
      if (i > 0) {  // the float law starts the sample from the double state, rounded
        auto s = cf.snapshot();
        s.eta = static_cast<float>(eta_prev);
        s.x1_prev = static_cast<float>(x1p);
        cf.restore(s);
      }
      const double ud = cd.update(0.0, i ? su.Ts : 0.0, x, 0.0, V1::Zero())(0);
      const double u_f = cf.update(0.0, i ? su.Ts : 0.0, xf, 0.0f, V1f::Zero())(0);
      const double eta = cd.integral();
      // η's error: the stored η and x1_prev, the inputs, h rounded, the sum, product and add
      const double E = i == 0 ? 0.0
                              : 1.01 * (uf * std::abs(eta_prev) + uf * std::abs(eta) +
                                        h * uf * (2.0 * std::abs(x1p) + std::abs(x(0))) +
                                        (dh + 2.0 * uf * h) * std::abs(x1p + x(0)));
      const double bs = 3.01 * uf * (std::abs(x(1)) + c1 * std::abs(x(0)) + c2 * std::abs(eta)) + c2 * E;
      const double bu = 1.01 * (uf * a_sens(m1, x, c1, c2) +
                                7.0 * uf * (a_terms(m1, x) + c1 * std::abs(x(1)) + c2 * std::abs(x(0)) + k) +
                                2.0 * uf * std::exp(x(0)));
      replay_sample(st, cd.surface(eta, x), cf.surface(cf.integral(), xf), ud, u_f, bs, bu, k);
    }
    report_replay("I-SMC (9.25) scenario 1", st, d.x1.size());
  }
  {  // NTSMC (9.28) on (9.26), Figs. 9.7-9.8
    const Run d = run<P2>(ch09::ntsmc(su), ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    CHECK(d.ok);
    const dobc::NtsmcGains g = su.ntsmc;
    dobc::Ntsmc<P2> cd(m2, g);
    dobc::Ntsmc<P2, float> cf(m2, g);
    cd.start(0.0, V1::Zero());
    cf.start(0.0, V1f::Zero());
    const double r = static_cast<double>(g.p) / g.q, e2 = 2.0 - r, br = g.beta / r;
    const double dr = std::abs(static_cast<double>(static_cast<float>(r)) - r);
    const double de2 = std::abs(static_cast<double>(static_cast<float>(e2)) - e2);
    ReplayStats st;
    for (std::size_t i = 0; i < d.x1.size(); ++i) {
      const V2 x(d.x1[i], d.x2[i]);
      const V2f xf = x.cast<float>();
      const double ud = cd.update(0.0, i ? su.Ts : 0.0, x, 0.0, V1::Zero())(0);
      const double u_f = cf.update(0.0, i ? su.Ts : 0.0, xf, 0.0f, V1f::Zero())(0);
      const double ax2 = std::abs(x(1)), lnx = ax2 > 0.0 ? std::abs(std::log(ax2)) : 0.0;
      const double pr = std::pow(ax2, r) / g.beta, pe = br * std::pow(ax2, e2);
      // s = x1 + x2^r / β: x1's input and the sum; x2's input (r u), pow (2 u), / β, the exponent
      const double bs = 1.01 * (2.0 * uf * std::abs(x(0)) + pr * (uf * (r + 4.0) + dr * lnx));
      // u = -(a + (β/r) x2^{2-r} + k sgn s) / b
      const double bu = 1.01 * (uf * a_sens(m2, x) + pe * (uf * (e2 + 4.0) + de2 * lnx) +
                                6.0 * uf * (a_terms(m2, x) + pe + g.k) + 2.0 * uf * std::exp(x(0)));
      replay_sample(st, cd.surface(x), cf.surface(xf), ud, u_f, bs, bu, g.k);
    }
    report_replay("NTSMC (9.26)", st, d.x1.size());
  }

  // ---- 2: closed loops ----------------------------------------------------------------------
  {  // SMC, boundary layer
    const auto terms = [&](const auto& cc, const V2& x) {
      (void)cc;
      return a_terms(m1, x) + c * std::abs(x(1)) + k + k / phi * (std::abs(x(1)) + c * std::abs(x(0)));
    };
    const Run d = run<P1>(dobc::make_loop(dobc::Smc<P1>(m1, c, k, phi)), d925, sc.x0, sc.T, su);
    const Run f = run<P1>(dobc::double_boundary(dobc::make_loop(dobc::Smc<P1, float>(m1, c, k, phi))), d925,
                          sc.x0, sc.T, su);
    // φ = 0.05 is not a float: the float law switches with φ_f (c = 5, k = 3 are exact)
    const auto bias = [&](const auto& cc, const V2& x) {
      const double s = cc.surface(x);
      return -k * (sat(s / as_float(phi)) - sat(s / phi)) / m1.p.b;
    };
    const Run p = run<P1>(perturbed_loop(dobc::Smc<P1>(m1, c, k, phi), terms, NoStatePert{}, bias), d925, sc.x0,
                          sc.T, su);
    compare("SMC (9.25) scenario 1, phi = 0.05", d, f, p, false);
    // a controller off by 16 eps_f in its gains is outside the tolerance (the test's resolution)
    const double g16 = 1.0 + 16.0 * eps_f;
    const Run w = run<P1>(dobc::make_loop(dobc::Smc<P1>(m1, c * g16, k * g16, phi)), d925, sc.x0, sc.T, su);
    std::printf("  gains off by 16 eps_f: x1 %.3g, u %.3g (2 dev: %.3g, %.3g)\n", rel_diff(w.x1, d.x1),
                rel_diff(w.u, d.u), 2.0 * rel_diff(p.x1, d.x1), 2.0 * rel_diff(p.u, d.u));
    CHECK(rel_diff(w.x1, d.x1) > 2.0 * rel_diff(p.x1, d.x1));
  }
  {  // SMC with sgn in float: the offset d/c of (9.4) (x1 inside the chattering band around it)
    const Run f = run<P1>(dobc::double_boundary(dobc::make_loop(dobc::Smc<P1, float>(m1, c, k))), d925, sc.x0,
                          sc.T, su);
    const Run d = run<P1>(ch09::smc(su, k), d925, sc.x0, sc.T, su);
    CHECK(f.ok && d.ok);
    std::printf("SMC sgn: x1(T) double %.6f, float %.6f (d/c = %.6f)\n", d.x1.back(), f.x1.back(), sc.d / c);
    CHECK_NEAR(f.x1.back(), sc.d / c, 2e-3);
    CHECK_NEAR(f.x1.back(), d.x1.back(), 2e-3);
  }
  {  // I-SMC, boundary layer
    const double c1 = su.c1, c2 = su.c2;
    const auto terms = [&](const auto& cc, const V2& x) {
      return a_terms(m1, x) + c1 * std::abs(x(1)) + c2 * std::abs(x(0)) + k +
             k / phi * (std::abs(x(1)) + c1 * std::abs(x(0)) + c2 * std::abs(static_cast<double>(cc.integral())));
    };
    const Run d = run<P1>(dobc::make_loop(dobc::IntegralSmc<P1>(m1, c1, c2, k, phi)), d925, sc.x0, sc.T, su);
    const Run f = run<P1>(dobc::double_boundary(dobc::make_loop(dobc::IntegralSmc<P1, float>(m1, c1, c2, k, phi))),
                          d925, sc.x0, sc.T, su);
    const auto bias = [&](const auto& cc, const V2& x) {
      const double s = cc.surface(cc.integral(), x);
      return -k * (sat(s / as_float(phi)) - sat(s / phi)) / m1.p.b;
    };
    const Run p = run<P1>(perturbed_loop(dobc::IntegralSmc<P1>(m1, c1, c2, k, phi), terms, EtaPert{}, bias), d925,
                          sc.x0, sc.T, su);
    compare("I-SMC (9.25) scenario 1, phi = 0.05", d, f, p, false);
    // with sgn in float: offset-free (x1 -> 0 after the step, (9.7))
    const Run fs = run<P1>(dobc::double_boundary(dobc::make_loop(dobc::IntegralSmc<P1, float>(m1, c1, c2, k))),
                           d925, sc.x0, sc.T, su);
    CHECK(fs.ok);
    std::printf("I-SMC sgn in float: x1(T) %.3g\n", fs.x1.back());
    CHECK(std::abs(fs.x1.back()) < 1e-3);
  }
  {  // NTSMC on (9.26), boundary layer
    const dobc::NtsmcGains g = su.ntsmc;
    const double r = static_cast<double>(g.p) / g.q;
    const auto terms = [&](const auto& cc, const V2& x) {
      (void)cc;
      return a_terms(m2, x) + g.beta / r * std::pow(std::abs(x(1)), 2.0 - r) + g.k +
             g.k / phi * (std::abs(x(0)) + std::pow(std::abs(x(1)), r) / g.beta);
    };
    const Run d = run<P2>(dobc::make_loop(dobc::Ntsmc<P2>(m2, g, phi)), ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    const Run f = run<P2>(dobc::double_boundary(dobc::make_loop(dobc::Ntsmc<P2, float>(m2, g, phi))),
                          ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    // the law (9.28) with p/q, 2 - p/q, β q/p and φ as the float law holds them, minus the
    // double law: the fixed error of the rounded constants (a random perturbation is not it)
    const auto law = [&](const V2& x, double rr, double ee, double br, double ph) {
      const double s = x(0) + dobc::signed_power(x(1), rr) / g.beta;
      return -(m2.a(x) + br * dobc::signed_power(x(1), ee) + g.k * sat(s / ph)) / m2.b(x);
    };
    const auto bias = [&](const auto& cc, const V2& x) {
      (void)cc;
      return law(x, as_float(r), as_float(2.0 - r), as_float(g.beta / r), as_float(phi)) -
             law(x, r, 2.0 - r, g.beta / r, phi);
    };
    const Run p = run<P2>(perturbed_loop(dobc::Ntsmc<P2>(m2, g, phi), terms, NoStatePert{}, bias), ch09::Dist926{},
                          ch09::x0_926(), 15.0, su);
    compare("NTSMC (9.26), phi = 0.05", d, f, p, false);
  }
  {  // FTDO-NTSMC on (9.26), the book's continuous law (9.34)
    const dobc::NtsmcGains g = su.ntsmc;
    const double r = static_cast<double>(g.p) / g.q;
    const auto terms = [&](const auto& cc, const V2& x) {
      const double dh = cc.disturbance_estimate(), xb = x(1) + dh;
      const double s = x(0) + dobc::signed_power(xb, r) / g.beta;
      return a_terms(m2, x) + g.beta / r * std::pow(std::abs(xb), 2.0 - r) + std::abs(cc.v1()) +
             g.k * std::pow(std::abs(s), su.alpha);
    };
    const Run d = run<P2>(ch09::ftdo_ntsmc(su), ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    const Run f = run<P2>(dobc::double_boundary(
                              dobc::make_loop(dobc::make_ftdo_ntsmc(float_ftdo(su), m2, g, su.alpha))),
                          ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    const Run p = run<P2>(perturbed_loop(dobc::make_ftdo_ntsmc(ch09::make_ftdo<1>(ch09::x0_926(), su.L), m2, g,
                                                               su.alpha),
                                         terms, ObserverPert{}),
                          ch09::Dist926{}, ch09::x0_926(), 15.0, su);
    compare("FTDO-NTSMC (9.26)", d, f, p, true);
    double du = 0.0, tmax = 0.0;
    for (std::size_t i = 0; i < d.u.size() && i < f.u.size(); ++i)
      if (std::abs(f.u[i] - d.u[i]) > du) du = std::abs(f.u[i] - d.u[i]), tmax = static_cast<double>(i) * su.Ts;
    std::printf("  FTDO-NTSMC max |u_f - u_d| = %.3g at t = %.3f s; one jump of the FTDO's top equation 2 lambda_2 L "
                "Ts = %.3g\n",
                du, tmax, 2.0 * 1.1 * su.L * su.Ts);
    std::printf("FTDO-NTSMC: x1(T) double %.3g, float %.3g\n", d.x1.back(), f.x1.back());
    CHECK(std::abs(f.x1.back()) < 1e-2);
  }

  // ---- 3: contract and allocations -----------------------------------------------------------
  {
    const double Ts = su.Ts;
    std::vector<V2f> xs;
    for (int i = 0; i < 60; ++i) xs.push_back(V2f(0.3f * std::cos(0.02f * i), -0.2f + 0.1f * std::sin(0.03f * i)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const V2f x_nan(nan, 0.0f), x_max(FLT_MAX, 0.0f);
    const auto rej = dobc::StepStatus::rejected_nonfinite;
    const dobc::Smc<P1, float> smc(m1, c, k);
    dobc_test::check_bad_sample_skipped("Smc<float> NaN", smc, V1f::Zero(), Ts, xs, 0.0f, 20, x_nan, rej);
    dobc_test::check_bad_sample_skipped("Smc<float> FLT_MAX", smc, V1f::Zero(), Ts, xs, 0.0f, 20, x_max, rej);
    dobc_test::check_save_restore("Smc<float>", smc, V1f::Zero(), Ts, xs, 0.0f, 30);
    const dobc::IntegralSmc<P1, float> is(m1, su.c1, su.c2, k);
    dobc_test::check_bad_sample_skipped("IntegralSmc<float> NaN", is, V1f::Zero(), Ts, xs, 0.0f, 20, x_nan, rej);
    dobc_test::check_bad_sample_skipped("IntegralSmc<float> FLT_MAX", is, V1f::Zero(), Ts, xs, 0.0f, 20, x_max,
                                        rej);
    dobc_test::check_save_restore("IntegralSmc<float>", is, V1f::Zero(), Ts, xs, 0.0f, 30);
    const dobc::Ntsmc<P2, float> nt(m2, su.ntsmc);
    dobc_test::check_bad_sample_skipped("Ntsmc<float> NaN", nt, V1f::Zero(), Ts, xs, 0.0f, 20, x_nan, rej);
    dobc_test::check_bad_sample_skipped("Ntsmc<float> FLT_MAX", nt, V1f::Zero(), Ts, xs, 0.0f, 20, x_max, rej);
    dobc_test::check_save_restore("Ntsmc<float>", nt, V1f::Zero(), Ts, xs, 0.0f, 30);
    const auto ft = dobc::make_ftdo_ntsmc(float_ftdo(su), m2, su.ntsmc, su.alpha);
    auto obs_accepted = [](const auto& cc) { return cc.last_observer_status() == dobc::StepStatus::ok; };
    dobc_test::check_bad_sample_skipped("FtdoNtsmc<float> NaN", ft, V1f::Zero(), Ts, xs, 0.0f, 20, x_nan, rej);
    dobc_test::check_bad_sample_skipped("FtdoNtsmc<float> FLT_MAX", ft, V1f::Zero(), Ts, xs, 0.0f, 20, x_max, rej);
    // x2 = 1e25: the float FTDO steps, (x2 + d_hat)^{5/3} overflows float in s, so u = -inf
    dobc_test::check_bad_sample_skipped("FtdoNtsmc<float> law overflow", ft, V1f::Zero(), Ts, xs, 0.0f, 20,
                                        V2f(0.0f, 1e25f), rej, obs_accepted,
                                        "the float FTDO accepted the step (the restore path)");
    dobc_test::check_save_restore("FtdoNtsmc<float>", ft, V1f::Zero(), Ts, xs, 0.0f, 30);
    // 0 allocations per Loop::update, each float loop
    auto count = [&](auto loop) {
      loop.start(0.0, V1f::Zero(), Ts);
      dobc_test::AllocGuard guard;
      float sink = 0.0f;
      for (int i = 0; i < 2000; ++i) sink += loop.update(i * Ts, xs[static_cast<std::size_t>(i % 60)], 0.0f)(0);
      const long n = guard.count();
      CHECK(std::isfinite(sink));
      return n;
    };
    CHECK(count(dobc::make_loop(smc)) == 0);
    CHECK(count(dobc::make_loop(is)) == 0);
    CHECK(count(dobc::make_loop(nt)) == 0);
    CHECK(count(dobc::make_loop(ft)) == 0);
  }
  // ---- a design value the float law cannot hold is a named error (validate::representable) --
  {
    CHECK_THROWS_NAMING((dobc::Smc<P1, float>(m1, c, 1e39)), "k");  // FLT_MAX is 3.4e38
    CHECK_THROWS_NAMING((dobc::Smc<P1, float>(m1, 1e-50, k)), "c");  // below 1.4e-45: 0
    CHECK_THROWS_NAMING((dobc::Smc<P1, float>(m1, c, k, 1e39)), "boundary_layer");
    CHECK_THROWS_NAMING((dobc::IntegralSmc<P1, float>(m1, c, 1e40, k)), "c2");
    dobc::NtsmcGains big = su.ntsmc;
    big.beta = 1e39;
    CHECK_THROWS_NAMING((dobc::Ntsmc<P2, float>(m2, big)), "beta");
    dobc::NtsmcGains bigk = su.ntsmc;
    bigk.k = 1e39;
    CHECK_THROWS_NAMING((dobc::Ntsmc<P2, float>(m2, bigk)), "k");
    CHECK_THROWS_NAMING(dobc::make_ftdo_ntsmc(float_ftdo(su), m2, bigk, su.alpha), "k");
    // the message says why
    CHECK(dobc_test::throws_naming([&] { dobc::Smc<P1, float>(m1, c, 1e39); },
                                   "cannot hold: it overflows to Inf"));
    // double holds them (what the value means for the loop is the user's design), and the
    // largest float gain is accepted
    bool accepted = true;
    try {
      const dobc::Smc<P1> sd(m1, c, 1e39);
      const dobc::Smc<P1, float> sf(m1, c, 3.0e38);
      (void)sd;
      (void)sf;
    } catch (const dobc::invalid_argument&) {
      accepted = false;
    }
    CHECK(accepted);
  }

  return dobc_test::report("test_float_sliding");
}
