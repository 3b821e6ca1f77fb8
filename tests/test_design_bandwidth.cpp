// Bandwidth (binomial) gains (dobc/design/bandwidth.hpp): coefficients of (s + omega)^n,
// the ESO gains beta_i = C(n, i) omega^i (n = 3, omega = 10: 30, 300, 1000), and that the
// observer error matrix of a chain of integrators then has all poles at -omega.
#include <climits>
#include <cmath>

#include <Eigen/Core>

#include "dobc/design/bandwidth.hpp"
#include "dobc/design/hurwitz.hpp"
#include "support/check.hpp"

int main() {
  namespace dd = dobc::design;
  // n = 3, omega = 10
  {
    const Eigen::VectorXd b = dd::bandwidth_gains(3, 10.0);
    CHECK(b.size() == 3);
    CHECK_NEAR(b(0), 30.0, 0.0);
    CHECK_NEAR(b(1), 300.0, 0.0);
    CHECK_NEAR(b(2), 1000.0, 0.0);
    const Eigen::Vector3d f = dd::bandwidth_gains<3>(10.0);
    CHECK(f == Eigen::Vector3d(30.0, 300.0, 1000.0));
  }
  // (s + 2)^4 = s^4 + 8 s^3 + 24 s^2 + 32 s + 16
  {
    const Eigen::VectorXd c = dd::binomial_polynomial(4, 2.0);
    CHECK(c.size() == 5);
    CHECK(c(0) == 1.0 && c(1) == 8.0 && c(2) == 24.0 && c(3) == 32.0 && c(4) == 16.0);
    CHECK_NEAR(dd::binomial(10, 3), 120.0, 0.0);
    CHECK_NEAR(dd::binomial(20, 10), 184756.0, 0.0);
    CHECK_NEAR(dd::binomial(5, 6), 0.0, 0.0);
  }
  // ESO of order n: error matrix A - L C with A the n-chain shift, C = e1': characteristic
  // polynomial s^n + beta_1 s^(n-1) + ... = (s + omega)^n; its roots all at -omega
  for (int n = 1; n <= 5; ++n) {
    const double w = 3.5;
    const Eigen::VectorXd L = dd::bandwidth_gains(n, w);
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n);
    if (n > 1) E.topRightCorner(n - 1, n - 1).setIdentity();
    E.col(0) -= L;
    const Eigen::VectorXd cp = dd::characteristic_polynomial(E);
    const Eigen::VectorXd want = dd::binomial_polynomial(n, w);
    for (int k = 0; k <= n; ++k) CHECK_NEAR(cp(k), want(k), 1e-9 * (1.0 + want(k)));
    // evaluating (s + w)^n at s = -w + 1 gives 1 (independent of the expansion)
    double v = 0.0;
    for (int k = 0; k <= n; ++k) v = v * (1.0 - w) + want(k);
    CHECK_NEAR(v, 1.0, 1e-10);
  }
  CHECK_THROWS_NAMING(dd::bandwidth_gains(0, 1.0), "n");
  CHECK_THROWS_NAMING(dd::bandwidth_gains(3, -1.0), "omega");
  CHECK_THROWS_NAMING(dd::bandwidth_gains(3, std::nan("")), "omega");
  CHECK_THROWS_NAMING(dd::bandwidth_gains<2>(0.0), "omega");
  CHECK_THROWS_NAMING(dd::binomial_polynomial(-1, 1.0), "n");
  // integer edges: bandwidth_gains(2000) returned Inf, huge n overflowed n + 1
  CHECK_THROWS_NAMING(dobc::design::bandwidth_gains(2000, 1.0), "n");
  CHECK_THROWS_NAMING(dobc::design::bandwidth_gains(INT_MAX, 1.0), "n");
  CHECK_THROWS_NAMING(dobc::design::bandwidth_gains(100, 1e10), "omega");
  CHECK_THROWS_NAMING(dobc::design::bandwidth_gains<3>(1e200), "omega");
  return dobc_test::report("test_design_bandwidth");
}
