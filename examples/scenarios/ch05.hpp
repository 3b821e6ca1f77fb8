#pragma once
// Chapter 5 scenarios (two-link manipulator, computed-torque control and NDOBC), shared by the
// example binary examples/ch05_manipulator.cpp and the test tests/test_ch05.cpp, so that the
// figures and the asserted numbers come from the same code.
//
// FOUND (book l.1560-1650): J(θ)θ̈ + G(θ, θ̇) = u + c2 d with c2 = [0; 1] (the torque on link 2);
// the CTC law (5.23) with kp_i = 30, kv_i = 7.5 (l.1603); the exosystem ξ' = A ξ, d = C ξ with
// A = [0 2; -2 0], C = [1 0] (l.1612–1614); observer gain K = [k1; k2] (values lost).
// PROPOSED (docs/parameters.md, Chapter 5): the arm (plants/two_link_manipulator.hpp:
// m1 = 10 kg, m2 = 2 kg, l1 = l2 = 1 m); d = 10 sin 2t N m from t = 0 (ξ(0) = [0; 10]); the
// reference θd1 = 0.75(1 - cos(πt/5)) for t < 5 s then 1.5 rad, θd2 = 1 - (1 + 2t)e^{-2t}; θ(0) = 0,
// θ̇(0) = 0; the design function p(x) = K c2ᵀ J(θ) θ̇ (the link-2 row of the generalised
// momentum), which makes l(x) g2(x) = K exactly (α(x) ≡ α0 = 1); K = [10; 10], the Theorem 3.2
// design (3.27)-(3.28) with α0 = 1 and Q = diag(160, 240); RK4 step 1e-3 s.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/two_link_manipulator.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch05 {

constexpr double pi = 3.14159265358979323846;

using Plant = dobc::plants::TwoLinkManipulator;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V4 = Eigen::Vector4d;
/// The reference r = [θd; θ̇d; θ̈d] (the CTC law needs the trajectory and its derivatives).
using Ref = Eigen::Matrix<double, 6, 1>;

struct Setup {
  dobc::plants::TwoLinkParams arm;  // PROPOSED (plant header)
  double kp = 30.0;                 // FOUND, l.1603
  double kv = 7.5;                  // FOUND, l.1603
  double omega = 2.0;               // FOUND: A = [0 2; -2 0] (l.1612–1614)
  double amplitude = 10.0;          // PROPOSED: d = 10 sin 2t (Fig. 5.4 axis)
  V2 K = V2(10.0, 10.0);            // PROPOSED: Theorem 3.2 with alpha0 = 1, Q = diag(160, 240)
  V4 x0 = V4::Zero();               // PROPOSED
  double T = 10.0;                  // the figures' time axis
  double h = 1e-3;                  // RK4 step [s]
};

/// Exosystem of the disturbance (FOUND).
inline Eigen::Matrix2d exo_A(double omega = 2.0) {
  Eigen::Matrix2d A;
  A << 0.0, omega, -omega, 0.0;
  return A;
}
inline Eigen::Matrix<double, 1, 2> exo_C() { return Eigen::Matrix<double, 1, 2>(1.0, 0.0); }

/// The reference trajectory (PROPOSED) with its derivatives, as a signal returning
/// r = [θd1, θd2, θ̇d1, θ̇d2, θ̈d1, θ̈d2]: θd1 = 0.75(1 - cos(πt/5)) for t < 5 s, then 1.5;
/// θd2 = 1 - (1 + t/τ)e^{-t/τ}, τ = 0.5 s. Both start at rest (θd(0) = θ̇d(0) = 0), so the
/// nominal CTC from θ(0) = θ̇(0) = 0 follows the reference exactly. θ̈d1 jumps at t = 5 s
/// (declared as a breakpoint).
struct Trajectory {
  double t_rise = 5.0, theta1_final = 1.5, theta2_final = 1.0, tau2 = 0.5;
  Ref operator()(double t) const noexcept {
    Ref r;
    const double w = pi / t_rise, a = 0.5 * theta1_final;
    if (t < t_rise) {
      r(0) = a * (1.0 - std::cos(w * t));
      r(2) = a * w * std::sin(w * t);
      r(4) = a * w * w * std::cos(w * t);
    } else {
      r(0) = theta1_final;
      r(2) = 0.0;
      r(4) = 0.0;
    }
    const double e = std::exp(-t / tau2), s = t / tau2;
    r(1) = theta2_final * (1.0 - (1.0 + s) * e);
    r(3) = theta2_final * s * e / tau2;
    r(5) = theta2_final * (1.0 - s) * e / (tau2 * tau2);
    return r;
  }
  double next_breakpoint(double t) const noexcept {
    return t < t_rise ? t_rise : dobc::signals::never;
  }
};

