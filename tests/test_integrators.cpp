// Convergence order of the fixed-step integrators (Euler 1, Heun 2, RK4 4) on ODEs with known
// solutions, for a scalar, a fixed-size and a dynamic-size Eigen state; and integrate()'s
// step bookkeeping.
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
// x' = -2 t x, x(0) = 1  ->  x(t) = exp(-t^2)   (scalar, time varying)
double scalar_error(int which, int n) {
  auto f = [](double t, double x) { return -2.0 * t * x; };
  double x = 1.0;
  const double T = 2.0;
  if (which == 1) dobc::integrate<dobc::Euler>(f, 0.0, T, x, T / n);
  if (which == 2) dobc::integrate<dobc::Heun>(f, 0.0, T, x, T / n);
  if (which == 4) dobc::integrate<dobc::Rk4>(f, 0.0, T, x, T / n);
  return std::abs(x - std::exp(-T * T));
}

// Harmonic oscillator x'' = -x with x(0) = 1, x'(0) = 0: x = cos t, x' = -sin t.
template <class Vec, class Stepper>
double oscillator_error(int n, Vec x0) {
  auto f = [](double, const Vec& x) {
    Vec d(x.size());
    d(0) = x(1);
    d(1) = -x(0);
    return d;
  };
  Vec x = x0;
  const double T = 3.0;
  dobc::integrate<Stepper>(f, 0.0, T, x, T / n);
  return std::hypot(x(0) - std::cos(T), x(1) + std::sin(T));
}

double observed_order(double e_coarse, double e_fine) { return std::log2(e_coarse / e_fine); }
template <class Vec, class Stepper>
double osc_order(int n, const Vec& x0) {
  return observed_order(oscillator_error<Vec, Stepper>(n, x0),
                        oscillator_error<Vec, Stepper>(2 * n, x0));
}
}  // namespace

