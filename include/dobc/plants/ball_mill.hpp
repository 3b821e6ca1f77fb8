#pragma once
/// @file
/// The ball-mill grinding circuit of Chapter 11 (book l.3700-4090, (11.5), (11.22)-(11.34);
/// X. Chen, J. Yang, S. Li, Q. Li, J. Process Control 19 (2009) 1205-1213). Time in minutes.
///
/// Two inputs (fresh ore feed u1 [t/h], dilution water u2 [m³/h]), two outputs (product
/// particle size y1 [% -200 mesh], circulating load y2 [t/h]), two external disturbances (ore
/// hardness d_oh and feed particle size d_fps, as fractions: 0.2 = +20 %). Every channel is a
/// first-order lag with its own dead time (11.5):
/// @f[ Y_i(s) = \sum_j \frac{K_{ij} e^{-\theta_{ij}s}}{T_{ij}s+1} U_j(s)
///            + \sum_j \frac{K^h_{ij} e^{-\theta^h_{ij}s}}{T^h_{ij}s+1} D_j(s) . @f]
/// Nominal model G (FOUND: (11.23), (11.25), (11.26); G12 PROPOSED, (11.24) lost in the text):
///   G11 = −0.58e^{−0.68s}/(2.5s+1), G12 = 0.26e^{−1.5s}/(3.0s+1) (PROPOSED),
///   G21 = 2.2e^{−0.6s}/(6s+1),      G22 = 2.83e^{−0.13s}/(3.5s+1);
/// disturbance channels H (FOUND, (11.27)-(11.30)):
///   H11 = −6.4e^{−0.52s}/(4.8s+1) (d_oh → y1), H12 = −8.6e^{−0.58s}/(5.2s+1) (d_fps → y1),
///   H21 = 32e^{−0.46s}/(5.3s+1) (d_oh → y2),   H22 = 40e^{−0.63s}/(6.2s+1) (d_fps → y2);
/// mismatch plant P (FOUND: (11.31), (11.33), (11.34); P12 PROPOSED, (11.32) lost):
///   P11 = −0.4e^{−0.5s}/(3.5s+1), P12 = 0.20e^{−1.0s}/(4.0s+1) (PROPOSED),
///   P21 = 0.8e^{−0.3s}/(3.2s+1),  P22 = 2.5e^{−0.2s}/(5.5s+1).
/// Operating point (PROPOSED, read from Figs 11.6-11.7): y* = (70, 150), u0 = (65, 45).
///
/// Realisation (exact for the held input of a sampled loop): the dead times differ per
/// (output, input) pair (θ11 ≠ θ21, θ12 ≠ θ22), and no split into a per-input delay
/// (Simulation::input_delay, fractional) plus a per-output delay (measurement_delay, whole
/// samples) reproduces them. So the plant's input has one copy per pair,
/// u_plant = (u1→y1, u1→y2, u2→y1, u2→y2) = (u1, u1, u2, u2), each copy with its own dead time
/// through the runner's input_delay (`input_delays()`), and the controller's two inputs are
/// fanned out by dobc::InputCopies<C, 0, 0, 1, 1> (controllers/adapters.hpp). Likewise the
/// disturbance vector holds one delayed copy per pair, d = (d_oh(t−θh11), d_oh(t−θh21),
/// d_fps(t−θh12), d_fps(t−θh22)) (`delayed_disturbance(d_oh, d_fps)`, a signal with the delayed
/// breakpoints). The state is one lag per pair:
/// x = (x11, x21, x12, x22, xh11, xh21, xh12, xh22), T ẋ = −x + K (input − operating value),
/// y = y* + Σ lags. (tests/test_ch11.cpp: the realisation against lti::step_response of each
/// transfer function.)
#include <array>
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"
#include "dobc/lti/transfer_function.hpp"
#include "dobc/sim/signals.hpp"

