#pragma once
/// @file
/// Loop functions, margins and norms of a linear loop: the plant's linear model (a
/// LinearPlant, or any (A, B, C, D), e.g. the Jacobian of a nonlinear plant at an operating
/// point) with an input delay θ, closed by a LinearController (analysis/equivalent_controller.hpp).
/// Documentation: docs/analysis.md.
///
/// With the controller's feedback part @f$ K @f$ (u = K y + K_r r, the sign as the controller
/// computes it) and the plant @f$ P @f$ (input delay included), the loop broken at the plant
/// input is
/// @f[ L = -K P, \quad S = \frac{1}{1 + L}, \quad T = \frac{L}{1 + L}, \quad
///     S_d = P S \;(\text{input disturbance} \to y), \quad S_n = K S \;(\text{noise on } y \to u).
///     @f]
/// With several plant inputs the loop is broken at one input channel i with the other loops
/// closed (loop-at-a-time): with G = K P (nu x nu) and E_i = e_i e_i^T,
/// @f$ L_i = -e_i^T (I - G (I - E_i))^{-1} G e_i @f$ (= -K P for one input); S and T follow
/// from L_i, @f$ P S = [(I - P K)^{-1} P]_{o,i} @f$ (input disturbance at u_i to output o),
/// @f$ K S = [(I - K P)^{-1} K]_{i,o} @f$ (noise on y_o to u_i), all loops closed.
/// A sampled controller (Ts > 0) is closed with the exact ZOH model of the plant at Ts,
/// delay included (lti::c2d_zoh_delayed: m whole samples and the fractional rest, exact at
/// the samples), and every function is evaluated at @f$ z = e^{j\omega T_s} @f$,
/// @f$ 0 < \omega \le \pi/T_s @f$; a continuous one at @f$ s = j\omega @f$ with
/// @f$ P(j\omega) e^{-j\omega\theta} @f$.
///
/// Margins (the definitions of Octave's `margin`, so that the numbers compare):
/// - gain crossovers @f$ |L(j\omega_c)| = 1 @f$; phase margin
///   @f$ \min_c (180° + \arg L(j\omega_c)) @f$, arg in (-180°, 180°];
/// - phase crossovers @f$ \operatorname{Im} L = 0,\ \operatorname{Re} L < 0 @f$ (the Nyquist
///   frequency of a sampled loop included); gain margin @f$ 1/|L| @f$, the smallest of those
///   with @f$ -1 \le \operatorname{Re} L < 0 @f$, else the largest of those with
///   @f$ \operatorname{Re} L < -1 @f$ (a lower gain margin < 1), else +inf;
///   `gain_margin_upper` / `gain_margin_lower` keep both;
/// - delay margin @f$ \min_c \phi_c / \omega_c @f$ with @f$ \phi_c \in [0, 2\pi) @f$ the
///   phase lag to -180° at the crossover (seconds; for a sampled loop the extra delay that
///   destabilises it, equal to what the frequency response of the sampled loop says);
/// - modulus margin @f$ 1/\|S\|_\infty @f$, the distance of the Nyquist curve from -1 (for a
///   continuous loop the limit ω → ∞ included: `s_peak_w` = +inf when the supremum is there);
/// - bandwidth: the lowest frequency at which |T| falls below @f$ |T(0)|/\sqrt 2 @f$.
/// Frequencies are located on a logarithmic grid (`points_per_decade`) and refined by
/// bisection (crossovers) and golden-section search (peaks) to about 1e-12 relative. The
/// margins are only meaningful for a stable closed loop: margins() throws naming "loop" when
/// the closed loop is unstable (checked on the closed-loop eigenvalues; a continuous loop with
/// a delay is checked with the (8,8) Padé approximation of the delay).
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "dobc/analysis/equivalent_controller.hpp"
#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace analysis {

/// The margins of a loop (file comment). Frequencies in rad/s, NaN where there is none.
struct Margins {
  double gain_margin = std::numeric_limits<double>::infinity();  ///< Octave's rule (file comment)
  double gain_margin_w = std::numeric_limits<double>::quiet_NaN();
  double gain_margin_upper = std::numeric_limits<double>::infinity();  ///< smallest gain > 1
  double gain_margin_lower = 0.0;  ///< largest gain < 1 that destabilises (0: none)
  double phase_margin_deg = std::numeric_limits<double>::infinity();  ///< +inf: no crossover
  double crossover_w = std::numeric_limits<double>::quiet_NaN();      ///< of the phase margin
  double delay_margin = std::numeric_limits<double>::infinity();      ///< seconds
  double delay_margin_w = std::numeric_limits<double>::quiet_NaN();
  double s_peak = 0.0;  ///< ||S||inf
  double s_peak_w = std::numeric_limits<double>::quiet_NaN();
  double modulus_margin = 0.0;                                  ///< 1 / ||S||inf
  double bandwidth = std::numeric_limits<double>::quiet_NaN();  ///< |T| below |T(0)|/sqrt(2)
};

