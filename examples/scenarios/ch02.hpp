#pragma once
// Chapter 2 scenarios (Figures 2.2, 2.3, 2.5, 2.7, 2.9), shared by the example binary
// examples/ch02_linear_observers.cpp and the test tests/test_ch02.cpp, so that the figures
// and the asserted numbers come from the same code.
//
// Values: (2.10) and its disturbance, the lambdas, the (2.12) structure and d = 3 from 2 s,
// and u = -4 z1 - 4 z2 - z3 of (2.31) are the book's. PROPOSED (parameters.md item i):
// u = 0 in Figure 2.3; kp, beta, tau, tau_p1, tau_p2 and Gp = Gn of (2.12); the matrices, u,
// L and the disturbances of (2.21); the plant, disturbance, x(0) and w_o = 10 of (2.31).
// Error curves are plotted as true - estimate (the sign of the book's Figures 2.3 and 2.5).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/observers/bank.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/example_2_10.hpp"
#include "dobc/plants/example_2_12.hpp"
#include "dobc/plants/example_2_21.hpp"
#include "dobc/plants/example_2_31.hpp"
#include "dobc/plants/linear_plant.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"

namespace ch02 {

using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using Vec = Eigen::VectorXd;

/// u = 0: the zero law of the estimation-only runs (Figs. 2.3, 2.5), a SISO law.
inline auto zero_law() {
  return dobc::siso_law([](double, double, double) { return 0.0; });
}
/// Estimation only: the observer (or bank) runs beside the baseline law without compensation
/// (K_d = 0, n_u x n_d).
template <class Observer, class Baseline>
auto estimation_only(Observer obs, Baseline baseline) {
  using Kd = Eigen::Matrix<double, 1, Observer::Disturbance::RowsAtCompileTime>;
  return dobc::make_loop(dobc::make_dobc(std::move(obs), std::move(baseline), Kd::Zero().eval()));
}
/// Three observers (one per λ of lambdas()), all on the single input and output.
template <class Obs>
auto bank_of_three(Obs a, Obs b, Obs c) {
  return dobc::make_observer_bank<V1, V1>(dobc::channel(std::move(a)), dobc::channel(std::move(b)),
                                          dobc::channel(std::move(c)));
}

inline const std::vector<double>& lambdas() {
  static const std::vector<double> l{0.02, 0.2, 2.0};
  return l;
}
inline std::string lam_name(double l) {
  if (l == 0.02) return "lambda0.02";
  if (l == 0.2) return "lambda0.2";
  return "lambda2";
}

// ---- Figure 2.2: Bode magnitude of 1 - Q from the realised observer of (2.10) -------------
/// Columns: t = log10(omega) (sim::Log names its first column t), mag_lambda2,
/// mag_lambda0.2, mag_lambda0.02 (dB), where the magnitude is |1 - Py(jw) Gn(jw)| with
/// Py = Q Gn^-1 the observer's realised y path; omega from 1e-2 to 1e2 rad/s.
inline dobc::sim::Log fig_2_2() {
  dobc::sim::Log log{"mag_lambda2", "mag_lambda0.2", "mag_lambda0.02"};
  const auto gn = dobc::plants::Example2_10::nominal();
  std::vector<dobc::FrequencyDob<2, 1>> dobs;
  for (double l : {2.0, 0.2, 0.02}) dobs.emplace_back(gn, dobc::q_binomial(1, l), 0.0);
  const Vec w = dobc::lti::logspace(-2.0, 2.0, 161);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    std::vector<double> row;
    for (const auto& d : dobs) {
      const std::complex<double> h = dobc::lti::freqresp(d.y_filter(), w(i)) * gn.evaluate({0.0, w(i)});
      row.push_back(dobc::lti::magnitude_db(1.0 - h));
    }
    log.record(std::log10(w(i)), row);
  }
  return log;
}

