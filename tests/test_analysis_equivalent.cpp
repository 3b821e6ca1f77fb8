// The equivalent linear controller of a composition (analysis/equivalent_controller.hpp,
// issue 30): the real component (dobc::Dobc, sampled update()) and the derived LTI system,
// driven with the same random measurement and reference (the applied input being the previous
// command), agree to round-off on every sample; the continuous forms agree at random states
// (Dobc::derivative() and output() against A X + B w and C X + D w). Compositions without an
// equivalent linear controller are refused, named.
#include <cmath>
#include <cstdio>
#include <dobc/analysis/equivalent_controller.hpp>
#include <dobc/controllers/adrc.hpp>
#include <dobc/controllers/setpoint_control.hpp>
#include <dobc/design/compensation_gain.hpp>
#include <dobc/design/geso.hpp>
#include <dobc/lti/frequency_response.hpp>
#include <complex>
#include <random>
#include <type_traits>

#include "support/check.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Matrix<double, 2, 1>;

// a reference value of type R (a double, or a 1-vector)
template <class R>
R ref(double r) {
  if constexpr (std::is_arithmetic_v<R>)
    return r;
  else
    return R(V1(r));
}

// max |u_component - u_lti| / max |u| over n random samples (y, r uniform in [-1, 1]; the
// first two samples zero, so that both start from the zero state: see the header comment)
template <class C>
double sampled_mismatch(C c, const dobc::analysis::LinearController& k, int n, unsigned seed,
                        double* umax_out = nullptr) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  const double Ts = k.Ts;
  V1 u_prev = V1::Zero();
  c.start(0.0, u_prev);
  u_prev = c.update(0.0, 0.0, V1::Zero(), ref<typename C::Reference>(0.0), u_prev);
  Eigen::VectorXd X = Eigen::VectorXd::Zero(k.ss.nx());
  double worst = 0.0, umax = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double y = i == 1 ? 0.0 : dist(gen), r = i == 1 ? 0.0 : dist(gen);
    const V1 u = c.update(i * Ts, Ts, V1(y), ref<typename C::Reference>(r), u_prev);
    Eigen::Vector2d w(y, r);
    const Eigen::VectorXd ul = k.ss.C * X + k.ss.D * w;
    X = k.ss.A * X + k.ss.B * w;
    worst = std::max(worst, std::abs(u(0) - ul(0)));
    umax = std::max(umax, std::abs(u(0)));
    u_prev = u;
  }
  if (umax_out) *umax_out = umax;
  return worst / umax;
}