/// The peak of |f(jω)| over the analysis range and where it is.
struct LoopPeak {
  double value = 0.0;  ///< the peak
  double w = 0.0;      ///< where (rad/s)
};

namespace detail {
/// What a SisoLoop holds (its kernels work on it): the plant model of the analysis (the exact
/// ZOH model with the delay line for a sampled loop), the continuous plant, the controller's
/// feedback part, the broken input and the reported output.
struct LoopData {
  double Ts = 0.0;
  double delay = 0.0;
  Eigen::Index in = 0, out = 0;
  lti::StateSpaceXd Pc, P, K;
};

/// The loop functions a kernel evaluates.
enum class LoopFunction : int { P, K, L, S, T, PS, KS };

/// |f(ω)| of a caller's loop function (ctx: the caller's callable).
using PeakFunction = double (*)(const void* ctx, double w);

#if DOBC_DESIGN_DEFINITIONS
template <class F>
double loop_bisect(F f, double a, double b) {
  const double fa = f(a);
  for (int it = 0; it < 200 && (b - a) > 1e-14 * b; ++it) {
    const double c = std::sqrt(a * b);
    const double fc = f(c);
    if ((fc > 0.0) == (fa > 0.0))
      a = c;
    else
      b = c;
  }
  return std::sqrt(a * b);
}

template <class F>
LoopPeak loop_golden_peak(F f, const std::vector<double>& w) {
  std::size_t best = 0;
  double v = -1.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double fi = f(w[i]);
    if (fi > v) {
      v = fi;
      best = i;
    }
  }
  double a = std::log(w[best > 0 ? best - 1 : 0]),
         b = std::log(w[std::min(best + 1, w.size() - 1)]);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(std::exp(c)), fd = f(std::exp(d));
  for (int it = 0; it < 200 && (b - a) > 1e-13; ++it) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(std::exp(c));
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(std::exp(d));
    }
  }
  LoopPeak p;
  const double x = std::exp(0.5 * (a + b)), fx = f(x);
  if (fx >= v) {
    p.value = fx;
    p.w = x;
  } else {
    p.value = v;
    p.w = w[best];
  }
  return p;
}

// b after a: u -> a -> b -> y
DOBC_LAZY
lti::StateSpaceXd loop_series(const lti::StateSpaceXd& a, const lti::StateSpaceXd& b) {
  const Eigen::Index na = a.nx(), nb = b.nx();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(na + nb, na + nb);
  A.topLeftCorner(na, na) = a.A;
  A.bottomLeftCorner(nb, na) = b.B * a.C;
  A.bottomRightCorner(nb, nb) = b.A;
  Eigen::MatrixXd B(na + nb, a.nu());
  B << a.B, b.B * a.D;
  Eigen::MatrixXd C(b.ny(), na + nb);
  C << b.D * a.C, b.C;
  return lti::StateSpaceXd(A, B, C, Eigen::MatrixXd(b.D * a.D));
}

DOBC_LAZY
std::complex<double> loop_point(const LoopData& d, double w) {
  if (d.Ts > 0.0) return std::polar(1.0, w * d.Ts);
  return {0.0, w};
}

// P at the point, delay included (ny x nu)
DOBC_LAZY
Eigen::MatrixXcd loop_plant_at(const LoopData& d, double w) {
  Eigen::MatrixXcd p = lti::evaluate(d.P, loop_point(d, w));
  if (d.Ts <= 0.0 && d.delay > 0.0) p *= std::polar(1.0, -w * d.delay);
  return p;
}

// the pole scales of the loop (continuous: |s|; sampled: |ln z|/Ts)
DOBC_LAZY
void loop_scales(const LoopData& d, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = 0.0;
  auto add = [&](const Eigen::MatrixXd& A) {
    if (A.rows() == 0) return;
    const Eigen::VectorXcd e = validate::detail::eigenvalues(A);
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const double s = d.Ts > 0.0
                           ? (std::abs(e(i)) > 0.0 ? std::abs(std::log(e(i))) / d.Ts : 0.0)
                           : std::abs(e(i));
      if (s > 1e-9) {
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
    }
  };
  add(d.Pc.A);
  add(d.K.A);
  if (!(hi > 0.0)) {
    lo = 1.0;
    hi = 1.0;
  }
  if (d.delay > 0.0) {
    lo = std::min(lo, 1.0 / d.delay);
    hi = std::max(hi, 1.0 / d.delay);
  }
}

