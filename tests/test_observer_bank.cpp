// ObserverBank (observers/bank.hpp) under the run-time contract (docs/design.md; issue 27):
//  - all or nothing: when one observer rejects the sample, the observers stepped before it are
//    restored, bit for bit (before: the first observer advanced and the bank said "rejected");
//  - the snapshot: the tuple of its observers' snapshots; save, step, restore bit for bit,
//    allocation-free;
//  - item 9: a Channels<I...> index out of range of a fixed-size vector does not compile
//    (tests/fail/observer_bank_channel_out_of_range.cpp); with run-time-sized loop vectors
//    step() returns rejected_size before reading anything (before: an out-of-bounds read, "ok"),
//    set_state() throws naming "y", and a selector never reads out of bounds (NaN);
//  - the bank of two scalar NDOs on x' = -x + u + d estimates both disturbances (analytic).
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "dobc/observers/bank.hpp"
#include "dobc/observers/ndo.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
// x' = -x + u + d, p = λ x: d̂' = -λ (d̂ - d) for x held at rest
auto f1 = [](const V1& x) { return V1(-x(0)); };
auto g1 = [](const V1&) { return V1(1.0); };
struct P {
  double lambda;
  template <class X>
  Eigen::Matrix<typename X::Scalar, 1, 1> operator()(const X& x) const {
    Eigen::Matrix<typename X::Scalar, 1, 1> r;
    r(0) = lambda * x(0);
    return r;
  }
};
auto ndo(double lambda) { return dobc::make_nonlinear_do<1, 1, 1>(f1, g1, g1, P{lambda}); }
}  // namespace

int main() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto a = ndo(10.0), b = ndo(20.0);
  a.initialize(V1(1.5));
  b.initialize(V1(-0.5));
  auto bank = dobc::make_observer_bank<V2, V2>(dobc::channel(a, dobc::Channels<0>{}, dobc::Channels<0>{}),
                                               dobc::channel(b, dobc::Channels<1>{}, dobc::Channels<1>{}));
  // ---- both channels at rest: x* = u + d, d = (1, -1.5) with u = (0.5, 1) -----------------
  {
    auto bk = bank;
    const V2 u(0.5, 1.0), x(1.5, -0.5);
    long allocs = 0;
    bool ok = true;
    {
      dobc_test::AllocGuard g;
      for (int k = 0; k < 100; ++k) ok = ok && bk.step(0.01, u, x) == dobc::StepStatus::ok;
      allocs = g.count();
    }
    CHECK(ok);
    CHECK(allocs == 0);
    // RK4 of d̂' = -λ(d̂ - d): d̂ - d = R(-λ dt)^k (0 - d)
    auto R = [](double z) { return 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0; };
    CHECK_NEAR(bk.disturbance_estimate()(0), 1.0 - std::pow(R(-0.1), 100), 1e-12);
    CHECK_NEAR(bk.disturbance_estimate()(1), -1.5 + 1.5 * std::pow(R(-0.2), 100), 1e-12);
    CHECK(bk.state()(0) == bk.observer<0>().state()(0) && bk.state()(1) == bk.observer<1>().state()(0));
  }
  // ---- all or nothing: observer 1 rejects (NaN on its channel), observer 0 is restored -----
  {
    auto bk = bank;
    bk.step(0.01, V2(0.5, 1.0), V2(1.5, -0.5));
    const auto before = bk;
    long allocs = 0;
    dobc::StepStatus st;
    {
      dobc_test::AllocGuard g;
      st = bk.step(0.01, V2(0.5, 1.0), V2(1.6, nan));
      allocs = g.count();
    }
    CHECK(st == dobc::StepStatus::rejected_nonfinite);
    CHECK(allocs == 0);
    CHECK(bk.observer<0>().state() == before.observer<0>().state());  // not advanced
    CHECK(bk.observer<0>().disturbance_estimate() == before.observer<0>().disturbance_estimate());
    CHECK(bk.observer<0>().time() == before.observer<0>().time());
    CHECK(bk.state() == before.state() && bk.disturbance_estimate() == before.disturbance_estimate());
    // and the next good sample continues as if the rejected one never came
    auto ref = before;
    CHECK(bk.step(0.02, V2(0.5, 1.0), V2(1.5, -0.5)) == dobc::StepStatus::ok);
    CHECK(ref.step(0.02, V2(0.5, 1.0), V2(1.5, -0.5)) == dobc::StepStatus::ok);
    CHECK(bk.state() == ref.state());
  }
  // ---- snapshot: the observers' snapshots; bit for bit, allocation-free ---------------------
  dobc_test::check_snapshot("ObserverBank", bank, 0.01, [](int k) { return V2(0.5 + 0.1 * k, 1.0); },
                            [](int k) { return V2(1.5 + 0.01 * k, -0.5 - 0.02 * k); }, 5);
  // ---- item 9 with run-time sizes: too short a vector is rejected_size, nothing read --------
  {
    using VX = Eigen::VectorXd;
    auto bd = dobc::make_observer_bank<VX, VX>(dobc::channel(a, dobc::Channels<0>{}, dobc::Channels<0>{}),
                                               dobc::channel(b, dobc::Channels<1>{}, dobc::Channels<5>{}));
    const VX u2 = V2(0.5, 1.0), y2 = V2(1.5, -0.5), y6 = VX::Constant(6, 0.1), u1 = VX::Constant(1, 0.5);
    const auto before = bd;
    long allocs = 0;
    dobc::StepStatus s1, s2;
    {
      dobc_test::AllocGuard g;
      s1 = bd.step(0.01, u2, y2);  // Channels<5> on a 2-vector: was an out-of-bounds read
      s2 = bd.step(0.01, u1, y6);  // Channels<1> on a 1-vector input
      allocs = g.count();
    }
    CHECK(s1 == dobc::StepStatus::rejected_size);
    CHECK(s2 == dobc::StepStatus::rejected_size);
    CHECK(allocs == 0);
    CHECK(bd.state() == before.state() && bd.observer<0>().time() == before.observer<0>().time());
    CHECK(bd.step(0.01, u2, y6) == dobc::StepStatus::ok);
    CHECK_THROWS_NAMING(bd.set_state(0.0, bd.state(), y2), "y");
    // a selector never reads out of bounds: a missing channel is NaN
    const V2 sel = dobc::Channels<0, 5>{}(y2);
    CHECK(sel(0) == 1.5 && std::isnan(sel(1)));
    // AllChannels on a run-time vector of the wrong size
    auto ba = dobc::make_observer_bank<VX, VX>(dobc::channel(a));
    CHECK(ba.step(0.01, u2, y2) == dobc::StepStatus::rejected_size);
    CHECK(ba.step(0.01, VX::Constant(1, 0.5), VX::Constant(1, 1.5)) == dobc::StepStatus::ok);
  }
  return dobc_test::report("test_observer_bank");
}
