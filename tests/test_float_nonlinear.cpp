// Issue 29: the nonlinear observers in float (the Scalar template parameter of the NDO family,
// HighOrderDo, the extended high-gain observer with SaturatedHighGainLaw, FiniteTimeDo).
//  1. Float instances pass the observer conformance suite (tests/support/conformance.hpp:
//     allocation-free steps, rejected samples bit for bit untouched, lifecycle, validation).
//  2. On one book example per observer the float estimate stays within a tolerance of the
//     double run fed with the same samples. The tolerance is derived from ε_f (the float
//     epsilon) and the problem's conditioning, measured: a third, double observer runs the
//     same samples with every measurement, every input and every new state perturbed by the
//     largest rounding of a float store, a relative ε_f/2, with random sign, and its deviation
//     from the double run, dev, is the problem's response to float-size rounding. A float step
//     rounds each entry a few times (the store and the right-hand side's products and sums,
//     each uniform in ±ε_f/2, rms ε_f/(2√3): four of them add to 1.15 times the injected
//     ε_f/2), so the float estimate must stay within 2 dev. For the NDO the worst-case linear
//     bound is printed beside it
//     (Σ_k R(-λ Ts)^k 4 ε_f S, S the largest state entry): the measured error is far below that
//     (rounding errors add like a random walk, not in phase).
//  3. The NDO's factored form (large observers): on six double integrators the estimate follows
//     d (1 - R(-λ Ts)^k) exactly (double to 1e-12, float to 100 ε_f |λ v|).
//  4. Double instances: the same arithmetic as before the Scalar parameter (the example CSVs of
//     Chapters 3-9, 14, 16 were compared bit for bit; docs/precision.md).
// The FTDO's discontinuous top equation: a rounding can flip the sign of its switching term
// (a jump of 2 λ_l L Ts in z_l); the perturbed double run sees such flips as well, so its dev
// holds them, and the test also asserts that dev stays below one such jump.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <type_traits>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/observers/finite_time.hpp"
#include "dobc/observers/high_gain.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_3_8.hpp"
#include "dobc/plants/example_4_32.hpp"
#include "dobc/plants/example_4_40.hpp"
#include "dobc/plants/example_4_6.hpp"
#include "support/check.hpp"
#include "support/example_3_8_ndo.hpp"
#include "support/conformance.hpp"