// Parlett-Reinsch balancing (Numerical Recipes' balanc, radix 2: exact in floating point):
// D^-1 A D with the row and column norms of each index equalised, the eigenvalues unchanged.
// Eigen's EigenSolver does not balance; without it a closed loop with a companion-form Pade
// delay and slow modes lost its eigenvalues (a slow stable pole computed at +0.33)
DOBC_LAZY
void loop_balance(Eigen::MatrixXd& A) {
  const double radix = 2.0, sqrdx = radix * radix;
  bool done = false;
  for (int sweep = 0; sweep < 200 && !done; ++sweep) {
    done = true;
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (!(c > 0.0 && r > 0.0) || !std::isfinite(c + r)) continue;
      double g = r / radix, f = 1.0;
      const double s = c + r;
      while (c < g) {
        f *= radix;
        c *= sqrdx;
      }
      g = r * radix;
      while (c > g) {
        f /= radix;
        c /= sqrdx;
      }
      if ((c + r) / f < 0.95 * s) {
        done = false;
        A.row(i) /= f;
        A.col(i) *= f;
      }
    }
  }
}

// the loop functions at P(j w), K(j w) given (ny x nu, nu x ny)
DOBC_LAZY
std::complex<double> loop_value_of(const LoopData& d, LoopFunction f,
                                          const Eigen::MatrixXcd& p, const Eigen::MatrixXcd& k) {
  if (f == LoopFunction::P) return p(d.out, d.in);
  if (f == LoopFunction::K) return k(d.in, d.out);
  const Eigen::Index nu = p.cols();
  if (f == LoopFunction::PS) {  // [(I - P K)^{-1} P]_{out, in}
    Eigen::MatrixXcd M = -p * k;
    M.diagonal().array() += 1.0;
    return M.partialPivLu().solve(p)(d.out, d.in);
  }
  if (f == LoopFunction::KS) {  // [(I - K P)^{-1} K]_{in, out}
    Eigen::MatrixXcd M = -k * p;
    M.diagonal().array() += 1.0;
    return M.partialPivLu().solve(k)(d.in, d.out);
  }
  const Eigen::MatrixXcd g = k * p;  // u_cmd = G u_applied
  std::complex<double> l;
  if (nu == 1) {
    l = -g(0, 0);
  } else {  // loop-at-a-time: the other inputs closed
    Eigen::MatrixXcd open = g;
    open.col(d.in).setZero();  // G (I - E_i)
    Eigen::MatrixXcd M = -open;
    M.diagonal().array() += 1.0;
    l = -M.partialPivLu().solve(Eigen::VectorXcd(g.col(d.in)))(d.in);
  }
  if (f == LoopFunction::L) return l;
  if (f == LoopFunction::S) return 1.0 / (1.0 + l);
  return l / (1.0 + l);  // T
}

// |f| in the limit w -> infinity of a continuous loop (P -> D_P, K -> D_K), where the sup of a
// loop function with feed-through lies when it is approached from below (e.g. |S| -> 1 for a
// strictly proper L); false (no limit) for a sampled loop, or a delay with D_P != 0 (then the
// phase of L(j w) keeps turning)
DOBC_LAZY
bool loop_limit(const LoopData& d, LoopFunction f, double& value) {
  if (d.Ts > 0.0) return false;
  if (d.delay > 0.0 && d.P.D.size() > 0 && d.P.D.cwiseAbs().maxCoeff() > 0.0) return false;
  value = std::abs(loop_value_of(d, f, d.P.D.cast<std::complex<double>>(),
                                 d.K.D.cast<std::complex<double>>()));
  return std::isfinite(value);
}

// the grid peak of a loop function, with the limit w -> infinity (w = +inf) when it is higher
DOBC_LAZY
LoopPeak loop_peak_with_limit(const LoopData& d, LoopFunction f, const LoopPeak& p) {
  double v = 0.0;
  if (loop_limit(d, f, v) && v > p.value) {
    LoopPeak q;
    q.value = v;
    q.w = std::numeric_limits<double>::infinity();
    return q;
  }
  return p;
}
#endif

/// The Padé (n, n) approximation of e^{-θ s} (SisoLoop::pade).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
lti::StateSpaceXd pade_model(double theta, int n) {
  validate::require(std::isfinite(theta) && theta > 0.0, "theta", "must be finite and > 0");
  validate::require(n >= 1, "n", "must be >= 1");
  Eigen::VectorXd num(n + 1), den(n + 1);
  double c = 1.0;  // c_k = (2n-k)! n! / ((2n)! k! (n-k)!), for θ = 1
  for (int k = 0; k <= n; ++k) {
    if (k > 0) c *= static_cast<double>(n - k + 1) / (static_cast<double>(k) * (2 * n - k + 1));
    den(n - k) = c;
    num(n - k) = (k % 2 == 0 ? 1.0 : -1.0) * c;
  }
  // realised for θ = 1 and time-scaled (s -> θ s: A/θ, B/θ), so that small delays keep a
  // well-conditioned companion matrix
  lti::StateSpaceXd r = lti::realize(lti::TransferFunction(num, den));
  r.A /= theta;
  r.B /= theta;
  return r;
}
#else
DOBC_KERNEL
lti::StateSpaceXd pade_model(double theta, int n);
#endif