// the continuous form: at random stacked states c, measurements and references, the
// composite's output() and derivative() against the LTI controller
template <class C>
double continuous_mismatch(const C& c, const dobc::analysis::LinearController& k, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    typename C::State x(k.ss.nx());
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = dist(gen);
    const double y = dist(gen), r = dist(gen);
    const V1 u = c.output(0.0, x, V1(y), ref<typename C::Reference>(r));
    typename C::State dx = x;
    c.derivative(0.0, x, V1(y), ref<typename C::Reference>(r), u, dx);
    const Eigen::Vector2d w(y, r);
    const Eigen::VectorXd ul = k.ss.C * Eigen::VectorXd(x) + k.ss.D * w;
    const Eigen::VectorXd dl = k.ss.A * Eigen::VectorXd(x) + k.ss.B * w;
    const double scale = 1.0 + std::abs(u(0)) + Eigen::VectorXd(dx).cwiseAbs().maxCoeff();
    worst = std::max(worst, std::abs(u(0) - ul(0)) / scale);
    worst = std::max(worst, (Eigen::VectorXd(dx) - dl).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

// a reference of type R from a vector (a double takes its first entry)
template <class R>
R ref_of(const Eigen::VectorXd& r) {
  if constexpr (std::is_arithmetic_v<R>)
    return r(0);
  else
    return R(r);
}

// sampled_mismatch for any number of measured and reference channels (one input)
template <class C>
double sampled_mismatch_n(C c, const dobc::analysis::LinearController& k, int n, unsigned seed,
                          double* umax_out = nullptr) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  const double Ts = k.Ts;
  const Eigen::Index ny = k.ny, nr = k.nr;
  using Meas = typename C::Measurement;
  using Ref = typename C::Reference;
  V1 u_prev = V1::Zero();
  c.start(0.0, u_prev);
  u_prev = c.update(0.0, 0.0, Meas(Eigen::VectorXd::Zero(ny)), ref_of<Ref>(Eigen::VectorXd::Zero(nr)),
                    u_prev);
  Eigen::VectorXd X = Eigen::VectorXd::Zero(k.ss.nx());
  double worst = 0.0, umax = 0.0;
  for (int i = 1; i <= n; ++i) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(ny + nr);
    if (i > 1)
      for (Eigen::Index j = 0; j < w.size(); ++j) w(j) = dist(gen);
    const V1 u = c.update(i * Ts, Ts, Meas(w.head(ny)), ref_of<Ref>(w.tail(nr)), u_prev);
    const Eigen::VectorXd ul = k.ss.C * X + k.ss.D * w;
    X = k.ss.A * X + k.ss.B * w;
    worst = std::max(worst, std::abs(u(0) - ul(0)));
    umax = std::max(umax, std::abs(u(0)));
    u_prev = u;
  }
  if (umax_out) *umax_out = umax;
  return worst / umax;
}

// continuous_mismatch for any number of measured and reference channels (one input)
template <class C>
double continuous_mismatch_n(const C& c, const dobc::analysis::LinearController& k,
                             unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  using Meas = typename C::Measurement;
  using Ref = typename C::Reference;
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    typename C::State x(k.ss.nx());
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = dist(gen);
    Eigen::VectorXd w(k.ny + k.nr);
    for (Eigen::Index j = 0; j < w.size(); ++j) w(j) = dist(gen);
    const Meas y(w.head(k.ny));
    const Ref r = ref_of<Ref>(w.tail(k.nr));
    const V1 u = c.output(0.0, x, y, r);
    typename C::State dx = x;
    c.derivative(0.0, x, y, r, u, dx);
    const Eigen::VectorXd ul = k.ss.C * Eigen::VectorXd(x) + k.ss.D * w;
    const Eigen::VectorXd dl = k.ss.A * Eigen::VectorXd(x) + k.ss.B * w;
    const double scale = 1.0 + std::abs(u(0)) + Eigen::VectorXd(dx).cwiseAbs().maxCoeff();
    worst = std::max(worst, std::abs(u(0) - ul(0)) / scale);
    worst = std::max(worst, (Eigen::VectorXd(dx) - dl).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

// sampled_mismatch for several inputs: max over the inputs and samples of |u - u_lti| / max |u|
template <class C>
double sampled_mismatch_mimo(C c, const dobc::analysis::LinearController& k, int n,
                             unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  const double Ts = k.Ts;
  const Eigen::Index ny = k.ny, nr = k.nr, nu = k.ss.ny();
  using In = typename C::Input;
  using Meas = typename C::Measurement;
  using Ref = typename C::Reference;
  In u_prev = In::Zero(nu);
  c.start(0.0, u_prev);
  u_prev = c.update(0.0, 0.0, Meas(Eigen::VectorXd::Zero(ny)), Ref(Eigen::VectorXd::Zero(nr)),
                    u_prev);
  Eigen::VectorXd X = Eigen::VectorXd::Zero(k.ss.nx());
  double worst = 0.0, umax = 0.0;
  for (int i = 1; i <= n; ++i) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(ny + nr);
    if (i > 1)
      for (Eigen::Index j = 0; j < w.size(); ++j) w(j) = dist(gen);
    const In u = c.update(i * Ts, Ts, Meas(w.head(ny)), Ref(w.tail(nr)), u_prev);
    const Eigen::VectorXd ul = k.ss.C * X + k.ss.D * w;
    X = k.ss.A * X + k.ss.B * w;
    worst = std::max(worst, (Eigen::VectorXd(u) - ul).cwiseAbs().maxCoeff());
    umax = std::max(umax, Eigen::VectorXd(u).cwiseAbs().maxCoeff());
    u_prev = u;
  }
  return worst / umax;
}
}  // namespace

