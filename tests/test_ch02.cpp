// Chapter 2 scenarios (examples/scenarios/ch02.hpp, the code behind the figures of
// examples/ch02_linear_observers): every number the example's summary.txt reports is checked
// here against an independent value (closed form or SciPy).
#include <cmath>

#include "../examples/scenarios/ch02.hpp"
#include "support/check.hpp"

int main() {
  // Figure 2.2: |1 - Q(jw)| in dB = -10 log10(1 + 1/(lambda w)^2) at every frequency
  {
    const auto log = ch02::fig_2_2();
    double worst = 0.0;
    for (std::size_t i = 0; i < log.rows(); ++i) {
      const double w = std::pow(10.0, log.time()[i]);
      for (double l : {2.0, 0.2, 0.02}) {
        const double ref = -10.0 * std::log10(1.0 + 1.0 / (l * w * l * w));
        worst = std::max(worst, std::abs(log.column("mag_" + ch02::lam_name(l))[i] - ref));
      }
    }
    CHECK(log.rows() == 161);
    CHECK(worst < 1e-9);
    CHECK_NEAR(ch02::value_at(log, "mag_lambda0.2", 0.0), -14.149733479708, 1e-9);
  }
  // Figure 2.3: d_hat = Q d_l with u = 0; SciPy reference scripts/ch02_reference.py (DOP853, rtol 1e-12, of
  // tf2ss(Q Gn^-1 Gp) driven by d, piecewise across t = 1) at t = 1.5, 3, 6
  {
    const auto log = ch02::fig_2_3();
    const double r002[] = {1.807754487690, 0.903430016585, 0.544034674919};
    const double r02[] = {1.705034209624, 1.071767394000, 0.391364754207};
    const double r2[] = {0.537505178140, 0.999994491526, 0.322638096834};
    const double ts[] = {1.5, 3.0, 6.0};
    for (int i = 0; i < 3; ++i) {
      CHECK_NEAR(ch02::value_at(log, "d_hat_lambda0.02", ts[i]), r002[i], 1e-6);
      CHECK_NEAR(ch02::value_at(log, "d_hat_lambda0.2", ts[i]), r02[i], 1e-6);
      CHECK_NEAR(ch02::value_at(log, "d_hat_lambda2", ts[i]), r2[i], 1e-6);
    }
    // the error is d_l - Q d_l: smaller lambda, smaller error (the book's reading of Fig 2.3)
    const double e1 = ch02::max_abs(log, "ed_lambda0.02", 5, 10), e2 = ch02::max_abs(log, "ed_lambda0.2", 5, 10),
                 e3 = ch02::max_abs(log, "ed_lambda2", 5, 10);
    CHECK(e1 < e2 && e2 < e3);
    // d_l itself (2.2) with u = 0: Gn^-1 Gp d, SciPy (same method, tf2ss of the biproper
    // (s+0.5)(s+2)(s+3)/((s+1)^2 (s+4)) plus its feed-through) at t = 0.5, 3, 10
    CHECK_NEAR(ch02::value_at(log, "d_lumped", 0.5), 0.449218435584, 1e-6);
    CHECK_NEAR(ch02::value_at(log, "d_lumped", 3.0), 0.883631147860, 1e-6);
    CHECK_NEAR(ch02::value_at(log, "d_lumped", 10.0), 0.168583542366, 1e-6);
  }
  // Figure 2.5: d_hat = 3 s(t - 2 - tau) with the closed-form step response of Q Gn+; no
  // offset; the all-pass undershoot (PROPOSED parameters beta = 0.2, tau = 0.1)
  {
    const auto log = ch02::fig_2_5();
    for (double l : ch02::lambdas()) {
      const std::string n = "d_hat_" + ch02::lam_name(l);
      double worst = 0.0, mn_ref = 0.0;
      for (std::size_t i = 0; i < log.rows(); ++i) {
        const double ref = 3.0 * ch02::allpass_step(log.time()[i] - 2.1, 0.2, l);
        worst = std::max(worst, std::abs(log.column(n)[i] - ref));
        mn_ref = std::min(mn_ref, ref);
      }
      CHECK(worst < 2e-4);  // O(Ts^2) first-order hold of y, Ts = 1 ms
      CHECK_NEAR(ch02::min_of(log, n), mn_ref, 2e-4);
      CHECK_NEAR(ch02::value_at(log, n, 20.0), 3.0 * ch02::allpass_step(17.9, 0.2, l), 1e-6);
    }
    CHECK_NEAR(ch02::value_at(log, "d_hat_lambda0.02", 20.0), 3.0, 1e-9);
    CHECK(ch02::min_of(log, "d_hat_lambda0.02") < ch02::min_of(log, "d_hat_lambda0.2"));
    CHECK(ch02::min_of(log, "d_hat_lambda0.2") < ch02::min_of(log, "d_hat_lambda2"));
  }
  // Figure 2.7: e_d decays as exp(-L Bd t) = exp(-20 t) after each step of d (2.24)
  {
    const auto log = ch02::fig_2_7();
    CHECK_NEAR(ch02::value_at(log, "d1_dhat1", 0.6), 2.0 * (1.0 - std::exp(-2.0)), 1e-8);
    CHECK_NEAR(ch02::value_at(log, "d2_dhat2", 1.1), 3.0 * (1.0 - std::exp(-2.0)), 1e-8);
    CHECK_NEAR(ch02::value_at(log, "d1_ed1", 1.5), 2.0 * std::exp(-20.0), 1e-9);
    CHECK_NEAR(ch02::value_at(log, "d2_ed2", 2.0), 3.0 * std::exp(-20.0), 1e-9);
    CHECK_NEAR(ch02::max_abs(log, "d1_dhat1", 0.0, 0.5), 0.0, 1e-9);  // d1 = 0 before 0.5 s
  }
  // Figure 2.9: the ESO with w_o = 10 (beta = 30, 300, 1000) in the loop u = -4z1-4z2-z3
  {
    const auto log = ch02::fig_2_9();
    // states and the lumped disturbance are tracked after the initial peaking
    CHECK(ch02::max_abs(log, "x1_e1", 2.0, 6.0) < 1e-3);
    CHECK(ch02::max_abs(log, "x3_e3", 2.0, 6.0) < 2e-2);
    // with f estimated, the loop is x'' = -4 x1 - 4 x2 (double pole at -2) plus the ESO
    // residual: x1 returns to 0 before the disturbance switches at t = 2 pi
    CHECK(std::abs(ch02::value_at(log, "x1_x1", 6.0)) < 1e-3);
    // the sampled exact-ZOH ESO at Ts = 10 ms gives nearly the same loop
    const auto ls = ch02::fig_2_9(0.01);
    double dmax = 0.0;
    for (std::size_t i = 0; i < ls.rows(); ++i)
      dmax = std::max(dmax, std::abs(ls.column("x1_x1")[i] - log.column("x1_x1")[i]));
    CHECK(dmax < 0.05);
    CHECK(ls.rows() == log.rows());
  }
  return dobc_test::report("test_ch02");
}
