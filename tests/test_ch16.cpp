// Chapter 16: the airbreathing hypersonic vehicle (plants/hypersonic_vehicle.hpp) under the
// NDOBC (16.15) with the finite-time disturbance observer (16.12), and the NDI baseline.
//  - trim VERIFIED against parameters.md item e (α0, β0 to 1e-5 relative; δe0 to the printed
//    digits); named errors of the plant and the trim;
//  - relative degrees (3, 4) and disturbance relative degrees (1, 1) found by the library;
//    decoupling matrix non-singular at the trim, checked against the nested-AutoDiff Lie
//    derivatives (core/lie.hpp) and finite differences; the Taylor-mode Lie derivatives against
//    the nested ones at the scale of the states (1e-3 rad .. 1e5 ft); named errors (singular A);
//  - nominal performance recovery (Remark 16.1): continuous form, NDOBC = baseline to 1e-9;
//  - constant disturbances and both uncertainty cases (Δ = ±0.25): NDOBC steady error below
//    1e-6 of the command steps, the baseline keeps the offset -Γ(x_s) w / c_0 computed from
//    the design; the FTDO estimates inside a stated layer a stated time after each jump;
//    the baseline's closed-loop equilibrium by Newton: Case I stable and equal to the run's
//    final state, Case II unstable (an oscillating pair in the right half-plane: why that
//    baseline never settles);
//  - update() allocation-free; a non-finite sample rejected.
// Labels: coefficients FOUND, trim VERIFIED, gains / disturbances / Δ-set PROPOSED
// (examples/scenarios/ch16.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../examples/scenarios/ch16.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

using ch16::Plant;
using ch16::V2;
using ch16::X;

