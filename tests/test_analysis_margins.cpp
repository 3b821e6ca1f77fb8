// Loop functions, margins and H-infinity norms (analysis/loop_analysis.hpp, issue 30) against
// Octave 7.3.0 + control 3.4.0 on 11 loops, sampled and continuous, with and without an input
// delay (margins, norms and Bode points of L). The reference numbers below were printed by
// scripts/analysis_reference.m, which builds every loop independently of dobc (the controllers
// written out from their equations, the ESO's gain by acker(), the FD-DOB's first-order hold by
// expm), so the test never needs Octave. Octave's margin() (polynomial roots) fails on the loops at
// Ts = 1 ms (poles clustered at z = 1: it finds no crossover) and on C10; the script's
// fzero-on-freqresp margins ("fz") are the reference there, and agree with margin() to 1e-11 where
// both work (C4-C9). Also: T = Q exactly for the FD-DOB loop without baseline at Gp = Gn (Chapter
// 2); the gain margin puts closed-loop poles on the stability boundary at the phase-crossover
// frequency, and the real component, in a simulated sampled loop with the loop gain multiplied by
// the gain margin, oscillates at that frequency with constant amplitude; named errors.
#include <cmath>
#include <complex>
#include <cstdio>
#include <dobc/analysis/loop_analysis.hpp>
#include <dobc/controllers/adrc.hpp>
#include <dobc/plants/linear_plant.hpp>
#include <dobc/sim/runner.hpp>
#include <dobc/sim/signals.hpp>
#include <initializer_list>
#include <limits>
#include <vector>

#include "support/check.hpp"

namespace {
namespace an = dobc::analysis;
using V1 = Eigen::Matrix<double, 1, 1>;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Ref {
  const char* name;
  double gm, pm, wgm, wpm, dm;  // Octave: gain margin, phase margin (deg), w_gm, w_pm, pm/w_pm
  double s, t, ks, ps;          // Octave: norm(., Inf) of S, T, K S, P S (-1: not computed)
};

void compare(const an::SisoLoop& loop, const Ref& r) {
  const an::Margins m = loop.margins();
  std::printf(
      "%s: gm %.12g (%.12g) w %.10g, pm %.12g (%.12g) w %.10g, dm %.10g, |S| %.10g, bw %.6g\n",
      r.name, m.gain_margin, r.gm, m.gain_margin_w, m.phase_margin_deg, r.pm, m.crossover_w,
      m.delay_margin, m.s_peak, m.bandwidth);
  const double tol = 1e-7;
  if (std::isinf(r.gm)) {
    CHECK(std::isinf(m.gain_margin));
  } else {
    CHECK_REL(m.gain_margin, r.gm, tol);
    CHECK_REL(m.gain_margin_w, r.wgm, tol);
  }
  CHECK_REL(m.phase_margin_deg, r.pm, tol);
  CHECK_REL(m.crossover_w, r.wpm, tol);
  CHECK_REL(m.delay_margin, r.dm, tol);
  // Octave's norm(sys, Inf) (SLICOT AB13DD) against the refined grid search
  CHECK_REL(m.s_peak, r.s, 1e-6);
  CHECK_REL(m.modulus_margin, 1.0 / r.s, 1e-6);
  // peak() includes the limit w -> infinity of a continuous loop (C12: |S| -> 1 and
  // |K S| -> |D_K| from below); hinf() with a callable searches the analysis range only
  if (r.t > 0) CHECK_REL(loop.peak('T').value, r.t, 1e-6);
  if (r.ks > 0) CHECK_REL(loop.peak('K').value, r.ks, 1e-6);
  if (r.ps > 0) CHECK_REL(loop.peak('P').value, r.ps, 1e-6);
  if (r.t > 0 && loop.sample_time() > 0.0)  // the callable form, where the range is all
    CHECK_REL(loop.hinf([&](double w) { return std::abs(loop.T(w)); }).value, r.t, 1e-6);
}

// Octave's bode(L, [1, 10, 100]): magnitudes (dB) then phases (deg, unwrapped by Octave: the
// comparison is of the complex values)
void check_bode(const an::SisoLoop& loop, const char* name, std::initializer_list<double> ref) {
  const double* r = ref.begin();
  const double w[3] = {1.0, 10.0, 100.0};
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    const std::complex<double> want =
        std::polar(std::pow(10.0, r[i] / 20.0), r[3 + i] * 3.14159265358979323846 / 180.0);
    worst = std::max(worst, std::abs(loop.L(w[i]) - want) / std::abs(want));
  }
  std::printf("%s: Bode points of L within %.3g (relative) of Octave's\n", name, worst);
  CHECK(worst < 1e-9);
}