/// The SisoLoop constructor's work (its documentation).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LoopData make_loop_data(const lti::StateSpaceXd& plant, double input_delay,
                        const LinearController& k, Eigen::Index input, Eigen::Index output) {
  plant.validate();
  validate::nonnegative(input_delay, "input_delay");
  validate::require(plant.nu() >= 1 && k.ss.ny() == plant.nu(), "plant",
                    "the controller must drive every plant input (plant inputs " +
                        std::to_string(plant.nu()) + ", controller outputs " +
                        std::to_string(k.ss.ny()) + ")");
  validate::require(k.ny == plant.ny(), "plant",
                    "the controller must measure every plant output (controller inputs " +
                        std::to_string(k.ny) + ", plant outputs " + std::to_string(plant.ny()) +
                        ")");
  validate::require(input >= 0 && input < plant.nu(), "input",
                    "must name a plant input (0-based)");
  validate::require(output >= 0 && output < plant.ny(), "output",
                    "must name a plant output (0-based)");
  LoopData d;
  d.Ts = k.Ts;
  d.delay = input_delay;
  d.in = input;
  d.out = output;
  d.K = k.feedback();
  d.Pc = plant;
  if (d.Ts > 0.0) {
    validate::require(plant.D.cwiseAbs().maxCoeff() == 0.0, "plant",
                      "a sampled loop needs a strictly proper plant (D = 0)");
    const lti::DelayedZohDiscretization dz = lti::c2d_zoh_delayed(
        Eigen::MatrixXd(plant.A), Eigen::MatrixXd(plant.B), d.Ts, input_delay);
    // state [x; u_early; u_{k-1} .. u_{k-m}] (each nu) with u_late = u_{k-m} (u_k for m = 0)
    const Eigen::Index n = plant.nx(), nu = plant.nu(), md = static_cast<Eigen::Index>(dz.m);
    const Eigen::Index ie = n, il = n + nu, nx = n + nu + md * nu;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nx, nx), B = Eigen::MatrixXd::Zero(nx, nu);
    Eigen::MatrixXd late_x = Eigen::MatrixXd::Zero(nu, nx), late_u = Eigen::MatrixXd::Zero(nu, nu);
    if (md == 0)
      late_u.setIdentity();
    else
      late_x.middleCols(il + (md - 1) * nu, nu).setIdentity();
    A.topLeftCorner(n, n) = dz.Phi;
    A.block(0, ie, n, nu) = dz.Gamma_early;
    A.topRows(n) += dz.Gamma_late * late_x;
    B.topRows(n) = dz.Gamma_late * late_u;
    A.middleRows(ie, nu) = late_x;
    B.middleRows(ie, nu) = late_u;
    if (md > 0) {
      B.middleRows(il, nu).setIdentity();
      for (Eigen::Index i = 1; i < md; ++i)
        A.block(il + i * nu, il + (i - 1) * nu, nu, nu).setIdentity();
    }
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(plant.ny(), nx);
    C.leftCols(n) = plant.C;
    d.P = lti::StateSpaceXd(A, B, C, Eigen::MatrixXd::Zero(plant.ny(), nu));
  } else {
    d.P = plant;
  }
  return d;
}
#else
DOBC_KERNEL
LoopData make_loop_data(const lti::StateSpaceXd& plant, double input_delay,
                        const LinearController& k, Eigen::Index input, Eigen::Index output);
#endif

/// One loop function at ω (SisoLoop::P .. KS).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
std::complex<double> loop_value(const LoopData& d, LoopFunction f, double w) {
  const Eigen::MatrixXcd p = loop_plant_at(d, w);
  if (f == LoopFunction::P) return p(d.out, d.in);
  return loop_value_of(d, f, p, lti::evaluate(d.K, loop_point(d, w)));
}
#else
DOBC_KERNEL
std::complex<double> loop_value(const LoopData& d, LoopFunction f, double w);
#endif

