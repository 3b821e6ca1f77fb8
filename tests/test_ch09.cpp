// Chapter 9 end to end (examples (9.25) and (9.26)): the numbers behind Figures 9.2-9.5 and
// 9.7-9.8, from the same scenario code as examples/ch09_sliding_mode.cpp (sampled-data, Ts =
// 1 ms, the figures' reference), against closed forms of the sliding motions:
//   SMC on s = 0: x1' = -c x1 + d (9.4) -> offset d/c under a constant d;
//   SMC with k < c|d|: off the surface for good, x2 -> k/c, x1' -> k/c + d (by hand);
//   I-SMC with k < c1|d|: x2 -> -d, x1 -> (k + c1 d)/c2 (by hand, from (9.6) with sgn = -1);
//   NTSMC on s = 0: x1' = -(β x1)^{q/p} + d (9.30) -> x1 = d^{p/q}/β under a constant d;
//   DO-LSMC (DOB-SMC with the NDO (9.10)) under d = 0.2 sin 2πt: x1 = s d /((s + c)(s + l)).
// Values labelled PROPOSED (a(x), the DOB-SMC row, the NTSMC and FTDO gains, Ts) are listed in
// examples/scenarios/ch09.hpp and docs/parameters.md.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "../examples/scenarios/ch09.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"

namespace {

double mean_over(const ch09::Trace& tr, const char* col, double t0, double t1) {
  const auto& t = tr.log.time();
  const auto& v = tr.log.column(col);
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) {
      s += v[i];
      ++n;
    }
  return s / n;
}
double at(const ch09::Trace& tr, const char* col, double t) {
  const auto& ts = tr.log.time();
  std::size_t i = 0;
  while (i + 1 < ts.size() && ts[i] < t - 1e-9) ++i;
  return tr.log.column(col)[i];
}
double signed_power_q(double v) { return dobc::signed_power(v, 3.0 / 5.0); }  // q/p
bool all_finite(const ch09::Trace& tr) {
  for (std::size_t c = 0; c < tr.log.names().size(); ++c)
    for (double v : tr.log.column(c))
      if (!std::isfinite(v)) return false;
  return true;
}
/// The samples of `tr` with t <= t_to, columns renamed col -> name (for an axis check of a
/// part of a curve).
dobc::sim::Log window(const ch09::Trace& tr, const char* col, double t_from, double t_to) {
  dobc::sim::Log l{"v"};
  const auto& t = tr.log.time();
  for (std::size_t i = 0; i < t.size() && t[i] <= t_to; ++i)
    if (t[i] >= t_from) l.record(t[i], {tr.log.column(col)[i]});
  return l;
}
dobc::sim::Log until(const ch09::Trace& tr, const char* col, double t_to) {
  return window(tr, col, 0.0, t_to);
}

}  // namespace

