// dobc::lie_derivative (core/lie.hpp) against Lie derivatives derived by hand, orders 0-3,
// plain L_f^k h and mixed L_g L_f^k h (matrix fields) and L_p L_f^k h (a single field), at
// several points, to 1e-12 (relative to the size of the value). Nested AutoDiff allocates
// nothing (fixed sizes).
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/lie.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

void near12(const char* file, int line, const char* what, double got, double want) {
  dobc_test::check_near(file, line, what, got, want, 1e-12 * std::max(1.0, std::abs(want)));
}
#define NEAR12(a, b) near12(__FILE__, __LINE__, #a, (a), (b))

// ---- system 1: example (3.8), f = [x2, x1 x2], g = [0, 1 + sin^2 x1], h = x1 ----------------
struct F1 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    return Eigen::Matrix<typename X::Scalar, 2, 1>(x(1), x(0) * x(1));
  }
};
struct G1 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    using std::sin;
    using S = typename X::Scalar;
    const S s = sin(x(0));
    return Eigen::Matrix<S, 2, 1>(S(0.0), 1.0 + s * s);
  }
};
struct H1 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    return Eigen::Matrix<typename X::Scalar, 1, 1>(x(0));
  }
};

// ---- system 2: three states, two outputs, two inputs, a single disturbance field -----------
// f = [sin x2, x3^2, -x1 + e^{x2}], h = [x1, x2 x3],
// g = [[0, 1], [x1, 0], [1, cos x1]], p = [x3, 1, 0]
struct F2 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 3, 1> operator()(const X& x) const {
    using std::exp;
    using std::sin;
    return Eigen::Matrix<typename X::Scalar, 3, 1>(sin(x(1)), x(2) * x(2), -x(0) + exp(x(1)));
  }
};
struct G2 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 3, 2> operator()(const X& x) const {
    using std::cos;
    Eigen::Matrix<typename X::Scalar, 3, 2> g;
    g << 0.0, 1.0, x(0), 0.0, 1.0, cos(x(0));
    return g;
  }
};
struct P2 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 3, 1> operator()(const X& x) const {
    using S = typename X::Scalar;
    return Eigen::Matrix<S, 3, 1>(x(2), S(1.0), S(0.0));
  }
};
struct H2 {
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    return Eigen::Matrix<typename X::Scalar, 2, 1>(x(0), x(1) * x(2));
  }
};

void system1(const V2& x) {
  const double x1 = x(0), x2 = x(1), s = std::sin(x1);
  NEAR12(dobc::lie_derivative<0>(F1{}, H1{}, x)(0), x1);
  NEAR12(dobc::lie_derivative<1>(F1{}, H1{}, x)(0), x2);
  NEAR12(dobc::lie_derivative<2>(F1{}, H1{}, x)(0), x1 * x2);
  // L_f^3 h = d(x1 x2)/dx . f = x2 * x2 + x1 * x1 x2
  NEAR12(dobc::lie_derivative<3>(F1{}, H1{}, x)(0), x2 * x2 + x1 * x1 * x2);
  NEAR12(dobc::lie_derivative<0>(G1{}, F1{}, H1{}, x)(0, 0), 0.0);
  NEAR12(dobc::lie_derivative<1>(G1{}, F1{}, H1{}, x)(0, 0), 1.0 + s * s);
  // L_g L_f^2 h = [x2, x1] . [0, 1 + sin^2 x1] = x1 (1 + sin^2 x1)
  NEAR12(dobc::lie_derivative<2>(G1{}, F1{}, H1{}, x)(0, 0), x1 * (1.0 + s * s));
}

