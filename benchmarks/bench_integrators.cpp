// ns per step of dobc's fixed-step integrators (Euler, Heun, Rk4) on a plant + observer closed
// loop, with a fixed-size (Eigen::Vector2d, returning right-hand side) and a dynamic-size
// (Eigen::VectorXd, in-place right-hand side) state; boost odeint's runge_kutta4 on the same
// loop when its headers are available (ratio printed); CVODE's cost per output sample when the
// adapter is available. Prints a consistency line (final states of all runs) so that a
// benchmark that computes garbage is visible. Speed is never asserted.
//
// Closed loop (Chapter 1 plant: a = 0.7, y_r = 2, k = 6 and a step d = 2 are the book's; the
// observer gain l = 10 is PROPOSED; the step is moved from 10 s to 1 s so that the state at the
// end of a run is still in its transient and the consistency line can tell the methods apart),
// state s = [x, z]:
//   plant     x' = -0.7 x + u + d
//   observer  z' = -l z - l (l x - 0.7 x + u),  d_hat = z + l x
//   control   u  = 6 (2 - x) - d_hat + 1.4
// over t in [0, 2] s with h = 0.1 ms (20000 steps per run).
//
// Usage: bench_integrators [--repeats N] [--scale S]   (S multiplies the number of steps)
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/core/integrators.hpp"

#if defined(DOBC_BENCH_HAVE_ODEINT)
#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/algebra/vector_space_algebra.hpp>
#include <boost/numeric/odeint/external/eigen/eigen_algebra.hpp>
#endif
#if defined(DOBC_BENCH_HAVE_SUNDIALS)
#include "dobc/sundials/cvode.hpp"
#endif

namespace {

constexpr double kA = 0.7, kL = 10.0, kK = 6.0, kYr = 2.0;

inline double disturbance(double t) { return t >= 1.0 ? 2.0 : 0.0; }

// One evaluation of the closed-loop right-hand side on plain doubles.
inline void loop_rhs(double t, double x, double z, double& dx, double& dz) {
  const double dh = z + kL * x;
  const double u = kK * (kYr - x) - dh + kA * kYr;
  dx = -kA * x + u + disturbance(t);
  dz = -kL * z - kL * (kL * x - kA * x + u);
}

struct LoopFixed {  // returning form, fixed size
  Eigen::Vector2d operator()(double t, const Eigen::Vector2d& s) const {
    Eigen::Vector2d d;
    loop_rhs(t, s(0), s(1), d(0), d(1));
    return d;
  }
};
struct LoopDynamic {  // in-place form, dynamic size
  void operator()(double t, const Eigen::VectorXd& s, Eigen::VectorXd& d) const {
    loop_rhs(t, s(0), s(1), d(0), d(1));
  }
};
struct LoopFixedInPlace {  // in-place form, fixed size
  void operator()(double t, const Eigen::Vector2d& s, Eigen::Vector2d& d) const {
    loop_rhs(t, s(0), s(1), d(0), d(1));
  }
};

constexpr double kT = 2.0, kH = 1e-4;

template <class Stepper, class X, class F>
X run_dobc(F f, const X& x0, long n) {
  X x = x0;
  dobc::StepScratch<X> s(x);
  const double h = kT / static_cast<double>(n);
  for (long k = 0; k < n; ++k) Stepper::step(f, static_cast<double>(k) * h, x, h, s);
  return x;
}

template <class Stepper, class X, class F>
double bench_dobc(const char* name, F f, const X& x0, long n, int repeats, X* out) {
  X last = x0;
  const dobc_bench::Result r = dobc_bench::measure(
      [&] {
        last = run_dobc<Stepper>(f, x0, n);
        dobc_bench::do_not_optimize(last);
      },
      n, repeats);
  dobc_bench::print(name, r);
  if (out) *out = last;
  return r.median_ns;
}

}  // namespace

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(std::lround(kT / kH * args.scale));
  std::printf("dobc integrators on the Chapter 1 plant + linear DO closed loop, %ld steps, "
              "%d repeats (median ns per step)\n",
              n, args.repeats);

  const Eigen::Vector2d x0f(0.0, 0.0);
  const Eigen::VectorXd x0d = x0f;
  Eigen::Vector2d ef, hf, rf;
  Eigen::VectorXd ed, hd, rd;
  bench_dobc<dobc::Euler>("dobc::Euler  Vector2d (returning f)", LoopFixed{}, x0f, n,
                          args.repeats, &ef);
  bench_dobc<dobc::Heun>("dobc::Heun   Vector2d (returning f)", LoopFixed{}, x0f, n,
                         args.repeats, &hf);
  const double rk4_fixed = bench_dobc<dobc::Rk4>("dobc::Rk4    Vector2d (returning f)",
                                                 LoopFixed{}, x0f, n, args.repeats, &rf);
  Eigen::Vector2d ri;
  bench_dobc<dobc::Rk4>("dobc::Rk4    Vector2d (in-place f)", LoopFixedInPlace{}, x0f, n,
                        args.repeats, &ri);
  bench_dobc<dobc::Euler>("dobc::Euler  VectorXd (in-place f)", LoopDynamic{}, x0d, n,
                          args.repeats, &ed);
  bench_dobc<dobc::Heun>("dobc::Heun   VectorXd (in-place f)", LoopDynamic{}, x0d, n,
                         args.repeats, &hd);
  const double rk4_dyn = bench_dobc<dobc::Rk4>("dobc::Rk4    VectorXd (in-place f)",
                                               LoopDynamic{}, x0d, n, args.repeats, &rd);
  std::printf("  ratio Rk4 VectorXd / Vector2d: %.2f\n", rk4_dyn / rk4_fixed);
  // Consistency against the exact solution. The loop is linear: with e = d_hat - d,
  // e' = -l e between jumps of d, and x' = -(0.7 + 6)(x - 2) - e. From x(0) = z(0) = 0,
  // e = 0 and x = 2 - 2 e^{-6.7 t} on [0, 1); at t = 1, e jumps to -2, so for tau = t - 1:
  // x - 2 = -2 e^{-6.7 t} + 2/(l - 6.7) (e^{-6.7 tau} - e^{-l tau}),  d_hat = 2 - 2 e^{-l tau}.
  // (The fixed-step methods carry an O(h) error from the step that straddles or ends on the
  // discontinuity; CVODE's error control resolves it.)
  const double x_exact = 2.0 - 2.0 * std::exp(-6.7 * kT) +
                         2.0 / (kL - 6.7) * (std::exp(-6.7 * (kT - 1.0)) - std::exp(-kL * (kT - 1.0)));
  const double dhat_exact = 2.0 - 2.0 * std::exp(-kL * (kT - 1.0));
  auto dhat = [](const auto& s) { return s(1) + kL * s(0); };
  std::printf("  check x(2) - exact (%.12f): Euler %.2e  Heun %.2e  Rk4 %.2e / %.2e / %.2e "
              "(fixed / fixed in-place / dynamic)\n",
              x_exact, ef(0) - x_exact, hf(0) - x_exact, rf(0) - x_exact, ri(0) - x_exact,
              rd(0) - x_exact);
  std::printf("  check d_hat(2) - exact (%.12f): Euler %.2e  Heun %.2e  Rk4 %.2e\n", dhat_exact,
              dhat(ef) - dhat_exact, dhat(hf) - dhat_exact, dhat(rf) - dhat_exact);

