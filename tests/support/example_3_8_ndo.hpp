#pragma once
// The NDO design functions of example (3.8) for every scalar (double, float, the AutoDiff
// scalar of l(x) = dp/dx): the model f, g1, g2 is dobc::plants::Example3_8's (scalar-generic
// since 2026-12-25), p(x) = λ x2 is the observer's design (Chapter 3, λ a parameter of the test).
#include <type_traits>

#include <Eigen/Core>

#include "dobc/plants/example_3_8.hpp"

namespace dobc_test {
namespace ex38 {

template <class X>
using ScalarOf = typename std::decay_t<X>::Scalar;
template <class S>
using RealOf = typename Eigen::NumTraits<S>::Real;

struct F38 {
  template <class X>
  auto operator()(const X& x) const { return dobc::plants::Example3_8::f(x); }
};
struct G138 {
  template <class X>
  auto operator()(const X& x) const { return dobc::plants::Example3_8::g1(x); }
};
struct G238 {
  template <class X>
  auto operator()(const X& x) const { return dobc::plants::Example3_8::g2(x); }
};
// p = λ x2, in the scalar of x (AutoDiff: λ in its Real)
struct P38 {
  double lambda;
  template <class X>
  Eigen::Matrix<ScalarOf<X>, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<ScalarOf<X>, 1, 1> r;
    r(0) = x(1) * static_cast<RealOf<ScalarOf<X>>>(lambda);
    return r;
  }
};

}  // namespace ex38
}  // namespace dobc_test
