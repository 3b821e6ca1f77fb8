// realize() (include/dobc/lti/realization.hpp): controllable canonical form.
//  - structure of (A, B, C, D) for a known example;
//  - the state-space frequency response C (jwI - A)^{-1} B + D equals num(jw)/den(jw) to 1e-12
//    (relative) for strictly proper and proper, monic and non-monic cases, fixed and dynamic;
//  - step responses (simulated exactly with the ZOH model, and with RK4) against closed forms;
//  - controllability always, observability exactly without common factors;
//  - to_transfer_function(): round trip, non-canonical coordinates, sampled models vs SciPy;
//  - a constant, and the errors (improper, delay, wrong fixed size).
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/integrators.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "support/check.hpp"

using dobc::lti::make_tf;
using dobc::lti::realize;
using dobc::lti::TransferFunction;

namespace {
// max over w of |G_ss(jw) - G_tf(jw)| / max(1, |G_tf(jw)|)
template <class SS>
double freq_mismatch(const SS& ss, const TransferFunction& g) {
  double e = 0.0;
  for (double w : {0.0, 0.01, 0.3, 1.0, 1.7, 7.0, 50.0, 1e3}) {
    const std::complex<double> a = dobc::lti::freqresp(ss, w), b = dobc::lti::freqresp(g, w);
    e = std::max(e, std::abs(a - b) / std::max(1.0, std::abs(b)));
  }
  return e;
}

// Unit-step response at t = k*Ts, k = 0..N, simulated with the exact ZOH model.
template <class SS>
Eigen::VectorXd zoh_step(const SS& ss, double Ts, int N) {
  const auto ab = dobc::lti::c2d_zoh(ss.A, ss.B, Ts);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ss.nx()), y(N + 1);
  for (int k = 0; k <= N; ++k) {
    y(k) = (ss.C * x)(0) + ss.D(0, 0);  // u = 1 for t >= 0 (y(0) is y(0+))
    x = ab.Ad * x + ab.Bd * 1.0;
  }
  return y;
}

template <class SS>
Eigen::Index rank_of(const SS& ss, bool controllability) {
  const Eigen::Index n = ss.nx();
  Eigen::MatrixXd m(n, n);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (controllability)
      m.col(k) = a * ss.B;
    else
      m.row(k) = ss.C * a;
    a = a * ss.A;
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
  lu.setThreshold(1e-10);
  return lu.rank();
}
}  // namespace