void system2(const V3& x) {
  const double x1 = x(0), x2 = x(1), x3 = x(2);
  const double e = std::exp(x2), c2 = std::cos(x2), s2 = std::sin(x2), c1 = std::cos(x1);
  const auto L0 = dobc::lie_derivative<0>(F2{}, H2{}, x);
  const auto L1 = dobc::lie_derivative<1>(F2{}, H2{}, x);
  const auto L2 = dobc::lie_derivative<2>(F2{}, H2{}, x);
  const auto L3 = dobc::lie_derivative<3>(F2{}, H2{}, x);
  static_assert(decltype(L3)::RowsAtCompileTime == 2, "two outputs");
  NEAR12(L0(1), x2 * x3);
  // h1 = x1
  NEAR12(L1(0), s2);
  NEAR12(L2(0), c2 * x3 * x3);
  NEAR12(L3(0), -s2 * std::pow(x3, 4) + 2.0 * x3 * c2 * (e - x1));
  // h2 = x2 x3: L_f h2 = x3^3 + x2 (e^{x2} - x1)
  NEAR12(L1(1), x3 * x3 * x3 + x2 * (e - x1));
  // grad(L_f h2) = [-x2, e(1 + x2) - x1, 3 x3^2]
  NEAR12(L2(1), -x2 * s2 + (e * (1.0 + x2) - x1) * x3 * x3 + 3.0 * x3 * x3 * (e - x1));
  // mixed, matrix field g (3 x 2)
  const auto Lg0 = dobc::lie_derivative<0>(G2{}, F2{}, H2{}, x);
  const auto Lg1 = dobc::lie_derivative<1>(G2{}, F2{}, H2{}, x);
  const auto Lg2 = dobc::lie_derivative<2>(G2{}, F2{}, H2{}, x);
  static_assert(decltype(Lg2)::RowsAtCompileTime == 2 && decltype(Lg2)::ColsAtCompileTime == 2,
                "L_g L_f^k h is Ny x Nu");
  NEAR12(Lg0(0, 0), 0.0);
  NEAR12(Lg0(0, 1), 1.0);
  NEAR12(Lg0(1, 0), x3 * x1 + x2);                    // grad h2 = [0, x3, x2]
  NEAR12(Lg0(1, 1), x2 * c1);
  NEAR12(Lg1(0, 0), x1 * c2);                         // grad(sin x2) = [0, cos x2, 0]
  NEAR12(Lg1(0, 1), 0.0);
  NEAR12(Lg1(1, 0), x1 * (e * (1.0 + x2) - x1) + 3.0 * x3 * x3);
  NEAR12(Lg1(1, 1), -x2 + 3.0 * x3 * x3 * c1);
  // grad(cos x2 x3^2) = [0, -sin x2 x3^2, 2 x3 cos x2]
  NEAR12(Lg2(0, 0), -s2 * x3 * x3 * x1 + 2.0 * x3 * c2);
  NEAR12(Lg2(0, 1), 2.0 * x3 * c2 * c1);
  // a single field p = [x3, 1, 0]
  const auto Lp0 = dobc::lie_derivative<0>(P2{}, F2{}, H2{}, x);
  const auto Lp1 = dobc::lie_derivative<1>(P2{}, F2{}, H2{}, x);
  static_assert(decltype(Lp1)::ColsAtCompileTime == 1, "a single field gives a column");
  NEAR12(Lp0(0), x3);
  NEAR12(Lp0(1), x3);
  NEAR12(Lp1(0), c2);
  NEAR12(Lp1(1), -x2 * x3 + e * (1.0 + x2) - x1);
  // the Jacobian helper on its own
  const auto J = dobc::lie::jacobian(H2{}, x);
  NEAR12(J(1, 1), x3);
  NEAR12(J(1, 2), x2);
  NEAR12(J(0, 1), 0.0);
}

}  // namespace

int main() {
  for (const V2& x : {V2(0.0, 0.0), V2(0.7, -1.3), V2(-2.1, 0.4), V2(3.0, 2.5)}) system1(x);
  for (const V3& x : {V3(0.0, 0.0, 0.0), V3(0.3, -0.8, 1.7), V3(-1.2, 0.5, -0.6), V3(2.0, 1.1, 0.9)})
    system2(x);
  {
    const V3 x(0.3, -0.8, 1.7);
    dobc_test::AllocGuard g;
    const auto L3 = dobc::lie_derivative<3>(F2{}, H2{}, x);
    const auto Lg2 = dobc::lie_derivative<2>(G2{}, F2{}, H2{}, x);
    CHECK(g.count() == 0);
    CHECK(std::isfinite(L3(0) + Lg2(1, 1)));
  }
  return dobc_test::report("test_lie_derivative");
}
