// freqresp / magnitude_db / phase_deg / bode (include/dobc/lti/frequency_response.hpp) against
// closed forms:
//  - the book's Q = 1/(lambda s + 1), lambda in {2, 0.2, 0.02} ((2.10), book-printed):
//    |Q|dB = -10 log10(1 + lambda^2 w^2), angle Q = -atan(lambda w);
//  - 1 - Q = lambda s/(lambda s + 1) (Fig. 2.2): |1-Q|dB = 20 log10(lambda w) - 10 log10(1 +
//    lambda^2 w^2), angle = 90 - atan(lambda w);
//  - 1/(s+1)^3: unwrapped phase -3 atan(w) through -180 deg;
//  - e^{-theta s}/(s+1) with the book's (10.29) theta = 1.8: phase -atan(w) - theta w, exact even
//    on a coarse grid (many turns);
//  - state-space bode equals tf bode; discrete frequency response of a ZOH model;
//  - unwrap_deg and logspace, and the validation.
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/lti/c2d.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "support/check.hpp"

using namespace dobc::lti;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
}  // namespace

int main() {
  // ---- scalar helpers -----------------------------------------------------------------------
  CHECK_NEAR(magnitude_db(cd(10, 0)), 20.0, 1e-14);
  CHECK_NEAR(magnitude_db(cd(0, 0.1)), -20.0, 1e-14);
  CHECK_NEAR(phase_deg(cd(0, 1)), 90.0, 1e-14);
  CHECK_NEAR(phase_deg(cd(-1, 1)), 135.0, 1e-13);
  CHECK_NEAR(phase_deg(cd(1, -1)), -45.0, 1e-14);
  {
    Eigen::VectorXd p(4);
    p << 170, -170, -150, 170;
    unwrap_deg(p);
    CHECK_NEAR(p(1), 190.0, 1e-12);
    CHECK_NEAR(p(2), 210.0, 1e-12);
    CHECK_NEAR(p(3), 170.0, 1e-12);
    const Eigen::VectorXd w = logspace(-1, 1, 3);
    CHECK_REL(w(0), 0.1, 1e-15);
    CHECK_REL(w(1), 1.0, 1e-15);
    CHECK_REL(w(2), 10.0, 1e-15);
  }

  // ---- Q = 1/(lambda s + 1) and 1 - Q, book (2.10) lambdas ------------------------------------
  const Eigen::VectorXd w = logspace(-3, 3, 61);
  for (double lam : {2.0, 0.2, 0.02}) {
    const auto q = make_tf({1}, {lam, 1});
    const Bode b = bode(q, w);
    const Bode b1 = bode(1.0 - q, w);
    double em = 0, ep = 0, em1 = 0, ep1 = 0;
    for (Eigen::Index k = 0; k < w.size(); ++k) {
      const double lw = lam * w(k);
      em = std::max(em, std::abs(b.magnitude_db(k) + 10 * std::log10(1 + lw * lw)));
      ep = std::max(ep, std::abs(b.phase_deg(k) + std::atan(lw) * kDeg));
      em1 = std::max(em1, std::abs(b1.magnitude_db(k) -
                                   (20 * std::log10(lw) - 10 * std::log10(1 + lw * lw))));
      ep1 = std::max(ep1, std::abs(b1.phase_deg(k) - (90.0 - std::atan(lw) * kDeg)));
      // single-point functions agree with bode()
      CHECK_NEAR(magnitude_db(freqresp(q, w(k))), b.magnitude_db(k), 1e-12);
    }
    CHECK_NEAR(em, 0.0, 1e-12);
    CHECK_NEAR(ep, 0.0, 1e-12);
    CHECK_NEAR(em1, 0.0, 1e-11);
    CHECK_NEAR(ep1, 0.0, 1e-11);
    // corner frequency 1/lambda: -3.0103 dB (10 log10 2), -45 deg
    CHECK_NEAR(magnitude_db(freqresp(q, 1.0 / lam)), -10 * std::log10(2.0), 1e-13);
    CHECK_NEAR(phase_deg(freqresp(q, 1.0 / lam)), -45.0, 1e-12);
  }

  // ---- 1/(s+1)^3: phase -3 atan(w), unwrapped through -180 -----------------------------------
  {
    const auto g = make_tf({1}, {1, 3, 3, 1});
    const Bode b = bode(g, w);
    double ep = 0, em = 0;
    for (Eigen::Index k = 0; k < w.size(); ++k) {
      ep = std::max(ep, std::abs(b.phase_deg(k) + 3 * std::atan(w(k)) * kDeg));
      em = std::max(em, std::abs(b.magnitude_db(k) + 30 * std::log10(1 + w(k) * w(k))));
    }
    CHECK_NEAR(ep, 0.0, 1e-10);
    CHECK_NEAR(em, 0.0, 1e-10);
    CHECK(b.phase_deg(w.size() - 1) < -269.0);  // -3 atan(1000) = -269.83 deg, not wrapped
    // the state-space model gives the same Bode data
    const Bode bs = bode(realize(g), w);
    CHECK_NEAR((bs.phase_deg - b.phase_deg).cwiseAbs().maxCoeff(), 0.0, 1e-9);
    CHECK_NEAR((bs.magnitude_db - b.magnitude_db).cwiseAbs().maxCoeff(), 0.0, 1e-9);
  }

  // ---- delay: e^{-1.8 s}/(s+1), phase -atan(w) - 1.8 w, on a coarse grid --------------------
  {
    const auto g = make_tf({1}, {1, 1}, 1.8);
    Eigen::VectorXd wc(4);
    wc << 0.1, 10.0, 100.0, 1000.0;  // at w = 1000 the delay alone is -103132 deg (286 turns)
    const Bode b = bode(g, wc);
    for (Eigen::Index k = 0; k < wc.size(); ++k) {
      CHECK_NEAR(b.phase_deg(k), -(std::atan(wc(k)) + 1.8 * wc(k)) * kDeg, 1e-9 * (1 + wc(k)));
      CHECK_NEAR(b.magnitude_db(k), -10 * std::log10(1 + wc(k) * wc(k)), 1e-12);
    }
    // freqresp() of the tf includes the delay: e^{-j 1.8 w}/(1 + j w)
    for (double x : {0.3, 2.0, 17.0}) {
      const cd ref = std::polar(1.0, -1.8 * x) / cd(1.0, x);
      CHECK_NEAR(std::abs(freqresp(g, x) - ref), 0.0, 1e-15);
    }
  }

  // ---- discrete: ZOH model of 1/(s+1) at Ts = 0.5: H(z) = (1 - e^{-Ts})/(z - e^{-Ts}) --------
  {
    const double Ts = 0.5;
    const auto sd = c2d_zoh(realize(make_tf({1}, {1, 1})), Ts);
    for (double x : {0.01, 1.0, 6.0}) {
      const cd z = std::polar(1.0, x * Ts);
      CHECK_NEAR(std::abs(freqresp_discrete(sd, x, Ts) - (1 - std::exp(-Ts)) / (z - std::exp(-Ts))),
                 0.0, 1e-15);
    }
  }

  // ---- MIMO evaluate and validation -----------------------------------------------------------
  {
    // diag(1/(s+1), 2/(s+2)) at s = 1: diag(1/2, 2/3)
    StateSpaceXd m(Eigen::Vector2d(-1, -2).asDiagonal(), Eigen::MatrixXd::Identity(2, 2),
                   Eigen::Vector2d(1, 2).asDiagonal(), Eigen::MatrixXd::Zero(2, 2));
    const Eigen::MatrixXcd g = evaluate(m, cd(1, 0));
    CHECK_NEAR(std::abs(g(0, 0) - 0.5), 0.0, 1e-15);
    CHECK_NEAR(std::abs(g(1, 1) - 2.0 / 3.0), 0.0, 1e-15);
    CHECK_NEAR(std::abs(g(0, 1)) + std::abs(g(1, 0)), 0.0, 1e-15);
    CHECK_THROWS_NAMING(freqresp(m, 1.0), "ss");
    CHECK_THROWS_NAMING(bode(m, w), "ss");
    Eigen::VectorXd bad = w;
    bad(3) = -1.0;
    CHECK_THROWS_NAMING(bode(make_tf({1}, {1, 1}), bad), "omegas");
    bad(3) = std::nan("");
    CHECK_THROWS_NAMING(bode(make_tf({1}, {1, 1}), bad), "omegas");
    CHECK_THROWS_NAMING(freqresp_discrete(realize(make_tf({1}, {1, 1})), 1.0, 0.0), "Ts");
    CHECK_THROWS_NAMING(logspace(0, 1, 1), "n");
  }
  return dobc_test::report("test_lti_frequency_response");
}
