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
#include <vector>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/plants/example_2_10.hpp"
#include "dobc/plants/example_2_12.hpp"
#include "dobc/plants/example_2_21.hpp"
#include "dobc/plants/example_2_31.hpp"
#include "dobc/sim/log.hpp"

namespace ch02 {

using V1 = Eigen::Matrix<double, 1, 1>;
using Vec = Eigen::VectorXd;

/// Integrates s' = f(t, s) from t0 to t1 with RK4 (step <= h), recording every dt_rec, and
/// splitting the integration at the breakpoints (jumps of the signals). Inside each
/// sub-interval [a, b] the right-hand side is evaluated at t clamped to (a, b), so a signal
/// that jumps at a breakpoint is seen from the correct side.
template <class F, class Rec>
void run_piecewise(F&& f, Vec& s, double t0, double t1, double h, double dt_rec,
                   std::vector<double> breaks, Rec&& rec) {
  const long nrec = std::lround((t1 - t0) / dt_rec);
  rec(t0, s);
  std::sort(breaks.begin(), breaks.end());
  for (long k = 0; k < nrec; ++k) {
    const double ra = t0 + k * dt_rec, rb = t0 + (k + 1) * dt_rec;
    std::vector<double> pts{ra};
    for (double b : breaks)
      if (b > ra + 1e-12 && b < rb - 1e-12) pts.push_back(b);
    pts.push_back(rb);
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const double a = pts[i], b = pts[i + 1], eps = 1e-9 * (b - a);
      auto g = [&](double t, const Vec& x) { return f(std::min(std::max(t, a + eps), b - eps), x); };
      dobc::integrate<dobc::Rk4>(g, a, b, s, h);
    }
    rec(rb, s);
  }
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
  for (double l : {2.0, 0.2, 0.02}) dobs.emplace_back(gn, dobc::q_binomial(1, l));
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
/// Columns: d_lumped (d_l of (2.2)), d_hat_<lambda> (3), ed_<lambda> = d_l - d_hat (3);
/// t in [0, 10], every 0.01 s.
inline dobc::sim::Log fig_2_3(double h = 1e-3) {
  using P = dobc::plants::Example2_10;
  const P plant;
  const auto gn = P::nominal();
  // d_l = Gn^-1 Gp d (u = 0), realised independently of the observer
  const dobc::lti::StateSpaceXd dl = dobc::lti::realize(gn.inverse() * P::true_plant());
  std::vector<std::string> names{"d_lumped"};
  for (double l : lambdas()) names.push_back("d_hat_" + lam_name(l));
  for (double l : lambdas()) names.push_back("ed_" + lam_name(l));
  dobc::sim::Log log(names);
  std::vector<dobc::FrequencyDob<2, 1>> dobs;
  for (double l : lambdas()) dobs.emplace_back(gn, dobc::q_binomial(1, l));
  const Eigen::Index ndl = dl.nx();
  Vec s = Vec::Zero(2 + ndl + 3 * 3);
  auto f = [&](double t, const Vec& st) {
    Vec ds(st.size());
    const P::State x = st.head<2>();
    const V1 u(0.0), d(P::disturbance(t));
    ds.head<2>() = plant.derivative(t, x, u, d);
    ds.segment(2, ndl) = dl.A * st.segment(2, ndl) + dl.B * d(0);
    const V1 y = plant.output(t, x, u, d);
    for (int i = 0; i < 3; ++i)
      ds.segment(2 + ndl + 3 * i, 3) = dobs[i].derivative(t, st.segment(2 + ndl + 3 * i, 3), u, y);
    return ds;
  };
  auto rec = [&](double t, const Vec& st) {
    const P::State x = st.head<2>();
    const V1 u(0.0), d(P::disturbance(t));
    const V1 y = plant.output(t, x, u, d);
    const double dlv = (dl.C * st.segment(2, ndl))(0) + dl.D(0, 0) * d(0);
    std::vector<double> row{dlv}, err;
    for (int i = 0; i < 3; ++i) {
      const double dh = dobs[i].disturbance_output(st.segment(2 + ndl + 3 * i, 3), y)(0);
      row.push_back(dh);
      err.push_back(dlv - dh);
    }
    row.insert(row.end(), err.begin(), err.end());
    log.record(t, row);
  };
  run_piecewise(f, s, 0.0, 10.0, h, 0.01, {1.0}, rec);
  return log;
}

// ---- Figure 2.5: (2.12), NMP + delay, sampled DOB (Ts = 1 ms), Gp = Gn, d = 3 from 2 s -----
/// Columns: d_true, d_hat_<lambda> (3), ed_<lambda> = d - d_hat (3); t in [0, 20], every
/// 0.01 s.
inline dobc::sim::Log fig_2_5(double Ts = 1e-3) {
  using P = dobc::plants::Example2_12;
  const P plant;
  const auto gn = plant.nominal();
  std::vector<std::string> names{"d_true"};
  for (double l : lambdas()) names.push_back("d_hat_" + lam_name(l));
  for (double l : lambdas()) names.push_back("ed_" + lam_name(l));
  dobc::sim::Log log(names);
  std::vector<dobc::FrequencyDob<2, 2>> dobs;
  for (double l : lambdas()) dobs.emplace_back(gn, dobc::q_binomial(1, l), Ts);
  auto dist = [](double t) { return t >= 2.0 - 1e-12 ? 3.0 : 0.0; };
  P::State x = P::State::Zero();
  const long n = std::lround(20.0 / Ts), every = std::lround(0.01 / Ts);
  auto rec = [&](double t) {
    std::vector<double> row{dist(t)}, err;
    for (const auto& d : dobs) {
      row.push_back(d.disturbance_estimate()(0));
      err.push_back(dist(t) - d.disturbance_estimate()(0));
    }
    row.insert(row.end(), err.begin(), err.end());
    log.record(t, row);
  };
  rec(0.0);
  for (long k = 0; k < n; ++k) {
    const double tk = k * Ts;
    const double u = 0.0;                       // u = 0 (Figure 2.5 shows estimation only)
    const V1 ud(0.0), dd(dist(tk - plant.p.tau));  // delayed input and disturbance, held
    auto f = [&](double t, const P::State& s) { return plant.derivative(t, s, ud, dd); };
    dobc::integrate<dobc::Rk4>(f, tk, tk + Ts, x, Ts / 4);
    const double y = plant.output(tk + Ts, x, ud, dd)(0);
    for (auto& d : dobs) d.step(Ts, u, y);
    if ((k + 1) % every == 0) rec(tk + Ts);
  }
  return log;
}

// ---- Figure 2.7: (2.21), time-domain DO (2.22), continuous ---------------------------------
/// Columns: d1_d1, d1_dhat1, d1_ed1, d2_d2, d2_dhat2, d2_ed2 (ed = d - d_hat); t in [0, 2],
/// every 0.002 s.
inline dobc::sim::Log fig_2_7(double h = 1e-4) {
  using P = dobc::plants::Example2_21;
  const P plant;
  dobc::LinearDo<2, 1, 2> obs(P::A(), P::Bu(), P::Bd(), P::L());
  dobc::sim::Log log{"d1_d1", "d1_dhat1", "d1_ed1", "d2_d2", "d2_dhat2", "d2_ed2"};
  Vec s = Vec::Zero(4);
  auto f = [&](double t, const Vec& st) {
    Vec ds(4);
    const P::State x = st.head<2>();
    const V1 u(P::input(t));
    ds.head<2>() = plant.derivative(t, x, u, P::disturbance(t));
    ds.tail<2>() = obs.derivative(t, st.tail<2>(), u, x);
    return ds;
  };
  auto rec = [&](double t, const Vec& st) {
    const Eigen::Vector2d dh = obs.disturbance_output(st.tail<2>(), st.head<2>());
    const P::Disturbance d = P::disturbance(t);
    log.record(t, {d(0), dh(0), d(0) - dh(0), d(1), dh(1), d(1) - dh(1)});
  };
  run_piecewise(f, s, 0.0, 2.0, h, 0.002, {0.5, 1.0}, rec);
  return log;
}

// ---- Figure 2.9: (2.31), linear ESO w_o = 10 in the loop u = -4 z1 - 4 z2 - z3 ------------
/// Columns: x1_x1, x1_z1, x1_e1, x2_x2, x2_z2, x2_e2, x3_x3, x3_z3, x3_e3 (x3 = f, e = x - z);
/// t in [0, 15], every 0.01 s. `Ts` > 0 runs the sampled exact-ZOH ESO instead (u held).
inline dobc::sim::Log fig_2_9(double Ts = 0.0, double h = 1e-3) {
  using P = dobc::plants::Example2_31;
  const P plant;
  auto eso = dobc::LinearEso<2>::bandwidth(10.0, plant.p.b, Ts);
  dobc::sim::Log log{"x1_x1", "x1_z1", "x1_e1", "x2_x2", "x2_z2", "x2_e2", "x3_x3", "x3_z3", "x3_e3"};
  const double pi = std::acos(-1.0);
  const std::vector<double> breaks{2 * pi, 4 * pi};
  auto rec_row = [&](double t, const P::State& x, const Eigen::Vector3d& z) {
    const double f = P::lumped(t, x, P::disturbance(t));
    log.record(t, {x(0), z(0), x(0) - z(0), x(1), z(1), x(1) - z(1), f, z(2), f - z(2)});
  };
  if (Ts <= 0.0) {
    Vec s = Vec::Zero(5);
    s(0) = 1.0;  // x(0) = [1, 0], z(0) = 0
    auto f = [&](double t, const Vec& st) {
      Vec ds(5);
      const P::State x = st.head<2>();
      const Eigen::Vector3d z = st.tail<3>();
      const V1 u(P::law(z));
      ds.head<2>() = plant.derivative(t, x, u, V1(P::disturbance(t)));
      ds.tail<3>() = eso.derivative(t, z, u, V1(x(0)));
      return ds;
    };
    run_piecewise(f, s, 0.0, 15.0, h, 0.01, breaks,
                  [&](double t, const Vec& st) { rec_row(t, st.head<2>(), st.tail<3>()); });
    return log;
  }
  Vec s = Vec::Zero(2);
  s(0) = 1.0;
  const long n = std::lround(15.0 / Ts), every = std::max(1L, std::lround(0.01 / Ts));
  rec_row(0.0, s, eso.state());
  double u = P::law(eso.state());
  for (long k = 0; k < n; ++k) {
    const double tk = k * Ts;
    auto f = [&](double t, const Vec& st) {
      Vec ds(2);
      ds = plant.derivative(t, st, V1(u), V1(P::disturbance(t)));
      return ds;
    };
    run_piecewise(f, s, tk, tk + Ts, std::min(h, Ts), Ts, breaks, [](double, const Vec&) {});
    eso.step(Ts, V1(u), V1(s(0)));  // the input applied over the last sample
    u = P::law(eso.state());
    if ((k + 1) % every == 0) rec_row(tk + Ts, s, eso.state());
  }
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