int main() {
  // ---- structure: (2s+3)/(s^3+4s^2+5s+6) --------------------------------------------------
  {
    const auto g = make_tf({2, 3}, {1, 4, 5, 6});
    const auto ss = realize(g);
    Eigen::Matrix3d A_ref;
    A_ref << 0, 1, 0, 0, 0, 1, -6, -5, -4;
    CHECK(ss.nx() == 3 && ss.nu() == 1 && ss.ny() == 1);
    CHECK((ss.A - A_ref).cwiseAbs().maxCoeff() == 0.0);
    CHECK(ss.B(0, 0) == 0.0 && ss.B(1, 0) == 0.0 && ss.B(2, 0) == 1.0);
    CHECK(ss.C(0, 0) == 3.0 && ss.C(0, 1) == 2.0 && ss.C(0, 2) == 0.0);
    CHECK(ss.D(0, 0) == 0.0);
    CHECK(freq_mismatch(ss, g) < 1e-12);
    // fixed-size realisation is the same system
    const auto sf = realize<3>(g);
    CHECK((sf.A - A_ref).cwiseAbs().maxCoeff() == 0.0);
    CHECK(freq_mismatch(sf, g) < 1e-12);
  }

  // ---- frequency response equality, several cases ------------------------------------------
  {
    // proper, non-monic: D = 3/2 (the leading ratio)
    const auto g = make_tf({3, 2, 1}, {2, 5, 4});
    const auto ss = realize(g);
    CHECK(ss.D(0, 0) == 1.5);
    CHECK(freq_mismatch(ss, g) < 1e-12);
    CHECK_NEAR(ss.dc_gain()(0, 0), 0.25, 1e-15);
    // strictly proper, non-monic, relative degree 3, order 5 (lightly damped modes)
    const auto g5 = make_tf({0.5, -1, 7}, {3, 2, 1, 4, 2, 1});
    CHECK(freq_mismatch(realize(g5), g5) < 1e-12);
    CHECK(freq_mismatch(realize<5>(g5), g5) < 1e-12);
    // proper with numerator of the full degree and a zero in the RHP
    const auto gp = make_tf({-1, 2, 0, 5}, {1, 6, 11, 6});
    const auto sp = realize(gp);
    CHECK(sp.D(0, 0) == -1.0);
    CHECK(freq_mismatch(sp, gp) < 1e-12);
    // numerator with explicit leading zeros = strictly proper
    const auto gz = make_tf({0, 0, 1}, {1, 1});
    CHECK(realize(gz).D(0, 0) == 0.0 && freq_mismatch(realize(gz), gz) < 1e-12);
    // book (2.10): Gn = (s+1)/((s+0.5)(s+2)) and Gp = (s+3)/((s+1)(s+4)); also Q Gn^{-1} with
    // Q = 1/(lambda s+1), lambda = 0.2: relative degree 1 + (-1) = 0 (proper)
    const auto gn = make_tf({1, 1}, {1, 2.5, 1});
    const auto gpp = make_tf({1, 3}, {1, 5, 4});
    const auto q1 = make_tf({1}, {0.2, 1});
    CHECK(freq_mismatch(realize(gn), gn) < 1e-12);
    CHECK(freq_mismatch(realize(gpp), gpp) < 1e-12);
    const auto qinv = q1 * gn.inverse();
    CHECK(qinv.relative_degree() == 0);
    CHECK(freq_mismatch(realize(qinv), qinv) < 1e-12);
    // SciPy cross-check of Gp's frequency response (scipy.signal.freqresp, SciPy 1.10.1):
    //   Gp(j0.1) = 0.743347289132411 - 0.06808863272335977j, Gp(j1) = 0.4117647058823529 -
    //   0.35294117647058826j, Gp(j10) = 0.01809491293956982 - 0.09474223284397405j
    const auto sgp = realize(gpp);
    CHECK_NEAR(std::abs(dobc::lti::freqresp(sgp, 0.1) -
                        std::complex<double>(0.743347289132411, -0.06808863272335977)), 0.0, 1e-14);
    CHECK_NEAR(std::abs(dobc::lti::freqresp(sgp, 1.0) -
                        std::complex<double>(0.4117647058823529, -0.35294117647058826)), 0.0, 1e-14);
    CHECK_NEAR(std::abs(dobc::lti::freqresp(sgp, 10.0) -
                        std::complex<double>(0.01809491293956982, -0.09474223284397405)), 0.0, 1e-14);
  }

  // ---- step responses against closed forms -------------------------------------------------
  {
    // 1/((s+1)(s+2)): y(t) = 1/2 - e^{-t} + e^{-2t}/2
    const double Ts = 0.01;
    const int N = 500;
    const Eigen::VectorXd y = zoh_step(realize(make_tf({1}, {1, 3, 2})), Ts, N);
    double e = 0.0;
    for (int k = 0; k <= N; ++k) {
      const double t = k * Ts;
      e = std::max(e, std::abs(y(k) - (0.5 - std::exp(-t) + 0.5 * std::exp(-2 * t))));
    }
    CHECK_NEAR(e, 0.0, 1e-13);
  }
  {
    // (s+3)/(s+1): D = 1, y(t) = 3 - 2 e^{-t} (y(0+) = 1)
    const Eigen::VectorXd y = zoh_step(realize<1>(make_tf({1, 3}, {1, 1})), 0.05, 100);
    CHECK_NEAR(y(0), 1.0, 1e-15);
    double e = 0.0;
    for (int k = 0; k <= 100; ++k) e = std::max(e, std::abs(y(k) - (3 - 2 * std::exp(-0.05 * k))));
    CHECK_NEAR(e, 0.0, 1e-13);
  }
  {
    // (3s^2+2s+1)/(2s^2+5s+4): poles -1.25 +- j w, w = sqrt(7)/4, so
    // y(t) = 1/4 + e^{-1.25 t} (alpha cos wt + beta sin wt) with y(0+) = D = 3/2 -> alpha = 5/4,
    // y'(0+) = lim s s (G(s) - 3/2) = -5.5/2 -> beta = (-2.75 + 1.25 alpha)/w.
    const double w = std::sqrt(7.0) / 4.0, alpha = 1.25, beta = (-2.75 + 1.25 * alpha) / w;
    const auto g = make_tf({3, 2, 1}, {2, 5, 4});
    const Eigen::VectorXd y = zoh_step(realize<2>(g), 0.02, 400);
    double e = 0.0;
    for (int k = 0; k <= 400; ++k) {
      const double t = 0.02 * k;
      const double ref = 0.25 + std::exp(-1.25 * t) * (alpha * std::cos(w * t) + beta * std::sin(w * t));
      e = std::max(e, std::abs(y(k) - ref));
    }
    CHECK_NEAR(e, 0.0, 1e-13);
    // the same with RK4 on x' = A x + B (u = 1), t = 3: independent of c2d
    const auto ss = realize<2>(g);
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    auto f = [&](double, const Eigen::Vector2d& z) -> Eigen::Vector2d { return ss.A * z + ss.B; };
    dobc::integrate<dobc::Rk4>(f, 0.0, 3.0, x, 1e-3);
    const double y3 = (ss.C * x)(0) + ss.D(0, 0);
    CHECK_NEAR(y3, 0.25 + std::exp(-3.75) * (alpha * std::cos(3 * w) + beta * std::sin(3 * w)), 1e-12);
  }

  // ---- minimality ----------------------------------------------------------------------------
  {
    const auto g = make_tf({0.5, -1, 7}, {3, 2, 1, 4, 2, 1});
    const auto ss = realize(g);
    CHECK(rank_of(ss, true) == 5);
    CHECK(rank_of(ss, false) == 5);
    // common factor (s+1): (s+1)/((s+1)(s+2)) -> controllable but not observable
    const auto gc = make_tf({1, 1}, {1, 3, 2});
    const auto sc = realize(gc);
    CHECK(rank_of(sc, true) == 2);
    CHECK(rank_of(sc, false) == 1);
  }

  // ---- back to a transfer function: det(sI - A) and Markov parameters -------------------------
  {
    // round trip tf -> ss -> tf gives the monic form; structural zeros of the numerator are exact
    const auto g5 = make_tf({0.5, -1, 7}, {3, 2, 1, 4, 2, 1});
    const auto r5 = dobc::lti::to_transfer_function(realize(g5));
    const auto n5 = g5.normalized();
    CHECK(r5.num.size() == 3 && r5.den.size() == 6);
    CHECK_NEAR((r5.num - n5.num).cwiseAbs().maxCoeff(), 0.0, 1e-13);
    CHECK_NEAR((r5.den - n5.den).cwiseAbs().maxCoeff(), 0.0, 1e-13);
    const auto gp = make_tf({3, 2, 1}, {2, 5, 4});  // proper: num keeps its s^2 term, D = 1.5
    const auto rp = dobc::lti::to_transfer_function(realize<2>(gp));
    CHECK(rp.num.size() == 3);
    CHECK_NEAR((rp.num - gp.normalized().num).cwiseAbs().maxCoeff(), 0.0, 1e-14);
    // a non-canonical realisation: (s+5)/(s^2+4s+3) from A = [-1 2; 0 -3], B = [1; 1], C = [1 0]
    // (by hand: C (sI - A)^{-1} B = 1/(s+1) + 2/((s+1)(s+3)))
    Eigen::Matrix2d An;
    An << -1, 2, 0, -3;
    const auto rn = dobc::lti::to_transfer_function(dobc::lti::make_state_space(
        An, Eigen::Vector2d(1, 1), Eigen::RowVector2d(1, 0), Eigen::Matrix<double, 1, 1>::Zero()));
    CHECK(rn.num.size() == 2);
    CHECK_NEAR(std::abs(rn.num(0) - 1) + std::abs(rn.num(1) - 5), 0.0, 1e-14);
    CHECK_NEAR(std::abs(rn.den(1) - 4) + std::abs(rn.den(2) - 3), 0.0, 1e-14);
    // similarity transform of 1/(s^2+3s+2): h1 = C B is 0 only up to rounding; zero_tol removes
    // the noise so that the relative degree is 2 again
    Eigen::Matrix2d T;
    T << 1.1, 0.37, 0.73, 2.9;  // (h1 came out as 5.6e-17 instead of 0 in a Release build)
    const auto sc = realize<2>(make_tf({1}, {1, 3, 2}));
    const Eigen::Matrix2d Ti = T.inverse();
    const auto st = dobc::lti::make_state_space(Eigen::Matrix2d(T * sc.A * Ti), Eigen::Vector2d(T * sc.B),
                                                Eigen::RowVector2d(sc.C * Ti), sc.D);
    // (without zero_tol the relative degree is 1 here on x86-64 -O2; not asserted, rounding
    // depends on the build)
    const auto rt = dobc::lti::to_transfer_function(st, 1e-12);
    CHECK(rt.relative_degree() == 2);
    CHECK_NEAR(rt.num(0), 1.0, 1e-14);
    CHECK(freq_mismatch(st, rt) < 1e-12);
    // sampled models: the (2.10) Gn at Ts = 0.1 against SciPy 1.10.1 cont2discrete transfer
    // functions (same numbers as in test_lti_c2d.cpp)
    const auto gn = make_tf({1, 1}, {1, 2.5, 1});
    const auto tz = dobc::lti::to_transfer_function(dobc::lti::c2d_zoh(realize<2>(gn), 0.1));
    CHECK(tz.num.size() == 2);  // D = 0: the z^2 coefficient is exactly 0
    CHECK_NEAR(tz.num(0), 0.0929367993068635, 1e-15);
    CHECK_NEAR(tz.num(1), -0.08409619381415445, 1e-15);
    CHECK_NEAR(tz.den(1), -1.769960177578696, 1e-15);
    CHECK_NEAR(tz.den(2), 0.7788007830714049, 1e-15);
    const auto tt = dobc::lti::to_transfer_function(dobc::lti::c2d_tustin(realize<2>(gn), 0.1));
    CHECK(tt.num.size() == 3);
    CHECK_NEAR(tt.num(0), 0.04656319290465627, 1e-15);
    CHECK_NEAR(tt.num(1), 0.00443458980044342, 1e-15);
    CHECK_NEAR(tt.num(2), -0.04212860310421296, 1e-15);
    CHECK_NEAR(tt.den(1), -1.7694013303769403, 1e-15);
    CHECK_NEAR(tt.den(2), 0.7782705099778272, 1e-15);
    // errors
    const dobc::lti::StateSpaceXd mimo(Eigen::MatrixXd::Identity(2, 2) * -1.0, Eigen::MatrixXd::Identity(2, 2),
                                       Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 2));
    CHECK_THROWS_NAMING(dobc::lti::to_transfer_function(mimo), "ss");
    CHECK_THROWS_NAMING(dobc::lti::to_transfer_function(sc, -1.0), "zero_tol");
  }

  // ---- constants and errors ------------------------------------------------------------------
  {
    const auto s0 = realize(make_tf({6}, {3}));
    CHECK(s0.nx() == 0 && s0.D(0, 0) == 2.0);
    CHECK_NEAR(std::abs(dobc::lti::freqresp(s0, 3.0) - 2.0), 0.0, 1e-15);
    const auto s0f = realize<0>(make_tf({6}, {3}));
    CHECK(s0f.D(0, 0) == 2.0);
    CHECK_THROWS_NAMING(realize(make_tf({1, 0, 0}, {1, 1})), "tf");
    CHECK_THROWS_NAMING(realize(make_tf({1}, {11.965, 1}, 1.8)), "tf.delay");
    CHECK_THROWS_NAMING(realize<2>(make_tf({1}, {1, 1, 1, 1})), "tf");
    // realising the rational part of the book's (10.29) Gn = 9.98 e^{-1.8s}/(11.965 s + 1) works
    const auto gn = make_tf({9.98}, {11.965, 1}, 1.8);
    const auto sn = realize<1>(gn.rational_part());
    CHECK_NEAR(sn.A(0, 0), -1.0 / 11.965, 1e-16);
    CHECK_NEAR(sn.dc_gain()(0, 0), 9.98, 1e-13);
    // a numerator edited by hand with leading zeros (longer than den) is still proper
    TransferFunction lz = make_tf({1}, {1, 2});
    lz.num = Eigen::Vector4d(0, 0, 3, 1);  // (3s + 1)/(s + 2): D = 3, C B = 1 - 3*2 = -5
    const auto slz = realize(lz);
    CHECK(slz.nx() == 1 && slz.D(0, 0) == 3.0 && slz.C(0, 0) * slz.B(0, 0) == -5.0);
    CHECK(freq_mismatch(slz, lz) < 1e-12);
    // bad members edited by hand are caught
    TransferFunction bad = make_tf({1}, {1, 1});
    bad.den(0) = 0.0;
    CHECK_THROWS_NAMING(realize(bad), "den");
  }
  return dobc_test::report("test_lti_realization");
}
