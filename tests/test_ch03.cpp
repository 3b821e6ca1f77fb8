// Chapter 3 end to end (example (3.8)): the numbers behind Figures 3.2 and 3.4, from the same
// scenario code as examples/ch03_nonlinear_do.cpp, against the analytic responses
//   Fig. 3.2: d̂ = 5(1 - e^{-λ(t-6)}) (λ = 1, 10), since l(x) g2(x) = λ (3.7);
//   Fig. 3.4: A_ξ = [-10 2; -12 0] with eigenvalues -4, -6 (book l.1112) and, for
//             ξ(0) = [0, 3] (PROPOSED), d̂ - d = 3(e^{-6t} - e^{-4t}) (by hand).
#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "../examples/scenarios/ch03.hpp"
#include "support/check.hpp"

int main() {
  const ch03::Setup su;
  for (double lam : {1.0, 10.0}) {
    const ch03::Trace tr = ch03::run_constant(su, lam);
    CHECK(tr.log.rows() == 20001);
    CHECK_NEAR(tr.log.time()[7000], 7.0, 1e-12);
    CHECK(ch03::max_deviation(tr, "dhat", [&](double t) {
            return ch03::constant_estimate_analytic(su, lam, t);
          }) < 1e-8);
    CHECK_NEAR(tr.log.column("dhat")[7000], 5.0 * (1.0 - std::exp(-lam)), 1e-8);
    // the composite law makes the output offset-free: x1 returns to 0 after the step
    // the composite law makes the output offset-free: once d̂ = d the loop is
    // x1'' + 30 x1' + 10 x1 = 0, so x1 decays with the slow root -15 + sqrt(215) = -0.336872
    CHECK(std::abs(tr.log.column("x1").back()) < 5e-3);
    if (lam == 10.0)
      CHECK_REL(tr.log.column("x1").back() / tr.log.column("x1")[10000],
                std::exp(-10.0 * (15.0 - std::sqrt(215.0))), 0.03);
  }
  {
    const auto obs = ch03::make_harmonic_ndo();
    const Eigen::Matrix2d Axi = obs.error_matrix(su.x0);
    CHECK_NEAR(Axi(0, 0), -10.0, 1e-14);
    CHECK_NEAR(Axi(1, 0), -12.0, 1e-14);
    Eigen::Vector2d ev = Axi.eigenvalues().real();
    std::sort(ev.data(), ev.data() + 2);
    CHECK_NEAR(ev(0), -6.0, 1e-12);
    CHECK_NEAR(ev(1), -4.0, 1e-12);
    const ch03::Trace tr = ch03::run_harmonic(su);
    const double dev = ch03::max_deviation(tr, "dhat", [](double t) {
      return ch03::harmonic_error_analytic(t) + 3.0 * std::sin(2.0 * t);
    });
    CHECK(dev < 1e-8);
    // exponential convergence: |e| at 6 s equals 3(e^-24 - e^-36) ≈ 1.1e-10
    const double e6 = tr.log.column("dhat").back() - tr.log.column("d").back();
    CHECK_NEAR(e6, ch03::harmonic_error_analytic(6.0), 1e-9);
    CHECK(std::abs(e6) < 2e-10);
  }
  // sampled-data runner with the observer's own step() at Ts = 0.01 s: d̂ after the step at
  // 6 s follows 5(1 - e^{-10(t-6)}) up to the sampled-form error (O(Ts^2)) and the one-sample
  // delay of the step in the samples
  {
    auto sim = dobc::sim::simulate(ch03::Plant{}, ch03::make_loop(su, ch03::make_constant_ndo(10.0)),
                                   dobc::signals::step(6.0, 5.0), dobc::signals::constant(0.0));
    double worst = 0.0, worst_start = 0.0;
    sim.run_sampled(0.0, 12.0, 0.01, 20, su.x0, [&](const auto& s) {
      const double e = std::abs(s.loop->controller().disturbance_estimate()(0) -
                                ch03::constant_estimate_analytic(su, 10.0, s.t));
      if (s.t > 6.5 || (s.t > 0.5 && s.t < 5.99)) worst = std::max(worst, e);
      if (s.t < 5.99) worst_start = std::max(worst_start, e);
    });
    CHECK(worst < 0.01);  // one-sample lag after the step: 5·10·Ts·e^{-5} = 3.4e-3 at 6.5 s
    // started with initialize(x0) the observer knows the first measurement: no start-up error
    // before the step (d = 0, d̂ stays at the sampled-form error of the nominal loop)
    CHECK(worst_start < 1e-3);
  }
  return dobc_test::report("test_ch03");
}