namespace {

void trim_verified() {
  const Plant plant;
  const Plant::Trim tr = plant.trim(15060.0, 110000.0);
  // VERIFIED (parameters.md item e): α0 = 0.031227 rad, β0 = 0.17619, δe0 = -0.006946 rad
  CHECK_REL(tr.alpha, 0.031227, 1e-5);
  CHECK_REL(tr.beta, 0.17619, 1e-5);
  // δe0 is printed to 4 digits: half a unit of the last digit (5e-7 rad, 7e-5 relative)
  CHECK_NEAR(tr.delta_e, -0.006946, 5e-7);
  CHECK(tr.residual < 1e-12);
  // T = 45,109 lbf and q̄ = 2758.5 lbf/ft² at the trim (parameters.md item e)
  const double qbar = 0.5 * plant.p.rho * 15060.0 * 15060.0;
  CHECK_NEAR(qbar, 2758.5, 0.05);
  CHECK_NEAR(qbar * plant.p.S * 0.02576 * tr.beta, 45109.0, 0.5);
  // the trim is an equilibrium of the whole model with u = (β0, δe0)
  const X dx = plant.derivative(0.0, tr.x, tr.u, Plant::Disturbance::Zero());
  CHECK(dx.cwiseAbs().maxCoeff() < 1e-12);
  // Δ = +0.25 moves the trim (more area and density: less α and throttle)
  Plant::Params p1;
  p1.delta = 0.25;
  const Plant::Trim t1 = Plant(p1).trim(15060.0, 110000.0);
  CHECK(t1.alpha < tr.alpha && t1.beta < tr.beta);
  // named errors
  CHECK_THROWS_NAMING(plant.trim(-1.0, 110000.0), "V");
  CHECK_THROWS_NAMING(plant.trim(15060.0, NAN), "h");
  CHECK_THROWS_NAMING(plant.trim(15060.0, 110000.0, 0.0), "tol");
  Plant::Params bad;
  bad.m = 0.0;
  CHECK_THROWS_NAMING(Plant{bad}, "m");
  bad = Plant::Params{};
  bad.delta = -1.0;
  CHECK_THROWS_NAMING(Plant{bad}, "delta");
}

// g with both inputs on the elevator: A(x) has rank 1
struct GElevatorTwice {
  Plant::G g;
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 7, 2> operator()(const Xv& x) const {
    Eigen::Matrix<typename Xv::Scalar, 7, 2> m = g(x);
    m.col(0) = m.col(1);
    return m;
  }
};

void design_from_lie_derivatives() {
  const ch16::Setup su;
  const ch16::Design d = ch16::make_design(su);
  CHECK(d.input_relative_degrees()[0] == 3);
  CHECK(d.input_relative_degrees()[1] == 4);
  CHECK(d.disturbance_relative_degrees()[0] == 1);
  CHECK(d.disturbance_relative_degrees()[1] == 1);
  const X x0 = ch16::trim(su).x;
  const auto f = ch16::nominal().f();
  const auto g = ch16::nominal().g();
  const Plant::H h;
  const auto A = d.decoupling_matrix(x0);
  const double det = A.determinant();
  std::printf("A(trim) = [%.6g %.6g; %.6g %.6g], det = %.6g\n", A(0, 0), A(0, 1), A(1, 0),
              A(1, 1), det);
  CHECK(std::isfinite(det) && std::abs(det) > 1e-3 * A.cwiseAbs().maxCoeff() * A.cwiseAbs().maxCoeff());
  // row 1 (σ1 = 3): L_g L_f^2 V by nested AutoDiff (depth 3)
  const Eigen::Matrix<double, 2, 2> LgL2 = dobc::lie_derivative<2>(g, f, h, x0);
  CHECK_REL(A(0, 0), LgL2(0, 0), 1e-12);
  CHECK_REL(A(0, 1), LgL2(0, 1), 1e-12);
  CHECK(std::abs(LgL2(1, 0)) + std::abs(LgL2(1, 1)) < 1e-12);  // L_g L_f^2 h = 0: σ2 > 3
  // row 2 (σ2 = 4): L_g L_f^3 h by central differences of L_f^3 h (Taylor mode) along g
  const Eigen::Matrix<double, 7, 2> gx = g(x0);
  for (int j = 0; j < 2; ++j) {
    const double e = 1e-4 / gx.col(j).norm();
    const auto Lp = dobc::lie::lie_derivatives<3>(f, h, X(x0 + e * gx.col(j)));
    const auto Lm = dobc::lie::lie_derivatives<3>(f, h, X(x0 - e * gx.col(j)));
    CHECK_REL(A(1, j), (Lp[3](1) - Lm[3](1)) / (2.0 * e), 1e-6);
  }
  // the Taylor-mode Lie derivatives against the nested ones (orders 0..3) at states spread
  // over the flight envelope: the worst relative difference is round-off
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) {
    X x = x0;
    x(0) += 40.0 * k;
    x(1) = 0.004 * std::sin(1.0 + k);
    x(2) += 500.0 * k;
    x(3) += 0.01 * std::cos(2.0 * k);
    x(4) = 0.02 * std::sin(3.0 * k);
    x(5) += 0.05 * k;
    x(6) = 0.1 * std::cos(k);
    const auto T = dobc::lie::lie_derivatives<3>(f, h, x);
    const Eigen::Vector2d N[4] = {dobc::lie_derivative<0>(f, h, x), dobc::lie_derivative<1>(f, h, x),
                                  dobc::lie_derivative<2>(f, h, x), dobc::lie_derivative<3>(f, h, x)};
    for (int o = 0; o < 4; ++o)
      for (int i = 0; i < 2; ++i) {
        const double rel = std::abs(T[o](i) - N[o](i)) / std::max(std::abs(N[o](i)), 1e-300);
        if (N[o](i) != 0.0) worst = std::max(worst, rel);
      }
    CHECK_REL(T[1](1), x(0) * std::sin(x(1)), 1e-14);  // L_f h = V sin γ
    CHECK_REL(T[1](0), f(x)(0), 1e-14);                 // L_f V = V̇ (no disturbance)
  }
  std::printf("Taylor vs nested Lie derivatives, orders 0-3: max relative difference %.2e\n",
              worst);
  CHECK(worst < 1e-12);
  // named errors: a singular decoupling matrix, gains of the wrong length or not Hurwitz
  CHECK_THROWS_NAMING((dobc::ArbitraryDegreeDesign<7, 2, 6, 4, Plant::F, GElevatorTwice, Plant::P, Plant::H>(
                          f, GElevatorTwice{g}, Plant::P{}, h, x0, {su.cV, su.ch})),
                      "A(x0)");
  CHECK_THROWS_NAMING(ch16::Design(f, g, Plant::P{}, h, x0, {su.ch, su.ch}), "c");
  CHECK_THROWS_NAMING(ch16::Design(f, g, Plant::P{}, h, x0, {{0.216, -1.08, 1.8}, su.ch}), "c");
}