/// The closed loop's eigenvalues, the controller's output `in` multiplied by `gain`.
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::VectorXcd loop_poles(const LoopData& d, double gain) {
  lti::StateSpaceXd p = d.P;
  if (d.Ts <= 0.0 && d.delay > 0.0) {
    const Eigen::Index nu = p.nu();
    // the same delay on every input: nu copies of the Padé model in front of the plant
    const lti::StateSpaceXd one = pade_model(d.delay, 8);
    const Eigen::Index n1 = one.nx();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 * nu, n1 * nu), B = Eigen::MatrixXd::Zero(n1 * nu, nu),
                    C = Eigen::MatrixXd::Zero(nu, n1 * nu), D = Eigen::MatrixXd::Zero(nu, nu);
    for (Eigen::Index i = 0; i < nu; ++i) {
      A.block(i * n1, i * n1, n1, n1) = one.A;
      B.block(i * n1, i, n1, 1) = one.B;
      C.block(i, i * n1, 1, n1) = one.C;
      D(i, i) = one.D(0, 0);
    }
    p = loop_series(lti::StateSpaceXd(A, B, C, D), d.P);
  }
  lti::StateSpaceXd k = d.K;
  k.C.row(d.in) *= gain;
  k.D.row(d.in) *= gain;
  const Eigen::Index np = p.nx(), nk = k.nx(), nu = p.nu();
  // u = Dk (Cp xp + Dp u) + Ck xk: (I - Dk Dp) u = Dk Cp xp + Ck xk
  Eigen::MatrixXd G = -k.D * p.D;
  G.diagonal().array() += 1.0;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
  validate::require(lu.isInvertible() && lu.rcond() > 1e-12, "loop",
                    "I - D_K D_P is singular: algebraic loop");
  Eigen::MatrixXd Cu(nu, np + nk);
  Cu << k.D * p.C, k.C;
  Cu = lu.solve(Cu);
  Eigen::MatrixXd Cy = Eigen::MatrixXd::Zero(p.ny(), np + nk);
  Cy.leftCols(np) = p.C;
  Cy += p.D * Cu;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(np + nk, np + nk);
  A.topLeftCorner(np, np) = p.A;
  A.topRows(np) += p.B * Cu;
  A.bottomRightCorner(nk, nk) = k.A;
  A.bottomRows(nk) += k.B * Cy;
  loop_balance(A);
  return validate::detail::eigenvalues(A);
}
#else
DOBC_KERNEL
Eigen::VectorXcd loop_poles(const LoopData& d, double gain);
#endif

/// The analysis range of SisoLoop::w_min() / w_max().
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
void loop_range(const LoopData& d, double& w_lo, double& w_hi) {
  double lo, hi;
  loop_scales(d, lo, hi);
  w_lo = 1e-4 * lo;
  w_hi = d.Ts > 0.0 ? 3.14159265358979323846 / d.Ts : 1e3 * hi;
}
#else
DOBC_KERNEL
void loop_range(const LoopData& d, double& w_lo, double& w_hi);
#endif

/// The grid of SisoLoop::grid().
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
std::vector<double> loop_grid(const LoopData& d, int ppd) {
  validate::require(ppd >= 20, "points_per_decade", "must be >= 20");
  double wl, wh;
  loop_range(d, wl, wh);
  const double lo = std::log10(wl), hi = std::log10(wh);
  const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) * ppd)) + 1);
  std::vector<double> w(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    w[static_cast<std::size_t>(k)] = std::pow(10.0, lo + (hi - lo) * k / (n - 1));
  if (d.Ts > 0.0) w.back() = wh;
  return w;
}
#else
DOBC_KERNEL
std::vector<double> loop_grid(const LoopData& d, int ppd);
#endif

/// ||f||inf over the grid, refined by golden-section search (SisoLoop::hinf()).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LoopPeak loop_peak(const LoopData& d, PeakFunction f, const void* ctx, int ppd) {
  return loop_golden_peak([&](double w) { return f(ctx, w); }, loop_grid(d, ppd));
}
#else
DOBC_KERNEL
LoopPeak loop_peak(const LoopData& d, PeakFunction f, const void* ctx, int ppd);
#endif

/// ||f||inf of one of the loop functions (SisoLoop::peak()).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LoopPeak loop_function_peak(const LoopData& d, LoopFunction f, int ppd) {
  return loop_peak_with_limit(
      d, f,
      loop_golden_peak([&](double w) { return std::abs(loop_value(d, f, w)); },
                       loop_grid(d, ppd)));
}
#else
DOBC_KERNEL
LoopPeak loop_function_peak(const LoopData& d, LoopFunction f, int ppd);
#endif

/// ||W T||inf (SisoLoop::robust_stability()).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LoopPeak loop_robust_stability(const LoopData& d, const lti::TransferFunction& W, int ppd) {
  return loop_golden_peak(
      [&](double x) {
        return std::abs(W.evaluate({0.0, x}) * loop_value(d, LoopFunction::T, x));
      },
      loop_grid(d, ppd));
}
#else
DOBC_KERNEL
LoopPeak loop_robust_stability(const LoopData& d, const lti::TransferFunction& W, int ppd);
#endif