#if defined(DOBC_BENCH_HAVE_ODEINT)
  {
    namespace odeint = boost::numeric::odeint;
    using A2 = std::array<double, 2>;
    auto sys = [](const A2& s, A2& d, double t) { loop_rhs(t, s[0], s[1], d[0], d[1]); };
    odeint::runge_kutta4<A2> stepper;
    A2 xo{};
    const double h = kT / static_cast<double>(n);
    const dobc_bench::Result r = dobc_bench::measure(
        [&] {
          xo = A2{0.0, 0.0};
          for (long k = 0; k < n; ++k) stepper.do_step(sys, xo, static_cast<double>(k) * h, h);
          dobc_bench::do_not_optimize(xo);
        },
        n, args.repeats);
    dobc_bench::print("odeint runge_kutta4 std::array<double,2>", r);

    using odeint_eigen_rk4 = odeint::runge_kutta4<Eigen::Vector2d, double, Eigen::Vector2d,
                                                  double, odeint::vector_space_algebra>;
    auto sys_e = [](const Eigen::Vector2d& s, Eigen::Vector2d& d, double t) {
      loop_rhs(t, s(0), s(1), d(0), d(1));
    };
    odeint_eigen_rk4 stepper_e;
    Eigen::Vector2d xe;
    const dobc_bench::Result re = dobc_bench::measure(
        [&] {
          xe.setZero();
          for (long k = 0; k < n; ++k) stepper_e.do_step(sys_e, xe, static_cast<double>(k) * h, h);
          dobc_bench::do_not_optimize(xe);
        },
        n, args.repeats);
    dobc_bench::print("odeint runge_kutta4 Vector2d (vector_space)", re);
    std::printf("  ratio dobc::Rk4 Vector2d / odeint rk4 std::array: %.2f, / odeint rk4 "
                "Vector2d: %.2f\n",
                rk4_fixed / r.median_ns, rk4_fixed / re.median_ns);
    std::printf("  check: |x_dobc - x_odeint| = %.3g (array), %.3g (Vector2d)\n",
                std::hypot(rf(0) - xo[0], rf(1) - xo[1]), (rf - xe).norm());
  }
#else
  std::printf("(boost odeint headers not found: odeint comparison skipped)\n");
#endif

#if defined(DOBC_BENCH_HAVE_SUNDIALS)
  {
    namespace sd = dobc::sundials;
    const long samples = static_cast<long>(std::lround(1000 * args.scale));
    std::vector<double> times;
    for (long k = 1; k <= samples; ++k)
      times.push_back(kT * static_cast<double>(k) / static_cast<double>(samples));
    for (sd::Method m : {sd::Method::bdf, sd::Method::adams}) {
      for (double rtol : {1e-6, 1e-10}) {
        sd::Options o;
        o.method = m;
        o.rtol = rtol;
        o.atol = rtol * 1e-2;
        sd::Trajectory<Eigen::Vector2d> tr;
        const dobc_bench::Result r = dobc_bench::measure(
            [&] {
              tr = sd::solve_at(LoopFixed{}, 0.0, x0f, times, o);
              dobc_bench::do_not_optimize(tr.x.back());
            },
            samples, args.repeats, 1);
        char name[96];
        std::snprintf(name, sizeof name, "CVODE %s rtol %.0e solve_at (Vector2d)",
                      m == sd::Method::bdf ? "BDF  " : "Adams", rtol);
        dobc_bench::print(name, r, "sample");
        std::printf("  %ld internal steps, %ld rhs evals for %ld samples; x(2) - exact = "
                    "%.2e\n",
                    tr.stats.steps, tr.stats.total_rhs_evals(), samples,
                    tr.x.back()(0) - x_exact);
      }
    }
  }
#else
  std::printf("(dobc::sundials not available: CVODE timing skipped)\n");
#endif
  return 0;
}
