// The CVODE adapter (include/dobc/sundials/cvode.hpp):
//  (1) linear ODEs with analytic solutions at rtol 1e-10 (error < 1e-8) for a scalar, a
//      fixed-size and a dynamic-size (in-place callable) state; statistics bookkeeping;
//  (1b) the stiff problem x' = -1000 (x - cos t): BDF needs far fewer steps than the explicit
//      stability bound of RK4, Adams with fixed-point iteration does not; a stiff 2-state
//      linear system with a user-supplied Jacobian;
//  (2) the Chapter 3 nonlinear closed loop (3.8) with the nonlinear disturbance observer
//      (3.5)-(3.6), d = 5 from t = 6 s, integrated piecewise: dobc::Rk4 (fine step) and CVODE
//      agree to 1e-8 and match an independent SciPy reference and the analytic estimation
//      error e_d(t) = -5 exp(-lambda (t - 6));
//  (3) Adams and BDF agree;
//  (4) bad options and bad calls are rejected naming the parameter; run-time failures of CVODE
//      are reported with CVODE's flag.
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/sundials/cvode.hpp"
#include "support/check.hpp"

namespace sd = dobc::sundials;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using VX = Eigen::VectorXd;

namespace {

sd::Options tight(sd::Method m = sd::Method::bdf) {
  sd::Options o;
  o.method = m;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

// ---- (1) linear ODEs ---------------------------------------------------------------------
void linear_analytic() {
  // scalar, time varying: x' = -2 t x, x(0) = 1  ->  x(t) = exp(-t^2)
  for (sd::Method m : {sd::Method::bdf, sd::Method::adams}) {
    long calls = 0;
    auto f = [&calls](double t, double x) {
      ++calls;
      return -2.0 * t * x;
    };
    sd::Cvode<double> s(f, 0.0, 1.0, tight(m));
    CHECK(std::abs(s.advance_to(1.0) - std::exp(-1.0)) < 1e-8);
    CHECK(std::abs(s.advance_to(2.0) - std::exp(-4.0)) < 1e-8);
    CHECK(s.time() == 2.0);
    const sd::Statistics st = s.statistics();
    CHECK(st.steps > 10);
    // every call of f is accounted for by CVODE's counters
    CHECK(calls == st.total_rhs_evals());
    CHECK(st.rhs_evals >= st.steps);
    if (m == sd::Method::adams) CHECK(st.rhs_evals_jacobian == 0 && st.jacobian_evals == 0);
    if (m == sd::Method::bdf) CHECK(st.jacobian_evals >= 1 && st.linear_setups >= 1);
  }

  // fixed size: damped oscillator q'' + 2 zeta w q' + w^2 q = 0, zeta = 0.1, w = 2,
  // q(0) = 1, q'(0) = 0:  q = e^{-a t} (cos(wd t) + a/wd sin(wd t)),
  // q' = -(w^2/wd) e^{-a t} sin(wd t), a = zeta w = 0.2, wd = w sqrt(1 - zeta^2).
  {
    const double w = 2.0, a = 0.2, wd = std::sqrt(w * w - a * a);
    auto f = [w, a](double, const V2& x) { return V2(x(1), -w * w * x(0) - 2.0 * a * x(1)); };
    for (sd::Method m : {sd::Method::bdf, sd::Method::adams}) {
      sd::Cvode<V2> s(f, 0.0, V2(1.0, 0.0), tight(m));
      for (double t : {0.5, 2.0, 5.0}) {
        const V2 x = s.advance_to(t);
        const double q = std::exp(-a * t) * (std::cos(wd * t) + a / wd * std::sin(wd * t));
        const double qd = -(w * w / wd) * std::exp(-a * t) * std::sin(wd * t);
        CHECK(std::abs(x(0) - q) < 1e-8);
        CHECK(std::abs(x(1) - qd) < 1e-8);
      }
    }
  }

  // dynamic size, in-place callable, sampled with solve_at:
  // x' = A x, A = [-1 2 0; -2 -1 0; 0 0 -3]:
  // x1 = e^{-t}(cos 2t x1(0) + sin 2t x2(0)), x2 = e^{-t}(-sin 2t x1(0) + cos 2t x2(0)),
  // x3 = e^{-3t} x3(0).
  {
    auto f = [](double, const VX& x, VX& dx) {
      dx(0) = -x(0) + 2.0 * x(1);
      dx(1) = -2.0 * x(0) - x(1);
      dx(2) = -3.0 * x(2);
    };
    VX x0(3);
    x0 << 1.0, -0.5, 2.0;
    std::vector<double> times;
    for (int k = 0; k <= 8; ++k) times.push_back(0.5 * k);
    const sd::Trajectory<VX> tr = sd::solve_at(f, 0.0, x0, times, tight());
    CHECK(tr.x.size() == times.size() && tr.t.size() == times.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double t = times[k], e = std::exp(-t), c = std::cos(2 * t), sn = std::sin(2 * t);
      VX ex(3);
      ex << e * (c * x0(0) + sn * x0(1)), e * (-sn * x0(0) + c * x0(1)), std::exp(-3 * t) * x0(2);
      worst = std::max(worst, (tr.x[k] - ex).cwiseAbs().maxCoeff());
    }
    CHECK(worst < 1e-8);
    CHECK(tr.x[0] == x0);  // the sample at t0 is x0 itself
    CHECK(tr.stats.steps > 0);

    // integrate_cvode: the same system to t = 4 in place
    VX x = x0;
    const sd::Statistics st = sd::integrate_cvode(f, 0.0, 4.0, x, tight());
    CHECK((x - tr.x.back()).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(st.steps > 0);

    // per-component absolute tolerances are accepted and give the same accuracy
    sd::Options ov = tight();
    ov.atol_vector = VX::Constant(3, 1e-12);
    VX xv = x0;
    sd::integrate_cvode(f, 0.0, 4.0, xv, ov);
    CHECK((xv - tr.x.back()).cwiseAbs().maxCoeff() < 1e-8);
  }

  // error weights rtol |x_i| + atol_i, per component: on x0' = -x0, x1' = -2 x1 to t = 20
  // (|x| ~ 2e-9 and 4e-18, so atol dominates the weights), atol = 1e-4 lets the error grow to
  // ~1e-6, far above rtol |x|; atol_vector = (1e-4, 1e-4) is the same as the scalar; making
  // only the weight of x0 tight, (1e-16, 1e-4), makes x0 accurate to < 1e-12.
  {
    auto f = [](double, const V2& x) { return V2(-x(0), -2.0 * x(1)); };
    auto err0 = [&f](const sd::Options& o, double* e1 = nullptr) {
      sd::Cvode<V2> s(f, 0.0, V2(1.0, 1.0), o);
      const V2 x = s.advance_to(20.0);
      if (e1) *e1 = std::abs(x(1) - std::exp(-40.0));
      return std::abs(x(0) - std::exp(-20.0));
    };
    sd::Options o;
    o.rtol = 1e-10;
    o.atol = 1e-4;
    const double loose = err0(o);
    CHECK(loose > 1e-8 && loose < 1e-4);
    o.atol_vector = V2(1e-4, 1e-4);
    CHECK(err0(o) == loose);
    o.atol_vector = V2(1e-16, 1e-4);
    double e1 = 1.0;
    CHECK(err0(o, &e1) < 1e-12);
    CHECK(e1 < 1e-12);  // one shared step size: the tight component drives it
  }

  // accuracy follows the tolerance: rtol 1e-5 is visibly worse than 1e-10 on x' = -2tx
  {
    auto f = [](double t, double x) { return -2.0 * t * x; };
    sd::Options loose;
    loose.rtol = 1e-5;
    loose.atol = 1e-8;
    double xl = 1.0, xt = 1.0;
    sd::integrate_cvode(f, 0.0, 2.0, xl, loose);
    sd::integrate_cvode(f, 0.0, 2.0, xt, tight());
    const double el = std::abs(xl - std::exp(-4.0)), et = std::abs(xt - std::exp(-4.0));
    CHECK(el > 100.0 * et);
    CHECK(el < 1e-4);
  }

  // reinit() past a stop time that was never reached drops it (the solver is rebuilt, since
  // SUNDIALS 6.4 cannot clear a stop time) and keeps counting work
  {
    long calls = 0;
    auto f = [&calls](double, double x) {
      ++calls;
      return -x;
    };
    sd::Options o = tight();
    o.stop_time = 5.0;
    sd::Cvode<double> s(f, 0.0, 1.0, o);
    s.advance_to(1.0);
    const long steps1 = s.statistics().steps;
    s.reinit(6.0, 2.0);
    CHECK(s.time() == 6.0 && s.state() == 2.0);
    CHECK(std::abs(s.advance_to(8.0) - 2.0 * std::exp(-2.0)) < 1e-8);
    CHECK(s.time() == 8.0);
    CHECK(s.statistics().steps > steps1);
    CHECK(calls == s.statistics().total_rhs_evals());
    // a stop time after the new start stays active across reinit()
    s.set_stop_time(9.0);
    s.reinit(8.5, 1.0);
    s.advance_to(10.0);
    CHECK(s.time() == 9.0);
    CHECK(std::abs(s.state() - std::exp(-0.5)) < 1e-8);
  }

  // a moved solver continues where it was
  {
    auto f = [](double, double x) { return -x; };
    sd::Cvode<double> a(f, 0.0, 1.0, tight());
    a.advance_to(1.0);
    sd::Cvode<double> b(std::move(a));
    CHECK(std::abs(b.advance_to(3.0) - std::exp(-3.0)) < 1e-8);
  }
}

// ---- (1b) stiff --------------------------------------------------------------------------
// x' = -1000 (x - cos t), x(0) = 0. Exact: x = (1e6 cos t + 1e3 sin t)/(1e6 + 1)
//                                             - 1e6/(1e6 + 1) e^{-1000 t}.
double stiff_exact(double t) {
  return (1e6 * std::cos(t) + 1e3 * std::sin(t)) / (1e6 + 1.0) -
         1e6 / (1e6 + 1.0) * std::exp(-1000.0 * t);
}
void stiff() {
  auto f = [](double t, double x) { return -1000.0 * (x - std::cos(t)); };
  const double T = 10.0;
  // Explicit RK4 is stable on x' = lambda x only for h |lambda| <= 2.7853 (real stability
  // interval of RK4), so it needs at least T * 1000 / 2.7853 = 3590 steps on [0, 10].
  const double rk4_min_steps = T * 1000.0 / 2.785293563405282;
  CHECK_NEAR(rk4_min_steps, 3590.3, 0.1);

  sd::Options o;
  o.method = sd::Method::bdf;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  sd::Cvode<double> bdf(f, 0.0, 0.0, o);
  double worst = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.1 * k;
    worst = std::max(worst, std::abs(bdf.advance_to(t) - stiff_exact(t)));
  }
  CHECK(worst < 1e-6);
  const sd::Statistics sb = bdf.statistics();
  std::printf("stiff BDF: %ld steps, %ld rhs evals (+%ld for the Jacobian), max error %.2e\n",
              sb.steps, sb.rhs_evals, sb.rhs_evals_jacobian, worst);
  CHECK(sb.steps < rk4_min_steps / 5.0);  // far fewer steps than any explicit method
  CHECK(sb.steps > 20);

  // Adams + fixed-point iteration is explicit-like: its steps are limited by stability too.
  o.method = sd::Method::adams;
  sd::Cvode<double> adams(f, 0.0, 0.0, o);
  CHECK(std::abs(adams.advance_to(T) - stiff_exact(T)) < 1e-6);
  const sd::Statistics sa = adams.statistics();
  std::printf("stiff Adams (fixed point): %ld steps\n", sa.steps);
  CHECK(sa.steps > 5 * sb.steps);
}

// Stiff linear 2-state system with eigenvalues -1 and -1000 and a user Jacobian:
// A = [-500.5 499.5; 499.5 -500.5] = V diag(-1, -1000) V^-1, V = [1 1; 1 -1], so
// x(t) = a e^{-t} (1, 1) + b e^{-1000 t} (1, -1), a = (x1(0) + x2(0))/2, b = (x1(0) - x2(0))/2.
void stiff_user_jacobian() {
  Eigen::Matrix2d A;
  A << -500.5, 499.5, 499.5, -500.5;
  auto f = [A](double, const V2& x) { return V2(A * x); };
  long jac_calls = 0;
  auto jac = [A, &jac_calls](double, const V2&, Eigen::MatrixXd& J) {
    ++jac_calls;
    J = A;
  };
  const V2 x0(2.0, 0.0);  // a = 1, b = 1
  auto exact = [](double t) {
    return V2(std::exp(-t) + std::exp(-1000.0 * t), std::exp(-t) - std::exp(-1000.0 * t));
  };
  sd::Cvode<V2> dq(f, 0.0, x0, tight());
  sd::Cvode<V2> uj(f, 0.0, x0, tight());
  uj.set_jacobian(jac);
  double worst_dq = 0.0, worst_uj = 0.0;
  for (double t : {0.001, 0.01, 0.1, 1.0, 5.0}) {
    worst_dq = std::max(worst_dq, (dq.advance_to(t) - exact(t)).cwiseAbs().maxCoeff());
    worst_uj = std::max(worst_uj, (uj.advance_to(t) - exact(t)).cwiseAbs().maxCoeff());
  }
  CHECK(worst_dq < 1e-8);
  CHECK(worst_uj < 1e-8);
  const sd::Statistics su = uj.statistics(), sq = dq.statistics();
  CHECK(su.rhs_evals_jacobian == 0);  // the user Jacobian replaced the difference quotients
  CHECK(su.jacobian_evals >= 1 && su.jacobian_evals == jac_calls);
  CHECK(sq.rhs_evals_jacobian == 2 * sq.jacobian_evals);  // dense DQ: one f call per column
  // 5 time units at |lambda| = 1000: explicit RK4 would need >= 5000/2.7853 = 1795 steps
  CHECK(su.steps < 1795 / 2);
  // a Jacobian needs a Newton iteration
  sd::Cvode<V2> fp(f, 0.0, x0, tight(sd::Method::adams));
  CHECK_THROWS_NAMING(fp.set_jacobian(jac), "jacobian");
  // a Jacobian that throws propagates like f
  sd::Cvode<double> bad([](double, double x) { return -1000.0 * x; }, 0.0, 1.0);
  bad.set_jacobian([](double, double, Eigen::MatrixXd&) { throw std::out_of_range("jac"); });
  bool caught = false;
  try {
    bad.advance_to(1.0);
  } catch (const std::out_of_range&) {
    caught = true;
  }
  CHECK(caught);
}

// ---- (2) Chapter 3 closed loop ------------------------------------------------------------
// Plant (3.8): x1' = x2, x2' = x1 x2 + (1 + sin^2 x1) u + d.
// NDO (3.5)-(3.6) with p(x) = lambda x2, l(x) = [0 lambda]:
//   z' = -lambda z - lambda (lambda x2 + x1 x2 + (1 + sin^2 x1) u),  d_hat = z + lambda x2,
// so that e_d' = -lambda e_d exactly (3.7), whatever u is.
// Control: the book's law with the input gain taken at its nominal value 1 (so that the
// nonlinearity is NOT cancelled and the closed loop stays nonlinear):
//   u = -(k1 x1 + k2 x2 + x1 x2 + d_hat),  k1 = 10, k2 = 30 (book), lambda = 1 (book).
// d = 0 on [0, 6), d = 5 from 6 s (book). State [x1, x2, z], x(0) = (0.5, -0.5),
// z(0) = -lambda x2(0) so that d_hat(0) = 0 = d(0).
struct Ch3Loop {
  double lambda = 1.0, k1 = 10.0, k2 = 30.0;
  const double* d = nullptr;  // disturbance level of the current piece
  template <class X>
  void operator()(double, const X& s, X& ds) const {
    const double x1 = s(0), x2 = s(1), z = s(2);
    const double dh = z + lambda * x2;
    const double sn = std::sin(x1), g1 = 1.0 + sn * sn;
    const double u = -(k1 * x1 + k2 * x2 + x1 * x2 + dh);
    ds(0) = x2;
    ds(1) = x1 * x2 + g1 * u + *d;
    ds(2) = -lambda * z - lambda * (lambda * x2 + x1 * x2 + g1 * u);
  }
};

// Reference by SciPy 1.10.1, solve_ivp(method="DOP853", rtol=1e-13, atol=1e-14), piecewise
// [0, 6] with d = 0 and [6, 12] with d = 5 (Radau at the same tolerances agrees to 1e-15):
const double kRef6[3] = {6.508231427492737e-02, -2.193936122211564e-02, 2.193936122211564e-02};
const double kRef12[3] = {3.910864896263929e-02, -1.301490634845844e-02, 5.000621145465129e+00};

V3 ch3_rk4(double h) {
  double d = 0.0;
  Ch3Loop loop;
  loop.d = &d;
  auto f = [&loop](double t, const V3& s, V3& ds) { loop(t, s, ds); };
  V3 x(0.5, -0.5, 0.5);
  dobc::integrate<dobc::Rk4>(f, 0.0, 6.0, x, h);
  d = 5.0;
  dobc::integrate<dobc::Rk4>(f, 6.0, 12.0, x, h);
  return x;
}

template <class X>
struct Ch3Cvode {
  X x6, x7, x12;
  double tmax_piece1 = 0.0;
  sd::Statistics st;
};

template <class X>
Ch3Cvode<X> ch3_cvode(const sd::Options& base, X x0) {
  double d = 0.0;
  double tmax = -1.0;
  Ch3Loop loop;
  loop.d = &d;
  auto f = [&loop, &tmax](double t, const X& s, X& ds) {
    tmax = std::max(tmax, t);
    loop(t, s, ds);
  };
  sd::Options o = base;
  o.stop_time = 6.0;  // the switching instant: CVODE does not step past it
  sd::Cvode<X> s(f, 0.0, x0, o);
  Ch3Cvode<X> r;
  r.x6 = s.advance_to(12.0);  // returns at the stop time
  r.tmax_piece1 = tmax;
  CHECK(s.time() == 6.0);
  d = 5.0;                    // switch the disturbance on ...
  s.reinit(6.0, s.state());   // ... and restart the multistep history there
  r.x7 = s.advance_to(7.0);
  r.x12 = s.advance_to(12.0);
  r.st = s.statistics();
  return r;
}

void chapter3_closed_loop() {
  const double lambda = 1.0;
  const V3 ref6(kRef6[0], kRef6[1], kRef6[2]);
  const V3 ref12(kRef12[0], kRef12[1], kRef12[2]);

  // RK4 with h = 1e-3 (12000 steps); halving the step changes it by < 1e-12 (order 4)
  const V3 rk = ch3_rk4(1e-3);
  const V3 rk_half = ch3_rk4(5e-4);
  CHECK((rk - rk_half).cwiseAbs().maxCoeff() < 1e-11);
  CHECK((rk - ref12).cwiseAbs().maxCoeff() < 1e-10);

  const Ch3Cvode<V3> bdf = ch3_cvode(tight(sd::Method::bdf), V3(0.5, -0.5, 0.5));
  const Ch3Cvode<V3> adams = ch3_cvode(tight(sd::Method::adams), V3(0.5, -0.5, 0.5));
  // piece 1 never evaluated f beyond the switching instant
  CHECK(bdf.tmax_piece1 <= 6.0 && bdf.tmax_piece1 > 5.9);
  CHECK(adams.tmax_piece1 <= 6.0);
  std::printf("ch3 loop: |rk4-ref| %.2e, |bdf-rk4| %.2e, |adams-rk4| %.2e, |adams-bdf| %.2e, "
              "BDF %ld steps, Adams %ld steps\n",
              (rk - ref12).cwiseAbs().maxCoeff(), (bdf.x12 - rk).cwiseAbs().maxCoeff(),
              (adams.x12 - rk).cwiseAbs().maxCoeff(), (adams.x12 - bdf.x12).cwiseAbs().maxCoeff(),
              bdf.st.steps, adams.st.steps);
  // RK4 and CVODE agree on the nonlinear closed loop
  CHECK((bdf.x12 - rk).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((adams.x12 - rk).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((bdf.x6 - ref6).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((bdf.x12 - ref12).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((adams.x12 - ref12).cwiseAbs().maxCoeff() < 1e-8);
  // (3) Adams and BDF agree
  CHECK((adams.x12 - bdf.x12).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((adams.x7 - bdf.x7).cwiseAbs().maxCoeff() < 1e-8);
  // Adams with a Newton iteration (dense linear solver) gives the same numbers
  {
    sd::Options o = tight(sd::Method::adams);
    o.nonlinear_solver = sd::NonlinearSolver::newton;
    const Ch3Cvode<V3> an = ch3_cvode(o, V3(0.5, -0.5, 0.5));
    CHECK((an.x12 - bdf.x12).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(an.st.jacobian_evals >= 1);
    CHECK(adams.st.jacobian_evals == 0);
  }
  // the estimation error is exactly first order (3.7): d_hat = 5 (1 - e^{-lambda (t - 6)})
  // for t >= 6, and d_hat = 0 (= d) before
  auto dhat = [lambda](const V3& x) { return x(2) + lambda * x(1); };
  CHECK(std::abs(dhat(bdf.x6)) < 1e-8);
  CHECK_NEAR(dhat(bdf.x7), 5.0 * (1.0 - std::exp(-1.0)), 1e-8);    // 3.16060279414
  CHECK_NEAR(dhat(bdf.x12), 5.0 * (1.0 - std::exp(-6.0)), 1e-8);   // 4.98760623912
  CHECK_NEAR(dhat(rk), 5.0 * (1.0 - std::exp(-6.0)), 1e-10);
  // statistics accumulate over reinit(): both pieces counted
  CHECK(bdf.st.steps > 0 && bdf.st.total_rhs_evals() > bdf.st.steps);

  // dynamic size with the same in-place right-hand side gives the same numbers
  VX x0(3);
  x0 << 0.5, -0.5, 0.5;
  const Ch3Cvode<VX> dyn = ch3_cvode(tight(sd::Method::bdf), x0);
  CHECK((dyn.x12 - bdf.x12).cwiseAbs().maxCoeff() < 1e-13);
}

// ---- (4) bad input, run-time failures ----------------------------------------------------
void bad_input() {
  auto f = [](double, double x) { return -x; };
  auto fv = [](double, const V2& x) { return V2(-x); };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto with = [](auto change) {
    sd::Options o;
    change(o);
    return o;
  };
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.rtol = 0.0; })),
                      "rtol");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.rtol = -1e-6; })),
                      "rtol");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([&](sd::Options& o) { o.rtol = nan; })),
                      "rtol");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.atol = -1.0; })),
                      "dobc: atol:");
  CHECK_THROWS_NAMING(
      sd::Cvode<V2>(fv, 0.0, V2(1, 1), with([](sd::Options& o) { o.atol_vector = VX::Ones(3); })),
      "atol_vector");
  CHECK_THROWS_NAMING(sd::Cvode<V2>(fv, 0.0, V2(1, 1), with([](sd::Options& o) {
                        o.atol_vector = V2(1e-9, -1e-9);
                      })),
                      "atol_vector");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.max_steps = 0; })),
                      "max_steps");
  CHECK_THROWS_NAMING(
      sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.initial_step = -0.1; })),
      "initial_step");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([&](sd::Options& o) { o.max_step = nan; })),
                      "max_step");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 1.0, 1.0, with([](sd::Options& o) { o.stop_time = 1.0; })),
                      "stop_time");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, 1.0, with([](sd::Options& o) { o.max_order = 6; })),
                      "max_order");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, 0.0, nan), "x0");
  CHECK_THROWS_NAMING(sd::Cvode<V2>(fv, 0.0, V2(1.0, inf)), "x0");
  CHECK_THROWS_NAMING(sd::Cvode<VX>([](double, const VX& x) { return VX(-x); }, 0.0, VX()), "x0");
  CHECK_THROWS_NAMING(sd::Cvode<double>(f, nan, 1.0), "t0");
  // Adams accepts orders up to 12
  {
    sd::Options o;
    o.method = sd::Method::adams;
    o.max_order = 12;
    sd::Cvode<double> s(f, 0.0, 1.0, o);
    CHECK(std::abs(s.advance_to(1.0) - std::exp(-1.0)) < 1e-6);
  }
  // bad calls
  {
    sd::Cvode<double> s(f, 0.0, 1.0);
    s.advance_to(1.0);
    CHECK_THROWS_NAMING(s.advance_to(0.5), "dobc: t:");
    CHECK_THROWS_NAMING(s.advance_to(nan), "dobc: t:");
    CHECK_THROWS_NAMING(s.set_stop_time(0.5), "t_stop");
    CHECK_THROWS_NAMING(s.reinit(1.0, nan), "x0");
    CHECK(s.time() == 1.0);
    CHECK(std::abs(s.state() - std::exp(-1.0)) < 1e-6);  // unchanged by the rejected calls
    double x = 1.0;
    CHECK_THROWS_NAMING(sd::integrate_cvode(f, 1.0, 1.0, x), "t1");
    CHECK_THROWS_NAMING(sd::solve_at(f, 0.0, 1.0, std::vector<double>{0.5, 0.2}), "times");
    CHECK_THROWS_NAMING(sd::solve_at(f, 1.0, 1.0, std::vector<double>{0.5}), "times");
  }
  // run time: too much work -> std::runtime_error carrying CVODE's flag
  {
    sd::Options o;
    o.max_steps = 10;
    sd::Cvode<V2> s([](double, const V2& x) { return V2(x(1), -x(0)); }, 0.0, V2(1, 0), o);
    bool caught = false;
    try {
      s.advance_to(100.0);
    } catch (const std::runtime_error& e) {
      caught = std::string(e.what()).find("CV_TOO_MUCH_WORK") != std::string::npos;
    }
    CHECK(caught);
    CHECK(s.time() > 0.0 && s.time() < 100.0);  // moved to where CVODE stopped
    // the integration can continue from there (max_steps is per call)
    const double t1 = s.time() + 0.01;
    const V2 x = s.advance_to(t1);
    CHECK(std::abs(x(0) - std::cos(t1)) < 1e-5);
  }
  // run time: exceptions thrown by f cross the C code safely and propagate
  {
    auto g = [](double t, double x) {
      if (t > 0.5) throw std::logic_error("rhs refused");
      return -x;
    };
    sd::Cvode<double> s(g, 0.0, 1.0);
    bool caught = false;
    try {
      s.advance_to(1.0);
    } catch (const std::logic_error& e) {
      caught = std::string(e.what()) == "rhs refused";
    }
    CHECK(caught);
  }
  // run time: a non-finite derivative ends in a CVODE failure flag, not in NaN output
  {
    auto g = [](double t, double x) {
      return t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : -x;
    };
    sd::Cvode<double> s(g, 0.0, 1.0);
    bool caught = false;
    try {
      s.advance_to(1.0);
    } catch (const std::runtime_error& e) {
      caught = std::string(e.what()).find("CV_") != std::string::npos;
    }
    CHECK(caught);
    CHECK(std::isfinite(s.state()));
  }
}

}  // namespace

int main() {
  linear_analytic();
  stiff();
  stiff_user_jacobian();
  chapter3_closed_loop();
  bad_input();
  return dobc_test::report("test_sundials_cvode");
}