/// The margins of the file comment (SisoLoop::margins()).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Margins loop_margins(const LoopData& d, int points_per_decade) {
  validate::require(points_per_decade >= 20, "points_per_decade", "must be >= 20");
  {
    const Eigen::VectorXcd e = loop_poles(d, 1.0);
    bool stable = true;
    for (Eigen::Index i = 0; i < e.size(); ++i)
      if (d.Ts > 0.0 ? !(std::abs(e(i)) < 1.0) : !(e(i).real() < 0.0)) stable = false;
    validate::require(stable, "loop", "the closed loop is unstable: its margins are not defined");
  }
  const std::vector<double> w = loop_grid(d, points_per_decade);
  auto L = [&](double x) { return loop_value(d, LoopFunction::L, x); };
  Margins m;
  auto logmag = [&](double x) { return std::log(std::abs(L(x))); };
  auto imag = [&](double x) { return L(x).imag(); };
  const double pi = 3.14159265358979323846;
  std::vector<std::complex<double>> lv(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) lv[i] = L(w[i]);
  std::vector<double> gc, pc;
  for (std::size_t i = 1; i < w.size(); ++i) {
    const std::complex<double> l = lv[i], l_prev = lv[i - 1];
    if ((std::log(std::abs(l_prev)) > 0.0) != (std::log(std::abs(l)) > 0.0))
      gc.push_back(loop_bisect(logmag, w[i - 1], w[i]));
    if ((l_prev.imag() > 0.0) != (l.imag() > 0.0) && (l.real() < 0.0 || l_prev.real() < 0.0))
      pc.push_back(loop_bisect(imag, w[i - 1], w[i]));
  }
  if (d.Ts > 0.0 && lv.back().real() < 0.0) pc.push_back(w.back());  // Nyquist: L is real
  double best_in = std::numeric_limits<double>::infinity(), best_in_w = m.gain_margin_w;
  double best_out = 0.0, best_out_w = m.gain_margin_w;
  for (double x : pc) {
    const std::complex<double> l = L(x);
    if (!(l.real() < 0.0) || std::abs(l.imag()) > 1e-6 * std::abs(l)) continue;
    const double gm = 1.0 / std::abs(l);
    if (l.real() >= -1.0) {
      if (gm < best_in) {
        best_in = gm;
        best_in_w = x;
      }
    } else if (gm > best_out) {
      best_out = gm;
      best_out_w = x;
    }
  }
  m.gain_margin_upper = best_in;
  m.gain_margin_lower = best_out;
  if (std::isfinite(best_in)) {
    m.gain_margin = best_in;
    m.gain_margin_w = best_in_w;
  } else if (best_out > 0.0) {
    m.gain_margin = best_out;
    m.gain_margin_w = best_out_w;
  }
  for (double x : gc) {
    const double ph = std::arg(L(x)) * 180.0 / pi;  // (-180, 180]
    const double pm = 180.0 + ph;
    if (pm < m.phase_margin_deg) {
      m.phase_margin_deg = pm;
      m.crossover_w = x;
    }
    double lag = std::fmod(pm, 360.0);
    if (lag < 0.0) lag += 360.0;
    const double dm = lag * pi / 180.0 / x;
    if (dm < m.delay_margin) {
      m.delay_margin = dm;
      m.delay_margin_w = x;
    }
  }
  const LoopPeak ps = loop_peak_with_limit(
      d, LoopFunction::S,
      loop_golden_peak([&](double x) { return std::abs(loop_value(d, LoopFunction::S, x)); }, w));
  m.s_peak = ps.value;
  m.s_peak_w = ps.w;
  m.modulus_margin = 1.0 / ps.value;
  auto T = [&](double x) { return std::abs(loop_value(d, LoopFunction::T, x)); };
  const double t0 = T(w[0]) / std::sqrt(2.0);
  auto tdrop = [&](double x) { return T(x) - t0; };
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (tdrop(w[i]) < 0.0) {
      m.bandwidth = loop_bisect(tdrop, w[i - 1], w[i]);
      break;
    }
  }
  return m;
}
#else
DOBC_KERNEL
Margins loop_margins(const LoopData& d, int points_per_decade);
#endif
}  // namespace detail