double max_diff(const ch16::Trace& a, const ch16::Trace& b, const char* col) {
  const auto& x = a.log.column(col);
  const auto& y = b.log.column(col);
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) m = std::max(m, std::abs(x[i] - y[i]));
  return m;
}
double max_abs(const ch16::Trace& a, const char* col) {
  double m = 0.0;
  for (double v : a.log.column(col)) m = std::max(m, std::abs(v));
  return m;
}

void nominal_recovery() {
  // Remark 16.1: no disturbance, nominal model, observer from z0 = x(0), z1 = z2 = 0. In the
  // continuous form z0 integrates the same f(x) + g(x) u as the plant: ŵ stays 0 and the
  // NDOBC is the baseline.
  ch16::Setup su;
  su.disturbed = false;
  su.sampled = false;
  const auto nd = ch16::run(su, ch16::Method::ndobc);
  const auto bl = ch16::run(su, ch16::Method::baseline);
  CHECK(nd.finished && bl.finished);
  CHECK(nd.log.time().size() == bl.log.time().size());
  for (const char* c : {"V", "h", "gamma", "alpha", "q", "beta", "beta_c", "delta_e"})
    CHECK(max_diff(nd, bl, c) <= 1e-9);
  for (const char* c : {"what1", "what2", "what3", "what4", "what5", "what6"}) CHECK(max_abs(nd, c) <= 1e-12);
  // the commands are followed (the prefiltered references, 150 s)
  CHECK(std::abs(ch16::last(nd, "V") - ch16::last(nd, "Vr")) < 1e-3);
  CHECK(std::abs(ch16::last(nd, "h") - ch16::last(nd, "hr")) < 1e-2);
  // sampled form (Ts = 0.01 s): the FTDO's discretisation of f leaves |ŵ| of a few 1e-3 in
  // the transients, and the NDOBC within 0.25 ft, 0.04 ft/s of the baseline (measured
  // 0.165 ft, 0.026 ft/s)
  su.sampled = true;
  const auto nds = ch16::run(su, ch16::Method::ndobc);
  const auto bls = ch16::run(su, ch16::Method::baseline);
  const double dh = max_diff(nds, bls, "h"), dV = max_diff(nds, bls, "V");
  std::printf("sampled nominal: max |h_ndobc - h_baseline| = %.3g ft, |V| %.3g ft/s\n", dh, dV);
  CHECK(dh < 0.25 && dV < 0.04);
}

double tail_dev(const ch16::Trace& tr, const char* col, double target) {
  return std::abs(ch16::last(tr, col) - target);
}

