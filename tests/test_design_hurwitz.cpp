// Hurwitz tests and polynomials (dobc/design/hurwitz.hpp): spectral abscissa (shared with
// dobc::validate), is_hurwitz with margin, characteristic polynomial against companion matrices
// and the Faddeev-LeVerrier recursion (an independent algorithm), poly_from_roots,
// Routh-Hurwitz.
#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "dobc/design/hurwitz.hpp"
#include "support/check.hpp"

namespace {
// Faddeev-LeVerrier: M_0 = 0, c_0 = 1; M_k = A M_{k-1} + c_{k-1} I, c_k = -tr(A M_k)/k.
Eigen::VectorXd leverrier(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd c(n + 1);
  c(0) = 1.0;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index k = 1; k <= n; ++k) {
    M = A * M + c(k - 1) * Eigen::MatrixXd::Identity(n, n);
    c(k) = -(A * M).trace() / static_cast<double>(k);
  }
  return c;
}
}  // namespace

int main() {
  namespace dd = dobc::design;
  using Eigen::MatrixXd;

  // companion matrix of s^4 + 2 s^3 + 3 s^2 + 4 s + 5 -> the same coefficients
  {
    MatrixXd A = MatrixXd::Zero(4, 4);
    A.topRightCorner(3, 3).setIdentity();
    A.row(3) << -5, -4, -3, -2;
    const Eigen::VectorXd c = dd::characteristic_polynomial(A);
    CHECK(c.size() == 5);
    CHECK_NEAR(c(0), 1.0, 0.0);
    CHECK_NEAR(c(1), 2.0, 1e-12);
    CHECK_NEAR(c(2), 3.0, 1e-12);
    CHECK_NEAR(c(3), 4.0, 1e-12);
    CHECK_NEAR(c(4), 5.0, 1e-12);
  }
  // a full matrix: eigenvalue route vs Faddeev-LeVerrier; det and trace identities
  {
    MatrixXd A(3, 3);
    A << 2, -1, 0.5, 3, 0.25, -2, 1, 4, -1.5;
    const Eigen::VectorXd c = dd::characteristic_polynomial(A);
    const Eigen::VectorXd r = leverrier(A);
    for (int k = 0; k <= 3; ++k) CHECK_NEAR(c(k), r(k), 1e-12 * (1.0 + std::abs(r(k))));
    CHECK_NEAR(c(1), -A.trace(), 1e-12);
    CHECK_NEAR(c(3), -A.determinant(), 1e-12);
  }
  // poly_from_roots: (s+1)(s+2)(s+3) = s^3 + 6 s^2 + 11 s + 6; (s+1 +- 2i) -> s^2+2s+5
  {
    const Eigen::VectorXd c = dobc::poly_from_roots(Eigen::VectorXd(Eigen::Vector3d(-1, -2, -3)));
    CHECK_NEAR(c(1), 6.0, 1e-14);
    CHECK_NEAR(c(2), 11.0, 1e-14);
    CHECK_NEAR(c(3), 6.0, 1e-14);
    Eigen::VectorXcd z(2);
    z << std::complex<double>(-1, 2), std::complex<double>(-1, -2);
    const Eigen::VectorXd q = dobc::poly_from_roots(z);
    CHECK_NEAR(q(1), 2.0, 1e-14);
    CHECK_NEAR(q(2), 5.0, 1e-14);
    Eigen::VectorXcd unpaired(1);
    unpaired << std::complex<double>(-1, 2);
    CHECK_THROWS_NAMING(dobc::poly_from_roots(unpaired), "roots");
  }
  // spectral abscissa and is_hurwitz with a margin
  {
    MatrixXd A(2, 2);
    A << -1, 5, 0, -3;  // eigenvalues -1, -3
    CHECK_NEAR(dd::spectral_abscissa(A), -1.0, 1e-14);
    CHECK(dd::is_hurwitz(A));
    CHECK(dd::is_hurwitz(A, 0.9));
    CHECK(!dd::is_hurwitz(A, 1.0));  // alpha = -1 is not < -1
    MatrixXd Osc(2, 2);
    Osc << 0, 1, -4, 0;  // +-2i: marginal, not Hurwitz
    CHECK_NEAR(dd::spectral_abscissa(Osc), 0.0, 1e-14);
    CHECK(!dd::is_hurwitz(Osc));
    MatrixXd Un(2, 2);
    Un << -2, 0, 1, 0.1;
    CHECK(!dd::is_hurwitz(Un));
    MatrixXd Nan = A;
    Nan(0, 1) = std::nan("");
    CHECK(!dd::is_hurwitz(Nan));
    CHECK_THROWS_NAMING(dd::is_hurwitz(MatrixXd::Zero(2, 3)), "A");
    CHECK_THROWS_NAMING(dd::is_hurwitz(A, -0.1), "margin");
    // fixed-size input works too
    const Eigen::Matrix2d F = A;
    CHECK(dd::is_hurwitz(F));
  }
  // Routh-Hurwitz agrees with the roots
  {
    CHECK(dd::is_hurwitz_polynomial(Eigen::Vector4d(1, 6, 11, 6)));
    CHECK(dd::is_hurwitz_polynomial(Eigen::Vector4d(1, 33.609521958715995, 614.61404210362389,
                                                    6532.5814938489193)));  // MAGLEV LQR loop
    CHECK(!dd::is_hurwitz_polynomial(
        Eigen::Vector4d(1, 33.80952380952385, -489.87714285714503, 6794.4371428571585)));
    // s^3 + s^2 + 2 s + 8: a1 a2 = 2 < a3 = 8 -> unstable (roots 0.5 +- 1.94i, -2)
    CHECK(!dd::is_hurwitz_polynomial(Eigen::Vector4d(1, 1, 2, 8)));
    // s^3 + s^2 + 2 s + 2 = (s+1)(s^2+2): roots on the axis -> not Hurwitz
    CHECK(!dd::is_hurwitz_polynomial(Eigen::Vector4d(1, 1, 2, 2)));
    // (s+1)^5
    Eigen::VectorXd p5(6);
    p5 << 1, 5, 10, 10, 5, 1;
    CHECK(dd::is_hurwitz_polynomial(p5));
    // s^4 + 2 s^3 + 3 s^2 + 4 s + 5: Routh column 1, 2, 1, -6, 5 -> unstable
    CHECK(!dd::is_hurwitz_polynomial(Eigen::VectorXd((Eigen::VectorXd(5) << 1, 2, 3, 4, 5).finished())));
    CHECK(!dd::is_hurwitz_polynomial(Eigen::Vector3d(1, -1, 2)));
    CHECK(dd::is_hurwitz_polynomial(Eigen::Vector2d(2, 3)));
    CHECK_THROWS_NAMING(dd::is_hurwitz_polynomial(Eigen::Vector2d(0, 3)), "c");
  }
  return dobc_test::report("test_design_hurwitz");
}
