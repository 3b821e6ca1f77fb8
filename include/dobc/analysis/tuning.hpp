#pragma once
/// @file
/// A tuning aid for the observer bandwidth of a linear ADRC loop (issue 30): given the plant
/// (its linear model, or b0 for the ideal chain b0/s^n), the sample time Ts, the input delay,
/// the measurement-noise level and a required margin, the largest ω_o that keeps the margin,
/// and the trade-off curves against ω_o: phase, gain, delay and modulus margins, the noise gain
/// and the disturbance rejection. Documentation: docs/analysis.md.
///
/// Each point is the exact sampled loop of analysis/loop_analysis.hpp (the ADRC controller of
/// controllers/adrc.hpp from its settings, through equivalent_controller()), with
/// - noise gain: @f$ \|K S\|_\infty @f$ (peak amplification of measurement noise into u) and
///   the RMS of u for white measurement noise of standard deviation σ_n per sample,
///   @f$ \sigma_u = \sigma_n \|K S\|_2 @f$ (discrete H2 norm of the closed loop n -> u,
///   @f$ \|G\|_2^2 = D^2 + C W C^T @f$, @f$ W = A W A^T + B B^T @f$ by the doubling iteration);
/// - disturbance rejection: @f$ \|P S\|_\infty @f$ (input disturbance to output) and
///   @f$ |P S| @f$ at a chosen low frequency.
/// The known discrete-ESO bound: the forward-Euler ESO (the common textbook form) has the error
/// matrix @f$ I + T_s(A - \beta C) @f$ with all eigenvalues @f$ 1 - \omega_o T_s @f$ under
/// bandwidth tuning, so it is stable only for @f$ \omega_o T_s < 2 @f$, at every order
/// (euler_eso_bound()); the exact-ZOH ESO of dobc places @f$ e^{-\omega_o T_s} @f$ and has no
/// such bound: there the loop's margins limit ω_o, which is what this aid computes.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dobc/analysis/equivalent_controller.hpp"
#include "dobc/analysis/loop_analysis.hpp"
#include "dobc/controllers/adrc.hpp"
#include "dobc/core/error.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace analysis {

/// The question the tuning aid answers (file comment).
struct AdrcTuning {
  lti::StateSpaceXd plant;   ///< the plant's linear model u -> y (empty: the chain b0/s^order)
  int order = 2;             ///< ADRC order N, 1 or 2
  double b0 = 0.0;           ///< nominal input gain of the ESO
  double omega_c = 0.0;      ///< controller bandwidth (rad/s)
  double Ts = 0.0;           ///< sample time (s), > 0
  double input_delay = 0.0;  ///< plant input delay (s)
  double noise_sigma = 0.0;  ///< standard deviation of the measurement noise per sample
  double min_phase_margin_deg = 45.0;  ///< the required phase margin (degrees)
  double min_modulus_margin = 0.0;     ///< the required 1/||S||inf (0: not required)
  double w_low = 0.0;  ///< frequency of the low-frequency disturbance gain |P S| (0: omega_c/10)
  EsoDiscretization method = EsoDiscretization::exact_zoh;  ///< the ESO's discretisation
};

/// One point of the trade-off curves.
struct TuningPoint {
  double omega_o = 0.0;     ///< observer bandwidth (rad/s)
  bool realizable = false;  ///< the ESO accepts omega_o at Ts (else `why` says why)
  std::string why;          ///< the ESO's error message when not realizable
  bool stable = false;      ///< closed loop stable (else the margins below are NaN)
  double phase_margin_deg = std::numeric_limits<double>::quiet_NaN();
  double gain_margin = std::numeric_limits<double>::quiet_NaN();
  double delay_margin = std::numeric_limits<double>::quiet_NaN();      ///< seconds
  double modulus_margin = std::numeric_limits<double>::quiet_NaN();    ///< 1/||S||inf
  double noise_peak = std::numeric_limits<double>::quiet_NaN();        ///< ||K S||inf
  double noise_rms_u = std::numeric_limits<double>::quiet_NaN();       ///< sigma_n ||K S||_2
  double disturbance_peak = std::numeric_limits<double>::quiet_NaN();  ///< ||P S||inf
  double disturbance_low = std::numeric_limits<double>::quiet_NaN();   ///< |P S(j w_low)|
};

