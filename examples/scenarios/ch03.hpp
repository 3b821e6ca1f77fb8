#pragma once
// Chapter 3 scenarios (example (3.8)), shared by the example binary
// examples/ch03_nonlinear_do.cpp and the test tests/test_ch03.cpp, so that the figures and the
// asserted numbers come from the same code.
//
// Values from the book (FOUND): model (3.8), k1 = 10, k2 = 30, p(x) = λ x2 with λ = 1 and 10,
// d = 5 for t >= 6 s (Fig. 3.2); exosystem A = [0 2; -2 0], C = [1 0], p(x) = [λ1 x2, λ2 x2]^T
// with λ1 = λ2 = 10 (Fig. 3.4).
// PROPOSED (not printed in the book): x(0) = [1, 0]; observer started with d̂(0) = 0
// (ξ̂(0) = 0); exosystem initial state ξ(0) = [0, 3], i.e. d = 3 sin 2t (consistent with
// the -3..4 axis of Fig. 3.4); RK4 step h = 1e-3 s.
#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/ndobc.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_3_8.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch03 {

using Plant = dobc::plants::Example3_8;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;

struct Setup {
  V2 x0 = V2(1.0, 0.0);    // PROPOSED
  V2 xi0 = V2(0.0, 3.0);   // PROPOSED: d = 3 sin 2t
  double h = 1e-3;         // RK4 step [s]
  double t_step = 6.0;     // FOUND: d = 5 for t >= 6 s
  double d_step = 5.0;     // FOUND
};

inline V2 f(const V2& x) { return Plant::f(x); }
struct F {
  V2 operator()(const V2& x) const { return Plant::f(x); }
};
struct G1 {
  V2 operator()(const V2& x) const { return Plant::g1(x); }
};
struct G2 {
  V2 operator()(const V2& x) const { return Plant::g2(x); }
};
/// p(x) = λ x2 (generic, for the AutoDiff gain l = [0, λ]).
struct PConstant {
  double lambda = 1.0;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 1, 1> r;
    r(0) = lambda * x(1);
    return r;
  }
};
/// p(x) = [λ1 x2, λ2 x2]^T.
struct PHarmonic {
  double l1 = 10.0, l2 = 10.0;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 2, 1> r;
    r(0) = l1 * x(1);
    r(1) = l2 * x(1);
    return r;
  }
};
using ConstantNdo = dobc::NonlinearDo<2, 1, 1, F, G1, G2, PConstant>;
using HarmonicNdo = dobc::HarmonicNdo<2, 1, 1, 2, F, G1, G2, PHarmonic>;

inline ConstantNdo make_constant_ndo(double lambda) {
  return ConstantNdo(F{}, G1{}, G2{}, PConstant{lambda});
}
inline Eigen::Matrix2d exo_A() {
  Eigen::Matrix2d A;
  A << 0.0, 2.0, -2.0, 0.0;
  return A;
}
inline Eigen::Matrix<double, 1, 2> exo_C() { return Eigen::Matrix<double, 1, 2>(1.0, 0.0); }
inline HarmonicNdo make_harmonic_ndo(double l1 = 10.0, double l2 = 10.0) {
  return HarmonicNdo(exo_A(), exo_C(), F{}, G1{}, G2{}, PHarmonic{l1, l2});
}

/// The book's composite law of (3.8), u = (-k1 x1 - k2 x2 - x1 x2 - d̂)/(1 + sin^2 x1), with
/// k1 = 10, k2 = 30 (FOUND, book l.1036-1041).
inline Plant::Input book_law(const V2& x, double d_hat, double k1 = 10.0, double k2 = 30.0) {
  const double s = std::sin(x(0));
  Plant::Input u;
  u(0) = (-k1 * x(0) - k2 * x(1) - x(0) * x(1) - d_hat) / (1.0 + s * s);
  return u;
}

/// The book's composite law as dobc::Ndobc's κ(t, x, r, d̂): the compensation gain
/// -1/(1 + sin^2 x1) = -g1(x)^+ g2(x) depends on the state, so dobc::Dobc (a constant K_d) does
/// not express it.
struct BookKappa {
  template <class D>
  Plant::Input operator()(double, const V2& x, double, const D& d_hat) const noexcept {
    return book_law(x, d_hat(0));
  }
};

struct Trace {
  dobc::sim::Log log{"x1", "x2", "u", "d", "dhat"};
};

/// The loop of Figs. 3.2 and 3.4: the book's law with the observer `obs` started from x(0)
/// with d̂(0) = 0.
template <class Observer>
auto make_loop(const Setup& su, Observer obs) {
  obs.initialize(su.x0, 0.0);
  return dobc::make_loop(dobc::make_ndobc<double>(std::move(obs), BookKappa{}));
}

/// Runs the loop on (3.8) in continuous mode (RK4 at su.h), 0..T, recording every step.
template <class Observer, class Dist>
Trace run(const Setup& su, Observer obs, Dist d, double T) {
  Trace tr;
  auto sim = dobc::sim::simulate(Plant{}, make_loop(su, std::move(obs)), std::move(d), dobc::signals::constant(0.0));
  sim.run_continuous(0.0, T, su.h, su.x0, [&](const auto& s) {
    tr.log.record(s.t, {s.x(0), s.x(1), s.u(0), s.d(0),
                        s.loop->controller().disturbance_estimate()(0)});
  });
  return tr;
}

/// Fig. 3.2: constant NDO with p = λ x2, d = 5 from 6 s, 0..T. The runner lands a step on the
/// disturbance step at 6 s (a breakpoint of signals::step).
inline Trace run_constant(const Setup& su, double lambda, double T = 20.0) {
  return run(su, make_constant_ndo(lambda), dobc::signals::step(su.t_step, su.d_step), T);
}

/// Fig. 3.4: harmonic NDO, d = C ξ with ξ(0) = xi0 (d = 3 sin 2t), 0..T.
inline Trace run_harmonic(const Setup& su, double T = 6.0) {
  const V2 xi0 = su.xi0;
  // ξ(t) = exp(A t) ξ(0) with A = [0 2; -2 0]: ξ1 = ξ1(0) cos 2t + ξ2(0) sin 2t
  auto d = dobc::signals::smooth(
      [xi0](double t) { return xi0(0) * std::cos(2.0 * t) + xi0(1) * std::sin(2.0 * t); });
  return run(su, make_harmonic_ndo(), d, T);
}

/// Analytic estimate of Fig. 3.2: d̂ = 5(1 - e^{-λ(t-6)}) for t >= 6, else 0.
inline double constant_estimate_analytic(const Setup& su, double lambda, double t) {
  return t < su.t_step ? 0.0 : su.d_step * (1.0 - std::exp(-lambda * (t - su.t_step)));
}
/// Analytic error of Fig. 3.4 for ξ(0) = [0, 3], ξ̂(0) = 0: d̂ - d = 3(e^{-6t} - e^{-4t}).
inline double harmonic_error_analytic(double t) {
  return 3.0 * (std::exp(-6.0 * t) - std::exp(-4.0 * t));
}

/// max |column(t) - ref(t)| over the log.
template <class Ref>
double max_deviation(const Trace& tr, const char* col, Ref ref) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(col);
  double m = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) m = std::max(m, std::abs(v[i] - ref(t[i])));
  return m;
}

}  // namespace ch03
