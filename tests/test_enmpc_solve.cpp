// dobc::detail::full_pivot_solve (controllers/enmpc.hpp), the m x m solve of the ENMPC law
// (14.44) with the singular test on the pivot ratio, against Eigen::FullPivLU:
//  - random well-conditioned 2x2, 3x3, 4x4 systems: the same solution to a few eps times the
//    condition number, a residual at rounding level;
//  - the same pivots: the singular decision flips exactly at Eigen's pivot ratio
//    min|U_ii| / max|U_ii| (tol 1e-12 above it: singular; below: solved);
//  - exactly singular (rank 3, zero thrust-like zero row), NaN entries and a zero matrix: false,
//    the output untouched; a diagonal system: the exact quotients.
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "dobc/controllers/enmpc.hpp"
#include "support/check.hpp"

namespace {
constexpr double eps = std::numeric_limits<double>::epsilon();

template <int M>
void random_systems(std::mt19937& gen, int count) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  using Mat = Eigen::Matrix<double, M, M>;
  using Vec = Eigen::Matrix<double, M, 1>;
  int agree = 0, residual_ok = 0, ratio_ok = 0;
  for (int n = 0; n < count; ++n) {
    Mat A;
    Vec b;
    for (int j = 0; j < M; ++j) {
      b(j) = uni(gen);
      for (int i = 0; i < M; ++i) A(i, j) = uni(gen);
    }
    const Eigen::JacobiSVD<Mat> svd(A);
    const double cond = svd.singularValues()(0) / svd.singularValues()(M - 1);
    if (!(cond < 1e6)) continue;
    const Eigen::FullPivLU<Mat> lu(A);
    const Vec xe = lu.solve(b);
    Vec x = Vec::Zero();
    if (!dobc::detail::full_pivot_solve<M>(A, b, 1e-14, x)) continue;  // counted below as a miss
    if ((x - xe).norm() <= 32.0 * eps * cond * xe.norm()) ++agree;
    if ((A * x - b).norm() <= 16.0 * eps * A.norm() * x.norm() + 16.0 * eps * b.norm()) ++residual_ok;
    // Eigen's pivot ratio: the decision changes there (the same pivots, the same U diagonal)
    double pmax = std::abs(lu.matrixLU()(0, 0)), pmin = pmax;
    for (int i = 1; i < M; ++i) pmin = std::min(pmin, std::abs(lu.matrixLU()(i, i)));
    const double ratio = pmin / pmax;
    Vec y = Vec::Constant(7.0);
    const bool below = dobc::detail::full_pivot_solve<M>(A, b, ratio * (1.0 - 1e-12), y);
    const bool above = dobc::detail::full_pivot_solve<M>(A, b, ratio * (1.0 + 1e-12), y);
    if (below && !above && y == x) ++ratio_ok;
  }
  CHECK(agree == count);
  CHECK(residual_ok == count);
  CHECK(ratio_ok == count);
}
}  // namespace

int main() {
  std::mt19937 gen(20261224);
  random_systems<2>(gen, 200);
  random_systems<3>(gen, 200);
  random_systems<4>(gen, 200);

  using M4 = Eigen::Matrix4d;
  using V4 = Eigen::Vector4d;
  const V4 b(1.0, -2.0, 3.0, 0.5);
  {  // exactly singular: row 3 = row 0 + row 1 (small integers: the elimination is exact)
    M4 A;
    A << 1, 2, 0, 1,  //
        0, 1, 3, 2,   //
        2, 0, 1, 1,   //
        1, 3, 3, 3;
    V4 x = V4::Constant(42.0);
    CHECK(!dobc::detail::full_pivot_solve<4>(A, b, 1e-9, x));
    CHECK(x == V4::Constant(42.0));
    CHECK(Eigen::FullPivLU<M4>(A).rank() == 3);
  }
  {  // a zero row (A(x, d) with zero thrust loses a row), a zero matrix, a NaN
    M4 A = M4::Identity();
    A.row(2).setZero();
    V4 x = V4::Constant(42.0);
    CHECK(!dobc::detail::full_pivot_solve<4>(A, b, 1e-9, x));
    CHECK(!dobc::detail::full_pivot_solve<4>(M4::Zero(), b, 1e-9, x));
    M4 N = M4::Identity();
    N(1, 3) = std::numeric_limits<double>::quiet_NaN();
    CHECK(!dobc::detail::full_pivot_solve<4>(N, b, 1e-9, x));
    CHECK(x == V4::Constant(42.0));
  }
  {  // diagonal: exact quotients; the pivot ratio 1e-10 against tol 1e-9 / 1e-11
    M4 A = M4::Zero();
    A.diagonal() << 4.0, -2.0, 0.5, 1e-10;
    V4 x = V4::Zero();
    CHECK(!dobc::detail::full_pivot_solve<4>(A, b, 1e-9, x));
    CHECK(dobc::detail::full_pivot_solve<4>(A, b, 1e-11, x));
    CHECK(x(0) == 1.0 / 4.0 && x(1) == -2.0 / -2.0 && x(2) == 3.0 / 0.5 && x(3) == 0.5 / 1e-10);
  }
  {  // a permutation matrix: every pivot exchanges rows and columns; the exact solution
    M4 P = M4::Zero();
    P(0, 2) = 1.0;
    P(1, 0) = 1.0;
    P(2, 3) = 1.0;
    P(3, 1) = 1.0;
    V4 x = V4::Zero();
    CHECK(dobc::detail::full_pivot_solve<4>(P, b, 1e-9, x));
    CHECK((P * x - b).cwiseAbs().maxCoeff() == 0.0);
  }
  return dobc_test::report("test_enmpc_solve");
}