/// The discrete H2 norm of a stable sampled system (doubling iteration of the file comment).
/// @param g a SISO discrete-time model, Schur stable
/// @return ||g||_2
/// @throws dobc::invalid_argument naming "g" when the iteration does not converge (not stable)
template <int = 0>
double h2_norm_discrete(const lti::StateSpaceXd& g) {
  Eigen::MatrixXd A = g.A, W = g.B * g.B.transpose();
  bool converged = g.nx() == 0;
  for (int it = 0; it < 80 && !converged; ++it) {
    const Eigen::MatrixXd step = A * W * A.transpose();
    W += step;
    A = A * A;
    converged = step.cwiseAbs().maxCoeff() <= 1e-16 * W.cwiseAbs().maxCoeff();
    if (!validate::all_finite(W)) break;
  }
  validate::require(converged, "g", "the discrete H2 norm diverges (the system is not stable)");
  const double v = (g.D * g.D.transpose() + g.C * W * g.C.transpose())(0, 0);
  return std::sqrt(std::max(0.0, v));
}

/// The forward-Euler ESO bound on ω_o (file comment): 2/Ts.
/// @param Ts the sample time, > 0
/// @return 2/Ts (rad/s)
/// @throws dobc::invalid_argument naming "Ts"
inline double euler_eso_bound(double Ts) {
  validate::positive(Ts, "Ts");
  return 2.0 / Ts;
}

namespace detail {
template <int = 0>
lti::StateSpaceXd tuning_plant(const AdrcTuning& q) {
  if (q.plant.nx() > 0) return q.plant;
  const int n = q.order;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 1),
                  C = Eigen::MatrixXd::Zero(1, n);
  for (int i = 0; i + 1 < n; ++i) A(i, i + 1) = 1.0;
  B(n - 1, 0) = q.b0;
  C(0, 0) = 1.0;
  return lti::StateSpaceXd(A, B, C, Eigen::MatrixXd::Zero(1, 1));
}

// the closed loop from measurement noise n (y + n) to u of a sampled SisoLoop
template <int = 0>
lti::StateSpaceXd noise_to_input(const SisoLoop& l) {
  const lti::StateSpaceXd& p = l.plant();
  const lti::StateSpaceXd& k = l.controller();
  const Eigen::Index np = p.nx(), nk = k.nx();
  // u = Ck xk + Dk (Cp xp + n); xp+ = Ap xp + Bp u; xk+ = Ak xk + Bk (Cp xp + n)
  Eigen::MatrixXd Cu(1, np + nk);
  Cu << k.D * p.C, k.C;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(np + nk, np + nk);
  A.topLeftCorner(np, np) = p.A;
  A.topRows(np) += p.B * Cu;
  A.block(np, 0, nk, np) = k.B * p.C;
  A.bottomRightCorner(nk, nk) = k.A;
  Eigen::MatrixXd B(np + nk, 1);
  B << p.B * k.D, k.B;
  return lti::StateSpaceXd(A, B, Cu, k.D);
}
}  // namespace detail

/// One point of the trade-off curves at observer bandwidth omega_o.
/// @param q       the question (file comment)
/// @param omega_o the observer bandwidth, > 0
/// @return the point (realizable = false with the ESO's message when the ESO refuses omega_o
///         at Ts; stable = false, NaN margins, when the closed loop is unstable)
/// @throws dobc::invalid_argument naming "order" (not 1 or 2), "Ts", "noise_sigma",
///         "omega_o", "input_delay", or what validate_adrc_settings() throws ("b0",
///         "omega_c")
template <int = 0>
TuningPoint adrc_tuning_point(const AdrcTuning& q, double omega_o) {
  validate::require(q.order == 1 || q.order == 2, "order", "must be 1 or 2");
  validate::positive(q.Ts, "Ts");
  validate::nonnegative(q.noise_sigma, "noise_sigma");
  AdrcSettings s;
  s.b0 = q.b0;
  s.omega_c = q.omega_c;
  s.omega_o = omega_o;
  s.Ts = q.Ts;
  s.method = q.method;
  validate::positive(omega_o, "omega_o");
  validate_adrc_settings(s);
  TuningPoint p;
  p.omega_o = omega_o;
  LinearController k;
  try {  // the sampled ESO may refuse omega_o at this Ts (forward Euler beyond 2/Ts, or its
         // pole placement check): the point is then not realizable, and says why
    k = q.order == 2 ? equivalent_controller(make_adrc<2>(s))
                     : equivalent_controller(make_adrc<1>(s));
  } catch (const invalid_argument& e) {
    p.why = e.what();
    return p;
  }
  p.realizable = true;
  const SisoLoop l(detail::tuning_plant(q), q.input_delay, k);
  p.stable = l.closed_loop_stable();
  if (!p.stable) return p;
  const Margins m = l.margins();
  p.phase_margin_deg = m.phase_margin_deg;
  p.gain_margin = m.gain_margin;
  p.delay_margin = m.delay_margin;
  p.modulus_margin = m.modulus_margin;
  p.noise_peak = l.hinf([&](double w) { return std::abs(l.KS(w)); }).value;
  p.noise_rms_u = q.noise_sigma * h2_norm_discrete(detail::noise_to_input(l));
  p.disturbance_peak = l.hinf([&](double w) { return std::abs(l.PS(w)); }).value;
  p.disturbance_low = std::abs(l.PS(q.w_low > 0.0 ? q.w_low : 0.1 * q.omega_c));
  return p;
}

