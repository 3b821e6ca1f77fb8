// Frequency-domain DOB (Figures 2.1, 2.4, 10.2): Q-filter helper; relative-degree rule;
// 1 - Q from the realised observer against the closed form (Figure 2.2); for example (2.10)
// d_hat = Q d_l of (2.2)-(2.3) against an independent SciPy solution to 1e-6; sampled ->
// continuous with order 2; the all-pass factorisation (Gn+(0) = 1, |Gn+| = 1, Gn- Gn+ = Gn);
// the non-minimum-phase delayed observer (2.12) (PROPOSED parameters) against the closed-form
// step response of Q Gn+ (zero steady-state error, all-pass undershoot); the fractional-delay
// u path of the FOPDT DOB (Chapter 10 numbers) exact at the samples; rejection; no allocation.
#include <cmath>
#include <cstdio>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/loop/actuator.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/plants/example_2_10.hpp"
#include "dobc/sim/runner.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using dobc::lti::make_tf;

// (2.10): Gn = (s+1)/((s+0.5)(s+2)), Gp = (s+3)/((s+1)(s+4)) (book values, complete).
dobc::lti::TransferFunction gn_2_10() { return make_tf({1, 1}, {1, 2.5, 1}); }

// Plant Gp of (2.10) in phase-variable form: x1' = x2, x2' = -4 x1 - 5 x2 + v, y = 3 x1 + x2.
// Continuous DOB stacked with it; d = sin t (t <= 1), 1 + sin t (t > 1); u = 0.5 cos 2t.
template <class Dob>
std::vector<double> run_2_10_continuous(const Dob& dob, const std::vector<double>& times) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(2 + dob.state().size());
  std::vector<double> out;
  double t0 = 0.0;
  for (double T : times) {
    auto piece = [&](double a, double b, double jump) {
      auto f = [&](double t, const Eigen::VectorXd& st) {
        Eigen::VectorXd ds(st.size());
        const double u = 0.5 * std::cos(2 * t), v = std::sin(t) + jump + u;
        ds(0) = st(1);
        ds(1) = -4 * st(0) - 5 * st(1) + v;
        const V1 y(3 * st(0) + st(1));
        ds.tail(st.size() - 2) = dob.derivative(t, st.tail(st.size() - 2), V1(u), y);
        return ds;
      };
      if (b > a) dobc::integrate<dobc::Rk4>(f, a, b, s, 1e-3);
    };
    if (t0 < 1.0) piece(t0, std::min(T, 1.0), 0.0);
    piece(std::max(t0, 1.0), T, 1.0);
    t0 = T;
    const V1 y(3 * s(0) + s(1));
    out.push_back(dob.disturbance_output(s.tail(s.size() - 2), y)(0));
  }
  return out;
}

// Closed-form unit-step response of Q Gn+ = (1 - b s)/((1 + b s)(1 + l s)) (partial
// fractions; the double pole l = b separately).
double allpass_step(double t, double b, double l) {
  if (t < 0) return 0.0;
  if (std::abs(l - b) < 1e-12) return 1.0 - std::exp(-t / b) - 2.0 * (t / b) * std::exp(-t / b);
  return 1.0 - 2 * b / (b - l) * std::exp(-t / b) - (l + b) / (l - b) * std::exp(-t / l);
}
}  // namespace