int main() {
  // scalar, halving the step
  CHECK_NEAR(observed_order(scalar_error(1, 400), scalar_error(1, 800)), 1.0, 0.05);
  CHECK_NEAR(observed_order(scalar_error(2, 400), scalar_error(2, 800)), 2.0, 0.05);
  CHECK_NEAR(observed_order(scalar_error(4, 100), scalar_error(4, 200)), 4.0, 0.1);

  using V2 = Eigen::Vector2d;
  using VX = Eigen::VectorXd;
  const V2 x0(1.0, 0.0);
  const VX xd0 = x0;
  CHECK_NEAR(osc_order<V2, dobc::Euler>(2000, x0), 1.0, 0.05);
  CHECK_NEAR(osc_order<V2, dobc::Heun>(200, x0), 2.0, 0.05);
  CHECK_NEAR(osc_order<V2, dobc::Rk4>(50, x0), 4.0, 0.1);
  CHECK_NEAR(osc_order<VX, dobc::Rk4>(50, xd0), 4.0, 0.1);
  // fixed and dynamic sizes give the same numbers
  CHECK_NEAR((oscillator_error<VX, dobc::Rk4>(64, xd0)), (oscillator_error<V2, dobc::Rk4>(64, x0)),
             1e-15);

  // RK4 at a fine step is accurate to ~1e-12 on the oscillator
  CHECK(oscillator_error<V2, dobc::Rk4>(3000, x0) < 1e-12);

  // integrate() lands on t1 exactly with equal steps no longer than h
  {
    double tl = -1.0;
    int calls = 0;
    auto f = [&](double t, double) {
      tl = t;
      ++calls;
      return 1.0;
    };
    double x = 0.0;
    const long n = dobc::integrate<dobc::Euler>(f, 0.0, 1.0, x, 0.3);
    CHECK(n == 4);
    CHECK_NEAR(x, 1.0, 1e-14);
    CHECK_NEAR(tl, 0.75, 1e-14);
    CHECK(calls == 4);
  }

  // in-place callable form with scratch: no allocation even for dynamic sizes
  {
    VX x = xd0;
    dobc::StepScratch<VX> s(x);
    auto f = [](double, const VX& z, VX& dz) {
      dz(0) = z(1);
      dz(1) = -z(0);
    };
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) dobc::Rk4::step(f, 0.01 * k, x, 0.01, s);
    CHECK(g.count() == 0);
    CHECK_NEAR(x(0), std::cos(1.0), 1e-9);
  }
  // fixed-size state with the returning callable form: no allocation
  {
    V2 x = x0;
    dobc::StepScratch<V2> s(x);
    auto f = [](double, const V2& z) { return V2(z(1), -z(0)); };
    dobc_test::AllocGuard g;
    for (int k = 0; k < 100; ++k) dobc::Rk4::step(f, 0.01 * k, x, 0.01, s);
    CHECK(g.count() == 0);
  }
  // the harness itself counts Eigen's heap allocations
  {
    dobc_test::AllocGuard g;
    VX v = VX::Ones(50);
    CHECK(g.count() >= 1);
    CHECK(v.sum() == 50.0);
  }
  // Rk4 combines the stages of a fixed-size state of up to 8 entries entry by entry and those
  // of larger or run-time-sized states as Eigen expressions: the same rounding, so the same
  // bits. A chain x_i' = -i x_i + x_{i-1} (+ sin t on x_0), 100 steps, breakpoint at 0.505
  // (the stage clock's path), for n = 3 (entry by entry) and n = 9 (expressions) against
  // VectorXd of the same size.
  {
    auto chain = [](double t, const auto& x, auto& dx) {
      for (Eigen::Index i = 0; i < x.size(); ++i)
        dx(i) = -static_cast<double>(i + 1) * x(i) + (i == 0 ? std::sin(t) + (t >= 0.505 ? 1.0 : 0.0) : x(i - 1));
    };
    auto bp = [](double t) { return t < 0.505 ? 0.505 : INFINITY; };
    auto run = [&](auto x) {
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = 1.0 / static_cast<double>(i + 1);
      dobc::StepScratch<decltype(x)> s(x);
      dobc::integrate<dobc::Rk4>(chain, 0.0, 1.0, x, 0.01, s, bp);
      return Eigen::VectorXd(x);
    };
    const Eigen::VectorXd a3 = run(Eigen::Vector3d()), b3 = run(Eigen::VectorXd(3));
    const Eigen::VectorXd a9 = run(Eigen::Matrix<double, 9, 1>()), b9 = run(Eigen::VectorXd(9));
    CHECK(a3 == b3);
    CHECK(a9 == b9);
    CHECK(a3 == a9.head(3));  // the chain is triangular: its first 3 entries do not see the rest
    CHECK(std::abs(a3(0) - 1.0) > 1e-3);  // it moved
  }
  // Rk4::step_points: the right-hand side at the three points of a step (start, midpoint for
  // the stages 2 and 3, end); with f(point, x) = g(t + point h/2, x) it is step() bit for bit,
  // for a fixed (entry by entry) and a run-time-sized state; the points are evaluated 1, 2, 1
  // times.
  {
    auto g = [](double t, const auto& x, auto& dx) {
      dx(0) = x(1) + std::sin(3.0 * t);
      dx(1) = -x(0) - 0.2 * x(1) * x(1);
    };
    auto compare = [&](auto x) {
      using X = decltype(x);
      x(0) = 0.3, x(1) = -0.7;
      X y = x;
      dobc::StepScratch<X> s(x), s2(x);
      int calls[3] = {0, 0, 0};
      const double h = 0.05;
      bool same = true;
      for (int k = 0; k < 40; ++k) {
        const double t = k * h, tp[3] = {t, t + 0.5 * h, t + h};
        dobc::Rk4::step(g, t, x, h, s);
        dobc::Rk4::step_points([&](int point, const X& z, X& dz) { ++calls[point]; g(tp[point], z, dz); }, y, h, s2);
        same = same && x == y;
      }
      CHECK(same);
      CHECK(calls[0] == 40 && calls[1] == 80 && calls[2] == 40);
      CHECK(std::abs(x(0) - 0.3) > 1e-2);  // it moved
    };
    compare(V2());
    compare(VX(2));
  }
  // integrate() names bad spans instead of overflowing or hanging
  {
    double xs = 1.0;
    auto g = [](double, double v) { return -v; };
    CHECK_THROWS_NAMING(dobc::integrate<dobc::Rk4>(g, 0.0, 1.0, xs, 1e-300), "h");
    CHECK_THROWS_NAMING(dobc::integrate<dobc::Rk4>(g, 0.0, INFINITY, xs, 1e-3), "t1");
    CHECK_THROWS_NAMING(dobc::integrate<dobc::Rk4>(g, 0.0, 1.0, xs, -1.0), "h");
    CHECK_THROWS_NAMING(dobc::integrate<dobc::Rk4>(g, NAN, 1.0, xs, 0.1), "t0");
    CHECK(xs == 1.0);  // untouched
  }
  return dobc_test::report("test_integrators");
}
