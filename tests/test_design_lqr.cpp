// LQR (dobc/design/lqr.hpp) against the gains printed in Chapter 12 of the book (MAGLEV,
// Q = I3, R = 0.1, eq. (12.31); LQR+I with q_i = 1e9) and against SciPy; the sign convention
// u = -K x (K = R^-1 B' P) versus the book's u = Kx x (Kx = -K); rejections.
//
// SciPy references: scripts/design_reference.py (scipy.linalg.solve_continuous_are, SciPy 1.10.1).
// Cross-check with Octave 7.3.0 + control 3.4.0 (SLICOT), scripts/design_reference.m:
//   lqr(A, Bu, eye(3), 0.1) -> Kx = [-60.57999611337323, 591.1771092858560, 40061.27103935758]
//   (agrees with SciPy to ~1e-11); LQR+I -> Kx = [-85.56150979550566, 1094.849952473797,
//   46938.88773677393, -100000.0041446257], i.e. Octave is off by ~4e-8 on ki, whose exact
//   value is -sqrt(q_i/r) = -1e5 (see below); SciPy gives -100000.00000000226.
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/design/hurwitz.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/plants/maglev.hpp"
#include "support/check.hpp"

int main() {
  namespace dd = dobc::design;
  using Eigen::MatrixXd;
  const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
  const MatrixXd R = MatrixXd::Constant(1, 1, 0.1);

  // MAGLEV LQR, Q = I3, R = 0.1. Book (12.31) prints "Kx = [-61 -591 40061]"; with the state
  // order [i, z', zt - z] the middle entry must be +591 (VERIFIED, parameters.md item a):
  // -591 gives s^3 + 33.81 s^2 - 489.9 s + 6794, which is unstable. Book digits are matched to
  // 4 significant digits of our values; SciPy gives [-60.579996113303494, 591.1771092852243,
  // 40061.27103930594].
  {
    const dd::LqrResult r = dd::lqr(m.A, m.Bu, MatrixXd::Identity(3, 3), R);
    const MatrixXd Kx = r.book_gain();
    CHECK(Kx.rows() == 1 && Kx.cols() == 3);
    // book_Kx_middle_sign_is_plus_591 (book prints "-61 -591 40061"; the dash is an artifact)
    CHECK_REL(Kx(0, 0), -60.58, 5e-4);
    CHECK_REL(Kx(0, 1), 591.2, 5e-4);
    CHECK_REL(Kx(0, 2), 40060.0, 5e-4);
    CHECK_NEAR(std::round(Kx(0, 0)), -61.0, 0.0);  // the book's rounded digits
    CHECK_NEAR(std::round(Kx(0, 1)), 591.0, 0.0);
    CHECK_NEAR(std::round(Kx(0, 2)), 40061.0, 0.0);
    // SciPy, 10 digits
    CHECK_REL(Kx(0, 0), -60.579996113303494, 1e-9);
    CHECK_REL(Kx(0, 1), 591.1771092852243, 1e-9);
    CHECK_REL(Kx(0, 2), 40061.27103930594, 1e-9);
    // convention: K = -Kx, u = -K x, closed loop A - B K = A + B Kx
    CHECK((r.K + Kx).cwiseAbs().maxCoeff() == 0.0);
    CHECK((dd::book_gain(r.K) - Kx).cwiseAbs().maxCoeff() == 0.0);
    // closed-loop poles (SciPy/NumPy eigvals of A + Bu Kx): -19.301573882128956,
    // -7.1539740382935175 +- 16.949005300050402 i; characteristic polynomial
    // s^3 + 33.609521958715995 s^2 + 614.61404210362389 s + 6532.5814938489193
    const Eigen::VectorXd cp = dd::characteristic_polynomial(MatrixXd(m.A + m.Bu * Kx));
    CHECK_REL(cp(1), 33.609521958715995, 1e-9);
    CHECK_REL(cp(2), 614.61404210362389, 1e-9);
    CHECK_REL(cp(3), 6532.5814938489193, 1e-9);
    double min_re = 0.0, max_im = 0.0;
    for (Eigen::Index k = 0; k < 3; ++k) {
      min_re = std::min(min_re, r.poles(k).real());
      max_im = std::max(max_im, r.poles(k).imag());
    }
    CHECK_NEAR(min_re, -19.301573882128956, 1e-8);
    CHECK_NEAR(max_im, 16.949005300050402, 1e-8);
    // the book's rounded gains with the printed minus on 591 are not stabilising
    MatrixXd Kbad(1, 3);
    Kbad << -61, -591, 40061;
    CHECK(!dd::is_hurwitz(MatrixXd(m.A + m.Bu * Kbad)));
    const Eigen::VectorXd cpb = dd::characteristic_polynomial(MatrixXd(m.A + m.Bu * Kbad));
    CHECK_REL(cpb(2), -489.87714285714, 1e-9);  // NumPy np.poly; parameters.md: -489.9
    MatrixXd Kgood(1, 3);
    Kgood << -61, 591, 40061;
    CHECK(dd::is_hurwitz(MatrixXd(m.A + m.Bu * Kgood)));
    // optimality: P solves the closed-loop Lyapunov equation (A-BK)'P + P(A-BK) + Q + K'RK = 0
    // (checked in test_design_lyapunov)
  }

  // MAGLEV LQR+I: augmented state [i, z', zt - z, int(zt - z)], Q = diag(1,1,1,1e9), R = 0.1.
  // Book (l.4419-4420): q_i = 1.0e9 gives ki = -1.0e5. parameters.md / SciPy:
  // Kx = [-85.561483947482344, 1094.849426513515, 46938.871944526734, -100000.00000000226].
  {
    MatrixXd Qa = MatrixXd::Identity(4, 4);
    Qa(3, 3) = 1e9;
    const dd::LqrResult r = dd::lqr_integral(m.A, m.Bu, m.C, Qa, R);
    const MatrixXd Kx = r.book_gain();
    CHECK(Kx.rows() == 1 && Kx.cols() == 4);
    CHECK_REL(Kx(0, 3), -1.0e5, 1e-9);  // ki = -1.0e5 (book)
    CHECK_REL(Kx(0, 0), -85.561483947482344, 1e-8);
    CHECK_REL(Kx(0, 1), 1094.849426513515, 1e-8);
    CHECK_REL(Kx(0, 2), 46938.871944526734, 1e-8);
    CHECK_REL(Kx(0, 0), -85.56, 1e-4);  // parameters.md 4 digits
    CHECK_REL(Kx(0, 1), 1094.85, 1e-5);
    CHECK_REL(Kx(0, 2), 46938.87, 1e-6);
    // ki = -sqrt(q_i / r) exactly for a single input and output: the (4,4) entry of the
    // augmented CARE has no A-terms (the last row of Aa' and column of Aa are zero), so
    // (P12' B) r^-1 (B' P12) = q_i, i.e. r ki^2 = q_i: -sqrt(1e9 / 0.1) = -1e5
    CHECK_REL(Kx(0, 3), -std::sqrt(1e9 / 0.1), 1e-12);
    for (Eigen::Index k = 0; k < 4; ++k) CHECK(r.poles(k).real() < 0.0);
    // the augmentation helper
    const dd::IntegralAugmented s = dd::augment_with_integral(m.A, m.Bu, m.C);
    CHECK(s.A.rows() == 4 && s.B.rows() == 4);
    CHECK(s.A(3, 2) == 1.0 && s.A(3, 0) == 0.0 && s.A.col(3).isZero() && s.B(3, 0) == 0.0);
  }

  // ki = -sqrt(q/r) also for a first-order plant x' = -a x + b u, y = x, Q = diag(0, q):
  // independent analytic check of the integral augmentation. The CARE reduces to
  // p12^2 b^2 / r = q for the integral weight, so ki = -b p12 / r = -sqrt(q / r).
  {
    MatrixXd A(1, 1), B(1, 1), C(1, 1), Q = MatrixXd::Zero(2, 2), r1(1, 1);
    A << -2.0;
    B << 3.0;
    C << 1.0;
    Q(1, 1) = 4.0;
    r1 << 0.25;
    const dd::LqrResult res = dd::lqr_integral(A, B, C, Q, r1);
    CHECK_REL(res.book_gain()(0, 1), -std::sqrt(4.0 / 0.25), 1e-10);
  }

  // scalar LQR analytic: x' = a x + b u, K = (a + sqrt(a^2 + b^2 q/r)) / b
  {
    MatrixXd A(1, 1), B(1, 1), Q(1, 1), r1(1, 1);
    A << 1.5;
    B << 2.0;
    Q << 5.0;
    r1 << 0.5;
    const dd::LqrResult res = dd::lqr(A, B, Q, r1);
    CHECK_REL(res.K(0, 0), (1.5 + std::sqrt(1.5 * 1.5 + 4.0 * 5.0 / 0.5)) / 2.0, 1e-13);
    CHECK_REL(res.poles(0).real(), -std::sqrt(1.5 * 1.5 + 4.0 * 5.0 / 0.5), 1e-13);
  }

  // rejections
  {
    MatrixXd Qa = MatrixXd::Identity(4, 4);
    CHECK_THROWS_NAMING(dd::lqr_integral(m.A, m.Bu, m.C, MatrixXd::Identity(3, 3), R), "Q_aug");
    MatrixXd Qneg = Qa;
    Qneg(3, 3) = -1.0;
    // an indefinite weight is not refused as such (care accepts indefinite Q whenever a
    // stabilising solution exists); this one puts a Hamiltonian eigenvalue on the imaginary axis
    CHECK_THROWS_NAMING(dd::lqr_integral(m.A, m.Bu, m.C, Qneg, R),
                        "(A, B, Q, R): no stabilising solution");
    CHECK_THROWS_NAMING(dd::lqr_integral(m.A, m.Bu, MatrixXd::Ones(1, 2), Qa, R), "C");
    // A = 0, B = 1, C = 0: [A B; C 0] = [0 1; 0 0] has rank 1 < 2, the integral of y is
    // uncontrollable
    CHECK_THROWS_NAMING(dd::lqr_integral(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1),
                                         MatrixXd::Zero(1, 1), MatrixXd::Identity(2, 2),
                                         MatrixXd::Ones(1, 1)),
                        "(A, B, C)");
    CHECK_THROWS_NAMING(dd::lqr(m.A, m.Bu, MatrixXd::Identity(3, 3), MatrixXd::Constant(1, 1, -1.0)),
                        "R");
    MatrixXd Au(2, 2), Bu(2, 1);
    Au << 2, 0, 0, -1;
    Bu << 0, 1;
    CHECK_THROWS_NAMING(dd::lqr(Au, Bu, MatrixXd::Identity(2, 2), MatrixXd::Ones(1, 1)), "(A, B)");
  }
  return dobc_test::report("test_design_lqr");
}