int main() {
  // ---- Q-filter helper: (0.5 s + 1)^3 = 0.125 s^3 + 0.75 s^2 + 1.5 s + 1
  {
    const auto q = dobc::q_binomial(3, 0.5);
    CHECK(q.den.size() == 4);
    CHECK_NEAR(q.den(0), 0.125, 1e-15);
    CHECK_NEAR(q.den(1), 0.75, 1e-15);
    CHECK_NEAR(q.den(2), 1.5, 1e-15);
    CHECK_NEAR(q.den(3), 1.0, 1e-15);
    CHECK(q.relative_degree() == 3);
    CHECK_THROWS_NAMING(dobc::q_binomial(0, 1.0), "order");
    CHECK_THROWS_NAMING(dobc::q_binomial(1, -1.0), "lambda");
  }

  // ---- the relative-degree rule and the other Q checks
  {
    const auto gn2 = make_tf({1}, {1, 3, 2});  // relative degree 2
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(gn2, dobc::q_binomial(1, 0.1), 0.0), "q");
    dobc::FrequencyDob<> ok(gn2, dobc::q_binomial(2, 0.1), 0.0);
    CHECK(ok.y_path().is_proper());
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(gn_2_10(), make_tf({2}, {0.1, 1}), 0.0), "q");       // Q(0) = 2
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(gn_2_10(), make_tf({0.1, 1}, {0.1, 1}), 0.0), "q");  // biproper
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(gn_2_10(), make_tf({-1}, {-1, 1}), 0.0), "q");       // unstable
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(make_tf({1, 0}, {1, 2, 1}), dobc::q_binomial(1, 0.1), 0.0), "gn");
    CHECK_THROWS_NAMING((dobc::FrequencyDob<1, 1>(gn_2_10(), dobc::q_binomial(1, 0.1), 0.0)), "gn");
    CHECK_THROWS_NAMING(dobc::FrequencyDob<>(gn_2_10(), dobc::q_binomial(1, 0.1), -1.0), "Ts");
  }

  // ---- Figure 2.2: the realised observer's d_l -> d_hat response is Q, so
  // |1 - Q(jw)| = l w / sqrt(1 + l^2 w^2) for Q = 1/(l s + 1), and u does not reach d_hat.
  for (double lam : {2.0, 0.2, 0.02}) {
    dobc::FrequencyDob<2, 1> dob(gn_2_10(), dobc::q_binomial(1, lam), 0.0);
    for (double w : {0.01, 0.3, 1.0, 10.0, 100.0}) {
      const std::complex<double> gn = gn_2_10().evaluate({0.0, w});
      const std::complex<double> py = dobc::lti::freqresp(dob.y_filter(), w);
      const std::complex<double> pu = dobc::lti::freqresp(dob.u_filter(), w);
      // y = Gn (u + d_l): d_hat = Py Gn d_l + (Py Gn - Pu) u
      const std::complex<double> h = py * gn;
      CHECK_REL(std::abs(1.0 - h), lam * w / std::sqrt(1 + lam * lam * w * w), 1e-10);
      CHECK_NEAR(std::abs(h * 1.0 - pu), 0.0, 1e-12);
    }
  }

  // ---- relative degree 2 with a binomial Q of order 2, and an unstable nominal pole:
  // d_l -> d_hat is still exactly Q = 1/(lambda s + 1)^2
  {
    const auto gn2 = make_tf({3}, {1, 1, -2});  // 3/((s + 2)(s - 1)): unstable plant
    dobc::FrequencyDob<2, 2> dob(gn2, dobc::q_binomial(2, 0.1), 0.0);
    for (double w : {0.1, 1.0, 10.0, 100.0}) {
      const std::complex<double> h = dobc::lti::freqresp(dob.y_filter(), w) * gn2.evaluate({0.0, w});
      const std::complex<double> q = 1.0 / ((std::complex<double>(1.0, 0.1 * w)) * std::complex<double>(1.0, 0.1 * w));
      CHECK_NEAR(std::abs(h - q), 0.0, 1e-12);
      CHECK_NEAR(std::abs(dobc::lti::freqresp(dob.u_filter(), w) - q), 0.0, 1e-12);
    }
    CHECK(dob.y_filter().is_stable());  // the unstable pole became a zero of Q Gn^-1
  }

  // ---- (2.10): d_hat = Q d_l, continuous DOB on the true plant Gp, against SciPy.
  // Reference: scripts/ch02_reference.py (scipy 1.10.1): solve_ivp(DOP853, rtol 1e-12) of
  // tf2ss(Q Gn^-1 Gp) driven by d + u minus tf2ss(Q) driven by u, piecewise across t = 1
  // (d = sin t, then 1 + sin t; u = 0.5 cos 2t), at t = 0.5, 1, 1.5, 3, 6, 10.
  {
    const std::vector<double> ts = {0.5, 1.0, 1.5, 3.0, 6.0, 10.0};
    const double ref02[] = {0.261513655892, 0.638665115080, 1.723642876425,
                            1.058279267955, 0.383073000230, 0.311124877440};
    const double ref002[] = {0.399523509543, 0.760024906779, 1.835994068645,
                             0.880797843457, 0.525479816438, 0.161801122051};
    const double ref2[] = {0.047288404405, 0.172482254828, 0.534338080013,
                           1.003339458589, 0.328159440413, 0.931551111531};
    const auto e02 = run_2_10_continuous(dobc::FrequencyDob<2, 1>(gn_2_10(), dobc::q_binomial(1, 0.2), 0.0), ts);
    const auto e002 = run_2_10_continuous(dobc::FrequencyDob<>(gn_2_10(), dobc::q_binomial(1, 0.02), 0.0), ts);
    const auto e2 = run_2_10_continuous(dobc::FrequencyDob<2, 1>(gn_2_10(), dobc::q_binomial(1, 2.0), 0.0), ts);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      CHECK_NEAR(e02[i], ref02[i], 1e-6);
      CHECK_NEAR(e002[i], ref002[i], 1e-6);
      CHECK_NEAR(e2[i], ref2[i], 1e-6);
    }
  }

  // ---- sampled -> continuous with order 2 (same ZOH input u_k = 0.5 cos 2 t_k, smooth d)
  {
    auto run = [](double Ts, bool sampled) {
      dobc::FrequencyDob<2, 1> dob(gn_2_10(), dobc::q_binomial(1, 0.2), Ts);
      Eigen::Matrix<double, 5, 1> s = Eigen::Matrix<double, 5, 1>::Zero();
      const int n = static_cast<int>(std::lround(2.0 / Ts));
      for (int k = 0; k < n; ++k) {
        const double tk = k * Ts, u = 0.5 * std::cos(2 * tk);
        auto f = [&](double t, const Eigen::Matrix<double, 5, 1>& st) {
          Eigen::Matrix<double, 5, 1> ds;
          ds(0) = st(1);
          ds(1) = -4 * st(0) - 5 * st(1) + std::sin(t) + u;
          ds.tail<3>() = dob.derivative(t, st.tail<3>(), V1(u), V1(3 * st(0) + st(1)));
          return ds;
        };
        dobc::integrate<dobc::Rk4>(f, tk, tk + Ts, s, 1e-3);
        if (sampled) dob.step(Ts, u, 3 * s(0) + s(1));
      }
      return sampled ? dob.disturbance_estimate()(0) : dob.disturbance_output(s.tail<3>(), V1(3 * s(0) + s(1)))(0);
    };
    const double e1 = std::abs(run(0.02, true) - run(0.02, false));
    const double e2 = std::abs(run(0.01, true) - run(0.01, false));
    const double e3 = std::abs(run(0.005, true) - run(0.005, false));
    CHECK(e1 > 1e-7);
    CHECK_NEAR(std::log2(e1 / e2), 2.0, 0.2);
    CHECK_NEAR(std::log2(e2 / e3), 2.0, 0.2);
  }

  // ---- in the sampled-data runner (Ts = 5 ms, u = 0) on the (2.10) plant: d_hat(3) matches
  // the SciPy value of Q d_l (scripts/ch02_reference.py, u = 0) up to the sampling error
  {
    using P = dobc::plants::Example2_10;
    dobc::FrequencyDob<2, 1> dob(P::nominal(), dobc::q_binomial(1, 0.2), 0.005);
    auto zero = dobc::siso_law([](double, double, double) { return 0.0; });
    auto sim = dobc::sim::simulate(P{}, dobc::make_loop(dobc::make_dobc(dob, zero, 0.0)),
                                   P::disturbance(), dobc::signals::constant(0.0));
    double at3 = 0.0;
    sim.run_sampled(0.0, 3.0, 0.005, 20, P::State::Zero(), [&](const auto& s) {
      if (std::abs(s.t - 3.0) < 1e-9) at3 = s.loop->controller().disturbance_estimate()(0);
    });
    CHECK_NEAR(at3, 1.071767394000, 5e-5);  // 6.8e-6 here
  }

  // ---- all-pass factorisation (2.15) of (2.12) with the PROPOSED parameters of
  // parameters.md item i: kp = 1, beta = 0.2, tau = 0.1, tau_p1 = 1, tau_p2 = 0.5
  const double beta = 0.2, tau = 0.1;
  const auto gn_2_12 = make_tf({-beta, 1}, {0.5, 1.5, 1}, tau);
  {
    const auto f = dobc::allpass_factorize(gn_2_12);
    CHECK(f.rhp_zeros == 1);
    CHECK_NEAR(f.plus.dc_gain(), 1.0, 1e-14);  // steady-state gain of Gn+ is 1
    CHECK_NEAR(f.plus.delay, tau, 0.0);
    CHECK_NEAR(f.minus.delay, 0.0, 0.0);
    const Eigen::VectorXcd zm = f.minus.zeros();
    CHECK(zm.size() == 1);
    CHECK_NEAR(zm(0).real(), -1.0 / beta, 1e-12);  // the RHP zero 5 reflected to -5
    for (double w : {0.1, 1.0, 7.0, 50.0}) {
      const std::complex<double> jw(0.0, w);
      CHECK_NEAR(std::abs(f.plus.evaluate(jw)), 1.0, 1e-13);  // all-pass
      CHECK_NEAR(std::abs(f.minus.evaluate(jw) * f.plus.evaluate(jw) - gn_2_12.evaluate(jw)), 0.0, 1e-13);
      // book form Gn+ = (-beta s + 1)/(beta s + 1) e^{-tau s}
      CHECK_NEAR(std::abs(f.plus.evaluate(jw) - (1.0 - beta * jw) / (1.0 + beta * jw) * std::exp(-tau * jw)), 0.0, 1e-13);
    }
    // complex RHP pair z = 1 +- 2j: (s^2 - 2 s + 5)/((s+1)(s+3)^2)
    const auto g2 = make_tf({1, -2, 5}, {1, 7, 15, 9});
    const auto f2 = dobc::allpass_factorize(g2);
    CHECK(f2.rhp_zeros == 2);
    CHECK_NEAR(f2.plus.dc_gain(), 1.0, 1e-13);
    for (double w : {0.3, 2.0, 11.0}) {
      const std::complex<double> jw(0.0, w);
      CHECK_NEAR(std::abs(f2.plus.evaluate(jw)), 1.0, 1e-12);
      CHECK_NEAR(std::abs(f2.minus.evaluate(jw) * f2.plus.evaluate(jw) - g2.evaluate(jw)), 0.0, 1e-12);
    }
    for (Eigen::Index i = 0; i < f2.minus.zeros().size(); ++i) CHECK(f2.minus.zeros()(i).real() < 0);
  }

  // ---- NMP + delay observer (Figure 2.4) on (2.12), Gp = Gn (PROPOSED), d = 3 for t >= 2,
  // sampled at Ts = 1 ms (tau = 100 samples): d_hat = Q Gn+ d = 3 s(t - 2 - tau) with s the
  // closed-form step response above; zero steady-state error; the all-pass undershoot; an
  // input u (delayed in the plant) does not reach d_hat.
  for (double lam : {0.02, 0.2}) {
    const double Ts = 1e-3;
    auto simulate = [&](bool with_u, std::vector<double>& dh) {
      dobc::FrequencyDob<2, 2> dob(gn_2_12, dobc::q_binomial(1, lam), Ts);
      CHECK(dob.delay_samples() == 100);
      // plant: x1' = (-x1 + v(t - tau))/1, x2' = (-x2 + x1)/0.5, y = x2 - beta x2'
      Eigen::Vector2d x = Eigen::Vector2d::Zero();
      const int n = 8000;
      std::vector<double> uk(n + 1, 0.0);
      for (int k = 0; k <= n; ++k) uk[k] = with_u ? 0.5 * std::sin(3.0 * k * Ts) : 0.0;
      auto y_of = [&](const Eigen::Vector2d& s) { return s(1) - beta * (-s(1) + s(0)) / 0.5; };
      dh.assign(n + 1, 0.0);
      for (int k = 0; k < n; ++k) {
        const double tk = k * Ts;
        const int j = k - 100;  // input applied tau = 100 samples earlier
        const double v = (j >= 0 ? uk[j] : 0.0) + (tk - tau >= 2.0 - 1e-12 ? 3.0 : 0.0);
        auto f = [&](double, const Eigen::Vector2d& s) {
          return Eigen::Vector2d(-s(0) + v, (-s(1) + s(0)) / 0.5);
        };
        dobc::integrate<dobc::Rk4>(f, tk, tk + Ts, x, Ts / 4);
        dob.step(Ts, uk[k], y_of(x));
        dh[k + 1] = dob.disturbance_estimate()(0);
      }
    };
    std::vector<double> d0, du;
    simulate(false, d0);
    simulate(true, du);
    double worst = 0.0, worst_u = 0.0, mn = 1e9, mn_ref = 1e9;
    for (std::size_t k = 0; k < d0.size(); ++k) {
      const double t = k * Ts, ref = 3.0 * allpass_step(t - 2.0 - tau, beta, lam);
      worst = std::max(worst, std::abs(d0[k] - ref));
      worst_u = std::max(worst_u, std::abs(du[k] - d0[k]));
      mn = std::min(mn, d0[k]);
      mn_ref = std::min(mn_ref, ref);
    }
    // the residual is the O(Ts^2) first-order-hold error of y through the high-frequency gain
    // of Q Gn-^-1 (0.5/(beta lam) = 125 for lam = 0.02); it is 8.7e-5 at Ts = 1 ms
    CHECK(worst < 2e-4);
    CHECK(worst_u < 5e-5);
    CHECK_NEAR(d0.back(), 3.0, 1e-6);  // no offset
    CHECK_NEAR(mn, mn_ref, 1e-4);      // the all-pass undershoot
    CHECK(mn < (lam < 0.1 ? -1.9 : -0.5));
  }

  // ---- FOPDT DOB of Chapter 10, (10.29)-(10.30): Gn = 9.98 e^{-1.8 s}/(11.965 s + 1),
  // Q = 1/(0.3 s + 1), Ts = 1/6 min: 1.8 = 10.8 samples (m = 10, fractional 0.8). With y = 0
  // the estimate is -(Q e^{-theta s} u)(t_k), exact at the samples for a ZOH input: for a
  // unit input step applied at t = 0, -(1 - e^{-(t - 1.8)/0.3}) for t >= 1.8.
  {
    const double Ts = 1.0 / 6.0, theta = 1.8, lam = 0.3;
    auto dob = dobc::fopdt_dob(9.98, 11.965, theta, lam, Ts);
    CHECK(dob.delay_samples() == 10);
    double worst = 0.0;
    for (int k = 1; k <= 60; ++k) {
      dob.step(Ts, 1.0, 0.0);
      const double t = k * Ts;
      const double ref = t >= theta ? -(1.0 - std::exp(-(t - theta) / lam)) : 0.0;
      worst = std::max(worst, std::abs(dob.disturbance_estimate()(0) - ref));
    }
    CHECK(worst < 1e-12);
    // y path: Q gn^-1 = (11.965 s + 1)/(9.98 (0.3 s + 1)) (proper, D = 11.965/(9.98*0.3))
    CHECK_NEAR(dob.y_filter().D(0, 0), 11.965 / (9.98 * 0.3), 1e-12);
    // plant = Gn with a step disturbance of 5 at t = 20 (on the input), Ts = 1/60 min
    // (1.8 = 108 samples): d_hat = Q e^{-theta s} d = 5 (1 - e^{-(t - 21.8)/0.3})
    const double Tf = 1.0 / 60.0;
    auto fine = dobc::fopdt_dob(9.98, 11.965, theta, lam, Tf);
    double x = 0.0, worst2 = 0.0;
    for (int k = 0; k < 60 * 30; ++k) {
      const double tk = k * Tf;
      const double v = (tk - theta >= 20.0 - 1e-9) ? 5.0 : 0.0;
      auto f = [&](double, double s) { return (-s + 9.98 * v) / 11.965; };
      dobc::integrate<dobc::Rk4>(f, tk, tk + Tf, x, Tf / 4);
      fine.step(Tf, 0.0, x);
      const double t = tk + Tf, ref = t >= 21.8 ? 5.0 * (1 - std::exp(-(t - 21.8) / lam)) : 0.0;
      worst2 = std::max(worst2, std::abs(fine.disturbance_estimate()(0) - ref));
    }
    CHECK(worst2 < 2e-3);
    CHECK_NEAR(fine.disturbance_estimate()(0), 5.0, 1e-4);  // FOH error of the still-moving y (tau = 12 min)
  }

  // ---- operating point (Chapter 10: nominal flow 250 L/h; any consistent y0 = Gn(0) u0):
  // started at steady state the estimate is 0 and stays 0 while nothing changes; a plant
  // offset y0 = Gn(0) (u0 + 3) gives d_hat = 3 at once
  {
    auto dob = dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0);
    dob.set_operating_point(250.0, 9.98 * 250.0);
    CHECK_NEAR(dob.disturbance_estimate()(0), 0.0, 1e-9);
    double worst = 0.0;
    for (int k = 0; k < 100; ++k) {
      dob.step(1.0 / 6.0, 250.0, 9.98 * 250.0);
      worst = std::max(worst, std::abs(dob.disturbance_estimate()(0)));
    }
    CHECK(worst < 1e-9);
    dob.set_operating_point(250.0, 9.98 * 253.0);
    CHECK_NEAR(dob.disturbance_estimate()(0), 3.0, 1e-9);
    dob.step(1.0 / 6.0, 250.0, 9.98 * 253.0);
    CHECK_NEAR(dob.disturbance_estimate()(0), 3.0, 1e-9);
  }

  // ---- non-finite data: rejected, state and history held; the observer then continues
  // exactly like a twin that never saw the bad sample
  {
    const auto gn = dobc::fopdt(2.0, 3.0, 0.25);
    dobc::FrequencyDob<1, 1> a(gn, dobc::q_binomial(1, 0.5), 0.1), b(gn, dobc::q_binomial(1, 0.5), 0.1);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int k = 0; k < 20; ++k) {
      const double u = std::sin(0.7 * k), y = std::cos(0.3 * k);
      if (k == 7) {
        const Eigen::Vector2d z = a.state();
        const double e = a.disturbance_estimate()(0);
        CHECK(a.step(0.1, nan, y) == dobc::StepStatus::rejected_nonfinite);
        CHECK(a.step(0.1, u, INFINITY) == dobc::StepStatus::rejected_nonfinite);
        CHECK(a.state() == z);
        CHECK(a.disturbance_estimate()(0) == e);
      }
      a.step(0.1, u, y);
      b.step(0.1, u, y);
    }
    CHECK_NEAR(a.disturbance_estimate()(0), b.disturbance_estimate()(0), 0.0);
    // a sample time other than the configured one (here one that could not even be discretised:
    // 0.25 s delay = 2.5e9 samples) is rejected without throwing, the configured one keeps working
    const Eigen::Vector2d z = a.state();
    CHECK(a.step(1e-10, 0.1, 0.2) == dobc::StepStatus::rejected_sample_time);
    CHECK(a.state() == z);
    a.step(0.1, 0.3, 0.4);
    b.step(0.1, 0.3, 0.4);
    CHECK_NEAR(a.disturbance_estimate()(0), b.disturbance_estimate()(0), 0.0);
  }

  // ---- step() and derivative() allocate nothing (fixed and dynamic, with a delay line)
  {
    dobc::FrequencyDob<2, 2> fx(gn_2_12, dobc::q_binomial(1, 0.2), 1e-3);
    dobc::FrequencyDob<> dy(gn_2_12, dobc::q_binomial(1, 0.2), 1e-3);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(4), dz(4);
    Eigen::Vector4d dzf;
    dobc_test::AllocGuard g;
    for (int k = 0; k < 300; ++k) {
      fx.step(1e-3, V1(0.1 * k), V1(0.5));
      dy.step(1e-3, 0.1 * k, 0.5);
      dzf = fx.derivative(0.0, fx.state(), V1(0.1), V1(0.5));
      dy.derivative(0.0, z, V1(0.1), V1(0.5), dz);
    }
    CHECK(g.count() == 0);
    CHECK_NEAR(fx.disturbance_estimate()(0), dy.disturbance_estimate()(0), 1e-12);
  }
  // ---- issue 8 reliability rows and the conformance suite --------------------------------
  {
    using V1 = Eigen::Matrix<double, 1, 1>;
    const double Ts = 1e-3;
    const auto gn = dobc::lti::make_tf({-0.2, 1}, {0.5, 1.5, 1}, 0.1);  // (2.12)
    dobc::FrequencyDob<2, 2> fx(gn, dobc::q_binomial(1, 0.2), Ts);
    dobc::FrequencyDob<> dy(gn, dobc::q_binomial(1, 0.2), Ts);
    dobc_test::check_observer_conformance("FrequencyDob<2,2>", fx, Ts, V1(0.5), V1(0.2));
    dobc_test::check_observer_conformance("FrequencyDob<>", dy, Ts, V1(0.5), V1(0.2));
    dobc_test::check_observer_conformance("FopdtDob", dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0),
                                          1.0 / 6.0, V1(250.0), V1(2495.0));
    dobc_test::check_fixed_dynamic_agreement(
        "FrequencyDob fixed vs dynamic", fx, dy, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return V1(std::cos(0.02 * k)); }, [](int k) { return V1(std::sin(0.01 * k)); },
        [](int k) { return V1(std::cos(0.02 * k)); }, 500, 1e-12);
    // run-time sizes take one packed pass over [z_y; z_u; d_hat] (detail::PackedProduct): 5 rows
    // above (fixed-size registers); a 6th-order Q gives 7 + 7 states, 15 rows (the plain loop)
    {
      dobc::FrequencyDob<7, 7> f6(gn, dobc::q_binomial(6, 0.05), Ts);
      dobc::FrequencyDob<> d6(gn, dobc::q_binomial(6, 0.05), Ts);
      CHECK(d6.state().size() == 14);
      dobc_test::check_fixed_dynamic_agreement(
          "FrequencyDob<7,7> fixed vs dynamic (15 packed rows)", f6, d6, Ts, [](int k) { return V1(std::sin(0.01 * k)); },
          [](int k) { return V1(std::cos(0.02 * k)); }, [](int k) { return V1(std::sin(0.01 * k)); },
          [](int k) { return V1(std::cos(0.02 * k)); }, 500, 1e-12);
      const Eigen::VectorXd z6 = d6.state();
      const double e6 = d6.disturbance_estimate()(0);
      CHECK(d6.step(Ts, 0.0, std::numeric_limits<double>::infinity()) == dobc::StepStatus::rejected_nonfinite);
      CHECK(d6.state() == z6);
      CHECK(d6.disturbance_estimate()(0) == e6);
    }
    // a jitter of 1e-9 in dt cleared the delay history (|d_hat error| 0.92 with no disturbance)
    {
      auto dob = dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0);
      dob.set_operating_point(250.0, 9.98 * 250.0);
      double worst = 0.0;
      bool all_ok = true;
      long allocs = 0;
      {
        dobc_test::AllocGuard g;  // no CHECK inside: its message string allocates
        for (int k = 0; k < 200; ++k) {
          const double dt = 1.0 / 6.0 + ((k % 2) ? 1e-9 : -1e-9);
          all_ok = all_ok && dob.step(dt, 250.0, 9.98 * 250.0) == dobc::StepStatus::ok;
          worst = std::max(worst, std::abs(dob.disturbance_estimate()(0)));
        }
        allocs = g.count();
      }
      CHECK(all_ok);
      CHECK(allocs == 0);
      CHECK(worst < 1e-9);
      CHECK(dob.step(0.2, 250.0, 9.98 * 250.0) == dobc::StepStatus::rejected_sample_time);
    }
    {
      dobc::FrequencyDob<2, 2> c(gn, dobc::q_binomial(1, 0.2), 0.0);  // Ts = 0: continuous only
      CHECK(c.step(Ts, 0.0, 0.0) == dobc::StepStatus::rejected_sample_time);
      c.discretize(Ts);
      CHECK(c.step(Ts, 0.0, 0.0) == dobc::StepStatus::ok);
    }
    // wrong run-time sizes of the templated step(): rejected_size
    {
      auto d = dy;
      CHECK(d.step(Ts, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)) == dobc::StepStatus::rejected_size);
      CHECK(d.step(Ts, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(0)) == dobc::StepStatus::rejected_size);
    }
    CHECK_THROWS_NAMING(fx.reset(Eigen::Vector4d(NAN, 0, 0, 0)), "z0");
    CHECK_THROWS_NAMING(dy.reset(Eigen::VectorXd::Zero(3)), "z0");
    // q_binomial: bounded order, named "order"; overflowing coefficients named "lambda"
    CHECK_THROWS_NAMING(dobc::q_binomial(100000, 0.5), "order");
    CHECK_THROWS_NAMING(dobc::q_binomial(50, 1e300), "lambda");
  }

  // ---- issue 27 items 1, 2 and 21: the run-time contract ----------------------------------
  // Ts a power of 2: the clocks are sums of exact numbers, so "exactly t" is exact. The FOPDT
  // DOB of (10.29) (minutes) with Ts = 1/64 min: a delay of 1.8 * 64 = 115.2 samples (115
  // whole, a fractional part: the early/late input); (2.12) with a 12.8-sample delay.
  {
    const double Ts = 1.0 / 64.0;
    auto fo = dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, Ts);
    fo.set_operating_point(250.0, 9.98 * 250.0);
    const auto gn = make_tf({-0.2, 1}, {0.5, 1.5, 1}, 0.1);  // (2.12), PROPOSED values
    const double Ts2 = 1.0 / 128.0;
    dobc::FrequencyDob<2, 2> fx(gn, dobc::q_binomial(1, 0.2), Ts2);
    dobc::FrequencyDob<> dy(gn, dobc::q_binomial(1, 0.2), Ts2);
    CHECK(fo.delay_samples() == 115 && fx.delay_samples() == 12);
    auto uf = [](int k) { return V1(250.0 + 20.0 * std::sin(0.05 * k)); };
    auto yf = [](int k) { return V1(9.98 * 250.0 + 30.0 * std::sin(0.02 * k)); };
    auto u2 = [](int k) { return V1(std::sin(0.05 * k)); };
    auto y2 = [](int k) { return V1(0.5 * std::sin(0.03 * k) + 0.1); };
    // item 1: Ts is required, sample_time() reports it (0: continuous only)
    CHECK(fo.sample_time() == Ts && fx.sample_time() == Ts2 && dy.sample_time() == Ts2);
    CHECK(dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 0.0).sample_time() == 0.0);
    CHECK_THROWS_NAMING(dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, -1.0), "the loop's Ts");
    // snapshot (contract item 3: the delay history and the early input included) and the
    // sample-time rule (item 4: m = 2 and 7 inside the delay line, m = 1000 beyond it)
    dobc_test::check_snapshot("FopdtDob", fo, Ts, uf, yf, 6);
    dobc_test::check_snapshot("FrequencyDob<2,2>", fx, Ts2, u2, y2, 6);
    dobc_test::check_snapshot("FrequencyDob<>", dy, Ts2, u2, y2, 6);
    {  // a history that is not constant, so that the catch-up reads its entries
      auto a = fo;
      auto b = fx;
      auto c = dy;
      for (int k = 0; k < 150; ++k) {
        a.step(Ts, uf(k), yf(k));
        b.step(Ts2, u2(k), y2(k));
        c.step(Ts2, u2(k), y2(k));
      }
      dobc_test::check_catch_up("FopdtDob", a, Ts, uf(1), yf(1));
      dobc_test::check_catch_up("FrequencyDob<2,2>", b, Ts2, u2(1), y2(1));
      dobc_test::check_catch_up("FrequencyDob<>", c, Ts2, u2(1), y2(1));
    }
    // item 2: a burst of n NaN measurements, then dt = (n + 1) Ts: d_hat rejoins the DOB fed
    // every sample to 1e-6 (absolute) within 300 samples for the FOPDT DOB (4.7 min; measured
    // 217, 250, 285 for n = 1, 3, 10; Q's pole e^{-Ts/0.3} = 0.949 per sample) and 330 for
    // (2.12) (2.6 s; measured 227, 276, 318; e^{-Ts/0.2} = 0.961)
    for (int n : {1, 3, 10}) {
      const int ko = dobc_test::check_glitch_recovery("FopdtDob", fo, Ts, uf, yf, 40, n, 2000, 1e-6, 300);
      const int kf = dobc_test::check_glitch_recovery("FrequencyDob<2,2>", fx, Ts2, u2, y2, 40, n, 2000, 1e-6, 330);
      const int kd = dobc_test::check_glitch_recovery("FrequencyDob<>", dy, Ts2, u2, y2, 40, n, 2000, 1e-6, 330);
      std::printf("FrequencyDob glitch recovery, burst of %d: FopdtDob %d, (2.12) %d (fixed) %d (dynamic)\n", n,
                  ko, kf, kd);
    }
    // item 21: the continuous form with pre-sized arguments and outputs (blocks of a stacked
    // state, as a runner holds them) allocates nothing for run-time orders
    {
      Eigen::VectorXd c(6), dc = Eigen::VectorXd::Zero(6);
      c << 0.1, -0.2, 0.3, 0.4, 0.5, 0.6;
      const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.7), y = Eigen::VectorXd::Constant(1, 0.15);
      Eigen::VectorXd d = Eigen::VectorXd::Zero(1);
      long allocs = 0;
      {
        dobc_test::AllocGuard g;
        dy.derivative(0.0, c.head(4), u, y, dc.head(4));
        dy.disturbance_output(c.head(4), y, d);
        allocs = g.count();
      }
      CHECK(allocs == 0);
      const Eigen::VectorXd z = c.head(4);
      CHECK(dc.head(4) == dy.derivative(0.0, z, u, y));
      CHECK(d(0) == dy.disturbance_output(z, y)(0));
    }
  }
  return dobc_test::report("test_observers_frequency_dob");
}