/// A loop broken at one plant input: plant P (delay included; any number of inputs and
/// measured outputs) and the controller's feedback part K (every plant output to every plant
/// input). With one input this is the SISO loop (with several outputs, full-state feedback as
/// in Chapters 1 and 12, L = -K P sums over them); with several inputs it is the loop at input
/// `input` with the other loops closed (loop-at-a-time, file comment). P, K, PS and KS are those
/// of the channel (`input`, `output`). The work is done by dynamic-size kernels (compiled once
/// into dobc::compiled when it is linked).
///
/// Use it as `SisoLoop`. It is a class template only so that its members, which call the
/// kernels, are compiled by the translation units that use them (core/config.hpp, DOBC_LAZY).
template <int = 0>
class BasicSisoLoop {
 public:
  using Peak = LoopPeak;  ///< the peak of a loop function and its frequency

  /// @param plant       the plant's linear model u -> y (continuous time), e.g. from a
  ///                    LinearPlant (plant_model()) or a Jacobian
  /// @param input_delay the plant's input delay θ >= 0 (seconds), on every input
  /// @param k           the controller (equivalent_controller()); its Ts selects the sampled
  ///                    analysis
  /// @param input       the plant input at which the loop is broken, 0-based
  /// @param output      the measured output whose P, K, PS and KS are reported, 0-based
  /// @throws dobc::invalid_argument naming "plant" (the controller's sizes do not match, or
  ///         direct feed-through with a sampled controller), "input_delay", "input",
  ///         "output", or "Ts" (the ZOH discretisation fails)
  BasicSisoLoop(const lti::StateSpaceXd& plant, double input_delay, const LinearController& k,
                Eigen::Index input = 0, Eigen::Index output = 0)
      : d_(detail::make_loop_data(plant, input_delay, k, input, output)) {}

  /// @return the sample time (0: continuous loop); never throws
  double sample_time() const { return d_.Ts; }
  /// @return the plant's input delay; never throws
  double input_delay() const { return d_.delay; }
  /// @return the plant input the loop is broken at; never throws
  Eigen::Index input() const { return d_.in; }
  /// @return the plant output of P, K, PS, KS; never throws
  Eigen::Index output() const { return d_.out; }
  /// @return the plant model the loop is closed with (the ZOH model with the delay for a
  ///         sampled loop); never throws
  const lti::StateSpaceXd& plant() const { return d_.P; }
  /// @return the controller's feedback part y -> u; never throws
  const lti::StateSpaceXd& controller() const { return d_.K; }

  /// P(jω) (or P(e^{jωTs})) of the channel (output, input), delay included.
  /// @param w rad/s @return the value; never throws
  std::complex<double> P(double w) const { return value(detail::LoopFunction::P, w); }
  /// K(jω) from the output to the input channel. @param w rad/s @return the value; never throws
  std::complex<double> K(double w) const { return value(detail::LoopFunction::K, w); }
  /// L: -K P for one input, the loop-at-a-time gain otherwise. @param w rad/s @return the
  /// value; never throws
  std::complex<double> L(double w) const { return value(detail::LoopFunction::L, w); }
  /// S = 1/(1+L). @param w rad/s @return the value; never throws
  std::complex<double> S(double w) const { return value(detail::LoopFunction::S, w); }
  /// T = L/(1+L). @param w rad/s @return the value; never throws
  std::complex<double> T(double w) const { return value(detail::LoopFunction::T, w); }
  /// P S: input disturbance to the output, all loops closed. @param w rad/s @return the value;
  /// never throws
  std::complex<double> PS(double w) const { return value(detail::LoopFunction::PS, w); }
  /// K S: noise on the output to the input, all loops closed. @param w rad/s @return the value;
  /// never throws
  std::complex<double> KS(double w) const { return value(detail::LoopFunction::KS, w); }

  /// The highest frequency of the analysis: π/Ts (sampled), else 1e3 times the largest
  /// pole scale of the plant and the controller (and of 1/θ with a delay).
  /// @return rad/s; never throws
  double w_max() const {
    double lo, hi;
    detail::loop_range(d_, lo, hi);
    return hi;
  }
  /// @return the lowest frequency of the analysis grid (rad/s); never throws
  double w_min() const {
    double lo, hi;
    detail::loop_range(d_, lo, hi);
    return lo;
  }

