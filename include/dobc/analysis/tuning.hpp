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
///
/// The second aid (FdobTuning, fdob_min_lambda) tunes the Q-filter of a FrequencyDob,
/// Q = 1/(λ s + 1)^r: the smallest λ that keeps Chapter 2's robust-stability condition
/// ||W T||inf < 1 and a phase margin. Every sweep is a dynamic-size kernel (core/config.hpp),
/// compiled once into dobc::compiled when it is linked.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dobc/analysis/equivalent_controller.hpp"
#include "dobc/analysis/loop_analysis.hpp"
#include "dobc/controllers/adrc.hpp"
#include "dobc/core/config.hpp"
#include "dobc/core/error.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/lti/transfer_function.hpp"
#include "dobc/observers/frequency_dob.hpp"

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
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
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
#else
DOBC_KERNEL
double h2_norm_discrete(const lti::StateSpaceXd& g);
#endif

/// The forward-Euler ESO bound on ω_o (file comment): 2/Ts.
/// @param Ts the sample time, > 0
/// @return 2/Ts (rad/s)
/// @throws dobc::invalid_argument naming "Ts"
inline double euler_eso_bound(double Ts) {
  validate::positive(Ts, "Ts");
  return 2.0 / Ts;
}

namespace detail {
#if DOBC_DESIGN_DEFINITIONS
DOBC_LAZY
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
DOBC_LAZY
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
#endif
}  // namespace detail

/// One point of the trade-off curves at observer bandwidth omega_o.
/// @param q       the question (file comment)
/// @param omega_o the observer bandwidth, > 0
/// @return the point (realizable = false with the ESO's message when the ESO refuses omega_o
///         at Ts; stable = false, NaN margins, when the closed loop is unstable)
/// @throws dobc::invalid_argument naming "order" (not 1 or 2), "Ts", "noise_sigma",
///         "omega_o", "input_delay", or what validate_adrc_settings() throws ("b0",
///         "omega_c")
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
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
#if DOBC_HAS_EXCEPTIONS
  try {  // the sampled ESO may refuse omega_o at this Ts (forward Euler beyond 2/Ts, or its
         // pole placement check): the point is then not realizable, and says why
    k = q.order == 2 ? equivalent_controller(make_adrc<2>(s))
                     : equivalent_controller(make_adrc<1>(s));
  } catch (const invalid_argument& e) {
    p.why = e.what();
    return p;
  }
#else
  // without exceptions the known refusal (forward Euler at omega_o Ts >= 2) is checked
  // beforehand; any other refusal of the ESO goes to the error handler (core/config.hpp)
  if (q.method == EsoDiscretization::forward_euler && !(omega_o * q.Ts < 2.0)) {
    p.why = "dobc: Ts: the forward-Euler ESO needs omega_o Ts < 2";
    return p;
  }
  k = q.order == 2 ? equivalent_controller(make_adrc<2>(s))
                   : equivalent_controller(make_adrc<1>(s));
