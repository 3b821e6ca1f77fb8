// dobc::design::place and place_observer on the cases of SciPy's own test suite
// (scipy/signal/tests/test_ltisys.py::TestPlacePoles), data in tests/data/design_place.txt
// written by scripts/design_scipy_cases.py from the installed python3-scipy.
//
// Grading: digits = -log10(max_i |lambda_i - p_i| / (1 + |p_i|)), lambda the eigenvalues of
// A - B K computed in long double (Eigen's EigenSolver on x87 extended precision) from the
// double K, matched greedily to the requested poles p. SciPy's test requires closeness to 1e-8
// (rtol = atol = 1e-8): 8 digits. Each case asserts 8 digits and at least SciPy's own digits
// (computed by the script with mpmath); the dual observer problem
// (A^T, B^T) -> place_observer asserts the same; the ill-posed ones assert the named error.
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/design/place.hpp"
#include "support/check.hpp"
#include "support/scipy_cases.hpp"

namespace {
using Eigen::MatrixXd;
using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

double pole_digits(const MatrixXd& Acl, const Eigen::VectorXcd& p) {
  Eigen::EigenSolver<LMat> es(LMat(Acl.cast<long double>()), false);
  const Eigen::VectorXcd ev = es.eigenvalues().cast<std::complex<double>>();
  const double e = dobc_test::worst_pole_error(ev, p);
  return e > 0.0 ? -std::log10(e) : 99.0;
}
}  // namespace

int main() {
  namespace dd = dobc::design;
  const auto cases = dobc_test::read_scipy_cases("design_place.txt");
  CHECK(cases.size() == 17);
  std::printf("%-24s %3s %3s %8s %8s %9s %9s\n", "case", "n", "m", "scipy", "dobc", "observer",
              "|K|_F");
  for (const auto& c : cases) {
    const MatrixXd& A = c.mat.at("A");
    const MatrixXd& B = c.mat.at("B");
    CHECK(A.rows() == c.n && B.cols() == c.m && c.poles.size() == c.n);
    if (c.expect == "not_controllable") {
      CHECK_THROWS_NAMING(dd::place(A, B, c.poles), "(A, B): not controllable");
      CHECK_THROWS_NAMING(dd::place_observer(MatrixXd(A.transpose()), MatrixXd(B.transpose()), c.poles),
                          "(A, C): not observable");
      std::printf("%-24s %3d %3d %8s %8s\n", c.name.c_str(), c.n, c.m, "error", "error");
      continue;
    }
    if (c.expect == "repeated_pole") {
      CHECK_THROWS_NAMING(dd::place(A, B, c.poles), "poles: the pole");
      CHECK_THROWS_NAMING(dd::place(A, B, c.poles), "more than rank(B) = 2");
      std::printf("%-24s %3d %3d %8s %8s\n", c.name.c_str(), c.n, c.m, "error", "error");
      continue;
    }
    MatrixXd K, L;
    try {
      K = dd::place(A, B, c.poles);
      L = dd::place_observer(MatrixXd(A.transpose()), MatrixXd(B.transpose()), c.poles);
    } catch (const std::exception& e) {
      std::printf("%-24s refused: %s\n", c.name.c_str(), e.what());
      CHECK(false);
      continue;
    }
    CHECK(K.rows() == c.m && K.cols() == c.n);
    CHECK(L.rows() == c.n && L.cols() == c.m);
    const double dig = pole_digits(MatrixXd(A - B * K), c.poles);
    const double dob = pole_digits(MatrixXd(A.transpose() - L * B.transpose()), c.poles);
    std::printf("%-24s %3d %3d %8.2f %8.2f %9.2f %9.3g\n", c.name.c_str(), c.n, c.m,
                c.scipy_digits, dig, dob, K.norm());
    CHECK(dig >= c.min_decimal);
    CHECK(dob >= c.min_decimal);
    CHECK(dig >= c.scipy_digits);  // at least as accurate as SciPy on its own cases
    CHECK(dob >= c.scipy_digits);
  }
  return dobc_test::report("test_design_scipy_place");
}
