// detail::small_product (core/entries.hpp): out = M v and out += M v written out entry by entry
// in the order of Eigen's own product, so that the observers' sampled steps (detail::matvec:
// LinearDo, LinearEso, FrequencyDob, Geso) keep the bits of Eigen's product while being always
// inlined (GCC called Eigen's product out of line in a large translation unit: bench_loop's
// MAGLEV update, docs/benchmarks.md). Every shape 1..8 x 1..4 in double and float, assigned and
// accumulated, 2000 random cases over six decades: the result must be Eigen's, every bit
// (memcmp). A shape whose order is not reproduced falls back to Eigen's product (the same
// bits trivially); the shapes of the book's observers must not fall back on this host's default
// flags (SSE2, no FMA), or the change would have bought nothing.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include <Eigen/Core>

#include "dobc/core/entries.hpp"
#include "support/check.hpp"

namespace {

template <class S, int R, int C, bool Acc>
long mismatches(std::mt19937& g) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  long bad = 0;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Matrix<S, R, C> M;
    Eigen::Matrix<S, C, 1> v;
    Eigen::Matrix<S, R, 1> o;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) M(i, j) = static_cast<S>(u(g) * std::pow(10.0, 3.0 * u(g)));
    for (int j = 0; j < C; ++j) v(j) = static_cast<S>(u(g) * std::pow(10.0, 3.0 * u(g)));
    for (int i = 0; i < R; ++i) o(i) = static_cast<S>(100.0 * u(g));
    Eigen::Matrix<S, R, 1> eigen = o, written = o;
    if (Acc) eigen.noalias() += M * v;
    else eigen.noalias() = M * v;
    dobc::detail::small_product<Acc>(written, M, v);
    if (std::memcmp(eigen.data(), written.data(), sizeof(S) * R) != 0) ++bad;
  }
  if (bad != 0)
    std::printf("  %s %dx%d %s: %ld of 2000 differ from Eigen's product\n",
                sizeof(S) == 8 ? "double" : "float", R, C, Acc ? "+=" : "=", bad);
  return bad;
}
template <class S, int R, int... Cs>
long row_shapes(std::mt19937& g) {
  return ((mismatches<S, R, Cs, true>(g) + mismatches<S, R, Cs, false>(g)) + ...);
}
template <class S, int... Rs>
long all_shapes(std::mt19937& g) {
  return (row_shapes<S, Rs, 1, 2, 3, 4>(g) + ...);
}
template <class S, int R, int C>
constexpr int packet_rows() {
  return dobc::detail::SmallProductOrder<Eigen::Matrix<S, R, 1>, Eigen::Matrix<S, R, C>,
                                         Eigen::Matrix<S, C, 1>>::packet_rows();
}

}  // namespace

int main() {
  std::mt19937 g(20261225);
  CHECK(all_shapes<double, 1, 2, 3, 4, 5, 6, 7, 8>(g) == 0);
  CHECK(all_shapes<float, 1, 2, 3, 4, 5, 6, 7, 8>(g) == 0);
  // non-finite entries: the same NaN / Inf pattern
  {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    Eigen::Vector3d v(1.0, std::numeric_limits<double>::infinity(), 2.0), a(0.5, 0.5, 0.5), b = a;
    M(2, 1) = 0.0;  // 0 * Inf
    a.noalias() += M * v;
    dobc::detail::small_product<true>(b, M, v);
    CHECK(std::memcmp(a.data(), b.data(), sizeof a) == 0);
  }
  // the shapes of the observers are written out (not Eigen's product) where that is possible
  if constexpr (dobc::detail::small_product_written_out) {
    CHECK(packet_rows<double, 3, 3>() >= 0);  // the MAGLEV DO (12.19): Phi, Gam_x0, Lam_x, L
    CHECK(packet_rows<double, 3, 1>() >= 0);  // its Gam_u
    CHECK(packet_rows<double, 1, 1>() >= 0);  // the Chapter 1 DO
    CHECK(packet_rows<double, 2, 2>() >= 0);
    CHECK(packet_rows<float, 3, 3>() >= 0);
  } else {
    std::printf("  (a target with FMA: Eigen's product is used, nothing written out)\n");
  }
  // the fallback: an 8 x 5 (more than 4 columns) is Eigen's product
  CHECK((dobc::detail::SmallProductOrder<Eigen::Matrix<double, 8, 1>, Eigen::Matrix<double, 8, 5>,
                                         Eigen::Matrix<double, 5, 1>>::packet_rows() == -1));
  return dobc_test::report("test_small_product");
}