int main() {
  namespace an = dobc::analysis;
  // (1) the README's ADRC loop, N = 2, exact ZOH ESO (b0 = 0.5, w_c = 10, w_o = 40, Ts = 1 ms)
  {
    dobc::AdrcSettings s;
    s.b0 = 0.5;
    s.omega_c = 10.0;
    s.omega_o = 40.0;
    s.Ts = 1e-3;
    const auto c = dobc::make_adrc<2>(s);
    const an::LinearController k = an::equivalent_controller(c);
    CHECK(k.Ts == 1e-3);
    CHECK(k.ss.nx() == 3 + 1 + 1);  // z (3), u_{k-1}, f_hat_{k-1}
    double umax = 0.0;
    const double e = sampled_mismatch(c, k, 3000, 1u, &umax);
    std::printf("ADRC N=2 ZOH: max |u - u_lti| / max |u| = %.3g (max |u| = %.3g)\n", e, umax);
    CHECK(e < 1e-11);
    CHECK(umax > 10.0);  // the inputs excite the controller
    // the loop form gives the same model
    const auto loop = dobc::make_adrc_loop<2>(s);
    const an::LinearController kl = an::equivalent_controller(loop);
    CHECK((kl.ss.A - k.ss.A).norm() == 0.0 && (kl.ss.D - k.ss.D).norm() == 0.0);
    // an integrator in the equivalent controller (the ESO's f_hat): a pole at z = 1
    const Eigen::VectorXcd p = k.ss.poles();
    double closest = 1e9;
    for (Eigen::Index i = 0; i < p.size(); ++i) closest = std::min(closest, std::abs(p(i) - 1.0));
    CHECK(closest < 1e-6);
  }
  // (2) ADRC N = 1, forward-Euler ESO, Ts = 10 ms
  {
    dobc::AdrcSettings s;
    s.b0 = 2.0;
    s.omega_c = 5.0;
    s.omega_o = 30.0;
    s.Ts = 0.01;
    s.method = dobc::EsoDiscretization::forward_euler;
    const auto c = dobc::make_adrc<1>(s);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch(c, k, 3000, 2u);
    std::printf("ADRC N=1 Euler: %.3g\n", e);
    CHECK(e < 1e-11);
  }
  // (3) the ESO law of (2.31) written as a lambda (u = -4 z1 - 4 z2 - z3 / b), Ts = 10 ms
  {
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    auto base = dobc::law<V1, V2, double>(
        [](double, const V2& xh, double r) { return V1(-4.0 * xh(0) - 4.0 * xh(1) + 4.0 * r); });
    const auto c = dobc::make_dobc_estimated(eso, base, -1.0);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch(c, k, 3000, 3u);
    std::printf("(2.31) law: %.3g\n", e);
    CHECK(e < 1e-11);
    CHECK_NEAR(k.ss.D(0, 1), 4.0, 1e-12);  // r enters with the law's 4
    // continuous form of the same composition
    const auto cc =
        dobc::make_dobc_estimated(dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.0), base, -1.0);
    const an::LinearController kc = an::equivalent_controller(cc);
    CHECK(kc.Ts == 0.0);
    const double ec = continuous_mismatch(cc, kc, 4u);
    std::printf("(2.31) law continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
  }
  // (4) FrequencyDob with a fractional delay (2 samples + 0.0037 s), Q of order 2, state
  // feedback baseline u = -3 (y - r), Kd = -1
  {
    Eigen::VectorXd num(1), den(3);
    num << 2.0;
    den << 1.0, 3.0, 2.0;
    const dobc::lti::TransferFunction gn(num, den, 0.0137);
    dobc::FrequencyDob<> dob(gn, dobc::q_binomial(2, 0.05), 0.005);
    CHECK(dob.delay_samples() == 2);
    dobc::StateFeedback<1, 1> base(V1(-3.0));
    const auto c = dobc::make_dobc(dob, base, -1.0);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch(c, k, 3000, 5u);
    std::printf("FrequencyDob delayed: %.3g\n", e);
    CHECK(e < 1e-11);
    // continuous form without the delay
    const dobc::lti::TransferFunction g0(num, den, 0.0);
    dobc::FrequencyDob<> dc(g0, dobc::q_binomial(2, 0.05), 0.0);
    const auto cc = dobc::make_dobc(dc, base, -1.0);
    const an::LinearController kc = an::equivalent_controller(cc);
    const double ec = continuous_mismatch(cc, kc, 6u);
    std::printf("FrequencyDob continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
    // refused: the continuous form of the delayed model
    dobc::FrequencyDob<> dd(gn, dobc::q_binomial(2, 0.05), 0.0);
    const auto cd = dobc::make_dobc(dd, base, -1.0);
    CHECK_THROWS_NAMING(an::equivalent_controller(cd), "observer");
  }
  // (5) the FOPDT DOB of Chapter 10 (K 9.98, T 11.965, theta 1.8 min, lambda 0.3, Ts 1/6 min:
  // 10 whole samples + 0.133 min) with a PI baseline (StateFeedbackIntegral)
  {
    dobc::FopdtDob dob = dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0);
    CHECK(dob.delay_samples() == 10);
    dobc::StateFeedbackIntegral<1, 1, 1> pi(V1(-0.1), V1(-0.02), V1(1.0));
    const auto c = dobc::make_dobc(dob, pi, -1.0);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch(c, k, 2000, 7u);
    std::printf("FOPDT DOB + PI: %.3g\n", e);
    CHECK(e < 1e-11);
    // continuous PI with an undelayed FOPDT DOB
    dobc::FopdtDob d0 = dobc::fopdt_dob(9.98, 11.965, 0.0, 0.3, 0.0);
    const auto cc = dobc::make_dobc(d0, pi, -1.0);
    const double ec = continuous_mismatch(cc, an::equivalent_controller(cc), 8u);
    std::printf("FOPDT DOB + PI continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
  }
  // (7) Chapter 1: the linear DO (2.22) for x' = -a x + u + d (a = 0.7, l = 10) with the
  // high-gain law k = 6 (dobc::basic_dobc), sampled at 10 ms and continuous
  {
    dobc::LinearDo<1, 1, 1> obs(V1(-0.7), V1(1.0), V1(1.0), V1(10.0), 0.01);
    obs.initialize(V1::Zero());
    const auto c = dobc::basic_dobc(6.0, 0.7, obs);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch(c, k, 3000, 9u);
    std::printf("Chapter 1 LinearDo sampled: %.3g\n", e);
    CHECK(e < 1e-11);
    dobc::LinearDo<1, 1, 1> oc(V1(-0.7), V1(1.0), V1(1.0), V1(10.0), 0.0);
    const auto cc = dobc::basic_dobc(6.0, 0.7, oc);
    const double ec = continuous_mismatch(cc, an::equivalent_controller(cc), 10u);
    std::printf("Chapter 1 LinearDo continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
  }
  // (8) the GeneralizedEso of Chapter 6 on a plant with a mismatched disturbance
  // (A = [0 1; -2 -3], B_u = e_2, B_d = e_1, C = e_1^T; observer poles -8, -9, -10), with the
  // estimated state feedback K_x = [-10 -5] and the compensation gain (6.15); sampled at
  // 5 ms and continuous. Then the same observer with the PI of (1.4) (IntegralControl) on the
  // measured output.
  {
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -2.0, -3.0;
    const Eigen::Vector2d Bu(0.0, 1.0), Bd(1.0, 0.0);
    const Eigen::RowVector2d C(1.0, 0.0);
    const Eigen::RowVector2d Kx(-10.0, -5.0);
    const Eigen::MatrixXd L = dobc::design::geso_gain(A, Bd, C, Eigen::Vector3d(-8.0, -9.0, -10.0));
    const Eigen::MatrixXd Kd = dobc::design::compensation_gain(A, Bu, C, Kx, Bd);
    using G = dobc::GeneralizedEso<2, 1, 1, 1>;
    const G gs(A, Bu, Bd, C, L, 0.005);
    const auto c = dobc::make_dobc_estimated(gs, dobc::StateFeedback<1, 2>(Kx), Kd);
    const an::LinearController k = an::equivalent_controller(c);
    CHECK(k.Ts == 0.005 && k.ny == 1 && k.nr == 2);
    CHECK(k.ss.nx() == 3 + 1 + 1 + 1);  // z (3), y_{k-1}, u_{k-1}, d_hat_{k-1}
    double umax = 0.0;
    const double e = sampled_mismatch_n(c, k, 3000, 11u, &umax);
    std::printf("GeneralizedEso + estimated state feedback, sampled: %.3g (max |u| = %.3g)\n", e,
                umax);
    CHECK(e < 1e-11);
    CHECK(umax > 1.0);
    const G gc(A, Bu, Bd, C, L, 0.0);
    const auto cc = dobc::make_dobc_estimated(gc, dobc::StateFeedback<1, 2>(Kx), Kd);
    const an::LinearController kc = an::equivalent_controller(cc);
    CHECK(kc.Ts == 0.0);
    const double ec = continuous_mismatch_n(cc, kc, 12u);
    std::printf("GeneralizedEso + estimated state feedback, continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
    // with the PI of (1.4) on the measured output (k0 = 20, k1 = 8, a = 2, anti-windup 0.5)
    const auto cp = dobc::make_dobc(gs, dobc::IntegralControl(20.0, 8.0, 2.0, 0.5), Kd);
    const an::LinearController kp = an::equivalent_controller(cp);
    CHECK(kp.ss.nx() == 3 + 1 + 3 + 1 + 1);  // z, y_{k-1}, [eta; e; u_b]_{k-1}, u_{k-1}, d_hat
    const double ep = sampled_mismatch_n(cp, kp, 3000, 13u);
    std::printf("GeneralizedEso + IntegralControl, sampled: %.3g\n", ep);
    CHECK(ep < 1e-11);
    const auto cpc = dobc::make_dobc(gc, dobc::IntegralControl(20.0, 8.0, 2.0, 0.5), Kd);
    const double epc = continuous_mismatch_n(cpc, an::equivalent_controller(cpc), 14u);
    std::printf("GeneralizedEso + IntegralControl, continuous: %.3g\n", epc);
    CHECK(epc < 1e-13);
  }
  // (9) Chapter 1: integral control (1.4) as the baseline of the linear DO (a = 0.7, l = 10,
  // k0 = 9, k1 = 6), sampled at 10 ms and continuous; a composition without the observer's
  // compensation is the PI alone, K(z) = k1 + k0 T/2 (z + 1)/(z - 1) from e to u: checked at
  // z = -1 and z = j (no pole there)
  {
    dobc::LinearDo<1, 1, 1> obs(V1(-0.7), V1(1.0), V1(1.0), V1(10.0), 0.01);
    obs.initialize(V1::Zero());
    const auto c = dobc::make_dobc(obs, dobc::IntegralControl(9.0, 6.0, 0.7), -1.0);
    const an::LinearController k = an::equivalent_controller(c);
    const double e = sampled_mismatch_n(c, k, 3000, 15u);
    std::printf("Chapter 1 LinearDo + IntegralControl sampled: %.3g\n", e);
    CHECK(e < 1e-11);
    dobc::LinearDo<1, 1, 1> oc(V1(-0.7), V1(1.0), V1(1.0), V1(10.0), 0.0);
    const auto cc = dobc::make_dobc(oc, dobc::IntegralControl(9.0, 6.0, 0.7), -1.0);
    const double ec = continuous_mismatch_n(cc, an::equivalent_controller(cc), 16u);
    std::printf("Chapter 1 LinearDo + IntegralControl continuous: %.3g\n", ec);
    CHECK(ec < 1e-13);
    // the PI's own transfer function: Kd = 0 removes the observer from u
    const auto c0 = dobc::make_dobc(obs, dobc::IntegralControl(9.0, 6.0, 0.7), 0.0);
    const an::LinearController k0 = an::equivalent_controller(c0);
    const dobc::lti::StateSpaceXd kf = k0.feedback();  // y -> u: -(k1 + k0 T/2 (z+1)/(z-1))
    for (const std::complex<double> z : {std::complex<double>(-1.0, 0.0), std::complex<double>(0.0, 1.0)}) {
      const std::complex<double> want = -(6.0 + 9.0 * 0.005 * (z + 1.0) / (z - 1.0));
      const std::complex<double> got = dobc::lti::evaluate(kf, z)(0, 0);
      std::printf("PI at z = (%g, %g): %.15g%+.15gj (want %.15g%+.15gj)\n", z.real(), z.imag(),
                  got.real(), got.imag(), want.real(), want.imag());
      CHECK(std::abs(got - want) < 1e-12);
    }
  }
  // (10) two inputs: the coupled 2x2 LinearDo DOBC of test_analysis_margins (C12), sampled at
  // 10 ms (x' = A x + u + d, full state, DO gain diag(5, 8), u = K (x - r) - d_hat)
  {
    Eigen::Matrix2d A2, K2;
    A2 << -1.0, 0.5, 0.3, -2.0;
    K2 << -4.0, -1.0, -0.5, -3.0;
    const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d Lg = Eigen::Vector2d(5.0, 8.0).asDiagonal();
    dobc::LinearDo<2, 2, 2> obs(A2, I2, I2, Lg, 0.01);
    obs.initialize(Eigen::Vector2d::Zero());
    const auto c = dobc::make_dobc(obs, dobc::StateFeedback<2, 2>(K2), Eigen::Matrix2d(-I2));
    const an::LinearController k = an::equivalent_controller(c);
    CHECK(k.ny == 2 && k.nr == 2 && k.ss.ny() == 2);
    const double e = sampled_mismatch_mimo(c, k, 3000, 17u);
    std::printf("2x2 LinearDo DOBC sampled: %.3g\n", e);
    CHECK(e < 1e-11);
  }
  // (6) refused: a law that is not linear
  {
    auto eso = dobc::LinearEso<2>::bandwidth(10.0, 1.0, 0.01);
    auto cubic = dobc::law<V1, V2, double>(
        [](double, const V2& xh, double) { return V1(-xh(0) * xh(0) * xh(0)); });
    const auto c = dobc::make_dobc_estimated(eso, cubic, -1.0);
    CHECK_THROWS_NAMING(an::equivalent_controller(c), "baseline");
    auto affine =
        dobc::law<V1, V2, double>([](double, const V2& xh, double) { return V1(1.0 - xh(0)); });
    const auto ca = dobc::make_dobc_estimated(eso, affine, -1.0);
    CHECK_THROWS_NAMING(an::equivalent_controller(ca), "baseline");
    auto timed = dobc::law<V1, V2, double>(
        [](double t, const V2& xh, double) { return V1(-(1.0 + t) * xh(0)); });
    const auto ct = dobc::make_dobc_estimated(eso, timed, -1.0);
    CHECK_THROWS_NAMING(an::equivalent_controller(ct), "baseline");
  }
  return dobc_test::report("test_analysis_equivalent");
}
