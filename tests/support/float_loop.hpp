#pragma once
// A float loop against its double run, with the tolerance derived from the loop's own
// sensitivity to float-size rounding (docs/precision.md, "The nonlinear DOBC laws in float";
// tests/test_float_ndobc*.cpp).
//
// Three runs of one closed loop on the same plant, the plant integrated in double by RK4 with
// the command held over each sample (sub-steps per sample):
//  - the double loop;
//  - the float loop behind dobc::DoubleBoundary (y and r rounded to float, u returned in
//    double: the ADC / PWM boundary);
//  - a perturbed double loop: at every sample its measurement and the controller's whole state
//    are multiplied entry by entry by 1 ± ε_f/2 (random sign), the largest rounding of a float
//    store, and its command (as the plant sees it) is moved by ±(ε_f/2) S_u, S_u the size of
//    the law's terms at that sample (what a float evaluation of the law rounds: |u| by default,
//    more where the law sums terms larger than u, e.g. c₀(|h| + |r|) in (8.51)). Twice: with
//    a new random sign at every sample (roundings that vary, adding like a random walk) and
//    with one random sign per entry for the whole run (the rounding of a slowly varying value
//    is the same for many samples: a bias, which the loop answers with its low-frequency gain;
//    ε_f/2 of the value bounds it). Its deviation from the double run, dev, is
//    the loop's response to float-size rounding (its sensitivity, measured: the closed loop's
//    gain from a rounding to the signal, observer, law and plant together).
// A float sample rounds each entry a few times (the store and the products and sums that
// make it, each uniform in ±ε_f/2 with rms ε_f/(2√3): four of them add to 1.15 times the
// injected ε_f/2 in rms), so the float run must stay within 2 dev of the double run, dev the
// larger deviation of the two perturbed runs. The
// float error is also asserted to be nonzero (a float run, not the double one).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"

namespace dobc_test {

/// Relative ±ε_f/2 perturbations of random sign (the rounding of a float store, in double).
struct FloatRounding {
  std::mt19937 gen{29};
  bool fixed = false;         ///< one sign per entry for the run (a bias), else a new one per call
  std::vector<double> signs;  ///< the fixed signs, by the entry's position in the sample
  std::size_t pos = 0;        ///< position in the current sample (fixed mode)
  void next_sample() { pos = 0; }
  double operator()(double v) {
    double sg;
    if (fixed) {
      if (pos == signs.size()) signs.push_back((gen() & 1u) ? 1.0 : -1.0);
      sg = signs[pos++];
    } else {
      sg = (gen() & 1u) ? 1.0 : -1.0;
    }
    return v * (1.0 + sg * std::numeric_limits<float>::epsilon() / 2.0);
  }
  template <class V>
  V vec(V v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = (*this)(v(i));
    return v;
  }
};

/// The default size of the command's terms: |u| (a law without cancellation).
struct CommandSize {
  template <class L, class Y, class R, class U>
  U operator()(const L&, const Y&, const R&, const U& u) const {
    return u.cwiseAbs();
  }
};

/// The recorded signals of one run: per sample the state x, the applied input u and the
/// disturbance estimate d̂ (all channels, in order).
struct LoopSignals {
  std::vector<std::vector<double>> x, u, d;  // [channel][sample]
  long rejected = 0;
};

/// Runs `loop` (a dobc::Loop in double or a dobc::DoubleBoundary) on `plant` from x0 for n
/// samples of Ts, the measurement y = x (every example here measures the state), reference r
/// (constant), disturbance dist(t). `d_hat(loop)` reads the estimate (an Eigen column of any
/// scalar). With `pert`, the perturbed run of the file comment (`loop` a double Loop);
/// `size(loop, y, r, u)` gives S_u (after the update, per channel).
template <class Plant, class LoopT, class Dist, class Ref, class DHat, class Size = CommandSize>
LoopSignals run_float_loop(const Plant& plant, LoopT loop, const Dist& dist, const Ref& r,
                           typename Plant::State x, double Ts, int substeps, long n,
                           const DHat& d_hat, FloatRounding* pert = nullptr,
                           const Size& size = Size()) {
  using State = typename Plant::State;
  using PlantInput = typename Plant::Input;
  LoopSignals out;
  const auto nx = static_cast<std::size_t>(x.size());
  out.x.resize(nx);
  loop.start(0.0, LoopT::Input::Zero());
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * Ts;
    State y = x;
    if (pert) {
      pert->next_sample();
      y = pert->vec(y);
    }
    PlantInput u = loop.update(t, y, r);
    if (loop.status() != dobc::StepStatus::ok) ++out.rejected;
    if constexpr (!std::is_const_v<std::remove_reference_t<decltype(loop.controller())>>) {
      if (pert) {  // (a double Loop: its controller is writable)
        const PlantInput su = size(loop, y, r, u);
        for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = u(i) + ((*pert)(su(i)) - su(i));
        auto& c = loop.controller();
        c.set_state(t, pert->vec(c.state()), y);
      }
    }
    const auto dh = d_hat(loop);
    if (out.u.empty()) {
      out.u.resize(static_cast<std::size_t>(u.size()));
      out.d.resize(static_cast<std::size_t>(dh.size()));
    }
    for (std::size_t i = 0; i < nx; ++i) out.x[i].push_back(x(static_cast<Eigen::Index>(i)));
    for (std::size_t i = 0; i < out.u.size(); ++i) out.u[i].push_back(u(static_cast<Eigen::Index>(i)));
    for (std::size_t i = 0; i < out.d.size(); ++i)
      out.d[i].push_back(static_cast<double>(dh(static_cast<Eigen::Index>(i))));
    auto rhs = [&](double tt, const State& xx) {
      return plant.derivative(tt, xx, u, typename Plant::Disturbance(dist(tt)));
    };
    dobc::StepScratch<State> sc(x);
    const double h = Ts / substeps;
    for (int j = 0; j < substeps; ++j) dobc::Rk4::step(rhs, t + j * h, x, h, sc);
  }
  return out;
}

/// max over the channels and samples of |a - b|.
inline double max_abs_diff(const std::vector<std::vector<double>>& a,
                           const std::vector<std::vector<double>>& b) {
  double e = (a.size() == b.size()) ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i].size() != b[i].size()) return std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < a[i].size(); ++k) e = std::max(e, std::abs(a[i][k] - b[i][k]));
  }
  return e;
}
/// max over the channels and samples of |b|.
inline double max_abs(const std::vector<std::vector<double>>& b) {
  double m = 0.0;
  for (const auto& c : b)
    for (double v : c) m = std::max(m, std::abs(v));
  return m;
}

}  // namespace dobc_test