/// The disturbance d = C ξ(t), ξ(t) = e^{At} ξ(0), ξ(0) = [0; amplitude]: d = amplitude sin ωt.
inline dobc::signals::Sine disturbance(const Setup& su) {
  return dobc::signals::sine(su.amplitude, su.omega);
}
/// No disturbance, of the same signal type (one Simulation instantiation per loop type keeps
/// the compile time down).
inline dobc::signals::Sine no_disturbance() { return dobc::signals::sine(0.0, 2.0); }

/// The computed-torque law (5.23) with the disturbance torque as an argument,
///   u = J(θ)(θ̈d - Kp(θ - θd) - Kv(θ̇ - θ̇d)) + G(θ, θ̇) - c2 d,
/// so that κ(t, x, r, 0) is the baseline CTC and κ(t, x, r, d̂) the NDOBC (5.1)-(5.18).
/// With d known, J(θ)θ̈ + G = u + c2 d gives ë + Kv ė + Kp e = J(θ)⁻¹ c2 (d - d̂) exactly.
struct CtcKappa {
  Plant arm;
  double kp, kv;
  /// @throws dobc::invalid_argument naming "kp" or "kv" (not finite and > 0)
  CtcKappa(const Plant& arm_, double kp_, double kv_) : arm(arm_), kp(kp_), kv(kv_) {
    dobc::validate::positive(kp, "kp");
    dobc::validate::positive(kv, "kv");
  }
  Plant::Input operator()(double, const V4& x, const Ref& r, double d) const noexcept {
    const V2 e = x.head<2>() - r.head<2>();
    const V2 ed = x.tail<2>() - r.segment<2>(2);
    const V2 a = r.tail<2>() - kp * e - kv * ed;
    Plant::Input u = arm.inertia(x(1)) * a + arm.bias(x);
    u(1) -= d;
    return u;
  }
  Plant::Input operator()(double t, const V4& x, const Ref& r, const V1& d) const noexcept {
    return (*this)(t, x, r, d(0));
  }
};

// ---- the harmonic NDO (3.13) on the link-2 torque ------------------------------------------
struct F {
  Plant arm;
  V4 operator()(const V4& x) const { return arm.f(x); }
};
struct G1 {
  Plant arm;
  Eigen::Matrix<double, 4, 2> operator()(const V4& x) const { return arm.g1(x); }
};
struct G2 {
  Plant arm;
  V4 operator()(const V4& x) const { return arm.g2(x); }
};
/// p(x) = K c2ᵀ J(θ) θ̇ = K (J21(θ2) θ̇1 + J22 θ̇2) (PROPOSED design function).
struct PMomentum {
  Plant arm;
  V2 K;
  V2 operator()(const V4& x) const {
    const V2 row = arm.inertia_row2(x(1));
    return K * (row(0) * x(2) + row(1) * x(3));
  }
};
/// l(x) = ∂p/∂x = K [0, ∂J21/∂θ2 θ̇1, J21, J22]; l(x) g2(x) = K c2ᵀ J J⁻¹ c2 = K.
struct LMomentum {
  Plant arm;
  V2 K;
  Eigen::Matrix<double, 2, 4> operator()(const V4& x) const {
    const auto& p = arm.params();
    const V2 row = arm.inertia_row2(x(1));
    const Eigen::Matrix<double, 1, 4> dp(0.0, -p.m2 * p.l1 * p.l2 * std::sin(x(1)) * x(2),
                                         row(0), row(1));
    return K * dp;
  }
};
using Ndo = dobc::HarmonicNdo<4, 2, 1, 2, F, G1, G2, PMomentum, LMomentum>;

/// The observer with gain K, started from x(0) with ξ̂(0) = 0 (d̂(0) = 0).
/// @throws dobc::invalid_argument naming "K" (not finite, or A - K C not Hurwitz)
inline Ndo make_ndo(const Setup& su) {
  dobc::validate::finite(su.K, "K");
  const Eigen::Matrix2d Abar = exo_A(su.omega) - su.K * exo_C();
  dobc::validate::hurwitz(Abar, "K", "A - K C (the error dynamics (5.4) with alpha = 1)");
  const Plant arm(su.arm);
  Ndo obs(exo_A(su.omega), exo_C(), F{arm}, G1{arm}, G2{arm}, PMomentum{arm, su.K},
          LMomentum{arm, su.K});
  obs.initialize(su.x0, 0.0);
  return obs;
}