// ---- Figure 2.3: (2.10), continuous DOB on the true plant Gp, u = 0 -------------------------
/// The disturbance of Fig. 2.3 (PROPOSED, parameters.md): d = sin t for t < 1 s, d = 1 from
/// 1 s. The extracted formula (book l.631, "1 + sin t for t > 1", the plant's disturbance())
/// drives d_l up to 1.81 and the errors from -0.77 to 1.58, outside both panels' -0.2..1.2
/// axes; with d = 1 after 1 s every curve fits (d_l in [0, 0.93], errors in [-0.01, 0.75]).
inline auto fig_2_3_disturbance() {
  namespace s = dobc::signals;
  return s::sine(1.0, 1.0) + s::after(1.0, s::sine(-1.0, 1.0) + s::constant(1.0));
}
/// Columns: d_lumped (d_l of (2.2)), d_hat_<lambda> (3), ed_<lambda> = d_l - d_hat (3);
/// t in [0, 10], every 0.01 s (RK4 at h; the runner lands a step on the disturbance jump).
inline dobc::sim::Log fig_2_3(double h = 1e-3) {
  using P = dobc::plants::Example2_10;
  const auto gn = P::nominal();
  const int every = static_cast<int>(std::lround(0.01 / h));
  // d_l = Gn^-1 Gp d (u = 0), realised independently of the observer: a plant driven by d
  const dobc::lti::StateSpaceXd dl = dobc::lti::realize(gn.inverse() * P::true_plant());
  using DlPlant = dobc::plants::LinearPlant<3, 1, 1, 1>;
  const DlPlant dl_plant(dl.A, Eigen::Vector3d::Zero(), dl.B, dl.C, V1::Zero(), dl.D);
  std::vector<double> d_l;
  {
    auto sim = dobc::sim::simulate(dl_plant, dobc::make_loop(zero_law()), fig_2_3_disturbance(),
                                   dobc::signals::constant(0.0));
    sim.run_continuous(0.0, 10.0, h, DlPlant::State::Zero(),
                       [&](const auto& s) { d_l.push_back(s.y(0)); }, every);
  }
  std::vector<std::string> names{"d_lumped"};
  for (double l : lambdas()) names.push_back("d_hat_" + lam_name(l));
  for (double l : lambdas()) names.push_back("ed_" + lam_name(l));
  dobc::sim::Log log(names);
  using Dob = dobc::FrequencyDob<2, 1>;
  auto dob = [&](double l) { return Dob(gn, dobc::q_binomial(1, l), 0.0); };  // continuous form
  auto sim = dobc::sim::simulate(
      P{}, estimation_only(bank_of_three(dob(lambdas()[0]), dob(lambdas()[1]), dob(lambdas()[2])),
                           zero_law()),
      fig_2_3_disturbance(), dobc::signals::constant(0.0));
  std::size_t row = 0;
  sim.run_continuous(0.0, 10.0, h, P::State::Zero(), [&](const auto& s) {
    const auto& dh = s.loop->controller().disturbance_estimate();
    const double dlv = d_l.at(row++);
    log.record(s.t, {dlv, dh(0), dh(1), dh(2), dlv - dh(0), dlv - dh(1), dlv - dh(2)});
  }, every);
  return log;
}

// ---- Figure 2.5: (2.12), NMP + delay, sampled DOB (Ts = 1 ms), Gp = Gn, d = 3 from 2 s -----
/// The disturbance of Fig. 2.5 (before the dead time of (2.12)).
inline dobc::signals::Step fig_2_5_disturbance() { return dobc::signals::step(2.0, 3.0); }

