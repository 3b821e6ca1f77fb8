// dobc::design::care on the cases of SciPy's own test suite
// (scipy/linalg/tests/test_solvers.py::test_solve_continuous_are: the CAREX collection of
// Benner, Laub and Mehrmann), data in tests/data/design_carex.txt written by
// scripts/design_scipy_cases.py from the installed python3-scipy.
//
// Grading (SciPy's own rule, assert_array_almost_equal(res, 0, decimal=min_decimal)):
//   digits = log10(1.5 / max|P A + A^T P - P B R^-1 B^T P + Q|),
// the residual of the double P evaluated in long double (x87 extended, 64-bit mantissa), so that
// the evaluation itself does not cap the digits. Each graded case asserts digits > SciPy's
// min_decimal, a Hurwitz closed loop and the closed-loop poles against SciPy's (rel 1e-6); the
// ill-posed one (carex11) asserts the named refusal; carex20 (SciPy's known failure, not graded)
// asserts the "margin below the documented bound" refusal (about 4 s of the run, Release).
// docs/design-toolkit.md has the table.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/design/care.hpp"
#include "support/check.hpp"
#include "support/scipy_cases.hpp"

namespace {
using Eigen::MatrixXd;
using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

double residual_digits(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                       const MatrixXd& P) {
  const LMat a = A.cast<long double>(), b = B.cast<long double>(), q = Q.cast<long double>(),
             r = R.cast<long double>(), p = P.cast<long double>();
  const LMat pb = p * b;
  const LMat y = r.ldlt().solve(LMat(pb.transpose()));
  const LMat res = p * a + a.transpose() * p + q - pb * y;
  const double mx = static_cast<double>(res.cwiseAbs().maxCoeff());
  return mx > 0.0 ? std::log10(1.5 / mx) : 99.0;
}
}  // namespace

int main() {
  namespace dd = dobc::design;
  const auto cases = dobc_test::read_scipy_cases("design_carex.txt");
  CHECK(cases.size() == 16);
  std::printf("%-8s %4s %4s %8s %8s %8s %9s\n", "case", "n", "m", "required", "scipy", "dobc",
              "time[s]");
  for (const auto& c : cases) {
    const MatrixXd& A = c.mat.at("A");
    const MatrixXd& B = c.mat.at("B");
    const MatrixXd& Q = c.mat.at("Q");
    const MatrixXd& R = c.mat.at("R");
    CHECK(A.rows() == c.n && B.cols() == c.m);
    const auto t0 = std::chrono::steady_clock::now();
    if (c.expect == "no_stabilising_solution") {
      // carex11: Hamiltonian polynomial exactly (s^2 + 1)^2, Q indefinite
      CHECK_THROWS_NAMING(dd::care(A, B, Q, R), "(A, B, Q, R): no stabilising solution");
      std::printf("%-8s %4d %4d %8d %8.2f %8s\n", c.name.c_str(), c.n, c.m, c.min_decimal,
                  c.scipy_digits, "refused");
      continue;
    }
    MatrixXd P;
    try {
      P = dd::care(A, B, Q, R);
    } catch (const std::exception& e) {
      std::printf("%-8s refused: %s\n", c.name.c_str(), e.what());
      // only an ungraded case may be refused: carex20 (421 x 211, A Hurwitz, Q >= 0; SciPy's
      // known failure, its X has -4.6 digits), with the true cause: the solution exists, its
      // margin is below the documented bound
      CHECK(c.min_decimal < 0);
      CHECK(std::string(e.what()).rfind(
                "dobc: (A, B, Q, R): closed-loop margin below the documented bound: a stabilising "
                "solution exists", 0) == 0);
      continue;
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double dig = residual_digits(A, B, Q, R, P);
    std::printf("%-8s %4d %4d %8d %8.2f %8.2f %9.3f\n", c.name.c_str(), c.n, c.m, c.min_decimal,
                c.scipy_digits, dig, secs);
    if (c.min_decimal >= 0) {
      CHECK(dig > c.min_decimal);
    }
    CHECK((P - P.transpose()).cwiseAbs().maxCoeff() == 0.0);
    const MatrixXd K = R.ldlt().solve(MatrixXd(B.transpose() * P));
    Eigen::EigenSolver<MatrixXd> es(MatrixXd(A - B * K), false);
    const Eigen::VectorXcd cl = es.eigenvalues();
    CHECK(cl.real().maxCoeff() < 0.0);
    if (c.poles.size() == c.n && c.min_decimal >= 0) {
      const double err = dobc_test::worst_pole_error(cl, c.poles);
      if (!(err < 1e-6)) std::printf("   closed-loop poles differ from SciPy's by %g\n", err);
      CHECK(err < 1e-6);
    }
  }
  return dobc_test::report("test_design_scipy_care");
}