  /// The closed loop's eigenvalues (the sampled loop's in z; a continuous delayed loop with
  /// the Padé (8,8) approximation of the delay), with the loop gain at the broken input
  /// multiplied by `gain` (1: the nominal loop; the gain margin puts a pole on the boundary).
  /// @param gain the factor on the controller's output `input`
  /// @return the eigenvalues; throws naming "loop" when I - D_K D_P is singular
  Eigen::VectorXcd closed_loop_poles(double gain = 1.0) const {
    return detail::loop_poles(d_, gain);
  }
  /// @return true when every closed-loop eigenvalue is inside the unit circle (sampled) or in
  ///         the open left half plane (continuous); never throws beyond closed_loop_poles()
  bool closed_loop_stable() const {
    const Eigen::VectorXcd e = closed_loop_poles();
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      if (d_.Ts > 0.0 ? !(std::abs(e(i)) < 1.0) : !(e(i).real() < 0.0)) return false;
    }
    return true;
  }

  /// The margins of the file comment.
  /// @param points_per_decade the density of the search grid (>= 20)
  /// @return the margins
  /// @throws dobc::invalid_argument naming "loop" (the closed loop is unstable) or
  ///         "points_per_decade"
  Margins margins(int points_per_decade = 200) const {
    return detail::loop_margins(d_, points_per_decade);
  }

  /// ||f||inf over the grid of margins() refined by golden-section search: f is a loop
  /// function of this loop (e.g. `[&](double w) { return std::abs(loop.S(w)); }`). Over the
  /// analysis range only: peak() and margins() also take the limit ω → ∞ of a continuous loop.
  /// @param f   |f(jω)| as a callable of ω
  /// @param ppd points per decade of the grid (>= 20)
  /// @return the peak and its frequency
  /// @throws dobc::invalid_argument naming "points_per_decade"
  template <class F>
  Peak hinf(const F& f, int ppd = 200) const {
    const detail::PeakFunction call = [](const void* ctx, double w) {
      return static_cast<double>((*static_cast<const F*>(ctx))(w));
    };
    return detail::loop_peak(d_, call, &f, ppd);
  }
  /// ||S||inf, ||T||inf, ||P S||inf or ||K S||inf without a callable (the name of the
  /// function: 'S', 'T', 'P' for P S, 'K' for K S, 'L' for |L|). For a continuous loop the
  /// limit ω → ∞ (P → D_P, K → D_K) is included: a supremum approached there (|S| → 1 from
  /// below, |K S| → |D_K|) is reported with w = +inf, as Octave's norm(sys, Inf) does.
  /// @param which the function
  /// @param ppd   points per decade of the grid (>= 20)
  /// @return the peak and its frequency
  /// @throws dobc::invalid_argument naming "which" or "points_per_decade"
  Peak peak(char which, int ppd = 200) const {
    detail::LoopFunction f = detail::LoopFunction::S;
    if (which == 'T')
      f = detail::LoopFunction::T;
    else if (which == 'P')
      f = detail::LoopFunction::PS;
    else if (which == 'K')
      f = detail::LoopFunction::KS;
    else if (which == 'L')
      f = detail::LoopFunction::L;
    else
      validate::require(which == 'S', "which", "must be 'S', 'T', 'P' (P S), 'K' (K S) or 'L'");
    return detail::loop_function_peak(d_, f, ppd);
  }

  /// The robust-stability test against a multiplicative uncertainty
  /// P_true = P (1 + Δ W), ||Δ||inf <= 1: the loop stays stable when ||W T||inf < 1 (Chapter 2's
  /// condition on Q for the FD-DOB, where T = Q). W is a continuous transfer function evaluated
  /// at s = jω (for a sampled loop, up to π/Ts).
  /// @param W   the uncertainty weight
  /// @param ppd points per decade of the grid
  /// @return ||W T||inf and its frequency (robustly stable when the value is < 1)
  Peak robust_stability(const lti::TransferFunction& W, int ppd = 200) const {
    return detail::loop_robust_stability(d_, W, ppd);
  }

  /// The frequency grid of margins(): logarithmic from w_min() to w_max().
  /// @param ppd points per decade
  /// @return the grid; never throws beyond std::bad_alloc
  std::vector<double> grid(int ppd) const { return detail::loop_grid(d_, ppd); }

  /// The Padé (n, n) approximation of e^{-θ s}.
  /// @param theta the delay > 0
  /// @param n     the order
  /// @return the realisation; never throws for finite θ > 0
  static lti::StateSpaceXd pade(double theta, int n) { return detail::pade_model(theta, n); }

 private:
  std::complex<double> value(detail::LoopFunction f, double w) const {
    return detail::loop_value(d_, f, w);
  }
  detail::LoopData d_;
};

/// The loop analysis of a SISO (or loop-at-a-time) loop: BasicSisoLoop's one instance.
using SisoLoop = BasicSisoLoop<>;

/// The (A, B_u, C, D_u) model of a LinearPlant (the disturbance inputs dropped).
/// @param p the plant
/// @return the model u -> y
template <class Plant>
lti::StateSpaceXd plant_model(const Plant& p) {
  return lti::StateSpaceXd(Eigen::MatrixXd(p.A()), Eigen::MatrixXd(p.Bu()), Eigen::MatrixXd(p.C()),
                           Eigen::MatrixXd(p.Du()));
}

}  // namespace analysis
}  // namespace dobc