/// Closed-form unit-step response of Q Gn+ = (1 - b s)/((1 + b s)(1 + l s)) (the estimate of a
/// unit step of d, Gp = Gn, shifted by the dead time).
inline double allpass_step(double t, double b, double l) {
  if (t < 0) return 0.0;
  if (std::abs(l - b) < 1e-12) return 1.0 - std::exp(-t / b) - 2.0 * (t / b) * std::exp(-t / b);
  return 1.0 - 2 * b / (b - l) * std::exp(-t / b) - (l + b) / (l - b) * std::exp(-t / l);
}
/// Time of the undershoot minimum of allpass_step (its derivative vanishes):
/// 2 l e^{-t/b} = (l + b) e^{-t/l}, i.e. t* = ln((l + b)/(2 l)) / (1/l - 1/b); t* = b/2 for l = b.
inline double allpass_step_argmin(double b, double l) {
  if (std::abs(l - b) < 1e-12) return 0.5 * b;
  return std::log((l + b) / (2.0 * l)) / (1.0 / l - 1.0 / b);
}

/// Columns: d_true, d_hat_<lambda> (3), ed_<lambda> = d - d_hat (3); t in [0, 20], every
/// 0.01 s. The plant sees d(t - tau) and u(t - tau) (the dead time of (2.12)).
inline dobc::sim::Log fig_2_5(double Ts = 1e-3) {
  using P = dobc::plants::Example2_12;
  const P plant;
  const auto gn = plant.nominal();
  std::vector<std::string> names{"d_true"};
  for (double l : lambdas()) names.push_back("d_hat_" + lam_name(l));
  for (double l : lambdas()) names.push_back("ed_" + lam_name(l));
  dobc::sim::Log log(names);
  using Dob = dobc::FrequencyDob<2, 2>;
  auto dob = [&](double l) { return Dob(gn, dobc::q_binomial(1, l), Ts); };
  const auto dist = fig_2_5_disturbance();
  // u = 0 (Figure 2.5 shows estimation only)
  auto sim = dobc::sim::simulate(
      plant,
      estimation_only(bank_of_three(dob(lambdas()[0]), dob(lambdas()[1]), dob(lambdas()[2])),
                      zero_law()),
      dobc::signals::shifted(dist, plant.p.tau), dobc::signals::constant(0.0));
  sim.input_delay(plant.p.tau);
  const long every = std::lround(0.01 / Ts);
  long k = 0;
  sim.run_sampled(0.0, 20.0, Ts, 4, P::State::Zero(), [&](const auto& s) {
    if (k++ % every != 0) return;
    const auto& dh = s.loop->controller().disturbance_estimate();
    const double d = dist(s.t);
    log.record(s.t, {d, dh(0), dh(1), dh(2), d - dh(0), d - dh(1), d - dh(2)});
  });
  return log;
}

// ---- Figure 2.7: (2.21), time-domain DO (2.22), continuous ---------------------------------
/// Columns: d1_d1, d1_dhat1, d1_ed1, d2_d2, d2_dhat2, d2_ed2 (ed = d - d_hat); t in [0, 2],
/// every 0.002 s. The known input u = sin t is the baseline law; the DO runs beside it (K_d = 0).
inline dobc::sim::Log fig_2_7(double h = 1e-4) {
  using P = dobc::plants::Example2_21;
  // observer gain L = 20 I (PROPOSED): error dynamics -L Bd = -20 I
  const Eigen::Matrix2d L = 20.0 * Eigen::Matrix2d::Identity();
  dobc::LinearDo<2, 1, 2> obs(P::A(), P::Bu(), P::Bd(), L, 0.0);  // continuous form
  obs.reset(V2::Zero(), 0.0);
  auto input = dobc::law<V1, V2, double>([](double t, const V2&, double) { return V1(P::input(t)); });
  dobc::sim::Log log{"d1_d1", "d1_dhat1", "d1_ed1", "d2_d2", "d2_dhat2", "d2_ed2"};
  auto sim = dobc::sim::simulate(P{}, estimation_only(std::move(obs), std::move(input)),
                                 P::disturbance(), dobc::signals::constant(0.0));
  sim.run_continuous(0.0, 2.0, h, P::State::Zero(), [&](const auto& s) {
    const auto& dh = s.loop->controller().disturbance_estimate();
    log.record(s.t, {s.d(0), dh(0), s.d(0) - dh(0), s.d(1), dh(1), s.d(1) - dh(1)});
  }, static_cast<int>(std::lround(0.002 / h)));
  return log;
}