inline CtcKappa make_kappa(const Setup& su) { return CtcKappa(Plant(su.arm), su.kp, su.kv); }

/// The baseline CTC (κ with d = 0) as a stateless law of the controller concept.
inline auto ctc_loop(const Setup& su) {
  const CtcKappa k = make_kappa(su);
  return dobc::make_loop(dobc::law<Plant::Input, V4, Ref>(
      [k](double t, const V4& x, const Ref& r) { return k(t, x, r, 0.0); }));
}
/// The NDOBC: the same κ with d replaced by the NDO's d̂.
inline auto ndobc_loop(const Setup& su) {
  return dobc::make_loop(dobc::make_ndobc<Ref>(make_ndo(su), make_kappa(su)));
}

struct Trace {
  dobc::sim::Log log{"th1", "th2", "w1", "w2", "r1", "r2", "d", "dhat", "u1", "u2"};
  const std::vector<double>& col(const char* c) const { return log.column(c); }
};

/// Runs a loop on the arm 0..T. Continuous form (RK4 at su.h, every step recorded) or sampled
/// (sample time Ts, `substeps` plant steps per sample). `dhat(sample)` reads the estimate.
template <class LoopT, class Dist, class Dhat>
Trace run(const Setup& su, LoopT loop, Dist d, Dhat dhat, bool sampled = false,
          double Ts = 1e-3, int substeps = 4, double T = -1.0) {
  Trace tr;
  if (T <= 0.0) T = su.T;
  auto sim = dobc::sim::simulate(Plant(su.arm), std::move(loop), std::move(d), Trajectory{});
  auto rec = [&](const auto& s) {
    tr.log.record(s.t, {s.x(0), s.x(1), s.x(2), s.x(3), s.r(0), s.r(1), s.d(0), dhat(s),
                        s.u(0), s.u(1)});
  };
  if (sampled) sim.run_sampled(0.0, T, Ts, substeps, su.x0, rec);
  else sim.run_continuous(0.0, T, su.h, su.x0, rec);
  return tr;
}
struct NoEstimate {
  template <class S>
  double operator()(const S&) const { return 0.0; }
};
struct Estimate {
  template <class S>
  double operator()(const S& s) const { return s.loop->controller().disturbance_estimate()(0); }
};

/// The three runs of Figs. 5.2-5.4 (continuous form).
struct Runs {
  Trace ctc_nominal, ctc_disturbed, ndobc_disturbed;
};
inline Runs run_all(const Setup& su) {
  return Runs{run(su, ctc_loop(su), no_disturbance(), NoEstimate{}),
              run(su, ctc_loop(su), disturbance(su), NoEstimate{}),
              run(su, ndobc_loop(su), disturbance(su), Estimate{})};
}

/// Figure logs: 5.2 (link 1), 5.3 (link 2), 5.4 (disturbance and estimate).
struct Figures {
  dobc::sim::Log fig_5_2{"theta1_reference", "theta1_ctc_disturbance", "theta1_dobc_disturbance",
                         "theta1_ctc_no_disturbance"};
  dobc::sim::Log fig_5_3{"theta2_reference", "theta2_ctc_disturbance", "theta2_dobc_disturbance",
                         "theta2_ctc_no_disturbance"};
  dobc::sim::Log fig_5_4{"d_disturbance", "d_estimate"};
};
inline Figures figures(const Runs& r, std::size_t every = 10) {
  Figures f;
  const auto& t = r.ndobc_disturbed.log.time();
  for (std::size_t i = 0; i < t.size(); i += every) {
    f.fig_5_2.record(t[i], {r.ndobc_disturbed.col("r1")[i], r.ctc_disturbed.col("th1")[i],
                            r.ndobc_disturbed.col("th1")[i], r.ctc_nominal.col("th1")[i]});
    f.fig_5_3.record(t[i], {r.ndobc_disturbed.col("r2")[i], r.ctc_disturbed.col("th2")[i],
                            r.ndobc_disturbed.col("th2")[i], r.ctc_nominal.col("th2")[i]});
    f.fig_5_4.record(t[i], {r.ndobc_disturbed.col("d")[i], r.ndobc_disturbed.col("dhat")[i]});
  }
  return f;
}