/// Whether a point keeps the required margins of q.
/// @param q the question
/// @param p a point
/// @return realizable, stable, phase margin >= the required one, modulus margin >= the
///         required one
inline bool meets(const AdrcTuning& q, const TuningPoint& p) {
  return p.realizable && p.stable && p.phase_margin_deg >= q.min_phase_margin_deg &&
         p.modulus_margin >= q.min_modulus_margin;
}

/// The answer: the largest ω_o that keeps the margins and the curves it was found on.
struct TuningResult {
  double omega_o_max = std::numeric_limits<double>::quiet_NaN();  ///< NaN: none on the range
  double omega_o_min = std::numeric_limits<double>::quiet_NaN();  ///< start of that interval
  TuningPoint at_max;                                             ///< the point at omega_o_max
  std::vector<TuningPoint> curve;  ///< the trade-off curves on the grid
};

/// Sweeps ω_o logarithmically over [w_lo, w_hi] (n points), finds the first realizable grid
/// point that breaks the margins after one that keeps them (points the ESO refuses are
/// skipped), and bisects between the two (to 1e-9
/// relative): omega_o_max is the end of the first interval of admissible ω_o, omega_o_min its
/// start (the margins of an ADRC loop with delay also fall at low ω_o, where the slow ESO
/// lags).
/// @param q    the question
/// @param w_lo lowest ω_o of the sweep (> 0)
/// @param w_hi highest ω_o (> w_lo; with forward Euler at most euler_eso_bound(Ts))
/// @param n    grid points (>= 3)
/// @return the answer
/// @throws dobc::invalid_argument naming "w_lo", "w_hi", "n", or as adrc_tuning_point()
template <int = 0>
TuningResult adrc_max_bandwidth(const AdrcTuning& q, double w_lo, double w_hi, int n = 60) {
  validate::positive(w_lo, "w_lo");
  validate::require(std::isfinite(w_hi) && w_hi > w_lo, "w_hi", "must be finite and > w_lo");
  validate::require(n >= 3, "n", "must be >= 3");
  if (q.method == EsoDiscretization::forward_euler)
    validate::require(w_hi < euler_eso_bound(q.Ts), "w_hi",
                      "must be below the forward-Euler ESO bound 2/Ts");
  TuningResult r;
  double before = std::numeric_limits<double>::quiet_NaN();  // last failing point before `first`
  double first = before, pass = before, fail = before;
  for (int i = 0; i < n; ++i) {
    const double w = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / (n - 1));
    const TuningPoint p = adrc_tuning_point(q, w);
    r.curve.push_back(p);
    if (!p.realizable) continue;
    if (meets(q, p)) {
      if (std::isnan(first)) first = w;
      if (std::isnan(fail)) pass = w;
    } else if (std::isnan(first)) {
      before = w;
    } else if (std::isnan(fail)) {
      fail = w;
    }
  }
  if (std::isnan(pass)) return r;
  // the interval's ends, by bisection between a failing and a keeping point (1e-9 relative)
  auto refine = [&](double keep, double lose) {
    for (int it = 0; it < 100 && std::abs(lose - keep) > 1e-9 * std::max(keep, lose); ++it) {
      const double c = std::sqrt(keep * lose);
      if (meets(q, adrc_tuning_point(q, c))) keep = c;
      else lose = c;
    }
    return keep;
  };
  r.omega_o_min = std::isnan(before) ? first : refine(first, before);
  r.omega_o_max = std::isnan(fail) ? pass : refine(pass, fail);
  r.at_max = adrc_tuning_point(q, r.omega_o_max);
  return r;
}

}  // namespace analysis
}  // namespace dobc