namespace dobc {
namespace plants {

/// The ball-mill grinding circuit (file comment).
struct BallMill {
  static constexpr int nx = 8, nu = 4, nd = 4, ny = 2;
  using State = Eigen::Matrix<double, 8, 1>;
  using Input = Eigen::Vector4d;        ///< (u1, u1, u2, u2): one copy per pair (file comment)
  using Disturbance = Eigen::Vector4d;  ///< (d_oh, d_oh, d_fps, d_fps), each copy delayed
  using Output = Eigen::Vector2d;       ///< (particle size [% -200 mesh], circulating load [t/h])
  /// One first-order-plus-dead-time channel K e^{−θs}/(Ts + 1).
  struct Fopdt {
    double K = 0.0, T = 1.0, theta = 0.0;
    /// @return the transfer function; throws only what make_tf throws
    lti::TransferFunction tf() const { return lti::make_tf({K}, {T, 1.0}, theta); }
  };
  /// Channels indexed [i][j] (output i, input j).
  struct Params {
    std::array<std::array<Fopdt, 2>, 2> g{{{{{-0.58, 2.5, 0.68}, {0.26, 3.0, 1.5}}},
                                           {{{2.2, 6.0, 0.6}, {2.83, 3.5, 0.13}}}}};
    std::array<std::array<Fopdt, 2>, 2> h{{{{{-6.4, 4.8, 0.52}, {-8.6, 5.2, 0.58}}},
                                           {{{32.0, 5.3, 0.46}, {40.0, 6.2, 0.63}}}}};
    Eigen::Vector2d u0{65.0, 45.0};   ///< operating inputs (PROPOSED)
    Eigen::Vector2d y0{70.0, 150.0};  ///< operating outputs = set-points (PROPOSED)
  };
  /// The nominal model G (11.23)-(11.26) with H (11.27)-(11.30).
  /// @return the parameters; never throws
  static Params nominal() { return Params{}; }
  /// The mismatch plant P (11.31)-(11.34) with the same H (Cases III, IV).
  /// @return the parameters; never throws
  static Params mismatch() {
    Params p;
    p.g = {{{{{-0.4, 3.5, 0.5}, {0.20, 4.0, 1.0}}}, {{{0.8, 3.2, 0.3}, {2.5, 5.5, 0.2}}}}};
    return p;
  }
  Params p;

  /// The nominal plant; never throws.
  BallMill() = default;
  /// @param params the parameters
  /// @throws dobc::invalid_argument naming "K" (not finite), "T" (not > 0), "theta"
  ///         (negative), "u0" or "y0" (not finite)
  explicit BallMill(const Params& params) : p(params) {
    for (const auto* m : {&p.g, &p.h})
      for (const auto& row : *m)
        for (const auto& c : row) {
          validate::finite(c.K, "K");
          validate::positive(c.T, "T");
          validate::nonnegative(c.theta, "theta");
        }
    validate::finite(p.u0, "u0");
    validate::finite(p.y0, "y0");
  }

  /// Pair k = 2 j + i (output i, input j) of the copies.
  /// @return the dead times (θ11, θ21, θ12, θ22) of the input copies, for input_delay()
  Input input_delays() const {
    return Input(p.g[0][0].theta, p.g[1][0].theta, p.g[0][1].theta, p.g[1][1].theta);
  }
  /// The plant's disturbance input as a signal: the ore-hardness signal d_oh and the
  /// feed-size signal d_fps, each delayed by the dead time of its two pairs,
  /// (d_oh(t−θh11), d_oh(t−θh21), d_fps(t−θh12), d_fps(t−θh22)). Built from
  /// signals::delayed and signals::stacked, so every jump or kink of d_oh and d_fps is a
  /// breakpoint at its delayed time (a plain callable evaluated at t − θ was integrated across
  /// the jumps: issue 27).
  /// @param d_oh  the ore-hardness disturbance, a signal of sim/signals.hpp
  /// @param d_fps the feed-size disturbance, a signal of sim/signals.hpp
  /// @return the 4-vector signal; throws only what copying the signals throws
  template <class Soh, class Sfps>
  auto delayed_disturbance(const Soh& d_oh, const Sfps& d_fps) const {
    namespace sg = ::dobc::signals;
    return sg::stacked(sg::delayed(d_oh, p.h[0][0].theta), sg::delayed(d_oh, p.h[1][0].theta),
                       sg::delayed(d_fps, p.h[0][1].theta), sg::delayed(d_fps, p.h[1][1].theta));
  }
  /// The time (unnamed) is not used.
  /// @param x the state (file comment)
  /// @param u the input copies (after their dead times)
  /// @param d the disturbance copies (after their dead times)
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    State dx;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const int k = 2 * j + i;
        const Fopdt& g = p.g[i][j];
        const Fopdt& h = p.h[i][j];
        dx(k) = (g.K * (u(k) - p.u0(j)) - x(k)) / g.T;
        dx(4 + k) = (h.K * d(k) - x(4 + k)) / h.T;
      }
    return dx;
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = y* + Σ lags; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const {
    return Output(p.y0(0) + x(0) + x(2) + x(4) + x(6), p.y0(1) + x(1) + x(3) + x(5) + x(7));
  }
  /// The part of the outputs due to the external disturbances (the "real" curves of Figs 11.8
  /// and 11.11): H d.
  /// @param x the state
  /// @return (xh11 + xh12, xh21 + xh22); never throws
  static Output disturbance_effect(const State& x) {
    return Output(x(4) + x(6), x(5) + x(7));
  }
};

}  // namespace plants
}  // namespace dobc