// ---- closed forms used by the summary and the test -----------------------------------------
/// The estimation error d̂ - d = C e^{Āt}(ξ̂(0) - ξ(0)), Ā = A - K C (α ≡ 1), ξ̂(0) = 0,
/// ξ(0) = [0; amplitude]. For K = [10; 10]: Ā = [-10 2; -12 0], eigenvalues -4 and -6, and
/// d̂ - d = amplitude (e^{-6t} - e^{-4t}) (by hand: e1 = a e^{-4t} + b e^{-6t}, e1(0) = 0,
/// e1'(0) = 2 e2(0) = -2 amplitude).
inline double estimation_error_analytic(const Setup& su, double t) {
  return su.amplitude * (std::exp(-6.0 * t) - std::exp(-4.0 * t));
}

/// Steady-state amplitude of CTC's tracking error under d = a sin ωt, from the closed loop
/// ë + kv ė + kp e = J(θ)⁻¹ c2 d with J frozen at the final reference θd = [1.5, 1.0]:
/// |e_i| = a |(J⁻¹)_{i2}| / |kp - ω² + j kv ω|.
inline V2 ctc_amplitude_predicted(const Setup& su) {
  const Plant arm(su.arm);
  const Trajectory ref;
  const Eigen::Matrix2d Jinv = arm.inertia(ref.theta2_final).inverse();
  const double den = std::hypot(su.kp - su.omega * su.omega, su.kv * su.omega);
  return su.amplitude * Jinv.col(1).cwiseAbs() / den;
}

/// Fundamental amplitude at ω of a column over exactly one period [t_end - 2π/ω, t_end]:
/// (2/period) |∫ v e^{jωt} dt|, by the trapezoidal rule of dobc::sim::metrics. The window
/// starts between two samples; its first point is v interpolated linearly there (the
/// trapezoid's own model of v between samples). metrics has no signed integral, so the
/// projections use its ISE: ∫ v s dt = (ISE(v + s) - ISE(v - s)) / 4, node by node the
/// trapezoid of v s.
inline double fundamental_amplitude(const dobc::sim::Log& log, const std::vector<double>& v,
                                    double omega) {
  const auto& t = log.time();
  dobc::validate::require(v.size() == t.size() && t.size() >= 2, "v",
                          "must have as many samples as the log (at least two)");
  const double t_end = t.back(), t0 = t_end - 2.0 * pi / omega;
  dobc::validate::require(t.front() <= t0, "omega", "one period must fit in the log");
  std::size_t i = t.size() - 1;  // t[i - 1] <= t0 < t[i]
  while (i > 1 && t[i - 1] > t0) --i;
  std::vector<double> tt{t0}, vv{v[i - 1] + (v[i] - v[i - 1]) * (t0 - t[i - 1]) / (t[i] - t[i - 1])};
  for (std::size_t k = i; k < t.size(); ++k) {
    tt.push_back(t[k]);
    vv.push_back(v[k]);
  }
  auto projection = [&](double (*f)(double)) {
    std::vector<double> p(tt.size()), m(tt.size());
    for (std::size_t k = 0; k < tt.size(); ++k) {
      const double s = f(omega * tt[k]);
      p[k] = vv[k] + s;
      m[k] = vv[k] - s;
    }
    return 0.25 * (dobc::sim::metrics::ise(tt, p) - dobc::sim::metrics::ise(tt, m));
  };
  const double a = projection([](double x) { return std::sin(x); });
  const double b = projection([](double x) { return std::cos(x); });
  const double scale = omega / pi;  // 2/period
  return std::hypot(a * scale, b * scale);
}

/// Tracking error θi - θdi of a trace.
inline std::vector<double> tracking_error(const Trace& tr, int link) {
  const auto& th = tr.col(link == 1 ? "th1" : "th2");
  const auto& r = tr.col(link == 1 ? "r1" : "r2");
  std::vector<double> e(th.size());
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = th[i] - r[i];
  return e;
}
/// RMS and peak of v over t >= t_from.
struct Stats {
  double rms = 0.0, peak = 0.0;
};
inline Stats stats_after(const dobc::sim::Log& log, const std::vector<double>& v, double t_from) {
  const auto& t = log.time();
  Stats s;
  long n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_from - 1e-12) {
      s.rms += v[i] * v[i];
      s.peak = std::max(s.peak, std::abs(v[i]));
      ++n;
    }
  s.rms = n > 0 ? std::sqrt(s.rms / static_cast<double>(n)) : 0.0;
  return s;
}

}  // namespace ch05