void disturbance_rejection() {
  ch16::Setup su;
  su.w2_sinusoid = false;  // constant disturbances: a zero steady error is what (16.22) says
  const double T = 250.0;  // the prefilter's remainder (1 + T/10) e^{-T/10} = 3.6e-10
  const auto nd = ch16::run(su, ch16::Method::ndobc, T);
  const auto bl = ch16::run(su, ch16::Method::baseline, T);
  CHECK(nd.finished && bl.finished && nd.rejected == 0);
  const double stepV = su.Vc - su.V0, steph = su.hc - su.h0;
  std::printf("NDOBC steady errors: V %.3g ft/s, h %.3g ft\n", tail_dev(nd, "V", su.Vc),
              tail_dev(nd, "h", su.hc));
  CHECK(tail_dev(nd, "V", su.Vc) < 1e-6 * stepV);
  CHECK(tail_dev(nd, "h", su.hc) < 1e-6 * steph);
  // the baseline keeps y_s - r = -Γ(x_s) w / c_0 (closed-loop steady state of (16.19) with
  // e_1 = -w, computed with the design's Γ at the final state)
  const ch16::Design d = ch16::make_design(su);
  const char* states[7] = {"V", "gamma", "h", "alpha", "q", "beta", "betadot"};
  X xs;
  for (int i = 0; i < 7; ++i) xs(i) = ch16::last(bl, states[i]);
  const ch16::W w = ch16::Disturbance16{true, false}(T);
  const V2 off = -(d.compensation_gain(xs) * w).cwiseQuotient(V2(su.cV[0], su.ch[0]));
  std::printf("baseline offsets: V %.6g (predicted %.6g) ft/s, h %.6g (predicted %.6g) ft\n",
              ch16::last(bl, "V") - su.Vc, off(0), ch16::last(bl, "h") - su.hc, off(1));
  CHECK_REL(ch16::last(bl, "V") - su.Vc, off(0), 1e-6);
  CHECK_REL(ch16::last(bl, "h") - su.hc, off(1), 1e-6);
  CHECK(std::abs(off(0)) > 10.0 && std::abs(off(1)) > 1000.0);
  // FTDO: each estimate is inside its layer 2 s after each jump (finite-time convergence,
  // then the chattering layer of the sampled differentiator, ~ L Ts^2; measured entry times
  // 0.26-1.42 s)
  const double layer[6] = {2e-3, 1e-5, 2e-2, 2e-4, 2e-3, 2e-3};
  const auto& t = nd.log.time();
  for (int i = 0; i < 6; ++i) {
    const char* wc[6] = {"w1", "w2", "w3", "w4", "w5", "w6"};
    const char* ec[6] = {"what1", "what2", "what3", "what4", "what5", "what6"};
    double worst = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      const bool settled = (t[k] >= 32.0 && t[k] < 60.0) || t[k] >= 62.0 || t[k] < 30.0;
      if (settled) worst = std::max(worst, std::abs(nd.log.column(ec[i])[k] - nd.log.column(wc[i])[k]));
    }
    std::printf("FTDO |w%d_hat - w%d| outside [30, 32) and [60, 62) s: %.3g (layer %.1g)\n", i + 1,
                i + 1, worst, layer[i]);
    CHECK(worst < layer[i]);
  }
}