// ---- Figure 2.9: (2.31), linear ESO w_o = 10 in the loop u = -4 z1 - 4 z2 - z3 ------------
/// The ESO-based law of (2.31) as a composite: the baseline reads x̂ = [z1, z2] and gives
/// -4 z1 - 4 z2, the compensation is K_d f̂ = -z3/b with b = 1.
template <class Eso>
auto fig_2_9_loop(Eso eso, double b) {
  auto baseline = dobc::law<V1, V2, double>(
      [](double, const V2& xh, double) { return V1(-4.0 * xh(0) - 4.0 * xh(1)); });
  return dobc::make_loop(dobc::make_dobc_estimated(std::move(eso), std::move(baseline), -1.0 / b));
}

/// Columns: x1_x1, x1_z1, x1_e1, x2_x2, x2_z2, x2_e2, x3_x3, x3_z3, x3_e3 (x3 = f, e = x - z);
/// t in [0, 15], every 0.01 s. `Ts` > 0 runs the sampled exact-ZOH ESO instead (u held, the
/// plant integrated with RK4 steps of at most h). The ESO starts from the first measurement,
/// z(0) = [y(0), 0, 0] (PROPOSED: from z(0) = 0 the peaking drives z3 to 23 and e3 to -22,
/// outside the -5..10 axis of panel (c)).
inline dobc::sim::Log fig_2_9(double Ts = 0.0, double h = 1e-3) {
  using P = dobc::plants::Example2_31;
  const P plant;
  auto eso = dobc::LinearEso<2>::bandwidth(10.0, plant.p.b, Ts);
  const P::State x0(1.0, 0.0);
  eso.initialize(V1(x0(0)), 0.0);  // z(0) = [y(0), 0, 0]
  dobc::sim::Log log{"x1_x1", "x1_z1", "x1_e1", "x2_x2", "x2_z2", "x2_e2", "x3_x3", "x3_z3", "x3_e3"};
  auto rec = [&](const auto& s) {
    const V3 z = s.loop->controller().observer().state();
    const double f = P::lumped(s.t, s.x, s.d(0));
    log.record(s.t, {s.x(0), z(0), s.x(0) - z(0), s.x(1), z(1), s.x(1) - z(1), f, z(2), f - z(2)});
  };
  auto sim = dobc::sim::simulate(plant, fig_2_9_loop(eso, plant.p.b), P::disturbance(),
                                 dobc::signals::constant(0.0));
  if (Ts <= 0.0) {
    sim.run_continuous(0.0, 15.0, h, x0, rec, static_cast<int>(std::lround(0.01 / h)));
    return log;
  }
  const long every = std::max(1L, std::lround(0.01 / Ts));
  const int substeps = static_cast<int>(std::max(1L, std::lround(std::ceil(Ts / h - 1e-9))));
  long k = 0;
  sim.run_sampled(0.0, 15.0, Ts, substeps, x0, [&](const auto& s) {
    if (k++ % every == 0) rec(s);
  });
  return log;
}

/// Value of a column at the recorded time nearest to t.
inline double value_at(const dobc::sim::Log& log, const std::string& col, double t) {
  const auto& ts = log.time();
  std::size_t best = 0;
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (std::abs(ts[i] - t) < std::abs(ts[best] - t)) best = i;
  return log.column(col)[best];
}
/// max |column| over t in [a, b].
inline double max_abs(const dobc::sim::Log& log, const std::string& col, double a, double b) {
  double m = 0.0;
  const auto& ts = log.time();
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (ts[i] >= a - 1e-12 && ts[i] <= b + 1e-12) m = std::max(m, std::abs(log.column(col)[i]));
  return m;
}
/// min of a column over the whole log.
inline double min_of(const dobc::sim::Log& log, const std::string& col) {
  const auto& c = log.column(col);
  return *std::min_element(c.begin(), c.end());
}

}  // namespace ch02