#endif
  p.realizable = true;
  const SisoLoop l(detail::tuning_plant(q), q.input_delay, k);
  p.stable = l.closed_loop_stable();
  if (!p.stable) return p;
  const Margins m = l.margins();
  p.phase_margin_deg = m.phase_margin_deg;
  p.gain_margin = m.gain_margin;
  p.delay_margin = m.delay_margin;
  p.modulus_margin = m.modulus_margin;
  p.noise_peak = l.peak('K').value;
  p.noise_rms_u = q.noise_sigma * h2_norm_discrete(detail::noise_to_input(l));
  p.disturbance_peak = l.peak('P').value;
  p.disturbance_low = std::abs(l.PS(q.w_low > 0.0 ? q.w_low : 0.1 * q.omega_c));
  return p;
}
#else
DOBC_KERNEL
TuningPoint adrc_tuning_point(const AdrcTuning& q, double omega_o);
#endif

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
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
TuningResult adrc_max_bandwidth(const AdrcTuning& q, double w_lo, double w_hi, int n) {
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
#else
DOBC_KERNEL
TuningResult adrc_max_bandwidth(const AdrcTuning& q, double w_lo, double w_hi, int n);
#endif
/// adrc_max_bandwidth() with 60 grid points.
/// @param q the question @param w_lo, w_hi the sweep's range
/// @return the answer @throws as adrc_max_bandwidth()
DOBC_LAZY
TuningResult adrc_max_bandwidth(const AdrcTuning& q, double w_lo, double w_hi) {
  return adrc_max_bandwidth(q, w_lo, w_hi, 60);
}

// ---- the FD-DOB's Q-filter bandwidth (Chapter 2) ---------------------------------------------

/// The question of the FD-DOB tuning aid: the Q-filter of a FrequencyDob,
/// @f$ Q = 1/(\lambda s + 1)^r @f$ (q_binomial), and the smallest λ (the highest Q bandwidth)
/// with which the loop keeps Chapter 2's robust-stability condition
/// @f$ \|W T\|_\infty < 1 @f$ against the multiplicative uncertainty
/// @f$ G_p = G_n (1 + \Delta W) @f$, @f$ \|\Delta\|_\infty \le 1 @f$ (small gain: sufficient),
/// and a required phase margin. Without a baseline and at G_p = G_n the loop's T is Q itself
/// (docs/analysis.md), so the condition is the book's @f$ \|W Q\|_\infty < 1 @f$.
struct FdobTuning {
  lti::TransferFunction gn;  ///< the nominal model G_n (its delay is the DOB's delay)
  int q_order = 0;           ///< r, the order of Q (0: the relative degree of G_n)
  lti::StateSpaceXd plant;   ///< the loop's plant u -> y (empty: G_n without its delay)
  double input_delay = 0.0;  ///< the loop plant's input delay (s)
  double Ts = 0.0;           ///< sample time of the DOB (0: continuous)
  double baseline_gain = 0.0;  ///< the baseline u_b = -k (y - r) (0: the DOB alone)
  bool check_weight = false;  ///< true: require ||W T||inf < max_wt
  lti::TransferFunction W;    ///< the multiplicative uncertainty weight (with check_weight)
  double max_wt = 1.0;        ///< required ||W T||inf < max_wt (Chapter 2: 1)
  double min_phase_margin_deg = 0.0;  ///< required phase margin (0: stability only)
};

/// One point of the λ trade-off curves.
struct LambdaPoint {
  double lambda = 0.0;  ///< the Q-filter's time constant (s)
  bool stable = false;  ///< the loop is stable (else the numbers below are NaN)
  double wt = std::numeric_limits<double>::quiet_NaN();  ///< ||W T||inf (NaN: not checked)
  double phase_margin_deg = std::numeric_limits<double>::quiet_NaN();
  double gain_margin = std::numeric_limits<double>::quiet_NaN();
  double delay_margin = std::numeric_limits<double>::quiet_NaN();    ///< seconds
  double modulus_margin = std::numeric_limits<double>::quiet_NaN();  ///< 1/||S||inf
  double noise_peak = std::numeric_limits<double>::quiet_NaN();      ///< ||K S||inf
  double disturbance_peak = std::numeric_limits<double>::quiet_NaN();  ///< ||P S||inf
};

/// The answer: the smallest λ that keeps the requirements, and the curves.
struct LambdaResult {
  double lambda_min = std::numeric_limits<double>::quiet_NaN();  ///< NaN: none on the range
  LambdaPoint at_min;                                             ///< the point at lambda_min
  std::vector<LambdaPoint> curve;                                 ///< on the grid
};

/// One point of the FD-DOB curves at λ (FdobTuning).
/// @param q      the question
/// @param lambda the Q-filter's time constant, > 0
/// @return the point (stable = false and NaN numbers when the loop is unstable)
/// @throws dobc::invalid_argument naming "lambda", "q_order", or what FrequencyDob,
///         equivalent_controller() and SisoLoop throw ("gn", "q", "Ts", "plant", "input_delay")
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LambdaPoint fdob_tuning_point(const FdobTuning& q, double lambda) {
  validate::positive(lambda, "lambda");
  const int r = q.q_order > 0 ? q.q_order : q.gn.relative_degree();
  validate::require(r >= 1, "q_order", "must be >= 1 (or G_n strictly proper)");
  FrequencyDob<> dob(q.gn, q_binomial(r, lambda), q.Ts);
  const StateFeedback<1, 1> base(Eigen::Matrix<double, 1, 1>(-q.baseline_gain));
  const LinearController k = equivalent_controller(make_dobc(dob, base, -1.0));
  lti::StateSpaceXd plant = q.plant;
  if (plant.nx() == 0 && plant.D.size() == 0) {
    lti::TransferFunction g = q.gn;
    g.delay = 0.0;
    plant = lti::realize(g);
  }
  const SisoLoop l(plant, q.input_delay, k);
  LambdaPoint p;
  p.lambda = lambda;
  p.stable = l.closed_loop_stable();
  if (!p.stable) return p;
  const Margins m = l.margins();
  p.phase_margin_deg = m.phase_margin_deg;
  p.gain_margin = m.gain_margin;
  p.delay_margin = m.delay_margin;
  p.modulus_margin = m.modulus_margin;
  p.noise_peak = l.peak('K').value;
  p.disturbance_peak = l.peak('P').value;
  if (q.check_weight) p.wt = l.robust_stability(q.W).value;
  return p;
}
#else
DOBC_KERNEL
LambdaPoint fdob_tuning_point(const FdobTuning& q, double lambda);
#endif

/// Whether a point keeps the requirements of q: stable, ||W T||inf < max_wt (when W is
/// given), phase margin >= the required one.
/// @param q the question @param p a point @return the verdict; never throws
inline bool meets(const FdobTuning& q, const LambdaPoint& p) {
  const bool wt_ok = std::isnan(p.wt) || p.wt < q.max_wt;
  return p.stable && wt_ok && p.phase_margin_deg >= q.min_phase_margin_deg;
}

/// Sweeps λ logarithmically over [l_lo, l_hi] (n points) from the largest down, finds the
/// first point that breaks the requirements after one that keeps them and bisects between the
/// two (1e-9 relative): lambda_min, the smallest λ (highest Q bandwidth) of the admissible
/// interval that reaches up to l_hi.
/// @param q    the question
/// @param l_lo the smallest λ of the sweep (> 0)
/// @param l_hi the largest (> l_lo)
/// @param n    grid points (>= 3)
/// @return the answer (lambda_min NaN when l_hi itself breaks the requirements; l_lo when
///         every point keeps them)
/// @throws dobc::invalid_argument naming "l_lo", "l_hi", "n", or as fdob_tuning_point()
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LambdaResult fdob_min_lambda(const FdobTuning& q, double l_lo, double l_hi, int n) {
  validate::positive(l_lo, "l_lo");
  validate::require(std::isfinite(l_hi) && l_hi > l_lo, "l_hi", "must be finite and > l_lo");
  validate::require(n >= 3, "n", "must be >= 3");
  LambdaResult res;
  double keep = std::numeric_limits<double>::quiet_NaN(), lose = keep;
  for (int i = 0; i < n; ++i) {  // from l_hi down
    const double l = l_hi * std::pow(l_lo / l_hi, static_cast<double>(i) / (n - 1));
    const LambdaPoint p = fdob_tuning_point(q, l);
    res.curve.push_back(p);
    if (!std::isnan(lose)) continue;
    if (meets(q, p))
      keep = l;
    else if (std::isnan(keep))
      break;  // l_hi breaks the requirements
    else
      lose = l;
  }
  if (std::isnan(keep)) return res;
  if (!std::isnan(lose)) {
    for (int it = 0; it < 100 && std::abs(keep - lose) > 1e-9 * keep; ++it) {
      const double c = std::sqrt(keep * lose);
      if (meets(q, fdob_tuning_point(q, c)))
        keep = c;
      else
        lose = c;
    }
  }
  res.lambda_min = keep;
  res.at_min = fdob_tuning_point(q, keep);
  return res;
}
#else
DOBC_KERNEL
LambdaResult fdob_min_lambda(const FdobTuning& q, double l_lo, double l_hi, int n);
#endif

}  // namespace analysis
}  // namespace dobc
