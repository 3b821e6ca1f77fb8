// Chapter 8 end to end (example (8.64), disturbances (8.67)): the numbers behind Figures 8.1
// and 8.2, from the same scenario code as examples/ch08_arbitrary_degree.cpp, plus the design
// layer (controllers/arbitrary_degree.hpp):
//  - relative degrees computed from the Lie derivatives: σ = (2, 2), ν = (1, 1) (book l.2840);
//    A(x), b(x), Γ(x) against the hand-derived expressions at several x;
//  - γ(x) = -1 when p = g (Remarks 8.3/8.4, SISO) and Γ = -A (Remark 8.7, MIMO) at several x;
//    the SISO mismatched gain (8.20) against its closed form;
//  - nominal recovery: NDOBC = baseline for t < 4 s (continuous: 1e-9; sampled: the NDO's
//    O(Ts^2) step error, order checked), both = the closed form r(1 - (1 + 7t)e^{-7t});
//  - under w = (2, -3): NDOBC offset-free (< 1e-3 of the step), the baseline offset equal to
//    the closed-loop prediction, integral control offset-free only slowly and with the
//    overshoot of its exactly linear nominal loop (c0 s + ci)/(s^3 + c1 s^2 + c0 s + ci);
//  - the curves inside the book's axis ranges; update() allocation-free; bad designs rejected.
#include <cmath>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "../examples/scenarios/ch08.hpp"
#include "dobc/lti/c2d.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {

using ch08::V2;
using ch08::X;
using Plant = ch08::Plant;

// ---- SISO test systems (example (3.8)'s f and g) ----------------------------------------------
struct Fs {
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 2, 1> operator()(const Xv& x) const {
    return Eigen::Matrix<typename Xv::Scalar, 2, 1>(x(1), x(0) * x(1));
  }
};
struct Gs {
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 2, 1> operator()(const Xv& x) const {
    using std::sin;
    using S = typename Xv::Scalar;
    const S s = sin(x(0));
    return Eigen::Matrix<S, 2, 1>(S(0.0), 1.0 + s * s);
  }
};
struct Pmismatched {  // d enters the first equation: ν = 1 < ρ = 2
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 2, 1> operator()(const Xv&) const {
    return Eigen::Matrix<typename Xv::Scalar, 2, 1>(1.0, 0.0);
  }
};
struct Gvanishing {  // L_g h = x1: zero at x0 = 0 but not near it
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 2, 1> operator()(const Xv& x) const {
    return Eigen::Matrix<typename Xv::Scalar, 2, 1>(x(0), 1.0);
  }
};
struct Hs {
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 1, 1> operator()(const Xv& x) const {
    return Eigen::Matrix<typename Xv::Scalar, 1, 1>(x(0));
  }
};
// ---- MIMO variants of (8.64) for the rejections ----------------------------------------------
struct Gsame {  // both inputs enter ẋ3: output 2 has no relative degree <= 2
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 4, 2> operator()(const Xv&) const {
    Eigen::Matrix<typename Xv::Scalar, 4, 2> g;
    g << 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0;
    return g;
  }
};
struct Gsingular {  // g = [e3 + e4, e3 + e4]: A = [1 1; -1 -1], rank 1
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 4, 2> operator()(const Xv&) const {
    Eigen::Matrix<typename Xv::Scalar, 4, 2> g;
    g << 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0;
    return g;
  }
};

std::vector<X> sample_states() {
  std::vector<X> xs;
  xs.push_back(X::Zero());
  xs.push_back((X() << 10.0, 20.0, -2.0, 3.0).finished());
  xs.push_back((X() << -1.3, 0.7, 2.2, -0.4).finished());
  xs.push_back((X() << 4.0, -5.5, 0.3, 8.0).finished());
  return xs;
}