namespace {
constexpr double eps_f = std::numeric_limits<float>::epsilon();

template <class S, int N>
using Vec = Eigen::Matrix<S, N, 1>;

// ---- generic functors (the user's, written for the scalar) ------------------------------------
template <class X>
using ScalarOf = typename std::decay_t<X>::Scalar;
template <class S>
using RealOf = typename Eigen::NumTraits<S>::Real;
using dobc_test::ex38::F38;  // (3.8): f, g1, g2 of plants::Example3_8; p = λ x2
using dobc_test::ex38::G138;
using dobc_test::ex38::G238;
using dobc_test::ex38::P38;
struct L38 {  // l = dp/dx = [0, λ], supplied
  double lambda;
  template <class X>
  Eigen::Matrix<ScalarOf<X>, 1, 2> operator()(const X&) const {
    Eigen::Matrix<ScalarOf<X>, 1, 2> l;
    l << ScalarOf<X>(0), static_cast<ScalarOf<X>>(lambda);
    return l;
  }
};
struct PH {  // the harmonic NDO's p = [10 x2, 10 x2]
  template <class X>
  Vec<ScalarOf<X>, 2> operator()(const X& x) const {
    using R = RealOf<ScalarOf<X>>;
    return Vec<ScalarOf<X>, 2>(x(1) * R(10), x(1) * R(10));
  }
};
// (4.6): f(x, u) = -a x + b u
template <class S>
struct F46 {
  S a, b;
  Vec<S, 1> operator()(double, const Vec<S, 1>& x, const Vec<S, 1>& u) const {
    return Vec<S, 1>(-a * x(0) + b * u(0));
  }
};
// (4.32): b_hat = sin x1 + e^{x1}, a_hat = 1, φ = -x1 - 2 x2
struct BHat {
  template <class X>
  ScalarOf<X> operator()(const X& x) const {
    using std::exp;
    using std::sin;
    return sin(x(0)) + exp(x(0));
  }
};
struct AHat {
  template <class X>
  ScalarOf<X> operator()(const X&) const { return ScalarOf<X>(1); }
};
struct Phi432 {
  template <class X>
  ScalarOf<X> operator()(const X& x) const { return -x(0) - ScalarOf<X>(2) * x(1); }
};
// (4.40): f(x, u) = [x2, -a1 x1 - a2 x2 + u]
template <class S>
struct F440 {
  S a1, a2;
  Vec<S, 2> operator()(double, const Vec<S, 2>& x, const Vec<S, 1>& u) const {
    return Vec<S, 2>(x(1), -a1 * x(0) - a2 * x(1) + u(0));
  }
};

// G = Σ_{k<n} ‖Φ^k‖∞ with Φ = R(Ts M), R the RK4 polynomial (the observers' sampled step on
// their linear error dynamics ds/dt = M s)
template <int N>
double amplification(const Eigen::Matrix<double, N, N>& M, double Ts, long n) {
  using Mat = Eigen::Matrix<double, N, N>;
  const Mat A = Ts * M;
  const Mat I = Mat::Identity();
  const Mat Phi = I + A + A * A / 2.0 + A * A * A / 6.0 + A * A * A * A / 24.0;
  Mat P = I;
  double G = 0.0;
  for (long k = 0; k < n; ++k) {
    G += P.cwiseAbs().rowwise().sum().maxCoeff();
    P = Phi * P;
  }
  return G;
}

// ---- a large NDO (the factored form): six double integrators, x = [q; v] (12), u, d (6) ----
// f = [v; 0], g1 = g2 = [0; I], p = λ v, l = [0, λ I]: l g2 = λ I
struct F12 {
  template <class X>
  Vec<ScalarOf<X>, 12> operator()(const X& x) const {
    Vec<ScalarOf<X>, 12> f = Vec<ScalarOf<X>, 12>::Zero();
    f.template head<6>() = x.template tail<6>();
    return f;
  }
};
struct G12 {
  template <class X>
  Eigen::Matrix<ScalarOf<X>, 12, 6> operator()(const X&) const {
    Eigen::Matrix<ScalarOf<X>, 12, 6> g = Eigen::Matrix<ScalarOf<X>, 12, 6>::Zero();
    g.template bottomRows<6>().setIdentity();
    return g;
  }
};
struct P12 {
  double lambda;
  template <class X>
  Vec<ScalarOf<X>, 6> operator()(const X& x) const {
    return x.template tail<6>() * static_cast<ScalarOf<X>>(lambda);
  }
};
struct L12 {
  double lambda;
  template <class X>
  Eigen::Matrix<ScalarOf<X>, 6, 12> operator()(const X&) const {
    Eigen::Matrix<ScalarOf<X>, 6, 12> l = Eigen::Matrix<ScalarOf<X>, 6, 12>::Zero();
    l.template rightCols<6>().diagonal().setConstant(static_cast<ScalarOf<X>>(lambda));
    return l;
  }
};

// relative ε_f perturbations of random sign (the rounding of a float store, in double)
struct Perturb {
  std::mt19937 gen{29};
  template <class V>
  V operator()(V v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) *= 1.0 + ((gen() & 1u) ? eps_f : -eps_f) / 2.0;
    return v;
  }
};
// one perturbed double step: the inputs perturbed, then the new state (set_state keeps y held)
template <class Obs>
void perturbed_step(Obs& obs, Perturb& pert, double Ts, const typename Obs::Input& u,
                    const typename Obs::Measurement& y) {
  const typename Obs::Measurement yp = pert(y);
  CHECK(obs.step(Ts, pert(u), yp) == dobc::StepStatus::ok);
  obs.set_state(obs.time(), pert(obs.state()), yp);
}