void uncertainty_cases() {
  for (double delta : {0.25, -0.25}) {
    ch16::Setup su;
    su.disturbed = false;
    su.delta = delta;
    const auto nd = ch16::run(su, ch16::Method::ndobc, 250.0);
    const auto bl = ch16::run(su, ch16::Method::baseline, 80.0);
    CHECK(nd.finished && bl.finished);
    std::printf("Delta = %+.2f: NDOBC steady errors V %.3g ft/s, h %.3g ft; baseline at 80 s: "
                "V %.4g ft/s, h %.5g ft\n",
                delta, tail_dev(nd, "V", su.Vc), tail_dev(nd, "h", su.hc),
                ch16::last(bl, "V") - su.Vc, ch16::last(bl, "h") - su.hc);
    CHECK(tail_dev(nd, "V", su.Vc) < 1e-6 * (su.Vc - su.V0));
    CHECK(tail_dev(nd, "h", su.hc) < 1e-6 * (su.hc - su.h0));
    // the FTDO's estimate is the model error it removed: the lumped disturbance
    // p⁺[f_Δ(x) + g_Δ(x) u - f(x) - g(x) u] at the final state, to the layer of each channel
    const char* states[7] = {"V", "gamma", "h", "alpha", "q", "beta", "betadot"};
    X xs;
    for (int i = 0; i < 7; ++i) xs(i) = ch16::last(nd, states[i]);
    const ch16::U us(ch16::last(nd, "beta_c"), ch16::last(nd, "delta_e"));
    const Plant truth = ch16::true_plant(su);
    const X err = truth.f()(xs) + truth.g()(xs) * us - ch16::nominal().f()(xs) -
                  ch16::nominal().g()(xs) * us;
    const ch16::W lumped = Plant::P::selection().transpose() * err;
    const char* ec[6] = {"what1", "what2", "what3", "what4", "what5", "what6"};
    const double layer[6] = {2e-3, 1e-5, 2e-2, 2e-4, 2e-3, 2e-3};
    for (int i = 0; i < 6; ++i) {
      std::printf("  lumped w%d = %.6g, estimate %.6g\n", i + 1, lumped(i), ch16::last(nd, ec[i]));
      CHECK_NEAR(ch16::last(nd, ec[i]), lumped(i), layer[i]);
    }
    CHECK(lumped.cwiseAbs().maxCoeff() > 1e-2);  // a real model error
    if (delta > 0.0) {
      // Case I: the baseline settles (300 s) and keeps y_s - r = -Γ(x_s) d(x_s, u_s) / c_0
      // with d the lumped model error at its own steady state (the offset computed from the
      // design); Case II: below
      const auto b3 = ch16::run(su, ch16::Method::baseline, 300.0);
      X xb;
      for (int i = 0; i < 7; ++i) xb(i) = ch16::last(b3, states[i]);
      const ch16::U ub(ch16::last(b3, "beta_c"), ch16::last(b3, "delta_e"));
      const X eb = truth.f()(xb) + truth.g()(xb) * ub - ch16::nominal().f()(xb) -
                   ch16::nominal().g()(xb) * ub;
      const ch16::W db = Plant::P::selection().transpose() * eb;
      const ch16::Design d = ch16::make_design(su);
      const V2 off = -(d.compensation_gain(xb) * db).cwiseQuotient(V2(su.cV[0], su.ch[0]));
      std::printf("  Case I baseline offsets at 300 s: V %.8g (predicted %.8g), h %.8g (%.8g)\n",
                  ch16::last(b3, "V") - su.Vc, off(0), ch16::last(b3, "h") - su.hc, off(1));
      CHECK_REL(ch16::last(b3, "V") - su.Vc, off(0), 1e-6);
      CHECK_REL(ch16::last(b3, "h") - su.hc, off(1), 1e-6);
      CHECK(std::abs(off(0)) > 1.0 && std::abs(off(1)) > 10.0);
      // the same equilibrium found independently of the run (Newton on the closed loop from
      // the trim at the commands), and it is stable (every eigenvalue of the linearisation in
      // the left half-plane: the baseline settles)
      X guess = ch16::trim(su).x;
      guess(2) = su.hc;
      const ch16::Equilibrium eq = ch16::baseline_equilibrium(su, guess);
      std::printf("  Case I baseline equilibrium (Newton, residual %.2g): V %.8g, h %.8g; "
                  "spectral abscissa %.4g\n", eq.residual, eq.x(0) - su.Vc, eq.x(2) - su.hc,
                  eq.eigenvalues.real().maxCoeff());
      CHECK(eq.residual < 1e-12);
      CHECK_REL(eq.x(0) - su.Vc, ch16::last(b3, "V") - su.Vc, 1e-6);
      CHECK_REL(eq.x(2) - su.hc, ch16::last(b3, "h") - su.hc, 1e-6);
      CHECK(eq.eigenvalues.real().maxCoeff() < -0.1);
    } else {
      // Case II (issue 26): the baseline has an equilibrium (V - V_c = -15.79 ft/s,
      // h - h_c = 177.86 ft), but it is UNSTABLE: its linearisation has the pair
      // 0.0299 ± 0.509i (an oscillation of period 12.3 s growing by e in 33 s). The baseline
      // therefore never settles (simulated to 3000 s: a bounded oscillation of period about
      // 350 s, V - V_c between -500 and -270 ft/s), so there is no steady offset to compare;
      // the NDOBC, above, settles to 1e-6 of the steps.
      X guess = ch16::trim(su).x;
      guess(2) = su.hc;
      const ch16::Equilibrium eq = ch16::baseline_equilibrium(su, guess);
      int unstable = 0;
      double re = 0.0, im = 0.0;
      for (Eigen::Index i = 0; i < eq.eigenvalues.size(); ++i)
        if (eq.eigenvalues(i).real() > 0.0) {
          ++unstable;
          re = eq.eigenvalues(i).real();
          im = std::abs(eq.eigenvalues(i).imag());
        }
      std::printf("  Case II baseline equilibrium (Newton, residual %.2g): V %.6g, h %.6g; "
                  "%d unstable eigenvalues, %.4g ± %.4gi\n", eq.residual, eq.x(0) - su.Vc,
                  eq.x(2) - su.hc, unstable, re, im);
      CHECK(eq.residual < 1e-12);
      CHECK_NEAR(eq.x(0) - su.Vc, -15.7939, 1e-3);
      CHECK_NEAR(eq.x(2) - su.hc, 177.856, 1e-2);
      CHECK(unstable == 2);
      CHECK_NEAR(re, 0.0299, 5e-4);
      CHECK_NEAR(im, 0.5090, 5e-4);
      // the run at 80 s is far from it (the oscillation, not a slow approach)
      CHECK(std::abs(ch16::last(bl, "V") - eq.x(0)) > 100.0);
    }
  }
}