int main() {
  const ch09::Setup su;

  // ---- scenario 1 (Table 9.1, Figs. 9.2-9.3) ------------------------------------------------
  const ch09::Scenario s1 = ch09::scenario1();
  const ch09::Runs925 r1 = ch09::run_925(su, s1);
  CHECK(r1.smc.log.rows() == 10001);
  CHECK(all_finite(r1.smc) && all_finite(r1.ismc) && all_finite(r1.dobsmc));
  {
    // Remark 9.4, sampled form: d̂ stays at the NDO's discretisation error (d = 0), so DOB-SMC
    // follows SMC before 6 s to that accuracy (x interpolated linearly inside the NDO's RK4)
    CHECK(ch09::max_diff_before(r1.dobsmc, r1.smc, "x1", s1.t_d) < 2e-6);
    CHECK(std::abs(at(r1.dobsmc, "dhat", 5.999)) < 1e-6);
    // SMC keeps the offset of its sliding motion (9.4): x1 -> d/c, x2 -> -d; the sampled law
    // chatters in a layer |s| = O(k Ts) around s = 0, which shifts the mean by < 1e-3
    const dobc::Smc<ch09::Plant1> smc(ch09::Plant1{}, su.c, s1.k);
    CHECK_NEAR(mean_over(r1.smc, "x1", 9.0, 10.0), smc.sliding_offset(s1.d), 1e-3);
    CHECK_NEAR(smc.sliding_offset(s1.d), 0.1, 1e-15);
    CHECK_NEAR(mean_over(r1.smc, "x2", 9.0, 10.0), -s1.d, 5e-3);
    const ch09::Metrics m_dob = ch09::metrics(r1.dobsmc, s1.t_d, 9.0);
    const ch09::Metrics m_ismc = ch09::metrics(r1.ismc, s1.t_d, 9.0);
    const ch09::Metrics m_smc = ch09::metrics(r1.smc, s1.t_d, 9.0);
    CHECK(m_dob.ss_x1 < 1e-4);      // DOB-SMC removes the mismatched offset
    CHECK(m_smc.ss_x1 > 0.09);      // SMC does not
    CHECK(std::isinf(m_smc.settle));
    // "the proposed method exhibits a much quicker convergence rate than the I-SMC method"
    CHECK(m_dob.settle < 0.5 * m_ismc.settle);
    // "integral action ... causes undesired overshoot": I-SMC's x1 overshoots zero by > 0.2
    const auto& x1i = r1.ismc.log.column("x1");
    CHECK(*std::max_element(x1i.begin(), x1i.end()) > 0.2);
    // book axes (Fig. 9.2 (a) x1 in [-1, 0.5], (b) x2 in [-1, 1.5]; Fig. 9.3 u in [-8, 6])
    for (const ch09::Trace* tr : {&r1.dobsmc, &r1.ismc, &r1.smc}) {
      CHECK_AXIS_RANGE("Fig. 9.2(a)", tr->log, -1.0, 0.5, "x1");
      CHECK_AXIS_RANGE("Fig. 9.2(b)", tr->log, -1.0, 1.5, "x2");
      CHECK_AXIS_RANGE("Fig. 9.3", tr->log, -8.0, 6.0, "u");
    }
  }

  // ---- scenario 2 (Table 9.2, Figs. 9.4-9.5): k = 1 ---------------------------------------
  const ch09::Scenario s2 = ch09::scenario2();
  const ch09::Runs925 r2 = ch09::run_925(su, s2);
  CHECK(all_finite(r2.smc) && all_finite(r2.ismc) && all_finite(r2.dobsmc));
  {
    const ch09::Metrics m_dob = ch09::metrics(r2.dobsmc, s2.t_d, 5.0);
    // DOB-SMC with k = 1 still rejects d = -0.5 (it needs k > (c + l)|e_d| only once e_d has
    // decayed, Theorem 9.1 / Remark 9.3)
    CHECK(m_dob.ss_x1 < 1e-4);
    // SMC with k = 1 < c|d| = 2.5 leaves the surface for good: x2 -> k/c, x1' -> k/c + d
    const double rate = (at(r2.smc, "x1", 6.0) - at(r2.smc, "x1", 4.0)) / 2.0;
    CHECK_NEAR(rate, s2.k / su.c + s2.d, 2e-3);
    CHECK_NEAR(at(r2.smc, "x2", 6.0), s2.k / su.c, 1e-3);
    // I-SMC with k = 1 < c1|d|: x2 -> -d, x1 -> (k + c1 d)/c2 = -0.25
    CHECK_NEAR(mean_over(r2.ismc, "x1", 5.5, 6.0), (s2.k + su.c1 * s2.d) / su.c2, 1e-3);
    CHECK_NEAR(at(r2.ismc, "x2", 6.0), -s2.d, 1e-3);
    // chattering (Remark 9.3): SMC and I-SMC need k > c|d| = 2.5 to reject the disturbance;
    // DOB-SMC with k = 1 chatters in a band of 2k = 2 against their 2k = 6 at k = 3 on the
    // same scenario, and its total variation of u per second is below SMC's and I-SMC's of
    // scenario 1 (Table 9.1, the gain with which they reject)
    const auto d = dobc::signals::step(s2.t_d, s2.d);
    const ch09::Trace smc3 = ch09::run_sampled<ch09::Plant1>(su, ch09::smc(su, 3.0), d, s2.x0, s2.T);
    const ch09::Trace ismc3 = ch09::run_sampled<ch09::Plant1>(su, ch09::ismc(su, 3.0), d, s2.x0, s2.T);
    const ch09::Metrics m_smc3 = ch09::metrics(smc3, s2.t_d, 5.0);
    const ch09::Metrics m_ismc3 = ch09::metrics(ismc3, s2.t_d, 5.0);
    CHECK(m_ismc3.ss_x1 < 2e-3);  // with k = 3, I-SMC rejects the disturbance
    CHECK(m_dob.ptp_u < 2.0 * s2.k + 0.1);
    CHECK(m_dob.ptp_u < 0.5 * m_smc3.ptp_u && m_dob.ptp_u < 0.5 * m_ismc3.ptp_u);
    const ch09::Metrics m1_smc = ch09::metrics(r1.smc, s1.t_d, 9.0);
    const ch09::Metrics m1_ismc = ch09::metrics(r1.ismc, s1.t_d, 9.0);
    const ch09::Metrics m1_dob = ch09::metrics(r1.dobsmc, s1.t_d, 9.0);
    CHECK(m_dob.tv_rate < 0.5 * m1_smc.tv_rate && m_dob.tv_rate < 0.5 * m1_ismc.tv_rate);
    CHECK(m_dob.tv_rate < 0.5 * m1_dob.tv_rate);  // smaller k, smaller chattering
    // axes: Fig. 9.4 (a) x1 in [-1, 0.5], (b) x2 in [-0.5, 1]; Fig. 9.5 u in [-3, 0] as printed,
    // upper limit taken as 1 (the top tick label is not in the extracted text; the chattering
    // band of DOB-SMC after the step is u_eq ± k = -0.5 ± 1)
    for (const ch09::Trace* tr : {&r2.dobsmc, &r2.ismc}) {
      CHECK_AXIS_RANGE("Fig. 9.4(a)", tr->log, -1.0, 0.5, "x1");
      CHECK_AXIS_RANGE("Fig. 9.4(b)", tr->log, -0.5, 1.0, "x2");
      CHECK_AXIS_RANGE("Fig. 9.5", tr->log, -3.0, 1.0, "u");
    }
    CHECK_AXIS_RANGE("Fig. 9.4(b) SMC", r2.smc.log, -0.5, 1.0, "x2");
    CHECK_AXIS_RANGE("Fig. 9.5 SMC", r2.smc.log, -3.0, 1.0, "u");
    // SMC's x1 drifts at k/c + d = -0.3 whatever a(x) and b are (they cancel in (9.2)), so it
    // leaves the printed axis [-1, 0.5] near the end of the 6 s window (docs/chapters/ch09.md)
    CHECK_AXIS_RANGE("Fig. 9.4(a) SMC until 5 s", until(r2.smc, "x1", 5.0), -1.0, 0.5, "v");
  }

  // ---- example (9.26), Figs. 9.7-9.8 -----------------------------------------------------
  const ch09::Runs926 r3 = ch09::run_926(su);
  CHECK(all_finite(r3.ftdo_ntsmc) && all_finite(r3.ntsmc) && all_finite(r3.dolsmc) &&
        all_finite(r3.ismc));
  {
    const ch09::Metrics m_ft = ch09::metrics(r3.ftdo_ntsmc, 5.0, 12.0);
    const ch09::Metrics m_nt = ch09::metrics(r3.ntsmc, 5.0, 12.0);
    const ch09::Metrics m_do = ch09::metrics(r3.dolsmc, 5.0, 12.0);
    const ch09::Metrics m_is = ch09::metrics(r3.ismc, 5.0, 12.0);
    // FTDO-NTSMC removes the harmonic mismatched disturbance; DO-LSMC and I-SMC only attenuate
    CHECK(m_ft.ss_x1 < 1e-3);
    CHECK(m_do.ss_x1 > 1e-2);
    CHECK(m_is.ss_x1 > 1e-2);
    // DO-LSMC's residual is the closed form |jω| 0.2 / |(jω + c)(jω + l)| at ω = 2π
    const std::complex<double> jw(0.0, 2.0 * M_PI);
    const double amp = std::abs(jw * 0.2 / ((jw + su.c) * (jw + su.l)));
    CHECK_REL(m_do.ss_x1, amp, 0.05);
    // NTSMC on its surface under d = 0.6 follows (9.30), x1' = -(β x1)^{q/p} + d, towards
    // x1 = d^{p/q}/β: the scalar ODE integrated from the run's x1(6 s) gives x1(9.99 s)
    {
      double xr = at(r3.ntsmc, "x1", 6.0);
      const double hh = 1e-4, b = su.ntsmc.beta;
      auto f = [&](double v) { return -signed_power_q(b * v) + 0.6; };
      for (int k = 0; k < 39900; ++k) {
        const double k1 = f(xr), k2 = f(xr + 0.5 * hh * k1), k3 = f(xr + 0.5 * hh * k2),
                     k4 = f(xr + hh * k3);
        xr += hh / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      CHECK_NEAR(at(r3.ntsmc, "x1", 9.99), xr, 1e-3);
      CHECK(std::abs(xr - std::pow(0.6, 5.0 / 3.0) / b) < 1e-2);  // near the equilibrium
    }
    // the continuous law (9.34) reduces chattering: TV of u 100 times below NTSMC's
    CHECK(m_ft.tv_u < 0.01 * m_nt.tv_u);
    CHECK(m_ft.tv_u < 0.01 * m_do.tv_u && m_ft.tv_u < 0.05 * m_is.tv_u);
    // before 5 s (d = 0) the FTDO estimate stays at its sampled accuracy and the run follows
    // NTSMC up to the difference of the reaching laws near s = 0 (x(0) lies on s = 0)
    CHECK(std::abs(at(r3.ftdo_ntsmc, "dhat", 4.999)) < 1e-4);
    CHECK(ch09::max_diff_before(r3.ftdo_ntsmc, r3.ntsmc, "x1", 5.0) < 1e-3);
    // axes: Fig. 9.7 (a) x1 in [-0.5, 1], (b) x2 in [-1.5, 0.5]; Fig. 9.8 (a) FTDO-NTSMC u in
    // [-6, 2], (c) DO-LSMC u in [-5, 5]
    for (const ch09::Trace* tr : {&r3.ftdo_ntsmc, &r3.ntsmc, &r3.dolsmc, &r3.ismc}) {
      CHECK_AXIS_RANGE("Fig. 9.7(a)", tr->log, -0.5, 1.0, "x1");
      CHECK_AXIS_RANGE("Fig. 9.7(b)", tr->log, -1.5, 0.5, "x2");
    }
    // the insets of Fig. 9.7(a): 4.5-6.5 s in [-0.1, 0.2] and 10-14 s in [-0.05, 0.1] (zooms on
    // the curves near zero; NTSMC's offset lies outside them by design)
    for (const ch09::Trace* tr : {&r3.ftdo_ntsmc, &r3.dolsmc, &r3.ismc}) {
      CHECK_AXIS_RANGE("Fig. 9.7(a) inset 4.5-6.5 s", window(*tr, "x1", 4.5, 6.5), -0.1, 0.2, "v");
      CHECK_AXIS_RANGE("Fig. 9.7(a) inset 10-14 s", window(*tr, "x1", 10.0, 14.0), -0.05, 0.1, "v");
    }
    CHECK_AXIS_RANGE("Fig. 9.8(a)", r3.ftdo_ntsmc.log, -6.0, 2.0, "u");
    CHECK_AXIS_RANGE("Fig. 9.8(c)", r3.dolsmc.log, -5.0, 5.0, "u");
    // known deviations (docs/chapters/ch09.md): NTSMC's chattering band reaches 2.24 (> the
    // printed 2 of Fig. 9.8(b)), I-SMC's u(0) = -(a(x0) + 4) = -5.72 (< the printed -5 of (d))
    CHECK_AXIS_RANGE("Fig. 9.8(b) (documented excess)", r3.ntsmc.log, -6.0, 2.3, "u");
    CHECK_AXIS_RANGE("Fig. 9.8(d) (documented excess)", r3.ismc.log, -5.75, 5.0, "u");
    CHECK_NEAR(r3.ismc.log.column("u")[0], -(ch09::Plant2{}.a(ch09::x0_926()) + 4.0), 1e-12);
  }
  // the FTDO error reaches 1e-6 in finite time after the step at 5 s and stays there (the
  // continuous form, RK4 at h and h/2: the convergence time is the observer's, not the step's)
  {
    double t_conv[2];
    int i = 0;
    for (double h : {1e-4, 5e-5}) {
      const ch09::Trace tr = ch09::run_continuous<ch09::Plant2>(ch09::ftdo_ntsmc(su),
                                                                ch09::Dist926{}, ch09::x0_926(),
                                                                10.0, h);
      CHECK(all_finite(tr));
      const auto& t = tr.log.time();
      const auto& dh = tr.log.column("dhat");
      const auto& d = tr.log.column("d");
      double last = 5.0;
      for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= 5.0 && std::abs(dh[k] - d[k]) > 1e-6) last = t[k];
      t_conv[i++] = last - 5.0;
      CHECK(std::abs(dh.back() - d.back()) < 1e-7);
    }
    CHECK(t_conv[0] > 0.05 && t_conv[0] < 1.0);  // bounded, and not instantaneous
    CHECK_NEAR(t_conv[1], t_conv[0], 0.01);
  }
  // (9.43): a matched d0 = 0.5 from 5 s as well; the extended law compensates d̂0 of the FTDO
  // with F = I2 and keeps |x1| < 1e-3, the law (9.34) without d̂0 does not
  {
    ch09::Dist926 dm;
    dm.d0_amp = 0.5;
    const ch09::Trace m43 = ch09::run_sampled<ch09::Plant2>(su, ch09::ftdo_ntsmc_matched(su), dm,
                                                            ch09::x0_926(), 15.0);
    const ch09::Trace m34 = ch09::run_sampled<ch09::Plant2>(su, ch09::ftdo_ntsmc(su), dm,
                                                            ch09::x0_926(), 15.0);
    CHECK(all_finite(m43) && all_finite(m34));
    CHECK(ch09::metrics(m43, 5.0, 12.0).ss_x1 < 1e-3);
    CHECK(ch09::metrics(m34, 5.0, 12.0).ss_x1 > 1e-2);
  }
  return dobc_test::report("test_ch09");
}