void design_of_8_64(const ch08::Setup& su) {
  const ch08::Design d = ch08::make_design(su);
  CHECK(d.input_relative_degrees()[0] == 2 && d.input_relative_degrees()[1] == 2);
  CHECK(d.disturbance_relative_degrees()[0] == 1 && d.disturbance_relative_degrees()[1] == 1);
  const V2 r = su.r;
  for (const X& x : sample_states()) {
    const auto t = d.terms(x, r);
    const double x1 = x(0), x2 = x(1), x3 = x(2), x4 = x(3);
    // by hand: L_f h1 = x3 + sin x2, L_f h2 = -x4 + 0.1 x1^2
    CHECK_NEAR(t.A(0, 0), 1.0, 1e-14);
    CHECK_NEAR(t.A(0, 1), 0.0, 1e-14);
    CHECK_NEAR(t.A(1, 0), 0.0, 1e-14);
    CHECK_NEAR(t.A(1, 1), -1.0, 1e-14);
    CHECK_NEAR(t.b(0), x4 + std::cos(x2) * (-x4 + 0.1 * x1 * x1), 1e-12);
    CHECK_NEAR(t.b(1), 0.2 * x1 * (x3 + std::sin(x2)), 1e-12);
    CHECK_NEAR(t.v(0), -su.c0 * (x1 - r(0)) - su.c1 * (x3 + std::sin(x2)), 1e-12);
    CHECK_NEAR(t.v(1), -su.c0 * (x2 - r(1)) - su.c1 * (-x4 + 0.1 * x1 * x1), 1e-12);
    // D = [L_p L_f h] = [0 cos x2; 0.2 x1 0], Γ = -c1 [L_p h] - D (8.39)
    CHECK_NEAR(t.D(0, 1), std::cos(x2), 1e-14);
    CHECK_NEAR(t.D(1, 0), 0.2 * x1, 1e-14);
    CHECK_NEAR(t.Gamma(0, 0), -su.c1, 1e-14);
    CHECK_NEAR(t.Gamma(0, 1), -std::cos(x2), 1e-14);
    CHECK_NEAR(t.Gamma(1, 0), -0.2 * x1, 1e-14);
    CHECK_NEAR(t.Gamma(1, 1), -su.c1, 1e-14);
    // (8.49): C (A^i)^{-1} D^i = 0 for the compensated channel, i.e. c0 y_s offset vanishes:
    // the steady state of ξ̇^i = A^i ξ^i + D^i w has first entry 0 (σ = 2: D^i = [m1; -c1 m1])
  }
}

