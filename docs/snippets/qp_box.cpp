// A two-move QP of the kind DMC solves at each sample: min ½ xᵀHx + gᵀx with |x_i| <= 1 (move
// bounds) and x1 + x2 <= 1.5 (a cumulative limit), solved by dobc::DenseQp (dual active set).
// Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/mpc/qp.hpp>

int main() {
  Eigen::Matrix2d H;
  H << 2.0, 0.5, 0.5, 1.0;
  Eigen::Matrix<double, 5, 2> C;
  C << dobc::box_rows(2), Eigen::RowVector2d(1.0, 1.0);  // [I; -I; 1 1]
  Eigen::Matrix<double, 5, 1> d;
  d << 1.0, 1.0, 1.0, 1.0, 1.5;
  dobc::DenseQp<2, 5> qp(H, C);  // factorises H, forms H^-1 C^T once; solve() never allocates

  const Eigen::Vector2d g(-4.0, -3.0);  // unconstrained minimum -H^-1 g = (10/7, 16/7)
  const dobc::QpStatus s = qp.solve(g, d);
  const Eigen::Vector2d x = qp.solution();
  std::printf("%s after %d active-set changes: x = (%.6f, %.6f), active constraints %ld\n",
              dobc::to_string(s), qp.iterations(), x(0), x(1), static_cast<long>(qp.active_count()));
  // only x1 + x2 <= 1.5 is active: the H^-1-projection of (10/7, 16/7) on x1 + x2 = 1.5 is
  // (7/8, 5/8), inside the bounds
  return s == dobc::QpStatus::optimal && std::abs(x(0) - 0.875) < 1e-12 &&
                 std::abs(x(1) - 0.625) < 1e-12
             ? 0
             : 1;
}