dobc::AdrcSettings adrc(double b0, double wc, double wo, double Ts, bool euler = false) {
  dobc::AdrcSettings s;
  s.b0 = b0;
  s.omega_c = wc;
  s.omega_o = wo;
  s.Ts = Ts;
  if (euler) s.method = dobc::EsoDiscretization::forward_euler;
  return s;
}

dobc::lti::StateSpaceXd tf_ss(std::initializer_list<double> num,
                              std::initializer_list<double> den) {
  Eigen::VectorXd n(num.size()), d(den.size());
  int i = 0;
  for (double v : num) n(i++) = v;
  i = 0;
  for (double v : den) d(i++) = v;
  return dobc::lti::realize(dobc::lti::TransferFunction(n, d));
}
}  // namespace

int main() {
  // the plant 0.5/s^2 as a LinearPlant (disturbance at the input)
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0.0, 0.5);
  const dobc::plants::LinearPlant<2, 1, 1, 1> dint(A, B, B, Eigen::RowVector2d(1.0, 0.0));
  const dobc::lti::StateSpaceXd P2 = an::plant_model(dint);
  const dobc::lti::StateSpaceXd P1 = tf_ss({2.0}, {1.0, 1.0});
  const dobc::lti::StateSpaceXd Pm = tf_ss({0.5}, {1.0, 0.4, 1.0});

  // C1-C3: ADRC N = 2 (b0 0.5, w_c 10), exact-ZOH ESO, Ts = 1 ms; input delay 0, 2, 3 samples
  const Ref c1{"C1",
               4.78525279448418,
               38.9260731844403,
               76.5769135435905,
               23.6279209630944,
               0.0287536149711152,
               1.68376928361938,
               1.65255138777286,
               3243.23894183533,
               0.002630548357278};
  const Ref c2{"C2",
               3.81560264516756,
               36.2185128847323,
               67.2899032850752,
               23.6279209630944,
               0.0267536149711152,
               1.81318797695607,
               1.71547908654634,
               3311.23340309626,
               0.00263713097497811};
  const Ref c3{"C3",
               2.81027318464623,
               43.3133950381303,
               192.857714704176,
               78.1179449115825,
               0.00967717922543892,
               1.85509992648054,
               1.3560117098462,
               41173.1347731934,
               0.000410300955004593};
  const an::LinearController k1 =
      an::equivalent_controller(dobc::make_adrc<2>(adrc(0.5, 10, 40, 1e-3)));
  compare(an::SisoLoop(P2, 0.0, k1), c1);
  check_bode(an::SisoLoop(P2, 0.0, k1), "C1",
             {59.016143905741, 9.02270997028591, -18.3201586444759, 104.653690191766,
              200.385774082724, 163.233579528819});
  compare(an::SisoLoop(P2, 2e-3, k1), c2);
  check_bode(an::SisoLoop(P2, 2e-3, k1), "C2",
             {59.016143905741, 9.02270997028591, -18.3201586444759, 104.53909863274,
              199.239858492462, 151.774423626203});
  compare(an::SisoLoop(P2, 3e-3,
                       an::equivalent_controller(dobc::make_adrc<2>(adrc(0.5, 10, 200, 1e-3)))),
          c3);
  // the delay margin is the added delay that puts the loop on the boundary: C1 + 2 samples
  // loses exactly 2 ms of it (the crossover does not move)
  CHECK_NEAR(c1.dm - c2.dm, 2e-3, 1e-12);

  // C4: ADRC N = 1, forward-Euler ESO (b0 2, w_c 5, w_o 30, Ts 10 ms), plant 2/(s+1); the
  // phase crossover is the Nyquist frequency pi/Ts
  const Ref c4{"C4",
               22.9301273882167,
               70.5713031188662,
               314.159265358979,
               18.2543963987633,
               0.0674742440089995,
               1.14682081998862,
               1.09996016565026,
               9.58342255958341,
               0.109569896953772};
  compare(an::SisoLoop(P1, 0.0,
                       an::equivalent_controller(dobc::make_adrc<1>(adrc(2, 5, 30, 0.01, true)))),
          c4);
  // C5: the same with the exact-ZOH ESO and one sample of input delay
  const Ref c5{"C5",
               5.18169276081197,
               54.7945352612332,
               68.4164417811272,
               18.1309271263591,
               0.0527466160855226,
               1.47288346491574,
               1.15359988115931,
               12.2388980546567,
               0.121828227245599};
  compare(
      an::SisoLoop(P1, 0.01, an::equivalent_controller(dobc::make_adrc<1>(adrc(2, 5, 30, 0.01)))),
      c5);

  // C6: continuous ADRC N = 2 on 0.5/(s^2 + 0.4 s + 1); C7: with an input delay of 10 ms
  {
    const auto eso = dobc::LinearEso<2>::bandwidth(40.0, 0.5, 0.0);
    dobc::AdrcLaw<2> law;
    law.kp = 100.0;
    law.kd = 20.0;
    law.b0 = 0.5;
    const dobc::Adrc<2> c(eso, dobc::AdrcBaseline<2>(law), -1.0 / 0.5);
    const an::LinearController k = an::equivalent_controller(c);
    CHECK(k.Ts == 0.0);
    const Ref c6{"C6",
                 4.84123638444729,
                 39.9470373277055,
                 76.91129554671,
                 23.6081287768242,
                 0.029532511211561,
                 1.66359536555356,
                 1.60825312952447,
                 3224.64950262633,
                 0.00261552689562693};
    compare(an::SisoLoop(Pm, 0.0, k), c6);
    check_bode(an::SisoLoop(Pm, 0.0, k), "C6",
               {66.9125811772786, 9.07056129357542, -18.356598698199, -165.318826473321,
                -157.155026448737, -196.550835783442});
    const Ref c7{"C7",
                 2.20362406908521,
                 26.4205759165717,
                 46.1537931654858,
                 23.6081287768242,
                 0.019532511211561,
                 2.54101631668567,
                 -1,
                 -1,
                 -1};
    compare(an::SisoLoop(Pm, 0.01, k), c7);
  }

  // C8, C9: continuous FD-DOB, Gn = 2/(s^2+3s+2), Q = 1/(0.05 s + 1)^2, u_b = -3 (y - r),
  // Kd = -1; C8 at Gp = Gn, C9 at Gp = 2.5/(s^2 + 2 s + 2); C11: ||W T||inf of C8
  const dobc::lti::TransferFunction gn(Eigen::VectorXd::Constant(1, 2.0),
                                       (Eigen::VectorXd(3) << 1.0, 3.0, 2.0).finished());
  const dobc::StateFeedback<1, 1> sf(V1(-3.0));
  {
    const auto c =
        dobc::make_dobc(dobc::FrequencyDob<>(gn, dobc::q_binomial(2, 0.05), 0.0), sf, -1.0);
    const an::LinearController k = an::equivalent_controller(c);
    const Ref c8{"C8",
                 kInf,
                 72.3055673388262,
                 0,
                 9.47608768626752,
                 0.13317418109309,
                 1.16365142185293,
                 1.17677357405668,
                 203,
                 0.0655332784675667};
    const an::SisoLoop l8(dobc::lti::realize(gn), 0.0, k);
    compare(l8, c8);
    check_bode(l8, "C8",
               {27.9036719511497, -0.460256443321648, -28.4776105394117, -135.731016059247,
                -108.073757644659, -158.512804014305});
    const Ref c9{"C9",
                 kInf,
                 65.5108007904989,
                 0,
                 12.0324191295779,
                 0.0950248787961248,
                 1.2134276639103,
                 1.17582931771475,
                 203,
                 0.0644408656016328};
    compare(an::SisoLoop(tf_ss({2.5}, {1.0, 2.0, 2.0}), 0.0, k), c9);
    const dobc::lti::TransferFunction W((Eigen::VectorXd(2) << 0.5, 0.5).finished(),
                                        (Eigen::VectorXd(2) << 0.05, 1.0).finished());
    const double wt = l8.robust_stability(W).value;
    std::printf("C11: ||W T||inf = %.12g (Octave 3.95582440697466)\n", wt);
    CHECK_REL(wt, 3.95582440697466, 1e-6);
  }
  // C10: the sampled FD-DOB (Ts = 5 ms) with the model's delay 10 ms (2 samples), Gp = Gn
  {
    const dobc::lti::TransferFunction gd(gn.num, gn.den, 0.01);
    const auto c =
        dobc::make_dobc(dobc::FrequencyDob<>(gd, dobc::q_binomial(2, 0.05), 0.005), sf, -1.0);
    const Ref c10{"C10",
                  9.3992455838888,
                  68.4072789699235,
                  54.7552585345409,
                  8.43427783825085,
                  0.141557140190564,
                  1.25739525045291,
                  1.20715288764654,
                  202.534339273728,
                  0.0755671498269614};
    const an::SisoLoop l10(dobc::lti::realize(gn), 0.01, an::equivalent_controller(c));
    compare(l10, c10);
    check_bode(l10, "C10",
               {26.8821937532633, -1.41933202522645, -28.4891367330731, -136.250121543448,
                -113.405761937415, -228.146983923698});
  }

  // Chapter 2: with no baseline and Gp = Gn (no delay) the FD-DOB loop has T = Q exactly
  // (u = -d_hat: L = Q/(1 - Q)), so ||W T||inf is the book's ||W Q||inf
  {
    auto zero = dobc::law<V1, V1, V1>([](double, const V1&, const V1&) { return V1(0.0); });
    const dobc::lti::TransferFunction q = dobc::q_binomial(2, 0.05);
    const auto c = dobc::make_dobc(dobc::FrequencyDob<>(gn, q, 0.0), zero, -1.0);
    const an::SisoLoop l(dobc::lti::realize(gn), 0.0, an::equivalent_controller(c));
    double worst = 0.0;
    for (double w : {0.1, 1.0, 7.0, 20.0, 100.0, 1e3})
      worst =
          std::max(worst, std::abs(l.T(w) - q.evaluate({0.0, w})) / std::abs(q.evaluate({0.0, w})));
    std::printf("T = Q: max relative difference %.3g\n", worst);
    CHECK(worst < 1e-12);
  }

  // the gain margin is exact: the sampled loop C1 with its plant gain times gm has a
  // closed-loop pole pair on the unit circle at e^{+-j w_gm Ts}; the real ADRC component in a
  // simulated sampled loop (exact ZOH plant) then oscillates at w_gm with constant amplitude
  {
    const an::Margins m = an::SisoLoop(P2, 0.0, k1).margins();
    dobc::lti::StateSpaceXd Pg = P2;
    Pg.B *= m.gain_margin;
    const an::SisoLoop lg(Pg, 0.0, k1);
    const Eigen::VectorXcd p = lg.closed_loop_poles();
    double rmax = 0.0, ang = 0.0;
    for (Eigen::Index i = 0; i < p.size(); ++i)
      if (std::abs(p(i)) > rmax) {
        rmax = std::abs(p(i));
        ang = std::abs(std::arg(p(i)));
      }
    std::printf("gm x loop: max |pole| = %.15g at angle/Ts = %.10g (w_gm %.10g)\n", rmax,
                ang / 1e-3, m.gain_margin_w);
    CHECK_NEAR(rmax, 1.0, 1e-9);
    CHECK_REL(ang / 1e-3, m.gain_margin_w, 1e-7);
    CHECK(!lg.closed_loop_stable() || rmax < 1.0);
    // simulation: x+ = Phi x + Gamma u (the ZOH plant from the loop model), the real component
    const dobc::lti::StateSpaceXd& pd = lg.plant();
    auto c = dobc::make_adrc<2>(adrc(0.5, 10, 40, 1e-3));
    c.start(0.0, V1::Zero());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(pd.nx());
    x(0) = 0.01;
    V1 u = V1::Zero();
    const int n = 20000;
    std::vector<double> y(n);
    for (int i = 0; i < n; ++i) {
      const double yi = (pd.C * x)(0);
      y[i] = yi;
      u = c.update(i * 1e-3, i == 0 ? 0.0 : 1e-3, V1(yi), 0.0, u);
      x = pd.A * x + pd.B * u(0);
    }
    // amplitude over [8, 12] s and [16, 20] s, period from the zero crossings after 8 s
    auto amp = [&](int a, int b) {
      double v = 0.0;
      for (int i = a; i < b; ++i) v = std::max(v, std::abs(y[i]));
      return v;
    };
    const double a1 = amp(8000, 12000), a2 = amp(16000, 20000);
    int first = -1, last = -1, count = 0;
    for (int i = 8001; i < n; ++i)
      if ((y[i - 1] < 0.0) != (y[i] < 0.0)) {
        if (first < 0) first = i;
        last = i;
        ++count;
      }
    const double w_sim = 3.14159265358979323846 * (count - 1) / ((last - first) * 1e-3);
    std::printf("simulated at gm: amplitude %.6g -> %.6g, w = %.6g rad/s (w_gm %.6g)\n", a1, a2,
                w_sim, m.gain_margin_w);
    CHECK(a1 > 1e-4);
    CHECK_NEAR(a2 / a1, 1.0, 0.02);
    CHECK_REL(w_sim, m.gain_margin_w, 0.01);
  }

  // the delay margin, in the time domain: C1 with its computed delay margin (28.75 ms: 28
  // samples and a fraction) added as an input delay. The exact sampled loop (the delayed ZOH
  // plant) then has its pole pair on the unit circle at e^{+-j w_c Ts} to within what the
  // fractional part costs (a fractional delay of a held input is not a pure phase shift of the
  // sampled loop: stated and bounded here), and the real ADRC loop (dobc::make_adrc_loop) in
  // the runner's sampled loop — the plant integrated between the samples by RK4 and the delay
  // applied exactly to the held input — oscillates at the crossover w_c with constant
  // amplitude; 0.9 and 1.1 times the delay margin decay and grow.
  {
    const an::Margins m = an::SisoLoop(P2, 0.0, k1).margins();
    const double dm = m.delay_margin, wc = m.delay_margin_w, Ts = 1e-3;
    const an::SisoLoop ld(P2, dm, k1);
    const Eigen::VectorXcd p = ld.closed_loop_poles();
    double rmax = 0.0, ang = 0.0;
    for (Eigen::Index i = 0; i < p.size(); ++i)
      if (std::abs(p(i)) > rmax) {
        rmax = std::abs(p(i));
        ang = std::abs(std::arg(p(i)));
      }
    std::printf("dm %.10g s added: max |pole| - 1 = %.3g at angle/Ts = %.10g (w_c %.10g)\n", dm,
                rmax - 1.0, ang / Ts, wc);
    CHECK(std::abs(rmax - 1.0) < 1e-6);
    CHECK_REL(ang / Ts, wc, 1e-4);
    // the whole-sample part of a delay is exact: 28 samples added (below the margin) keep the
    // loop stable, 29 (above it) destabilise it
    CHECK(an::SisoLoop(P2, 28e-3, k1).closed_loop_stable());
    CHECK(!an::SisoLoop(P2, 29e-3, k1).closed_loop_stable());
    // simulation: amplitude over [8, 12] s and [16, 20] s, frequency from the zero crossings
    auto run = [&](double theta, double& ratio, double& w_sim) {
      namespace sg = dobc::signals;
      auto sim = dobc::sim::simulate(dint, dobc::make_adrc_loop<2>(adrc(0.5, 10, 40, Ts)),
                                     sg::constant(0.0), sg::constant(0.0));
      sim.input_delay(theta);
      std::vector<double> y;
      y.reserve(20001);
      sim.run_sampled(0.0, 20.0, Ts, 4, Eigen::Vector2d(0.01, 0.0),
                      [&](const auto& smp) { y.push_back(smp.x(0)); });
      auto amp = [&](std::size_t a, std::size_t b) {
        double v = 0.0;
        for (std::size_t i = a; i < b && i < y.size(); ++i) v = std::max(v, std::abs(y[i]));
        return v;
      };
      ratio = amp(16000, 20000) / amp(8000, 12000);
      long first = -1, last = -1, count = 0;
      for (std::size_t i = 8001; i < y.size(); ++i)
        if ((y[i - 1] < 0.0) != (y[i] < 0.0)) {
          if (first < 0) first = static_cast<long>(i);
          last = static_cast<long>(i);
          ++count;
        }
      w_sim = 3.14159265358979323846 * static_cast<double>(count - 1) /
              (static_cast<double>(last - first) * Ts);
      return amp(8000, 12000);
    };
    double ratio = 0.0, w_sim = 0.0, r_lo = 0.0, r_hi = 0.0, w_dummy = 0.0;
    const double a1 = run(dm, ratio, w_sim);
    run(0.9 * dm, r_lo, w_dummy);
    run(1.1 * dm, r_hi, w_dummy);
    std::printf("simulated with dm: amplitude %.6g, ratio over 8 s %.6f, w = %.6g rad/s (w_c "
                "%.6g); 0.9 dm ratio %.4g, 1.1 dm ratio %.4g\n",
                a1, ratio, w_sim, wc, r_lo, r_hi);
    CHECK(a1 > 1e-4);
    CHECK_NEAR(ratio, 1.0, 0.02);
    CHECK_REL(w_sim, wc, 0.01);
    CHECK(r_lo < 0.5);
    CHECK(r_hi > 2.0);
  }

  // C12, loop-at-a-time (two inputs): the continuous LinearDo DOBC of the 2x2 plant
  // x' = A x + u + d (A = [-1 0.5; 0.3 -2], full state measured), DO gain diag(5, 8), the
  // baseline u = K x (K = [-4 -1; -0.5 -3]), K_d = -I; each loop broken at its input with the
  // other closed, against Octave (feedback() closing the other channel; margin() works here)
  {
    Eigen::Matrix2d A2, K2;
    A2 << -1.0, 0.5, 0.3, -2.0;
    K2 << -4.0, -1.0, -0.5, -3.0;
    const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d Lg = Eigen::Vector2d(5.0, 8.0).asDiagonal();
    const dobc::lti::StateSpaceXd P22(A2, I2, I2, Eigen::Matrix2d::Zero());
    auto make = [&](double Ts) {
      return dobc::make_dobc(dobc::LinearDo<2, 2, 2>(A2, I2, I2, Lg, Ts),
                             dobc::StateFeedback<2, 2>(K2), Eigen::Matrix2d(-I2));
    };
    const an::LinearController k22 = an::equivalent_controller(make(0.0));
    CHECK(k22.ny == 2 && k22.ss.ny() == 2);
    const Ref c12a{"C12 L1", kInf, 79.679108274594, 0, 9.33472867423042, 0.148977311818801,
                   1.0, 1.08037456727544, 9.0, 0.1};
    const Ref c12b{"C12 L2", kInf, 82.3706826811361, 0, 11.3749047387813, 0.126386959092488,
                   1.0, 1.03981827648539, 11.0, 0.0768957326491981};
    const an::SisoLoop l1(P22, 0.0, k22, 0, 0), l2(P22, 0.0, k22, 1, 1);
    compare(l1, c12a);
    check_bode(l1, "C12 L1",
               {25.3764838960983, -0.637076217980339, -20.9122491409852, -114.508116627202,
                -99.6863588848874, -91.005469234541});
    compare(l2, c12b);
    CHECK(std::isinf(l1.margins().s_peak_w));  // the supremum of |S| is the limit w -> inf
    check_bode(l2, "C12 L2",
               {25.244071393469, 1.19750922602438, -19.1681212018882, -100.693834490507,
                -98.5260445325088, -90.9237578881863});
    // a decoupled plant with diagonal gains: loop-at-a-time is the SISO loop of the channel
    const Eigen::Matrix2d Ad = Eigen::Vector2d(-1.0, -2.0).asDiagonal(),
                          Kdg = Eigen::Vector2d(-4.0, -3.0).asDiagonal();
    const dobc::lti::StateSpaceXd Pdg(Ad, I2, I2, Eigen::Matrix2d::Zero());
    const auto cdg = dobc::make_dobc(dobc::LinearDo<2, 2, 2>(Ad, I2, I2, Lg, 0.0),
                                     dobc::StateFeedback<2, 2>(Kdg), Eigen::Matrix2d(-I2));
    const an::SisoLoop ldg(Pdg, 0.0, an::equivalent_controller(cdg), 1, 1);
    const auto c1d = dobc::make_dobc(dobc::LinearDo<1, 1, 1>(V1(-2.0), V1(1.0), V1(1.0), V1(8.0), 0.0),
                                     dobc::StateFeedback<1, 1>(V1(-3.0)), -1.0);
    const an::SisoLoop l1d(tf_ss({1.0}, {1.0, 2.0}), 0.0, an::equivalent_controller(c1d));
    double worst = 0.0;
    for (double w : {0.1, 1.0, 10.0, 100.0})
      worst = std::max(worst, std::abs(ldg.L(w) - l1d.L(w)) / std::abs(l1d.L(w)));
    std::printf("decoupled 2x2, loop 2 against the SISO loop: %.3g\n", worst);
    CHECK(worst < 1e-12);
    // sampled at 10 ms with 2 samples of input delay on both inputs: loop i's gain margin
    // (the controller's output i times gm) puts a closed-loop pole on the unit circle at the
    // angle w_gm Ts, the other loop closed
    const an::LinearController ks = an::equivalent_controller(make(0.01));
    CHECK(ks.Ts == 0.01);
    for (Eigen::Index i = 0; i < 2; ++i) {
      const an::SisoLoop li(P22, 0.02, ks, i, i);
      const an::Margins m = li.margins();
      const Eigen::VectorXcd p = li.closed_loop_poles(m.gain_margin);
      double rmax = 0.0, ang = 0.0;
      for (Eigen::Index j = 0; j < p.size(); ++j)
        if (std::abs(p(j)) > rmax) {
          rmax = std::abs(p(j));
          ang = std::abs(std::arg(p(j)));
        }
      std::printf("C12 sampled, loop %d: GM %.10g at %.10g rad/s, PM %.6g; max |pole| at gm "
                  "%.15g, angle/Ts %.10g\n",
                  static_cast<int>(i) + 1, m.gain_margin, m.gain_margin_w, m.phase_margin_deg,
                  rmax, ang / 0.01);
      CHECK(std::isfinite(m.gain_margin) && m.gain_margin > 1.0);
      CHECK_NEAR(rmax, 1.0, 1e-9);
      CHECK_REL(ang / 0.01, m.gain_margin_w, 1e-7);
      CHECK(li.closed_loop_stable());
    }
  }

  // named errors: an unstable closed loop has no margins; a 2-input plant with a
  // single-output controller; a sampled loop with feed-through
  {
    dobc::lti::StateSpaceXd Pneg = P2;
    Pneg.B *= -1.0;
    const an::SisoLoop bad(Pneg, 0.0, k1);
    CHECK(!bad.closed_loop_stable());
    CHECK_THROWS_NAMING(bad.margins(), "loop");
    dobc::lti::StateSpaceXd P2x2(Eigen::Matrix2d::Identity() * -1.0, Eigen::Matrix2d::Identity(),
                                 Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero());
    CHECK_THROWS_NAMING(an::SisoLoop(P2x2, 0.0, k1), "plant");
    dobc::lti::StateSpaceXd Pd = P1;
    Pd.D(0, 0) = 1.0;
    CHECK_THROWS_NAMING(an::SisoLoop(Pd, 0.0, k1), "plant");
    CHECK_THROWS_NAMING(an::SisoLoop(P1, -1.0, k1), "input_delay");
  }
  return dobc_test::report("test_analysis_margins");
}
