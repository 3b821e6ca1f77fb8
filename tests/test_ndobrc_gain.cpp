// The compensation gain β of (7.19) (controllers/ndobrc.hpp, ndobrc_gain), checked bit for bit
// against the general form it replaces for one input: β = −(h̄ M⁻¹ g1)⁻¹ h̄ M⁻¹ g2 with both
// inverses through Eigen's PartialPivLU and its rcond() floor (the reference below, the code of
// ndobrc_gain before its one-input path). Random matrices over 40 decades, the shapes of the
// missile (Nx = 3, Nd = 3), of a one-disturbance plant (Nx = 2, Nd = 1) and of a two-input plant
// (the general path), plus the singular and non-finite cases: the same β (every bit, a NaN
// pattern included), the same verdict. Then the written-out 2x2 / 3x3 decomposition that
// ndobrc_gain uses (dobc::detail::SmallPartialPivLu) against Eigen's PartialPivLU directly:
// rcond() and solve() with one and three right-hand columns, random and small-integer
// (ties, zero pivots, singular) matrices and the non-finite cases.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/ndobrc.hpp"
#include "support/check.hpp"

namespace {
template <class FB, class G1, class G2, class HB, class AB, class B>
bool reference_gain(const FB& fbar, const G1& g1, const G2& g2, const HB& hbar, const AB& abar,
                    B& beta) {
  constexpr int Nx = FB::RowsAtCompileTime, Nu = G1::ColsAtCompileTime,
                Nd = G2::ColsAtCompileTime, Ny = HB::RowsAtCompileTime;
  using Mx = Eigen::Matrix<double, Nx, Nx>;
  using Su = Eigen::Matrix<double, Nu, Nu>;
  const Mx M = fbar + g1 * abar;
  const Eigen::PartialPivLU<Mx> lu(M);
  if (!(lu.rcond() > dobc::kNdobrcRcondFloor)) {
    beta.setZero();
    return false;
  }
  const Eigen::Matrix<double, Nx, Nu> mg1 = lu.solve(g1);
  const Eigen::Matrix<double, Nx, Nd> mg2 = lu.solve(g2);
  const Su S = hbar * mg1;
  const Eigen::PartialPivLU<Su> ls(S);
  if (!(ls.rcond() > dobc::kNdobrcRcondFloor)) {
    beta.setZero();
    return false;
  }
  beta = -ls.solve(Eigen::Matrix<double, Ny, Nd>(hbar * mg2));
  if (!beta.allFinite()) {
    beta.setZero();
    return false;
  }
  return true;
}

std::mt19937_64 rng(7019);
double draw(int decades) {
  std::uniform_real_distribution<double> m(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-decades, decades);
  return m(rng) * std::pow(10.0, e(rng));
}
template <class M>
M random_matrix(int decades) {
  M a;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) a(i, j) = draw(decades);
  return a;
}

// The written-out decomposition (detail::SmallPartialPivLu, N <= 3) against Eigen's
// PartialPivLU: the same rcond() and the same solve() for a vector and a matrix right-hand side,
// every bit (two NaNs count as equal: the operations are the same, a NaN's payload is not
// compared)
int lu_differ = 0, lu_cases = 0, lu_singular = 0;
bool same_value(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof(double)) == 0;
}
template <int N, int C>
bool same_solution(const Eigen::Matrix<double, N, C>& a, const Eigen::Matrix<double, N, C>& b) {
  for (int i = 0; i < N * C; ++i)
    if (!same_value(a.data()[i], b.data()[i])) return false;
  return true;
}
template <int N>
void compare_lu(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, 1>& b,
                const Eigen::Matrix<double, N, 3>& B) {
  const Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> e(A);
  const dobc::detail::SmallPartialPivLu<double, N> w(A);
  const double re = e.rcond(), rw = w.rcond();
  const Eigen::Matrix<double, N, 1> xe = e.solve(b), xw = w.solve(b);
  const Eigen::Matrix<double, N, 3> Xe = e.solve(B), Xw = w.solve(B);
  const bool same = same_value(re, rw) && same_solution(xe, xw) && same_solution(Xe, Xw);
  if (!same && ++lu_differ <= 5)
    std::printf("  LU differs (N = %d): rcond %.17g vs %.17g, x0 %.17g vs %.17g\n", N, re, rw, xe(0), xw(0));
  CHECK(same);
  ++lu_cases;
  if (!(re > dobc::kNdobrcRcondFloor)) ++lu_singular;
}
template <int N>
void lu_cases_random(int n, int decades) {
  for (int k = 0; k < n; ++k)
    compare_lu<N>(random_matrix<Eigen::Matrix<double, N, N>>(decades), random_matrix<Eigen::Matrix<double, N, 1>>(decades),
                  random_matrix<Eigen::Matrix<double, N, 3>>(decades));
}
// small integers: ties in the pivot search, exact zero pivots, singular matrices
template <int N>
void lu_cases_integer(int n) {
  std::uniform_int_distribution<int> e(-2, 2);
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, N, N> A;
    Eigen::Matrix<double, N, 1> b;
    Eigen::Matrix<double, N, 3> B;
    for (int i = 0; i < N * N; ++i) A.data()[i] = e(rng);
    for (int i = 0; i < N; ++i) b(i) = e(rng) + 0.5;
    for (int i = 0; i < N * 3; ++i) B.data()[i] = e(rng) - 0.25;
    compare_lu<N>(A, b, B);
  }
}