void allocation_free_and_rejection() {
  const ch16::Setup su;
  auto loop = ch16::make_ndobc_loop(su);
  auto base = ch16::make_baseline_loop(su);
  const Plant::Trim tr = ch16::trim(su);
  loop.start(0.0, tr.u);
  base.start(0.0, tr.u);
  X x = tr.x;
  const V2 r(su.Vc, su.hc);
  V2 u1, u2;
  {
    dobc_test::AllocGuard g;
    for (int k = 0; k < 20; ++k) {
      x(0) += 0.01;
      u1 = loop.update(0.01 * k, x, r);
      u2 = base.update(0.01 * k, x, r);
    }
    CHECK(g.count() == 0);
  }
  CHECK(u1.allFinite() && u2.allFinite());
  X bad = x;
  bad(3) = NAN;
  const auto held = loop.controller().disturbance_estimate();
  const V2 u_held = loop.update(0.2, bad, r);
  CHECK((u_held - u1).norm() == 0.0);
  CHECK(loop.rejected_samples() == 1);
  CHECK((loop.controller().disturbance_estimate() - held).norm() == 0.0);
}

void figures_inside_book_axes() {
  // the reproduced Figs. 16.1-16.4 inside the book's axis ranges (PROPOSED values must be);
  // Fig. 16.2 within 0.1 % of each axis span: a zero w_i lies on the axis edge (w3, w6 of
  // Fig. 16.2 end at 0) and the estimate's chattering layer crosses it by < 1e-3
  for (int fig : {1, 3, 4}) {
    const ch16::Setup su = ch16::figure_setup(fig);
    const auto nd = ch16::run(su, ch16::Method::ndobc, su.T, 10);
    const auto bl = ch16::run(su, ch16::Method::baseline, su.T, 10);
    CHECK(nd.finished && bl.finished);
    const auto f = ch16::figure_states(nd, bl);
    const auto axes = fig == 1 ? ch16::axes_16_1() : (fig == 3 ? ch16::axes_16_3() : ch16::axes_16_4());
    for (const auto& a : axes)
      dobc_test::check_axis_range(__FILE__, __LINE__,
                                  "Fig. 16." + std::to_string(fig) + " " + a.prefix, f,
                                  ch16::panel_columns(f, a.prefix), a.lo, a.hi);
    if (fig == 1) {
      const auto e = ch16::figure_estimates(nd);
      for (const auto& a : ch16::axes_16_2()) {
        const double tol = 1e-3 * (a.hi - a.lo);
        dobc_test::check_axis_range(__FILE__, __LINE__, std::string("Fig. 16.2 ") + a.prefix, e,
                                    ch16::panel_columns(e, a.prefix), a.lo - tol, a.hi + tol);
      }
      // NDOBC against the baseline under the disturbances (the book's point): the baseline's
      // altitude offset is more than 1000 ft, the NDOBC's (w2 a sinusoid) below 2 ft
      CHECK(std::abs(ch16::last(bl, "h") - su.hc) > 1000.0);
      CHECK(std::abs(ch16::last(nd, "h") - su.hc) < 2.0);
    }
  }
}

}  // namespace

int main() {
  trim_verified();
  design_from_lie_derivatives();
  nominal_recovery();
  disturbance_rejection();
  uncertainty_cases();
  allocation_free_and_rejection();
  figures_inside_book_axes();
  return dobc_test::report("test_ch16");
}
