// Chapter 2 scenarios (examples/scenarios/ch02.hpp, the code behind the figures of
// examples/ch02_linear_observers): every number the example's summary.txt reports is checked
// here against an independent value (closed form or SciPy).
#include <algorithm>
#include <array>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "../examples/scenarios/ch02.hpp"
#include "support/axis_range.hpp"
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
  // Figure 2.3: d_hat = Q d_l with u = 0 and the PROPOSED d = sin t (t < 1), 1 (t >= 1),
  // against the exact solution (matrix exponential of the augmented autonomous system, by hand:
  // Gn^-1 Gp - 1 = -(0.5 s^2 + 0.5 s + 1)/(s^3 + 6 s^2 + 9 s + 4) in controllable form, the
  // three filters Q, and a sine generator / constant for d), to 1e-9: the runner lands a step
  // on the jump at 1 s
  {
    const auto log = ch02::fig_2_3();
    // s = [x (3), q (3), w (2), c]: d = w1 + c
    auto exact = [](double t) {
      Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Zero();
      const Eigen::RowVector3d C(-1.0, -0.5, -0.5);
      M(0, 1) = 1.0;
      M(1, 2) = 1.0;
      M(2, 0) = -4.0, M(2, 1) = -9.0, M(2, 2) = -6.0, M(2, 6) = 1.0, M(2, 8) = 1.0;
      const double lam[3] = {0.02, 0.2, 2.0};
      for (int i = 0; i < 3; ++i) {  // q_i' = (C x + d - q_i)/lambda_i
        M.block<1, 3>(3 + i, 0) = C / lam[i];
        M(3 + i, 3 + i) = -1.0 / lam[i];
        M(3 + i, 6) = 1.0 / lam[i];
        M(3 + i, 8) = 1.0 / lam[i];
      }
      M(6, 7) = 1.0;  // w = [sin t, cos t]
      M(7, 6) = -1.0;
      Eigen::Matrix<double, 9, 1> s0 = Eigen::Matrix<double, 9, 1>::Zero();
      s0(7) = 1.0;
      Eigen::Matrix<double, 9, 1> st = (M * std::min(t, 1.0)).exp() * s0;
      if (t >= 1.0) {  // from 1 s: d = 1
        st(6) = st(7) = 0.0;
        st(8) = 1.0;
        st = ((M * (t - 1.0)).exp() * st).eval();
      }
      const double d = st(6) + st(8);
      return std::array<double, 4>{C * st.head<3>() + d, st(3), st(4), st(5)};
    };
    double worst = 0.0;
    for (std::size_t i = 0; i < log.rows(); i += 25) {
      const double t = log.time()[i];
      const auto e = exact(t);
      worst = std::max({worst, std::abs(log.column("d_lumped")[i] - e[0]),
                        std::abs(log.column("d_hat_lambda0.02")[i] - e[1]),
                        std::abs(log.column("d_hat_lambda0.2")[i] - e[2]),
                        std::abs(log.column("d_hat_lambda2")[i] - e[3])});
    }
    CHECK(worst < 1e-9);
    for (double t : {1.0, 1.5, 3.0, 6.0, 10.0}) {
      const auto e = exact(t);
      CHECK_NEAR(ch02::value_at(log, "d_lumped", t), e[0], 1e-9);
      CHECK_NEAR(ch02::value_at(log, "d_hat_lambda0.02", t), e[1], 1e-9);
      CHECK_NEAR(ch02::value_at(log, "d_hat_lambda2", t), e[3], 1e-9);
    }
    // the error is d_l - Q d_l: smaller lambda, smaller error (the book's reading of Fig 2.3)
    const double e1 = ch02::max_abs(log, "ed_lambda0.02", 5, 10), e2 = ch02::max_abs(log, "ed_lambda0.2", 5, 10),
                 e3 = ch02::max_abs(log, "ed_lambda2", 5, 10);
    CHECK(e1 < e2 && e2 < e3);
    // issue 9: both panels inside the book's -0.2..1.2 axes
    CHECK_AXIS_RANGE("Fig. 2.3(a)", log, -0.2, 1.2, "d_lumped", "d_hat_lambda0.02",
                     "d_hat_lambda0.2", "d_hat_lambda2");
    CHECK_AXIS_RANGE("Fig. 2.3(b)", log, -0.2, 1.2, "ed_lambda0.02", "ed_lambda0.2", "ed_lambda2");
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
    // the summary's closed-form undershoot 3 s(t*) (fig2_5.min_d_hat_closed_form) is the
    // minimum of the closed form on a 1e-6 s grid, and not above the recorded 0.01 s grid's
    for (double l : ch02::lambdas()) {
      const double ts = ch02::allpass_step_argmin(0.2, l), v = ch02::allpass_step(ts, 0.2, l);
      double fine = 1e300;
      for (double t = 0.0; t < 2.0; t += 1e-6) fine = std::min(fine, ch02::allpass_step(t, 0.2, l));
      CHECK_NEAR(v, fine, 1e-10);
      CHECK(3.0 * v <= ch02::min_of(log, "d_hat_" + ch02::lam_name(l)) + 2e-4);
    }
    CHECK_NEAR(3.0 * ch02::allpass_step(ch02::allpass_step_argmin(0.2, 0.02), 0.2, 0.02), -1.964651057, 1e-9);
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
    // (started from y(0) there is no peaking, but the plant's own transient, a double pole at
    // -2, still moves f at 2 s: the ESO's rate lag e3 ≈ (β2/β3) ḟ is 0.046 at 2 s, 4.6e-3 from 3 s)
    CHECK(ch02::max_abs(log, "x3_e3", 3.0, 6.0) < 1e-2);
    // with f estimated, the loop is x'' = -4 x1 - 4 x2 (double pole at -2) plus the ESO
    // residual: x1 returns to 0 before the disturbance switches at t = 2 pi
    CHECK(std::abs(ch02::value_at(log, "x1_x1", 6.0)) < 1e-3);
    // the sampled exact-ZOH ESO at Ts = 10 ms gives nearly the same loop
    const auto ls = ch02::fig_2_9(0.01);
    double dmax = 0.0;
    for (std::size_t i = 0; i < ls.rows(); ++i)
      dmax = std::max(dmax, std::abs(ls.column("x1_x1")[i] - log.column("x1_x1")[i]));
    CHECK(dmax < 0.01);  // 3.1e-3 (0.022 from the former z(0) = 0)
    CHECK(ls.rows() == log.rows());
    // issue 9: the three panels inside the book's axes (z(0) = [y(0), 0, 0], PROPOSED)
    CHECK_AXIS_RANGE("Fig. 2.9(a)", log, -0.5, 2.0, "x1_x1", "x1_z1", "x1_e1");
    CHECK_AXIS_RANGE("Fig. 2.9(b)", log, -9.0, 6.0, "x2_x2", "x2_z2", "x2_e2");
    CHECK_AXIS_RANGE("Fig. 2.9(c)", log, -5.0, 10.0, "x3_x3", "x3_z3", "x3_e3");
  }
  return dobc_test::report("test_ch02");
}