void matched_and_siso() {
  // Remark 8.3/8.4 (SISO, p = g): γ(x) = -1 at several x
  const Eigen::Vector2d x0 = Eigen::Vector2d::Zero();
  auto siso = dobc::make_arbitrary_degree_design<2, 1, 1, 2>(Fs{}, Gs{}, Gs{}, Hs{}, x0,
                                                             {{10.0, 30.0}});
  CHECK(siso.input_relative_degrees()[0] == 2);
  CHECK(siso.disturbance_relative_degrees()[0] == 2);  // ν = ρ
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.9, -2.0),
                                   Eigen::Vector2d(-1.7, 0.3), Eigen::Vector2d(3.0, 5.0)}) {
    CHECK_NEAR(siso.input_compensation_gain(x)(0, 0), -1.0, 1e-14);
    const double s = std::sin(x(0));
    CHECK_NEAR(siso.decoupling_matrix(x)(0, 0), 1.0 + s * s, 1e-14);  // L_g L_f h
  }
  // SISO mismatched (8.20): p = e1, ν = 1 < ρ = 2: γ = -(c1 L_p h + L_p L_f h)/L_g L_f h
  //   = -(30·1 + 0)/(1 + sin^2 x1)
  auto mis = dobc::make_arbitrary_degree_design<2, 1, 1, 2>(Fs{}, Gs{}, Pmismatched{}, Hs{}, x0,
                                                            {{10.0, 30.0}});
  CHECK(mis.disturbance_relative_degrees()[0] == 1);
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.4, 1.0), Eigen::Vector2d(-2.0, 0.5)}) {
    const double s = std::sin(x(0));
    CHECK_NEAR(mis.input_compensation_gain(x)(0, 0), -30.0 / (1.0 + s * s), 1e-12);
  }
  // Remark 8.7 (MIMO, p = g): Γ(x) = -A(x), u = A^{-1}(-b + v) - d̂
  const Plant plant;
  dobc::ArbitraryDegreeDesign<4, 2, 2, 2, Plant::F, Plant::G, Plant::G, Plant::H> matched(
      plant.f(), Plant::G{}, Plant::G{}, Plant::H{}, X::Zero(), {{49.0, 14.0}, {49.0, 14.0}});
  CHECK(matched.disturbance_relative_degrees()[0] == 2);
  for (const X& x : sample_states()) {
    const Eigen::Matrix2d K = matched.input_compensation_gain(x);
    CHECK((K + Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    const V2 dh(0.3, -1.1), r(1.0, 2.0);
    CHECK((matched.ndobc(x, r, dh) - (matched.baseline(x, r) - dh)).cwiseAbs().maxCoeff() < 1e-12);
  }
}

void rejections(const ch08::Setup& su) {
  const Plant plant;
  const X x0 = X::Zero();
  using Gains = std::vector<std::vector<double>>;
  auto make = [&](const Gains& c) {
    return ch08::Design(plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, x0, c);
  };
  CHECK_THROWS_NAMING(make({{49.0, 14.0}}), "c");                       // one list per output
  CHECK_THROWS_NAMING(make({{49.0, 14.0}, {49.0}}), "c");               // σ2 = 2 coefficients
  CHECK_THROWS_NAMING(make({{49.0, 14.0}, {49.0, NAN}}), "c");          // not finite
  CHECK_THROWS_NAMING(make({{49.0, -14.0}, {49.0, 14.0}}), "Hurwitz");  // s^2 - 14 s + 49
  CHECK_THROWS_NAMING(make({{-1.0, 14.0}, {49.0, 14.0}}), "Hurwitz");
  {
    X bad = x0;
    bad(2) = INFINITY;
    CHECK_THROWS_NAMING(ch08::Design(plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, bad,
                                     {{49.0, 14.0}, {49.0, 14.0}}),
                        "x0");
    CHECK_THROWS_NAMING(ch08::Design(plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, x0,
                                     {{49.0, 14.0}, {49.0, 14.0}}, -1.0),
                        "tol");
  }
  // no relative degree <= MaxDegree: L_g L_f^k h2 = 0 for k = 0, 1
  CHECK_THROWS_NAMING((dobc::ArbitraryDegreeDesign<4, 2, 2, 2, Plant::F, Gsame, Plant::P, Plant::H>(
                          plant.f(), Gsame{}, Plant::P{}, Plant::H{}, x0,
                          {{49.0, 14.0}, {49.0, 14.0}})),
                      "no input relative degree");
  // singular decoupling matrix
  CHECK_THROWS_NAMING(
      (dobc::ArbitraryDegreeDesign<4, 2, 2, 2, Plant::F, Gsingular, Plant::P, Plant::H>(
          plant.f(), Gsingular{}, Plant::P{}, Plant::H{}, x0, {{49.0, 14.0}, {49.0, 14.0}})),
      "A(x0)");
  // relative degree not defined at x0 (L_g h = x1 vanishes at 0 only)
  CHECK_THROWS_NAMING((dobc::make_arbitrary_degree_design<2, 1, 1, 2>(
                          Fs{}, Gvanishing{}, Gvanishing{}, Hs{}, Eigen::Vector2d::Zero(),
                          {{10.0, 30.0}})),
                      "not defined at x0");
  // the NDO (8.36) with λ(x) = -10 (x1, x2): error dynamics -l p = +10 I not Hurwitz
  {
    ch08::Setup bad = su;
    bad.lambda = -10.0;
    CHECK_THROWS_NAMING(ch08::make_ndo(bad), "p");
  }
  // integral gains: s^3 + 14 s^2 + 49 s + ci is Hurwitz iff ci < 686
  const ch08::Design d = ch08::make_design(su);
  CHECK_THROWS_NAMING(dobc::make_decoupling_integral_control(d, V2(25.0, 690.0)), "ci");
  CHECK_THROWS_NAMING(dobc::make_decoupling_integral_control(d, V2(0.0, 30.0)), "ci");
  dobc::make_decoupling_integral_control(d, V2(680.0, 680.0));  // inside: accepted
  CHECK(true);
}

// A(x) singular at run time (issue 27: no status ok over a wrong result): L_g h = x1 vanishes on
// x1 = 0, so the design is defined at x0 = (1, 0) and A(x) = 0 at x = (0, 0.5). The design's
// StepStatus overloads, the NDOBC's kappa and the integral controller report rejected_singular
// (u = 0, integral state kept) where the bool overloads only ever returned u = 0.
void singular_at_run_time() {
  const auto des = dobc::make_arbitrary_degree_design<2, 1, 1, 2>(
      Fs{}, Gvanishing{}, Gvanishing{}, Hs{}, Eigen::Vector2d(1.0, 0.0), {{10.0}});
  using D = std::decay_t<decltype(des)>;
  const D::State xs(0.0, 0.5), xr(0.8, 0.5);
  const D::Output r(0.3);
  const D::Disturbance dh(0.2);
  dobc::StepStatus st = dobc::StepStatus::ok;
  const D::Input us = des.ndobc(xs, r, dh, st);
  CHECK(st == dobc::StepStatus::rejected_singular);
  CHECK(us(0) == 0.0);
  bool finite = false;
  CHECK(des.ndobc(xs, r, dh, finite)(0) == 0.0 && finite);  // the bool form cannot tell
  // a regular state: ok, and the same command as the bool form; by hand (f = (x2, x1 x2),
  // g = p = (x1, 1), h = x1, relative degree 1): A = L_g h = x1, b = L_f h = x2,
  // v = -10 (x1 - r), Gamma = -D = -L_p h = -x1: u = (-x2 + v - x1 d) / x1
  const D::Input ur = des.ndobc(xr, r, dh, st);
  CHECK(st == dobc::StepStatus::ok);
  CHECK_NEAR(ur(0), (-0.5 - 10.0 * (0.8 - 0.3) - 0.8 * 0.2) / 0.8, 1e-12);
  CHECK(ur(0) == des.ndobc(xr, r, dh, finite)(0));
  des.baseline_plus(xs, r, D::Output(0.1), st);
  CHECK(st == dobc::StepStatus::rejected_singular);
  // the NDOBC's law as dobc::Ndobc calls it
  const dobc::ArbitraryDegreeKappa<D> kappa{des};
  kappa(0.0, xs, r, dh, st);
  CHECK(st == dobc::StepStatus::rejected_singular);
  CHECK_NEAR(kappa(0.0, xr, r, dh, st)(0), ur(0), 0.0);
  CHECK(st == dobc::StepStatus::ok);
  // the feedback-linearisation law: NaN at the singular state (the loop rejects it), not u = 0
  auto fl = dobc::make_feedback_linearisation(des);
  fl.start(0.0, D::Input::Zero());
  const D::Input ub = fl.update(0.0, 0.01, xr, r, D::Input::Zero());
  CHECK(fl.status() == dobc::StepStatus::ok && std::isfinite(ub(0)));
  CHECK(fl.update(0.01, 0.01, xs, r, ub)(0) == ub(0));  // held
  CHECK(fl.status() == dobc::StepStatus::rejected_nonfinite);
  // integral control: rejected_singular, its integral and command kept
  auto integ = dobc::make_decoupling_integral_control(des, D::Output(5.0));
  integ.start(0.0, D::Input::Zero());
  const D::Input u1 = integ.update(0.0, 0.0, xr, r, D::Input::Zero());
  CHECK(integ.status() == dobc::StepStatus::ok);
  integ.update(0.0, 0.01, xr, r, u1);
  const auto eta = integ.state();
  const D::Input u2 = integ.update(0.0, 0.01, xs, r, u1);
  CHECK(integ.status() == dobc::StepStatus::rejected_singular);
  CHECK(u2(0) == integ.update(0.0, 0.01, xs, r, u1)(0));
  CHECK(integ.state() == eta);
}

void allocation_free(const ch08::Setup& su) {
  auto ndobc = dobc::make_arbitrary_degree_ndobc(ch08::make_ndo(su), ch08::make_design(su));
  auto base = dobc::make_feedback_linearisation(ch08::make_design(su));
  auto integ = dobc::make_decoupling_integral_control(ch08::make_design(su), su.ci);
  const V2 u0 = V2::Zero();
  ndobc.start(0.0, u0);
  base.start(0.0, u0);
  integ.start(0.0, u0);
  X x = (X() << 0.5, 1.0, -0.2, 0.1).finished();
  V2 u1, u2, u3;
  {
    dobc_test::AllocGuard g;
    for (int k = 0; k < 10; ++k) {
      x(0) += 0.01;
      u1 = ndobc.update(0.01 * k, k ? 0.01 : 0.0, x, su.r, u1);
      u2 = base.update(0.01 * k, k ? 0.01 : 0.0, x, su.r, u2);
      u3 = integ.update(0.01 * k, k ? 0.01 : 0.0, x, su.r, u3);
    }
    CHECK(g.count() == 0);
  }
  CHECK(u1.allFinite() && u2.allFinite() && u3.allFinite());
  // a non-finite measurement: the NDO rejects the step, the integral is held, u stays finite
  X bad = x;
  bad(1) = NAN;
  const V2 eta = integ.state();
  CHECK(ndobc.update(0.2, 0.01, bad, su.r, u1).allFinite());
  CHECK(ndobc.rejected_samples() == 1);
  CHECK(integ.update(0.2, 0.01, bad, su.r, u3).allFinite());
  CHECK((integ.state() - eta).norm() == 0.0);
  CHECK(ndobc.update(0.21, 0.01, x, su.r, u1).allFinite());
}

// nominal closed form of the baseline and NDOBC: e'' + c1 e' + c0 e = 0 with (s + 7)^2
double nominal(double r, double t) { return r * (1.0 - (1.0 + 7.0 * t) * std::exp(-7.0 * t)); }

void figures(const ch08::Setup& su) {
  const ch08::Trace nd = ch08::run(su, ch08::Method::ndobc);
  const ch08::Trace bl = ch08::run(su, ch08::Method::baseline);
  const ch08::Trace in = ch08::run(su, ch08::Method::integral);
  const auto& t = nd.log.time();
  CHECK(t.size() == 20001 && bl.log.rows() == 20001 && in.log.rows() == 20001);
  const std::size_t i4 = ch08::index_at(nd, 4.0);  // first sample at 4 s
  CHECK_NEAR(t[i4], 4.0, 1e-12);

  // nominal performance recovery (Remark 8.8), continuous form: NDOBC = baseline for t < 4
  double dy = 0.0, du = 0.0, dcf = 0.0, dh = 0.0;
  for (std::size_t i = 0; i < i4; ++i) {
    for (const char* c : {"y1", "y2"}) dy = std::max(dy, std::abs(nd.log.column(c)[i] - bl.log.column(c)[i]));
    for (const char* c : {"u1", "u2"}) du = std::max(du, std::abs(nd.log.column(c)[i] - bl.log.column(c)[i]));
    dcf = std::max(dcf, std::abs(nd.log.column("y1")[i] - nominal(su.r(0), t[i])));
    dcf = std::max(dcf, std::abs(nd.log.column("y2")[i] - nominal(su.r(1), t[i])));
    dh = std::max({dh, std::abs(nd.log.column("dhat1")[i]), std::abs(nd.log.column("dhat2")[i])});
  }
  CHECK(dy < 1e-9);
  CHECK(du < 1e-9);
  CHECK(dh < 1e-9);    // d̂ ≡ 0 before the disturbance
  CHECK(dcf < 1e-8);   // both are the linear closed form (exact feedback linearisation)
  // and they separate once the disturbance acts
  CHECK(std::abs(nd.log.column("y1")[ch08::index_at(nd, 6.0)] -
                 bl.log.column("y1")[ch08::index_at(bl, 6.0)]) > 0.1);

  // under w = (2, -3), just before 8 s
  const std::size_t i8 = ch08::index_at(nd, 8.0) - 1;
  for (int ch = 0; ch < 2; ++ch) {
    const char* y = ch == 0 ? "y1" : "y2";
    CHECK(std::abs(nd.log.column(y)[i8] - su.r(ch)) < 1e-3 * su.r(ch));
    CHECK(std::abs(nd.log.column(y)[i8] - su.r(ch)) < 1e-8);  // it is in fact exponential
  }
  const V2 ys = ch08::baseline_steady_state(su, V2(2.0, -3.0));
  CHECK_NEAR(bl.log.column("y1")[i8], ys(0), 1e-6);  // 10.5146
  CHECK_NEAR(bl.log.column("y2")[i8], ys(1), 1e-6);  // 19.2287
  CHECK(ys(0) - su.r(0) > 0.5 && ys(1) - su.r(1) < -0.75);
  // the disturbance estimate is exact in the constant phase
  CHECK_NEAR(nd.log.column("dhat1")[i8], 2.0, 1e-8);
  CHECK_NEAR(nd.log.column("dhat2")[i8], -3.0, 1e-8);

  // integral control: the nominal loop of channel i is exactly linear,
  // e''' + c1 e'' + c0 e' + ci e = 0 in (η, e, e'), e(0) = -r; its exact ZOH discretisation
  // on the run's grid gives the response the nonlinear loop must follow for t < 4
  for (int ch = 0; ch < 2; ++ch) {
    Eigen::Matrix3d A;
    A << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -su.ci(ch), -su.c0, -su.c1;
    const auto ab = dobc::lti::c2d_zoh(A, Eigen::Vector3d::Zero(), su.h);
    Eigen::Vector3d s(0.0, -su.r(ch), 0.0);
    const char* y = ch == 0 ? "y1" : "y2";
    double dev = 0.0, peak_lin = -1e300;
    for (std::size_t i = 0; i < i4; ++i) {
      dev = std::max(dev, std::abs(in.log.column(y)[i] - (su.r(ch) + s(1))));
      peak_lin = std::max(peak_lin, su.r(ch) + s(1));
      s = ab.Ad * s;
    }
    CHECK(dev < 1e-7);
    const double os = (ch08::max_over(in, y, 0.0, 4.0) - su.r(ch)) / su.r(ch);
    CHECK_NEAR(os, (peak_lin - su.r(ch)) / su.r(ch), 1e-7);
    CHECK(os > 0.10);  // 11.2 % (y1, ci = 25) and 13.0 % (y2, ci = 30)
    CHECK((ch08::max_over(nd, y, 0.0, 4.0) - su.r(ch)) / su.r(ch) < 1e-9);  // no overshoot
  }
  // ... and it removes the offset only slowly: still 0.09 (y1) at 8 s, where NDOBC is at 1e-8
  CHECK(std::abs(in.log.column("y1")[i8] - su.r(0)) > 0.05);
  CHECK(ch08::iae(in, "y1", su.r(0), 4.0, 8.0) > 5.0 * ch08::iae(nd, "y1", su.r(0), 4.0, 8.0));
  CHECK(ch08::iae(bl, "y1", su.r(0), 8.0, 20.0) > 10.0 * ch08::iae(nd, "y1", su.r(0), 8.0, 20.0));
  // the summary's IAE_a_b is sim::metrics::iae over exactly [a, b] (it was a rectangle rule
  // over [a, b)): the trapezoid of the samples from t = a to t = b inclusive
  {
    const auto& yv = in.log.column("y1");
    const std::size_t j4 = ch08::index_at(in, 4.0), j8 = ch08::index_at(in, 8.0);
    CHECK_NEAR(t[j8], 8.0, 1e-12);
    double trap = 0.0;
    for (std::size_t i = j4; i < j8; ++i)
      trap += 0.5 * (t[i + 1] - t[i]) * (std::abs(yv[i] - su.r(0)) + std::abs(yv[i + 1] - su.r(0)));
    CHECK_NEAR(ch08::iae(in, "y1", su.r(0), 4.0, 8.0), trap, 1e-12);
    CHECK_THROWS_NAMING(ch08::iae(in, "y1", su.r(0), 4.0005, 8.0), "a");  // not a recorded time
    CHECK_THROWS_NAMING(ch08::iae(in, "y1", su.r(0), 4.0, 7.9995), "b");
  }

  // the book's axis ranges (Figure 8.1: inputs; Figure 8.2: outputs), t in [0, 20]
  for (const ch08::Trace* tr : {&nd, &bl, &in}) {
    CHECK_AXIS_RANGE("Fig 8.1(a) u1", tr->log, -400.0, 800.0, "u1");
    CHECK_AXIS_RANGE("Fig 8.1(b) u2", tr->log, -1200.0, 600.0, "u2");
    CHECK_AXIS_RANGE("Fig 8.2(a) y1", tr->log, 0.0, 14.0, "y1");
    CHECK_AXIS_RANGE("Fig 8.2(b) y2", tr->log, 0.0, 30.0, "y2");
    CHECK_NEAR(tr->log.time().back(), 20.0, 1e-9);
  }
}

// integral control does remove a constant offset, given time: w = (2, -3) from 4 s on
void integral_long_run(const ch08::Setup& su) {
  struct ConstantW {
    V2 operator()(double t) const { return t < 4.0 ? V2::Zero() : V2(2.0, -3.0); }
    double next_breakpoint(double t) const { return t < 4.0 ? 4.0 : dobc::signals::never; }
  };
  const V2 r = su.r;
  auto sim = dobc::sim::simulate(Plant{}, ch08::make_integral_loop(su), ConstantW{},
                                 dobc::signals::smooth([r](double) { return r; }));
  X xf = X::Zero();
  double e1 = 0.0;
  sim.run_continuous(0.0, 40.0, 1e-2, su.x0, [&](const auto& s) {
    xf = s.x;
    if (std::abs(s.t - 8.0) < 1e-9) e1 = s.x(0) - r(0);
  });
  CHECK(std::abs(e1) > 0.05);
  CHECK(std::abs(xf(0) - r(0)) < 1e-3 * r(0));
  CHECK(std::abs(xf(1) - r(1)) < 1e-3 * r(1));
}

// sampled form (what a target runs): the NDO's own step (RK4 with the measured state
// interpolated) makes d̂ deviate from 0 by O(Ts^2) before the disturbance, so the sampled
// NDOBC follows the sampled baseline to O(Ts^2)
double sampled_nominal_gap(const ch08::Setup& su, double Ts) {
  const V2 r = su.r;
  std::vector<V2> yb, yn;
  auto sb = dobc::sim::simulate(Plant{}, ch08::make_baseline_loop(su), ch08::Disturbance867{},
                                dobc::signals::smooth([r](double) { return r; }));
  sb.run_sampled(0.0, 3.99, Ts, 10, su.x0, [&](const auto& s) { yb.push_back(s.x.template head<2>()); });
  auto sn = dobc::sim::simulate(Plant{}, ch08::make_ndobc_loop(su), ch08::Disturbance867{},
                                dobc::signals::smooth([r](double) { return r; }));
  sn.run_sampled(0.0, 3.99, Ts, 10, su.x0, [&](const auto& s) { yn.push_back(s.x.template head<2>()); });
  double gap = 0.0;
  for (std::size_t i = 0; i < std::min(yb.size(), yn.size()); ++i)
    gap = std::max(gap, (yb[i] - yn[i]).cwiseAbs().maxCoeff());
  CHECK(yb.size() == yn.size() && yb.size() > 100);
  return gap;
}

}  // namespace

int main() {
  const ch08::Setup su;
  design_of_8_64(su);
  matched_and_siso();
  rejections(su);
  singular_at_run_time();
  allocation_free(su);
  figures(su);
  integral_long_run(su);
  {
    const double g1 = sampled_nominal_gap(su, 0.01), g2 = sampled_nominal_gap(su, 0.005);
    std::printf("sampled NDOBC - baseline for t < 4 s: %.3g (Ts = 10 ms), %.3g (Ts = 5 ms)\n", g1, g2);
    CHECK(g1 < 1e-2);
    CHECK(g1 / g2 > 3.0);  // second order in Ts
  }
  return dobc_test::report("test_ch08");
}