int differ = 0, cases_true = 0, cases_false = 0;
template <int Nx, int Nu, int Nd>
void compare(const Eigen::Matrix<double, Nx, Nx>& F, const Eigen::Matrix<double, Nx, Nu>& G1,
             const Eigen::Matrix<double, Nx, Nd>& G2, const Eigen::Matrix<double, Nu, Nx>& H,
             const Eigen::Matrix<double, Nu, Nx>& A) {
  Eigen::Matrix<double, Nu, Nd> b1, b2;
  b1.setConstant(3.0);
  b2.setConstant(-5.0);
  const bool ok1 = dobc::ndobrc_gain(F, G1, G2, H, A, b1);
  const bool ok2 = reference_gain(F, G1, G2, H, A, b2);
  const bool same = ok1 == ok2 && std::memcmp(b1.data(), b2.data(), sizeof(double) * Nu * Nd) == 0;
  if (!same && ++differ <= 5)
    std::printf("  differs (ok %d vs %d): beta(0,0) %.17g vs %.17g\n", ok1, ok2, b1(0, 0), b2(0, 0));
  CHECK(same);
  (ok2 ? cases_true : cases_false)++;
}

template <int Nx, int Nu, int Nd>
void random_cases(int n, int decades) {
  using MF = Eigen::Matrix<double, Nx, Nx>;
  using MG1 = Eigen::Matrix<double, Nx, Nu>;
  using MG2 = Eigen::Matrix<double, Nx, Nd>;
  using MH = Eigen::Matrix<double, Nu, Nx>;
  for (int k = 0; k < n; ++k)
    compare<Nx, Nu, Nd>(random_matrix<MF>(decades), random_matrix<MG1>(decades),
                        random_matrix<MG2>(decades), random_matrix<MH>(decades),
                        random_matrix<MH>(decades));
}
}  // namespace

int main() {
  random_cases<3, 1, 3>(20000, 20);  // the missile's shape
  random_cases<3, 1, 3>(2000, 1);
  random_cases<2, 1, 1>(20000, 20);
  random_cases<3, 2, 1>(2000, 3);  // two inputs: the general path

  using V3 = Eigen::Vector3d;
  using R3 = Eigen::RowVector3d;
  const Eigen::Matrix3d F = (Eigen::Matrix3d() << -1, 0.2, 0, 0.1, -2, 0.3, 0, 0.5, -3).finished();
  const V3 g1(0.0, 1.0, 0.5);
  const Eigen::Matrix3d g2 = Eigen::Matrix3d::Identity();
  const R3 h(1.0, 0.3, 0.0), a(-0.5, 0.1, 0.2);
  compare<3, 1, 3>(F, g1, g2, h, a);                      // regular
  compare<3, 1, 3>(F, g1, g2, R3::Zero(), a);             // h̄ = 0: s = 0
  compare<3, 1, 3>(F, g1, g2, -R3::Zero(), a);            // s = -0
  compare<3, 1, 3>(F, V3::Zero(), g2, h, a);              // g1 = 0: s = 0
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  compare<3, 1, 3>(F, g1, g2, R3(nan, 0.3, 0.0), a);      // s NaN
  compare<3, 1, 3>(F, g1, g2, R3(inf, 0.3, 0.0), a);      // s inf
  Eigen::Matrix3d g2n = g2;
  g2n(1, 2) = nan;
  compare<3, 1, 3>(F, g1, g2n, h, a);                     // a NaN in g2
  compare<3, 1, 3>(Eigen::Matrix3d::Zero(), V3::Zero(), g2, h, a);  // M = 0: singular
  compare<3, 1, 3>(F * 1e-300, g1 * 1e-300, g2, h * 1e300, a);      // extreme scales
  compare<2, 1, 1>(Eigen::Matrix2d::Identity(), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1),
                   Eigen::RowVector2d(0, 1), Eigen::RowVector2d::Zero());  // s = 0
  CHECK(differ == 0);
  std::printf("ndobrc_gain = the PartialPivLU form in every case: %d regular, %d singular or not "
              "finite\n", cases_true, cases_false);
  CHECK(cases_true > 1000 && cases_false > 5);

  lu_cases_random<3>(20000, 20);
  lu_cases_random<2>(10000, 20);
  lu_cases_integer<3>(20000);
  lu_cases_integer<2>(5000);
  {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    compare_lu<3>(A, Eigen::Vector3d(1, 2, 3), Eigen::Matrix<double, 3, 3>::Identity());  // zero: rcond 0
    A = F;
    A(1, 1) = nan;
    compare_lu<3>(A, Eigen::Vector3d(1, 2, 3), Eigen::Matrix<double, 3, 3>::Identity());
    A = F;
    A(2, 0) = inf;
    compare_lu<3>(A, Eigen::Vector3d(1, 2, 3), Eigen::Matrix<double, 3, 3>::Identity());
    compare_lu<3>(F * 1e-300, Eigen::Vector3d(1, 2, 3), Eigen::Matrix<double, 3, 3>::Identity());
  }
  CHECK(lu_differ == 0);
  std::printf("SmallPartialPivLu = Eigen's PartialPivLU (rcond and both solves, every bit) in %d cases, %d of "
              "them below the rcond floor\n", lu_cases, lu_singular);
  CHECK(lu_singular > 100);
  return dobc_test::report("test_ndobrc_gain");
}
