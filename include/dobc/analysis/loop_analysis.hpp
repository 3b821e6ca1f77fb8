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
/// - modulus margin @f$ 1/\|S\|_\infty @f$, the distance of the Nyquist curve from -1;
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
#include <sstream>
#include <string>
#include <vector>

#include "dobc/analysis/equivalent_controller.hpp"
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

/// A single-input loop broken at the plant input: plant P (delay included; one input, any
/// number of measured outputs) and the controller's feedback part K (every plant output to
/// the one input). With one output this is the SISO loop; with several (full-state feedback,
/// Chapters 1 and 12) L = -K P sums over them, P, K, PS and KS are those of the `output`
/// channel.
class SisoLoop {
 public:
  /// @param plant       the plant's linear model u -> y (continuous time), e.g. from a
  ///                    LinearPlant (plant_model()) or a Jacobian
  /// @param input_delay the plant's input delay θ >= 0 (seconds)
  /// @param k           the controller (equivalent_controller()); its Ts selects the sampled
  ///                    analysis
  /// @param input       the plant input of the loop (0: the plant has one input)
  /// @param output      the measured output whose P, K, PS and KS are reported, 0-based
  /// @throws dobc::invalid_argument naming "plant" (not SISO in the chosen channels, or
  ///         direct feed-through with a sampled controller), "input_delay", "input",
  ///         "output", or "Ts" (the ZOH discretisation fails)
  SisoLoop(const lti::StateSpaceXd& plant, double input_delay, const LinearController& k,
           Eigen::Index input = 0, Eigen::Index output = 0) {
    plant.validate();
    validate::nonnegative(input_delay, "input_delay");
    validate::require(plant.nu() == 1 && k.ss.ny() == 1, "plant",
                      "SisoLoop needs a single-input plant and controller (the loop broken at "
                      "the plant input; loop-at-a-time for several inputs is not implemented)");
    validate::require(k.ny == plant.ny(), "plant",
                      "the controller must measure every plant output (controller inputs " +
                          std::to_string(k.ny) + ", plant outputs " + std::to_string(plant.ny()) +
                          ")");
    validate::require(input == 0, "input", "must be 0 (single-input plant)");
    validate::require(output >= 0 && output < plant.ny(), "output",
                      "must name a plant output (0-based)");
    Ts_ = k.Ts;
    delay_ = input_delay;
    out_ = output;
    K_ = k.feedback();
    Pc_ = plant;
    if (Ts_ > 0.0) {
      validate::require(plant.D.cwiseAbs().maxCoeff() == 0.0, "plant",
                        "a sampled loop needs a strictly proper plant (D = 0)");
      const lti::DelayedZohDiscretization dz = lti::c2d_zoh_delayed(
          Eigen::MatrixXd(plant.A), Eigen::MatrixXd(plant.B), Ts_, input_delay);
      // state [x; u_early; u_{k-1} .. u_{k-m}] with u_late = u_{k-m} (u_k for m = 0)
      const Eigen::Index n = plant.nx(), md = static_cast<Eigen::Index>(dz.m);
      const Eigen::Index ie = n, il = n + 1, nx = n + 1 + md;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nx, nx), B = Eigen::MatrixXd::Zero(nx, 1);
      Eigen::RowVectorXd late_x = Eigen::RowVectorXd::Zero(nx);
      double late_u = 0.0;
      if (md == 0)
        late_u = 1.0;
      else
        late_x(il + md - 1) = 1.0;
      A.topLeftCorner(n, n) = dz.Phi;
      A.block(0, ie, n, 1) = dz.Gamma_early;
      A.topRows(n) += dz.Gamma_late * late_x;
      B.topRows(n) = dz.Gamma_late * late_u;
      A.row(ie) = late_x;
      B(ie, 0) = late_u;
      if (md > 0) {
        B(il, 0) = 1.0;
        for (Eigen::Index i = 1; i < md; ++i) A(il + i, il + i - 1) = 1.0;
      }
      Eigen::MatrixXd C = Eigen::MatrixXd::Zero(plant.ny(), nx);
      C.leftCols(n) = plant.C;
      P_ = lti::StateSpaceXd(A, B, C, Eigen::MatrixXd::Zero(plant.ny(), 1));
    } else {
      P_ = plant;
    }
  }

  /// @return the sample time (0: continuous loop); never throws
  double sample_time() const { return Ts_; }
  /// @return the plant's input delay; never throws
  double input_delay() const { return delay_; }
  /// @return the plant model the loop is closed with (the ZOH model with the delay for a
  ///         sampled loop); never throws
  const lti::StateSpaceXd& plant() const { return P_; }
  /// @return the controller's feedback part y -> u; never throws
  const lti::StateSpaceXd& controller() const { return K_; }

  /// P(jω) (or P(e^{jωTs})) of the loop's output channel, delay included.
  /// @param w rad/s @return the value; never throws
  std::complex<double> P(double w) const { return Pvec(w)(out_); }
  /// K(jω) from the loop's output channel to u. @param w rad/s @return the value; never throws
  std::complex<double> K(double w) const { return lti::evaluate(K_, point(w))(0, out_); }
  /// L = -K P (over every measured output). @param w rad/s @return the value; never throws
  std::complex<double> L(double w) const {
    const Eigen::MatrixXcd k = lti::evaluate(K_, point(w));
    return -(k * Pvec(w))(0, 0);
  }
  /// S = 1/(1+L). @param w rad/s @return the value; never throws
  std::complex<double> S(double w) const { return 1.0 / (1.0 + L(w)); }
  /// T = L/(1+L). @param w rad/s @return the value; never throws
  std::complex<double> T(double w) const {
    const std::complex<double> l = L(w);
    return l / (1.0 + l);
  }
  /// P S: input disturbance to the loop's output. @param w rad/s @return the value; never throws
  std::complex<double> PS(double w) const { return P(w) * S(w); }
  /// K S: noise on the loop's output to the plant input. @param w rad/s @return the value;
  /// never throws
  std::complex<double> KS(double w) const { return K(w) * S(w); }

  /// The highest frequency of the analysis: π/Ts (sampled), else 1e3 times the largest
  /// pole scale of the plant and the controller (and of 1/θ with a delay).
  /// @return rad/s; never throws
  double w_max() const {
    if (Ts_ > 0.0) return 3.14159265358979323846 / Ts_;
    return 1e3 * scale_hi();
  }
  /// @return the lowest frequency of the analysis grid (rad/s); never throws
  double w_min() const { return 1e-4 * scale_lo(); }

  /// The closed loop's eigenvalues (the sampled loop's in z; a continuous delayed loop with
  /// the Padé (8,8) approximation of the delay).
  /// @return the eigenvalues; throws naming "loop" when 1 - D_K D_P is singular
  Eigen::VectorXcd closed_loop_poles() const {
    lti::StateSpaceXd p = P_;
    if (Ts_ <= 0.0 && delay_ > 0.0) p = series(pade(delay_, 8), P_);
    const Eigen::Index np = p.nx(), nk = K_.nx();
    const double g = 1.0 - (K_.D * p.D)(0, 0);
    validate::require(std::abs(g) > 1e-12, "loop", "1 - D_K D_P = 0: algebraic loop");
    // u = (Dk Cp xp + Ck xk)/g, y = Cp xp + Dp u
    Eigen::MatrixXd Cu(1, np + nk);
    Cu << K_.D * p.C, K_.C;
    Cu /= g;
    Eigen::MatrixXd Cy = Eigen::MatrixXd::Zero(p.ny(), np + nk);
    Cy.leftCols(np) = p.C;
    Cy += p.D * Cu;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(np + nk, np + nk);
    A.topLeftCorner(np, np) = p.A;
    A.topRows(np) += p.B * Cu;
    A.bottomRightCorner(nk, nk) = K_.A;
    A.bottomRows(nk) += K_.B * Cy;
    return validate::detail::eigenvalues(A);
  }
  /// @return true when every closed-loop eigenvalue is inside the unit circle (sampled) or in
  ///         the open left half plane (continuous); never throws beyond closed_loop_poles()
  bool closed_loop_stable() const {
    const Eigen::VectorXcd e = closed_loop_poles();
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      if (Ts_ > 0.0 ? !(std::abs(e(i)) < 1.0) : !(e(i).real() < 0.0)) return false;
    }
    return true;
  }

  /// The margins of the file comment.
  /// @param points_per_decade the density of the search grid (>= 20)
  /// @return the margins
  /// @throws dobc::invalid_argument naming "loop" (the closed loop is unstable) or
  ///         "points_per_decade"
  Margins margins(int points_per_decade = 200) const {
    validate::require(points_per_decade >= 20, "points_per_decade", "must be >= 20");
    validate::require(closed_loop_stable(), "loop",
                      "the closed loop is unstable: its margins are not defined");
    const std::vector<double> w = grid(points_per_decade);
    Margins m;
    auto logmag = [&](double x) { return std::log(std::abs(L(x))); };
    auto imag = [&](double x) { return L(x).imag(); };
    const double pi = 3.14159265358979323846;
    double lm_prev = logmag(w[0]);
    std::complex<double> l_prev = L(w[0]);
    std::vector<double> gc, pc;
    for (std::size_t i = 1; i < w.size(); ++i) {
      const std::complex<double> l = L(w[i]);
      const double lm = std::log(std::abs(l));
      if ((lm_prev > 0.0) != (lm > 0.0)) gc.push_back(bisect(logmag, w[i - 1], w[i]));
      if ((l_prev.imag() > 0.0) != (l.imag() > 0.0) && (l.real() < 0.0 || l_prev.real() < 0.0))
        pc.push_back(bisect(imag, w[i - 1], w[i]));
      lm_prev = lm;
      l_prev = l;
    }
    if (Ts_ > 0.0) {  // the Nyquist frequency: L is real there
      const std::complex<double> l = L(w_max());
      if (l.real() < 0.0) pc.push_back(w_max());
    }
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
    const Peak ps = peak([&](double x) { return std::abs(S(x)); }, w);
    m.s_peak = ps.value;
    m.s_peak_w = ps.w;
    m.modulus_margin = 1.0 / ps.value;
    const double t0 = std::abs(T(w[0])) / std::sqrt(2.0);
    auto tdrop = [&](double x) { return std::abs(T(x)) - t0; };
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (tdrop(w[i]) < 0.0) {
        m.bandwidth = bisect(tdrop, w[i - 1], w[i]);
        break;
      }
    }
    return m;
  }

  /// The peak of |f(jω)| over the analysis range and where it is.
  struct Peak {
    double value = 0.0;  ///< the peak
    double w = 0.0;      ///< where (rad/s)
  };
  /// ||f||inf over the grid of margins() refined by golden-section search: f is a loop
  /// function of this loop (e.g. `[&](double w) { return std::abs(loop.S(w)); }`).
  /// @param f   |f(jω)| as a callable of ω
  /// @param ppd points per decade of the grid (>= 20)
  /// @return the peak and its frequency
  /// @throws dobc::invalid_argument naming "points_per_decade"
  template <class F>
  Peak hinf(F f, int ppd = 200) const {
    validate::require(ppd >= 20, "points_per_decade", "must be >= 20");
    return peak(f, grid(ppd));
  }

  /// The robust-stability test against a multiplicative uncertainty
  /// P_true = P (1 + Δ W), ||Δ||inf <= 1: the loop stays stable when ||W T||inf < 1 (Chapter 2's
  /// condition on Q for the FD-DOB, where T = Q). W is a continuous transfer function evaluated
  /// at s = jω (for a sampled loop, up to π/Ts).
  /// @param W   the uncertainty weight
  /// @param ppd points per decade of the grid
  /// @return ||W T||inf and its frequency (robustly stable when the value is < 1)
  Peak robust_stability(const lti::TransferFunction& W, int ppd = 200) const {
    return hinf([&](double x) { return std::abs(W.evaluate({0.0, x}) * T(x)); }, ppd);
  }

  /// The frequency grid of margins(): logarithmic from w_min() to w_max().
  /// @param ppd points per decade
  /// @return the grid; never throws beyond std::bad_alloc
  std::vector<double> grid(int ppd) const {
    const double lo = std::log10(w_min()), hi = std::log10(w_max());
    const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) * ppd)) + 1);
    std::vector<double> w(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k)
      w[static_cast<std::size_t>(k)] = std::pow(10.0, lo + (hi - lo) * k / (n - 1));
    if (Ts_ > 0.0) w.back() = w_max();
    return w;
  }

  /// The Padé (n, n) approximation of e^{-θ s}.
  /// @param theta the delay > 0
  /// @param n     the order
  /// @return the realisation; never throws for finite θ > 0
  static lti::StateSpaceXd pade(double theta, int n) {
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

 private:
  Eigen::VectorXcd Pvec(double w) const {
    Eigen::VectorXcd p = lti::evaluate(P_, point(w)).col(0);
    if (Ts_ <= 0.0 && delay_ > 0.0) p *= std::polar(1.0, -w * delay_);
    return p;
  }
  std::complex<double> point(double w) const {
    if (Ts_ > 0.0) return std::polar(1.0, w * Ts_);
    return {0.0, w};
  }
  // the pole and zero scales of the loop (continuous: |s|; sampled: |ln z|/Ts)
  void scales(double& lo, double& hi) const {
    lo = std::numeric_limits<double>::infinity();
    hi = 0.0;
    auto add = [&](const Eigen::MatrixXd& A) {
      if (A.rows() == 0) return;
      const Eigen::VectorXcd e = validate::detail::eigenvalues(A);
      for (Eigen::Index i = 0; i < e.size(); ++i) {
        double s = Ts_ > 0.0 ? (std::abs(e(i)) > 0.0 ? std::abs(std::log(e(i))) / Ts_ : 0.0)
                             : std::abs(e(i));
        if (s > 1e-9) {
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
      }
    };
    add(Pc_.A);
    add(K_.A);
    if (!(hi > 0.0)) {
      lo = 1.0;
      hi = 1.0;
    }
    if (delay_ > 0.0) {
      lo = std::min(lo, 1.0 / delay_);
      hi = std::max(hi, 1.0 / delay_);
    }
  }
  double scale_lo() const {
    double lo, hi;
    scales(lo, hi);
    return lo;
  }
  double scale_hi() const {
    double lo, hi;
    scales(lo, hi);
    return hi;
  }

  static lti::StateSpaceXd series(const lti::StateSpaceXd& a, const lti::StateSpaceXd& b) {
    // b after a: u -> a -> b -> y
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

  template <class F>
  static double bisect(F f, double a, double b) {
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
  static Peak peak(F f, const std::vector<double>& w) {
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
    Peak p;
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

  double Ts_ = 0.0;
  double delay_ = 0.0;
  Eigen::Index out_ = 0;
  lti::StateSpaceXd Pc_, P_, K_;
};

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