void report_error(const char* what, double err, double tol) {
  std::printf("%-44s float - double: %.3g (tolerance %.3g, ratio %.2g)\n", what, err, tol, err / tol);
}
}  // namespace

int main() {
  const double Ts = 1e-3;

  // ================= 1. the NDO family: (3.8) with p = λ x2, λ = 10 (Chapter 3) ================
  {
    const double lambda = 10.0;
    using Plant = dobc::plants::Example3_8;
    auto nd = dobc::make_nonlinear_do<2, 1, 1>(F38{}, G138{}, G238{}, P38{lambda});  // AutoDiff l
    auto nf = dobc::make_nonlinear_do<2, 1, 1, float>(F38{}, G138{}, G238{}, P38{lambda});
    auto nfl = dobc::make_nonlinear_do<2, 1, 1, float>(F38{}, G138{}, G238{}, P38{lambda}, L38{lambda});
    static_assert(std::is_same<decltype(nf)::Scalar, float>::value, "float NDO");
    static_assert(std::is_same<decltype(nd)::State, Eigen::Matrix<double, 1, 1>>::value, "double NDO");
    CHECK(nf.gain(Vec<float, 2>(0.3f, -0.2f)) == (Eigen::Matrix<float, 1, 2>() << 0.0f, 10.0f).finished());
    // the closed loop of (3.8) with the book's law on the double estimate, d = 5 from t = 1 s;
    // the float observers see the same samples (rounded to float)
    const Plant plant;
    Eigen::Vector2d x(0.5, -0.3);
    nd.initialize(x);
    nf.initialize(x.cast<float>());
    nfl.initialize(x.cast<float>());
    auto np = nd;
    Perturb pert;
    const long n = 4000;
    double err = 0.0, err_l = 0.0, zmax = 0.0, dev = 0.0;
    for (long k = 1; k <= n; ++k) {
      const double t0 = (k - 1) * Ts;
      const double u = (-10.0 * x(0) - 30.0 * x(1) - x(0) * x(1) - nd.disturbance_estimate()(0)) /
                       (1.0 + std::sin(x(0)) * std::sin(x(0)));
      const double d = t0 >= 1.0 ? 5.0 : 0.0;
      auto rhs = [&](double t, const Eigen::Vector2d& xx) {
        return plant.derivative(t, xx, Plant::Input::Constant(u), Plant::Disturbance::Constant(d));
      };
      dobc::StepScratch<Eigen::Vector2d> sc(x);
      for (int j = 0; j < 10; ++j) dobc::Rk4::step(rhs, t0 + j * Ts / 10, x, Ts / 10, sc);
      CHECK(nd.step(Ts, Eigen::Matrix<double, 1, 1>(u), x) == dobc::StepStatus::ok);
      CHECK(nf.step(Ts, Vec<float, 1>(static_cast<float>(u)), x.cast<float>()) == dobc::StepStatus::ok);
      CHECK(nfl.step(Ts, Vec<float, 1>(static_cast<float>(u)), x.cast<float>()) == dobc::StepStatus::ok);
      perturbed_step(np, pert, Ts, Eigen::Matrix<double, 1, 1>(u), x);
      dev = std::max(dev, std::abs(np.disturbance_estimate()(0) - nd.disturbance_estimate()(0)));
      err = std::max(err, std::abs(double(nf.disturbance_estimate()(0)) - nd.disturbance_estimate()(0)));
      err_l = std::max(err_l, std::abs(double(nfl.disturbance_estimate()(0)) - nd.disturbance_estimate()(0)));
      zmax = std::max({zmax, std::abs(nd.state()(0)), std::abs(lambda * x(1))});
    }
    CHECK_NEAR(nd.disturbance_estimate()(0), 5.0, 1e-6);  // the double run converged
    // error dynamics of z: dz/dt = -λ z + ..., one RK4 step R(-λ Ts)
    const double G = amplification<1>(Eigen::Matrix<double, 1, 1>(-lambda), Ts, n);
    const double worst = G * 4.0 * eps_f * zmax;
    std::printf("NDO (3.8): worst-case linear accumulation bound %.3g (G = %.1f, S = %.3g)\n", worst, G, zmax);
    const double tol = 2.0 * dev;
    report_error("NonlinearDo<2,1,1,float> (3.8), AutoDiff l", err, tol);
    report_error("NonlinearDo<2,1,1,float> (3.8), supplied l", err_l, tol);
    CHECK(err <= tol);
    CHECK(err_l <= tol);
    CHECK(tol <= worst);
    CHECK(err > 0.0);  // a float run, not the double one
    dobc_test::check_observer_conformance("NonlinearDo<2,1,1,float> (3.8)", nf, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 2>(0.5f, -0.3f));
    dobc_test::check_observer_conformance("NonlinearDo<2,1,1,float> (3.8), l", nfl, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 2>(0.5f, -0.3f));
    // the harmonic NDO in float (constant d here: A = [0 1; -1 0] scaled, C = [1 0])
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -4.0, 0.0;
    auto hf = dobc::make_harmonic_ndo<2, 1, 1, 2, float>(A, Eigen::Matrix<double, 1, 2>(1.0, 0.0), F38{},
                                                         G138{}, G238{}, PH{});
    CHECK(hf.A().cast<double>() == A);
    dobc_test::check_observer_conformance("HarmonicNdo<2,1,1,2,float>", hf, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 2>(0.5f, -0.3f));
  }

  // ================= 2. HighOrderDo, q = 2, roots -10 (Chapter 4, Fig. 4.4: (4.6), d = 0.6 t - 0.35 t^2)
  {
    using Plant = dobc::plants::Example4_6;
    const Plant plant;
    const double a = plant.p.a, b = plant.p.b;
    const Eigen::VectorXd gam = dobc::high_order_do_gains(2, 10.0);  // (30, 300, 1000)
    auto hd = dobc::make_high_order_do<1, 1, 1, 2>(Eigen::Matrix<double, 1, 1>::Ones(), gam, F46<double>{a, b});
    auto hf = dobc::make_high_order_do<1, 1, 1, 2, float>(Eigen::Matrix<double, 1, 1>::Ones(), gam,
                                                          F46<float>{float(a), float(b)});
    static_assert(std::is_same<decltype(hf)::State, Vec<float, 3>>::value, "float HighOrderDo");
    Eigen::Matrix<double, 1, 1> x(0.2);
    hd.initialize(x);
    hf.initialize(x.cast<float>());
    auto hp = hd;
    Perturb pert;
    const long n = 3000;
    double err = 0.0, dev = 0.0;
    for (long k = 1; k <= n; ++k) {
      const double t0 = (k - 1) * Ts;
      const double u = 0.5 * std::sin(t0);
      auto rhs = [&](double t, const Eigen::Matrix<double, 1, 1>& xx) {
        return plant.derivative(t, xx, Plant::Input::Constant(u),
                                Plant::Disturbance::Constant(0.6 * t - 0.35 * t * t));
      };
      dobc::StepScratch<Eigen::Matrix<double, 1, 1>> sc(x);
      for (int j = 0; j < 10; ++j) dobc::Rk4::step(rhs, t0 + j * Ts / 10, x, Ts / 10, sc);
      CHECK(hd.step(Ts, Eigen::Matrix<double, 1, 1>(u), x) == dobc::StepStatus::ok);
      CHECK(hf.step(Ts, Vec<float, 1>(float(u)), x.cast<float>()) == dobc::StepStatus::ok);
      perturbed_step(hp, pert, Ts, Eigen::Matrix<double, 1, 1>(u), x);
      dev = std::max(dev, std::abs(hp.disturbance_estimate()(0) - hd.disturbance_estimate()(0)));
      err = std::max(err, std::abs(double(hf.disturbance_estimate()(0)) - hd.disturbance_estimate()(0)));
    }
    const double t_end = n * Ts;
    CHECK_NEAR(hd.disturbance_estimate()(0), 0.6 * t_end - 0.35 * t_end * t_end, 1e-4);  // q = 2: exact up to the RK4 error
    const double tol = 2.0 * dev;
    report_error("HighOrderDo<1,1,1,2,float> (4.6)", err, tol);
    CHECK(err <= tol);
    CHECK(err > 0.0);
    CHECK(hf.gains().cast<double>().row(0).transpose() == gam);
    dobc_test::check_observer_conformance("HighOrderDo<1,1,1,2,float> (4.6)", hf, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 1>(0.2f));
  }

  // ================= 3. EHGO + SaturatedHighGainLaw, ε = 0.01, α = (3, 3, 1) (Chapter 4, Fig. 4.6)
  {
    using Plant = dobc::plants::Example4_32;
    const Plant plant;
    const double epsilon = 0.01, M = 10.0;
    const Eigen::Vector3d alpha(3.0, 3.0, 1.0);
    auto ed = dobc::make_extended_high_gain_observer<2>(epsilon, alpha, BHat{}, AHat{});
    auto ef = dobc::make_extended_high_gain_observer<2, float>(epsilon, alpha, BHat{}, AHat{});
    auto lawd = dobc::make_saturated_high_gain_law<2>(M, BHat{}, AHat{}, Phi432{});
    auto lawf = dobc::make_saturated_high_gain_law<2, float>(M, BHat{}, AHat{}, Phi432{});
    static_assert(std::is_same<decltype(lawf(Vec<float, 3>())), float>::value, "float law");
    Eigen::Vector2d x(0.3, 0.0);
    ed.initialize(Eigen::Matrix<double, 1, 1>(x(0)));
    ef.initialize(Vec<float, 1>(float(x(0))));
    auto ep = ed;
    Perturb pert;
    const long n = 5000;
    double err = 0.0, err_u = 0.0, smax = 0.0, dev = 0.0;
    double u = 0.0;
    for (long k = 1; k <= n; ++k) {
      const double t0 = (k - 1) * Ts;
      auto rhs = [&](double t, const Eigen::Vector2d& xx) {
        return plant.derivative(t, xx, Plant::Input::Constant(u), Plant::Disturbance::Constant(std::sin(2.0 * t)));
      };
      dobc::StepScratch<Eigen::Vector2d> sc(x);
      for (int j = 0; j < 10; ++j) dobc::Rk4::step(rhs, t0 + j * Ts / 10, x, Ts / 10, sc);
      CHECK(ed.step(Ts, Eigen::Matrix<double, 1, 1>(u), Eigen::Matrix<double, 1, 1>(x(0))) == dobc::StepStatus::ok);
      CHECK(ef.step(Ts, Vec<float, 1>(float(u)), Vec<float, 1>(float(x(0)))) == dobc::StepStatus::ok);
      perturbed_step(ep, pert, Ts, Eigen::Matrix<double, 1, 1>(u), Eigen::Matrix<double, 1, 1>(x(0)));
      dev = std::max(dev, std::abs(ep.disturbance_estimate()(0) - ed.disturbance_estimate()(0)));
      err = std::max(err, std::abs(double(ef.disturbance_estimate()(0)) - ed.disturbance_estimate()(0)));
      smax = std::max(smax, ed.state().cwiseAbs().maxCoeff());
      // the law in float on the float estimate against the double law on the same (cast) values
      const double uf = lawf(ef.state());
      err_u = std::max(err_u, std::abs(uf - lawd(ef.state().cast<double>())));
      u = lawd(ed.state());
    }
    const double tol = 2.0 * dev;
    report_error("ExtendedHighGainObserver<2,float> (4.32)", err, tol);
    CHECK(err <= tol);
    CHECK(err > 0.0);
    // ψ = (-σ̂ - b̂ + φ)/â: a few roundings of terms of size |b̂| + |φ| + |σ̂| <= S_u
    const double Su = 2.0 + std::exp(smax) + 3.0 * smax;
    report_error("SaturatedHighGainLaw<2,...,float>", err_u, 8.0 * eps_f * Su);
    CHECK(err_u <= 8.0 * eps_f * Su);
    CHECK(std::abs(double(lawf.bound()) - M) == 0.0);
    dobc_test::check_observer_conformance("ExtendedHighGainObserver<2,float>", ef, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 1>(0.2f));
    CHECK_THROWS_NAMING((dobc::make_extended_high_gain_observer<2, float>(1e-20, alpha, BHat{}, AHat{})),
                        "epsilon");  // α3/ε³ = 1e60: finite in double, not in float
  }

  // ================= 4. FiniteTimeDo, l = 3, L = 5, λ = (8, 3, 1.5, 1.1) (Chapter 4, Fig. 4.7) ====
  {
    using Plant = dobc::plants::Example4_40;
    const Plant plant;
    const auto dist = Plant::disturbance();
    const Eigen::Vector4d lam(8.0, 3.0, 1.5, 1.1);
    const double L = 5.0;
    auto fd = dobc::make_finite_time_do<2, 1, 1, 3>(Eigen::Vector2d(0.0, 1.0), lam, L,
                                                    F440<double>{plant.p.a1, plant.p.a2});
    auto ff = dobc::make_finite_time_do<2, 1, 1, 3, float>(Eigen::Vector2d(0.0, 1.0), lam, L,
                                                           F440<float>{float(plant.p.a1), float(plant.p.a2)});
    Eigen::Vector2d x(0.0, 0.0);
    fd.initialize(x);
    ff.initialize(x.cast<float>());
    auto fp = fd;
    Perturb pert;
    const long n = 8000;
    double err = 0.0, dev = 0.0;
    for (long k = 1; k <= n; ++k) {
      const double t0 = (k - 1) * Ts;
      auto rhs = [&](double t, const Eigen::Vector2d& xx) {
        return plant.derivative(t, xx, Plant::Input::Zero(), Plant::Disturbance::Constant(dist(t)));
      };
      dobc::StepScratch<Eigen::Vector2d> sc(x);
      for (int j = 0; j < 10; ++j) dobc::Rk4::step(rhs, t0 + j * Ts / 10, x, Ts / 10, sc);
      CHECK(fd.step(Ts, Eigen::Matrix<double, 1, 1>::Zero(), x) == dobc::StepStatus::ok);
      CHECK(ff.step(Ts, Vec<float, 1>::Zero(), x.cast<float>()) == dobc::StepStatus::ok);
      perturbed_step(fp, pert, Ts, Eigen::Matrix<double, 1, 1>::Zero(), x);
      if (k * Ts > 1.0) {  // after the finite-time transient
        err = std::max(err, std::abs(double(ff.disturbance_estimate()(0)) - fd.disturbance_estimate()(0)));
        dev = std::max(dev, std::abs(fp.disturbance_estimate()(0) - fd.disturbance_estimate()(0)));
      }
    }
    // (a rounding that flips the sign of the switching term λ_l L sign(.) changes z_l by
    // 2 λ_l L Ts = 0.011 at once; the perturbed double run sees the same flips, so dev holds it)
    const double tol = 2.0 * dev;
    report_error("FiniteTimeDo<2,1,1,3,float> (4.40), t > 1 s", err, tol);
    CHECK(err <= tol);
    CHECK(tol < 2.0 * lam(3) * L * Ts);
    CHECK(err > 0.0);
    dobc_test::check_observer_conformance("FiniteTimeDo<2,1,1,3,float> (4.40)", ff, Ts, Vec<float, 1>(0.3f),
                                          Vec<float, 2>(0.1f, -0.2f));
  }
  // ================= 5. the NDO's factored form (large observers, HarmonicNdo::factored_model) ===
  // u and d constant: v is linear in t, so the linear interpolation of the sampled step is exact
  // and the estimate follows d̂_k = d (1 - R(-λ Ts)^k) per channel, R the RK4 polynomial
  {
    using N12d = dobc::NonlinearDo<12, 6, 6, F12, G12, G12, P12, L12>;
    using N12f = dobc::NonlinearDo<12, 6, 6, F12, G12, G12, P12, L12, float>;
    static_assert(N12d::factored_model && N12f::factored_model, "the factored form");
    const double lambda = 20.0;
    N12d od(F12{}, G12{}, G12{}, P12{lambda}, L12{lambda});
    N12f of(F12{}, G12{}, G12{}, P12{lambda}, L12{lambda});
    Vec<double, 6> u, d;
    u << 0.5, -1.0, 0.25, 2.0, -0.75, 1.5;
    d << 1.0, -2.0, 0.5, 3.0, -1.5, 0.25;
    Vec<double, 12> x = Vec<double, 12>::Zero();
    x.tail<6>() << 0.1, 0.2, -0.3, 0.4, -0.5, 0.6;
    od.initialize(x);
    of.initialize(x.cast<float>());
    const double hl = -lambda * Ts;
    const double R = 1.0 + hl + hl * hl / 2.0 + hl * hl * hl / 6.0 + hl * hl * hl * hl / 24.0;
    double err_d = 0.0, err_f = 0.0;
    for (long k = 1; k <= 500; ++k) {
      const double t = k * Ts;
      Vec<double, 12> xk;  // the exact state of q'' = u + d
      xk.tail<6>() = x.tail<6>() + t * (u + d);
      xk.head<6>() = x.head<6>() + t * x.tail<6>() + 0.5 * t * t * (u + d);
      CHECK(od.step(Ts, u, xk) == dobc::StepStatus::ok);
      CHECK(of.step(Ts, u.cast<float>(), xk.cast<float>()) == dobc::StepStatus::ok);
      const Vec<double, 6> expect = d * (1.0 - std::pow(R, double(k)));
      err_d = std::max(err_d, (od.disturbance_estimate() - expect).cwiseAbs().maxCoeff());
      err_f = std::max(err_f, (of.disturbance_estimate().cast<double>() - expect).cwiseAbs().maxCoeff());
    }
    std::printf("NonlinearDo<12,6,6> factored form: |d_hat - d (1 - R^k)| double %.3g, float %.3g\n", err_d, err_f);
    CHECK(err_d < 1e-12);
    // float: d̂ = z + λ v with |λ v| <= 20 (2.3 + 0.6), each step rounds z and λ v
    CHECK(err_f < 100.0 * eps_f * lambda * 3.0);
    dobc_test::check_observer_conformance("NonlinearDo<12,6,6,float> (factored)", of, Ts,
                                          u.cast<float>(), x.cast<float>());
    // a stall: dt λ = 2 > 1 takes two sub-steps (the bound settles it, then ‖E‖∞ = λ)
    N12d o2 = od;
    CHECK(o2.error_rate_bound_at(o2.at(0.0, u, x)) >= o2.error_rate_at(o2.at(0.0, u, x)));
    CHECK(o2.error_rate_at(o2.at(0.0, u, x)) == lambda);
    CHECK(o2.step(0.1, u, x) == dobc::StepStatus::ok);
  }
  return dobc_test::report("test_float_nonlinear");
}
