// c2d_zoh and c2d_tustin (include/dobc/lti/c2d.hpp) against closed forms and SciPy numbers:
//  - ZOH scalar: Ad = e^{a Ts}, Bd = (e^{a Ts} - 1)/a * b (stable and unstable a);
//  - ZOH with a singular A: double integrator Ad = [1 T; 0 1], Bd = [T^2/2; T];
//  - ZOH of a harmonic oscillator (rotation matrix) and of a diagonal multi-input system;
//  - ZOH of a non-normal 3x3, 2-input system against scipy.signal.cont2discrete;
//  - Tustin of b/(s+a) against the analytic bilinear substitution; Tustin's frequency warping
//    identity, pre-warping, and the (2.10) nominal model against scipy's 'bilinear' tf;
//  - DC gain preservation, fixed and dynamic sizes, parameter validation.
#include <climits>
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/lti/c2d.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "support/check.hpp"

using dobc::lti::c2d_tustin;
using dobc::lti::c2d_zoh;
using dobc::lti::make_tf;
using dobc::lti::realize;
using cd = std::complex<double>;

namespace {
double max_abs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

int main() {
  // ---- ZOH, scalar: Ad = e^{a T}, Bd = (e^{a T} - 1)/a * b ----------------------------------
  for (double a : {-2.0, 0.5, -1e-3}) {
    const double b = 3.0, T = 0.1;
    Eigen::Matrix<double, 1, 1> A, B;
    A << a;
    B << b;
    const auto f = c2d_zoh(A, B, T);  // fixed 1x1
    CHECK_REL(f.Ad(0, 0), std::exp(a * T), 1e-15);
    CHECK_REL(f.Bd(0, 0), std::expm1(a * T) / a * b, 1e-14);
    const Eigen::MatrixXd Ax = A, Bx = B;
    const auto d = c2d_zoh(Ax, Bx, T);  // dynamic
    CHECK(d.Ad.rows() == 1 && d.Bd.cols() == 1);
    CHECK_REL(d.Ad(0, 0), std::exp(a * T), 1e-15);
    CHECK_REL(d.Bd(0, 0), std::expm1(a * T) / a * b, 1e-14);
  }

  // ---- ZOH, singular A (double integrator): Ad = [1 T; 0 1], Bd = [T^2/2; T] ----------------
  for (double T : {0.25, 0.01, 3.0}) {
    Eigen::Matrix2d A;
    A << 0, 1, 0, 0;
    const Eigen::Vector2d B(0, 1);
    const auto f = c2d_zoh(A, B, T);
    CHECK_NEAR(f.Ad(0, 0), 1.0, 1e-15);
    CHECK_NEAR(f.Ad(0, 1), T, 1e-15 * T);
    CHECK_NEAR(f.Ad(1, 0), 0.0, 1e-15);
    CHECK_NEAR(f.Ad(1, 1), 1.0, 1e-15);
    CHECK_REL(f.Bd(0), T * T / 2.0, 1e-14);
    CHECK_REL(f.Bd(1), T, 1e-14);
    const auto d = c2d_zoh(Eigen::MatrixXd(A), Eigen::MatrixXd(B), T);
    CHECK(max_abs(d.Ad - f.Ad) < 1e-15 && max_abs(d.Bd - f.Bd) < 1e-15);
  }

  // ---- ZOH, harmonic oscillator A = [0 w; -w 0], B = [0; 1] -------------------------------
  // e^{A t} = [cos wt, sin wt; -sin wt, cos wt], Bd = [(1 - cos wT)/w; sin(wT)/w].
  {
    const double w = 2.5, T = 0.4;
    Eigen::Matrix2d A;
    A << 0, w, -w, 0;
    const auto f = c2d_zoh(A, Eigen::Vector2d(0, 1), T);
    CHECK_NEAR(f.Ad(0, 0), std::cos(w * T), 1e-15);
    CHECK_NEAR(f.Ad(0, 1), std::sin(w * T), 1e-15);
    CHECK_NEAR(f.Ad(1, 0), -std::sin(w * T), 1e-15);
    CHECK_NEAR(f.Ad(1, 1), std::cos(w * T), 1e-15);
    CHECK_NEAR(f.Bd(0), (1.0 - std::cos(w * T)) / w, 1e-15);
    CHECK_NEAR(f.Bd(1), std::sin(w * T) / w, 1e-15);
  }

  // ---- ZOH, diagonal two-input: Bd = diag(1 - e^{-T}, (1 - e^{-2T})/2) -----------------------
  {
    const double T = 0.7;
    Eigen::Matrix2d A = Eigen::Vector2d(-1, -2).asDiagonal();
    const auto f = c2d_zoh(A, Eigen::Matrix2d::Identity(), T);
    CHECK_NEAR(f.Ad(0, 0), std::exp(-T), 1e-15);
    CHECK_NEAR(f.Ad(1, 1), std::exp(-2 * T), 1e-15);
    CHECK_NEAR(f.Bd(0, 0), -std::expm1(-T), 1e-15);
    CHECK_NEAR(f.Bd(1, 1), -std::expm1(-2 * T) / 2, 1e-15);
    CHECK_NEAR(f.Bd(0, 1), 0.0, 1e-15);
    CHECK_NEAR(f.Bd(1, 0), 0.0, 1e-15);
  }

  // ---- ZOH, non-normal 3x3 with 2 inputs, Ts = 0.3, against SciPy 1.10.1 ----------------------
  // Reference: scipy.signal.cont2discrete((A, B, I, 0), 0.3, method='zoh') with
  // A = [[-1,2,0],[0,-3,1],[0.5,0,-0.2]], B = [[1,0],[0,1],[1,-1]].
  {
    Eigen::Matrix3d A;
    A << -1, 2, 0, 0, -3, 1, 0.5, 0, -0.2;
    Eigen::Matrix<double, 3, 2> B;
    B << 1, 0, 0, 1, 1, -1;
    Eigen::Matrix3d Ad_ref;
    Ad_ref << 0.7438943264102602, 0.3346653826763632, 0.06006871213824776,  //
        0.01501717803456195, 0.40922894373389673, 0.1913601761934808,       //
        0.12571444416586428, 0.03003435606912388, 0.9450374370756429;
    Eigen::Matrix<double, 3, 2> Bd_ref;
    Bd_ref << 0.26608131825834075, 0.05474836831499395,  //
        0.03502217840342436, 0.16467251942655475,         //
        0.3114438894383158, -0.2881136741799197;
    const auto f = c2d_zoh(A, B, 0.3);
    CHECK_NEAR(max_abs(f.Ad - Ad_ref), 0.0, 1e-14);
    CHECK_NEAR(max_abs(f.Bd - Bd_ref), 0.0, 1e-14);
    const auto d = c2d_zoh(Eigen::MatrixXd(A), Eigen::MatrixXd(B), 0.3);
    CHECK_NEAR(max_abs(d.Ad - Ad_ref), 0.0, 1e-14);
    CHECK_NEAR(max_abs(d.Bd - Bd_ref), 0.0, 1e-14);
  }

  // ---- ZOH of a StateSpace keeps C, D and the DC gain: G_d(1) = G(0) ------------------------
  {
    const auto g = make_tf({3, 2, 1}, {2, 5, 4});  // proper, DC gain 1/4
    const auto ss = realize(g);
    const auto sd = c2d_zoh(ss, 0.05);
    CHECK(max_abs(sd.C - ss.C) == 0.0 && max_abs(sd.D - ss.D) == 0.0);
    CHECK_NEAR(sd.dc_gain_discrete()(0, 0), 0.25, 1e-13);
    CHECK(sd.is_stable_discrete());
    // ZOH poles are e^{p Ts} of the continuous poles (-1.25 +- j 0.6614...)
    const Eigen::VectorXcd pc = ss.poles(), pd = sd.poles();
    double err = 0.0;
    for (Eigen::Index i = 0; i < pc.size(); ++i) {
      double best = 1e9;
      for (Eigen::Index j = 0; j < pd.size(); ++j)
        best = std::min(best, std::abs(std::exp(pc(i) * 0.05) - pd(j)));
      err = std::max(err, best);
    }
    CHECK_NEAR(err, 0.0, 1e-13);
  }

  // ---- ZOH of 1/(s+1): H(z) = (1 - e^{-T})/(z - e^{-T}) on the unit circle ---------------------
  {
    const double T = 0.2;
    const auto sd = c2d_zoh(realize<1>(make_tf({1}, {1, 1})), T);
    for (double w : {0.1, 1.0, 5.0, 15.0}) {
      const cd z = std::polar(1.0, w * T);
      const cd ref = (1.0 - std::exp(-T)) / (z - std::exp(-T));
      CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(sd, w, T) - ref), 0.0, 1e-14);
    }
  }

  // ---- Tustin of b/(s+a): H(z) = bT/(2+aT) (z+1)/(z-p), p = (2-aT)/(2+aT) ---------------------
  for (double a : {1.0, 4.0, -0.5}) {
    const double b = 2.0, T = 0.1;
    const auto ss = realize<1>(make_tf({b}, {1, a}));
    const auto sd = c2d_tustin(ss, T);
    const double p = (2 - a * T) / (2 + a * T), K = b * T / (2 + a * T);
    CHECK_NEAR(sd.A(0, 0), p, 1e-15);
    CHECK_NEAR(sd.D(0, 0), K, 1e-15);                       // H(z) = K + K(1+p)/(z-p)
    CHECK_NEAR(sd.C(0, 0) * sd.B(0, 0), K * (1 + p), 1e-15);
    for (double w : {0.3, 3.0, 30.0}) {
      const cd z = std::polar(1.0, w * T);
      const cd ref = K * (z + 1.0) / (z - p);
      CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(sd, w, T) - ref), 0.0, 1e-14);
    }
  }

  // ---- Tustin: the frequency-warping identity H(e^{jwT}) = G(j (2/T) tan(wT/2)) ---------------
  // and the DC gain G_d(1) = G(0), for (2.10)'s Gp = (s+3)/((s+1)(s+4)) (book-printed model).
  {
    const double T = 0.05;
    const auto g = make_tf({1, 3}, {1, 5, 4});
    const auto sd = c2d_tustin(realize(g), T);
    for (double w : {0.1, 2.0, 20.0, 60.0}) {
      const double wc = 2.0 / T * std::tan(w * T / 2);
      CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(sd, w, T) - dobc::lti::freqresp(g, wc)), 0.0,
                 1e-13);
    }
    CHECK_NEAR(sd.dc_gain_discrete()(0, 0), 0.75, 1e-13);
    // pre-warped at wp: exact match of the frequency response at wp
    const double wp = 40.0;
    const auto sp = c2d_tustin(realize(g), T, wp);
    CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(sp, wp, T) - dobc::lti::freqresp(g, wp)), 0.0,
               1e-13);
    // ... which the plain Tustin model does not do (warping error at 40 rad/s, T = 0.05)
    CHECK(std::abs(dobc::lti::freqresp_discrete(sd, wp, T) - dobc::lti::freqresp(g, wp)) > 1e-3);
  }

  // ---- (2.10) nominal Gn = (s+1)/((s+0.5)(s+2)), Ts = 0.1, against SciPy 1.10.1 ----------------
  // Reference: scipy.signal.cont2discrete(([1,1], [1,2.5,1]), 0.1, method=...) transfer functions
  //   bilinear: num [0.04656319290465627, 0.00443458980044342, -0.04212860310421296],
  //             den [1, -1.7694013303769403, 0.7782705099778272]
  //   zoh:      num [0, 0.0929367993068635, -0.08409619381415445],
  //             den [1, -1.769960177578696, 0.7788007830714049]
  {
    const double T = 0.1;
    const auto gn = make_tf({1, 1}, {1, 2.5, 1});
    Eigen::VectorXd nt(3), dt(3), nz(3), dz(3);
    nt << 0.04656319290465627, 0.00443458980044342, -0.04212860310421296;
    dt << 1, -1.7694013303769403, 0.7782705099778272;
    nz << 0, 0.0929367993068635, -0.08409619381415445;
    dz << 1, -1.769960177578696, 0.7788007830714049;
    const auto st = c2d_tustin(realize<2>(gn), T);
    const auto sz = c2d_zoh(realize<2>(gn), T);
    for (double w : {0.05, 0.5, 5.0, 25.0}) {
      const cd z = std::polar(1.0, w * T);
      const cd ht = dobc::lti::poly_eval(nt, z) / dobc::lti::poly_eval(dt, z);
      const cd hz = dobc::lti::poly_eval(nz, z) / dobc::lti::poly_eval(dz, z);
      CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(st, w, T) - ht), 0.0, 1e-13);
      CHECK_NEAR(std::abs(dobc::lti::freqresp_discrete(sz, w, T) - hz), 0.0, 1e-13);
    }
    // the characteristic polynomials agree too: det(zI - Ad) = den_d(z)
    const Eigen::VectorXcd pz = sz.poles();
    for (Eigen::Index i = 0; i < pz.size(); ++i)
      CHECK_NEAR(std::abs(dobc::lti::poly_eval(dz, pz(i))), 0.0, 1e-13);
  }

  // ---- validation ---------------------------------------------------------------------------
  {
    const Eigen::Matrix2d A = -Eigen::Matrix2d::Identity();
    const Eigen::Vector2d B(1, 1);
    CHECK_THROWS_NAMING(c2d_zoh(A, B, 0.0), "Ts");
    CHECK_THROWS_NAMING(c2d_zoh(A, B, -0.1), "Ts");
    CHECK_THROWS_NAMING(c2d_zoh(A, B, std::nan("")), "Ts");
    CHECK_THROWS_NAMING(c2d_zoh(A, B, INFINITY), "Ts");
    CHECK_THROWS_NAMING(c2d_zoh(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1), 0.1), "A");
    CHECK_THROWS_NAMING(c2d_zoh(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 1), 0.1), "B");
    Eigen::Matrix2d An = A;
    An(0, 1) = std::nan("");
    CHECK_THROWS_NAMING(c2d_zoh(An, B, 0.1), "A");
    const auto ss = realize<1>(make_tf({1}, {1, -20}));  // pole at s = 20 = 2/Ts for Ts = 0.1
    CHECK_THROWS_NAMING(c2d_tustin(ss, 0.1), "Ts");
    CHECK_THROWS_NAMING(c2d_tustin(ss, 0.0), "Ts");
    CHECK_THROWS_NAMING(c2d_tustin(ss, 0.01, 400.0), "prewarp_w");  // 400*0.01 > pi
    CHECK_THROWS_NAMING(c2d_tustin(ss, 0.01, -1.0), "prewarp_w");
    // a system with no states is passed through by both
    const auto s0 = realize(make_tf({4}, {2}));
    CHECK(c2d_zoh(s0, 0.1).nx() == 0 && c2d_tustin(s0, 0.1).D(0, 0) == 2.0);
  }
  // bounds of the ZOH: an integrator at Ts = 1e20 gave Ad = 0 (wrong from 1e11), an unstable
  // A at Ts = 1e3 gave Inf without a word; both now throw naming "Ts"
  {
    Eigen::Matrix2d A;
    A << 0, 1, 0, 0;
    const Eigen::Vector2d B(0, 1);
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh(A, B, 1e20), "Ts");
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh(A, B, 1e11), "Ts");
    const auto ok = dobc::lti::c2d_zoh(A, B, 1e4);
    CHECK_REL(ok.Ad(0, 1), 1e4, 1e-12);
    CHECK_REL(ok.Bd(0), 0.5e8, 1e-12);
    CHECK_THROWS_NAMING(dobc::lti::c2d_zoh(Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(1.0), 1e3), "Ts");
  }
  return dobc_test::report("test_lti_c2d");
}
