// Unit tests of the sliding-mode family (dobc/controllers/sliding_mode.hpp) and of the one
// signed fractional power (dobc/core/power.hpp):
//  - signed_power at, around and far from zero (no NaN, exact 0, odd symmetry, real branch);
//  - the laws against their formulas (9.2), (9.6), (9.12), (9.28), (9.34) at given states;
//  - Remark 9.4 in the continuous form: DOB-SMC equals SMC before the disturbance to 1e-9;
//  - the continuous runner with the discontinuous law: results at h and h/2 agree to O(h);
//  - update() allocates nothing; bad gains are named;
//  - the run-time contract (issue 27 item 3; tests/support/controller_contract.hpp) for Smc,
//    Ntsmc, IntegralSmc, DobSmc and FtdoNtsmc: a bad sample (x = DBL_MAX, a huge x2 that the
//    observer accepts but the law overflows, NaN) returns the previous command with the state
//    as it was, and the run continues bit for bit as the run without it; snapshot / save /
//    restore repeat a run bit for bit.
#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "../examples/scenarios/ch09.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

template <class LoopT>
long allocations_of_updates(LoopT loop) {
  loop.start(0.0);
  Eigen::Vector2d x(0.3, -0.2);
  dobc_test::AllocGuard g;
  for (int k = 0; k < 200; ++k) {
    const auto& u = loop.update(1e-3 * k, x, 0.0);
    x(0) += 1e-3 * x(1);
    x(1) += 1e-3 * (0.1 * u(0) - x(0));
  }
  return g.count();
}

/// max |x_a(t) - x_b(t)| over the common records (b recorded every step of h/2).
double max_dev(const ch09::Trace& a, const ch09::Trace& b, const char* col) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.log.rows(); ++i)
    m = std::max(m, std::abs(a.log.column(col)[i] - b.log.column(col)[2 * i]));
  return m;
}

}  // namespace

int main() {
  using dobc::signed_power;
  // ---- signed_power ---------------------------------------------------------------------
  CHECK(signed_power(0.0, 1.0 / 3.0) == 0.0);
  CHECK(signed_power(-0.0, 2.0 / 3.0) == 0.0);
  CHECK(signed_power(0.0, 0.0) == 0.0);  // sgn(0) = 0
  CHECK(signed_power(-2.0, 0.0) == -1.0 && signed_power(3.0, 0.0) == 1.0);
  CHECK_NEAR(signed_power(-8.0, 1.0 / 3.0), -2.0, 1e-15);  // the real cube root
  CHECK_NEAR(signed_power(8.0, 1.0 / 3.0), 2.0, 1e-15);
  CHECK_NEAR(signed_power(-8.0, 5.0 / 3.0), -32.0, 1e-12);
  CHECK(std::isnan(std::pow(-8.0, 1.0 / 3.0)));  // what it avoids: pow of a negative base
  const double tiny = std::numeric_limits<double>::denorm_min();
  for (double a : {1.0 / 3.0, 0.5, 2.0 / 3.0, 5.0 / 3.0}) {
    for (double x : {tiny, -tiny, 1e-300, -1e-300, 1e-12, -1e-12, 1e150, -1e150}) {
      const double v = signed_power(x, a);
      CHECK(std::isfinite(v));
      CHECK((x > 0.0) == (v > 0.0) || v == 0.0);
      CHECK(signed_power(-x, a) == -v);  // odd
    }
    // continuous at 0: |x|^a -> 0
    CHECK(std::abs(signed_power(-1e-12, a)) <= std::pow(1e-12, a) * (1.0 + 1e-15));
  }
  CHECK_NEAR(signed_power(-1e-12, 1.0 / 3.0), -1e-4, 1e-18);
  CHECK(dobc::switching(0.0, 0.0) == 0.0 && dobc::switching(-1e-300, 0.0) == -1.0);
  CHECK(dobc::switching(0.05, 0.1) == 0.5 && dobc::switching(-3.0, 0.1) == -1.0);

  // ---- the laws at a state against their formulas ---------------------------------------
  const ch09::Plant1 m1;
  const Eigen::Vector2d x(0.4, -0.7);
  const double a = -2.0 * x(0) - x(1) + std::exp(x(0));
  CHECK_NEAR(m1.a(x), a, 1e-15);
  {
    const dobc::Smc<ch09::Plant1> smc(m1, 5.0, 3.0);
    const double s = x(1) + 5.0 * x(0);
    CHECK_NEAR(smc.output(0.0, dobc::NoState(), x, 0.0)(0), -(a + 5.0 * x(1) + 3.0 * (s > 0 ? 1 : -1)), 1e-14);
    const dobc::Smc<ch09::Plant1> bl(m1, 5.0, 3.0, 10.0);  // boundary layer: sat(s/φ)
    CHECK_NEAR(bl.output(0.0, dobc::NoState(), x, 0.0)(0), -(a + 5.0 * x(1) + 3.0 * s / 10.0), 1e-14);
    dobc::IntegralSmc<ch09::Plant1> is(m1, 5.0, 6.0, 3.0);
    const Eigen::Matrix<double, 1, 1> eta(-0.9);
    const double si = x(1) + 5.0 * x(0) + 6.0 * eta(0);
    CHECK(si < 0.0);
    CHECK_NEAR(is.output(0.0, eta, x, 0.0)(0), -(a + 5.0 * x(1) + 6.0 * x(0) - 3.0), 1e-14);
    const dobc::NtsmcGains g{1.5, 5, 3, 2.0};
    const dobc::Ntsmc<ch09::Plant1> nt(m1, g);
    const double sn = x(0) + signed_power(x(1), 5.0 / 3.0) / 1.5;
    CHECK_NEAR(nt.surface(x), sn, 1e-15);
    CHECK_NEAR(nt.output(0.0, dobc::NoState(), x, 0.0)(0),
               -(a + 1.5 * 0.6 * signed_power(x(1), 1.0 / 3.0) + 2.0 * (sn > 0 ? 1 : -1)), 1e-14);
    // DOB-SMC and FTDO-NTSMC at an observer state with d̂ != 0
    auto dob = dobc::make_dob_smc(ch09::make_ndo(6.0, x), m1, 5.0, 3.0);
    const Eigen::Matrix<double, 1, 1> z(-6.0 * x(0) + 0.25);  // d̂ = z + l x1 = 0.25
    const double sd = x(1) + 5.0 * x(0) + 0.25;
    CHECK_NEAR(dob.output(0.0, z, x, 0.0)(0), -(a + 5.0 * (x(1) + 0.25) + 3.0 * (sd > 0 ? 1 : -1)), 1e-14);
    auto ft = dobc::make_ftdo_ntsmc(ch09::make_ftdo<1>(x), ch09::Plant2{}, g, 0.5);
    ch09::Ftdo<1>::State zf;
    zf << x(0) + 1e-3, x(1), 0.2, 0.0, 0.1, 0.0;  // z0 (2), z1 (2: d̂ = 0.2), z2 (2)
    const double v1 = ft.observer().v_output(zf, x, 1)(0);
    // v1 = -λ1 L^{1/2} sig(z1 - v0)^{1/2} + z2, v0 = -λ0 L^{1/3} sig(z0 - x1)^{2/3} + z1
    const double v0 = -3.0 * std::cbrt(10.0) * signed_power(1e-3, 2.0 / 3.0) + 0.2;
    CHECK_NEAR(v1, -1.5 * std::sqrt(10.0) * signed_power(0.2 - v0, 0.5) + 0.1, 1e-12);
    const double xb = x(1) + 0.2, sf = x(0) + signed_power(xb, 5.0 / 3.0) / 1.5;
    CHECK_NEAR(ft.output(0.0, zf, x, 0.0)(0),
               -(a + 1.5 * 0.6 * signed_power(xb, 1.0 / 3.0) + v1 + 2.0 * signed_power(sf, 0.5)),
               1e-12);
    // the observer's v_estimate at its stored state equals v_output there
    auto o = ch09::make_ftdo<1>(x);
    CHECK(o.v_estimate(1)(0) == o.v_output(o.state(), x, 1)(0));
    CHECK(o.v_estimate(1)(0) == 0.0);  // Remark 9.5: zero derivative estimates at start
    CHECK(std::isnan(o.v_estimate(2)(0)));  // v_l does not exist (index outside 0..l-1)
  }

  // ---- Remark 9.4 in the continuous form, and h vs h/2 ----------------------------------
  const ch09::Setup su;
  const ch09::Scenario s1 = ch09::scenario1();
  const auto d = dobc::signals::step(s1.t_d, s1.d);
  {
    // with d = 0 the NDO's d̂ stays 0 up to rounding (~1e-15); a continuous law turns that
    // into a difference of the same order. (With sgn the same holds except when s is within
    // rounding of 0 at a stage, where the two laws may switch differently: an O(k h) event.)
    auto dob = dobc::make_loop(dobc::make_dob_smc(ch09::make_ndo(su.l, s1.x0), m1, su.c, 3.0, 0.05));
    auto smc = dobc::make_loop(dobc::Smc<ch09::Plant1>(m1, su.c, 3.0, 0.05));
    const ch09::Trace a_ = ch09::run_continuous<ch09::Plant1>(dob, d, s1.x0, s1.T, 1e-3);
    const ch09::Trace b_ = ch09::run_continuous<ch09::Plant1>(smc, d, s1.x0, s1.T, 1e-3);
    CHECK(ch09::max_diff_before(a_, b_, "x1", s1.t_d) < 1e-9);
    CHECK(ch09::max_diff_before(a_, b_, "x2", s1.t_d) < 1e-9);
    CHECK(ch09::max_diff_before(a_, b_, "u", s1.t_d) < 1e-9);
    // and after the disturbance the boundary-layer DOB-SMC still removes the offset
    CHECK(std::abs(a_.log.column("x1").back()) < 1e-3);
  }
  {
    // the continuous runner with sgn(s) inside RK4: in sliding mode the integrator chatters at
    // its own step, so h and h/2 agree to O(h) (not O(h^4)); measured on scenario 1 of (9.25):
    // max |x1(h) - x1(h/2)| ≈ 0.15 h, max |x2(h) - x2(h/2)| ≈ 2.6 h
    double dev1[2], dev2[2];
    int i = 0;
    for (double h : {1e-3, 2.5e-4}) {
      const ch09::Trace a_ = ch09::run_continuous<ch09::Plant1>(ch09::dobsmc(su, 3.0, s1.x0), d, s1.x0, s1.T, h);
      const ch09::Trace b_ = ch09::run_continuous<ch09::Plant1>(ch09::dobsmc(su, 3.0, s1.x0), d, s1.x0, s1.T, h / 2);
      dev1[i] = max_dev(a_, b_, "x1");
      dev2[i] = max_dev(a_, b_, "x2");
      CHECK(dev1[i] < 0.5 * h);
      CHECK(dev2[i] < 5.0 * h);
      ++i;
    }
    // first order: four times smaller h, at least twice smaller difference
    CHECK(dev1[1] < 0.5 * dev1[0]);
    CHECK(dev2[1] < 0.5 * dev2[0]);
    // and the sampled-data run (the figures' reference) agrees with the continuous one to
    // O(Ts) as well
    const ch09::Trace c_ = ch09::run_continuous<ch09::Plant1>(ch09::dobsmc(su, 3.0, s1.x0), d, s1.x0, s1.T, su.Ts);
    const ch09::Trace s_ = ch09::run_sampled<ch09::Plant1>(su, ch09::dobsmc(su, 3.0, s1.x0), d, s1.x0, s1.T);
    double m = 0.0;
    for (std::size_t k = 0; k < s_.log.rows(); ++k)
      m = std::max(m, std::abs(s_.log.column("x1")[k] - c_.log.column("x1")[k]));
    CHECK(m < 2e-3);
  }

  // ---- update() allocates nothing -------------------------------------------------------
  CHECK(allocations_of_updates(ch09::smc(su, 3.0)) == 0);
  CHECK(allocations_of_updates(ch09::ismc(su, 3.0)) == 0);
  CHECK(allocations_of_updates(ch09::dobsmc(su, 3.0, s1.x0)) == 0);
  CHECK(allocations_of_updates(ch09::ntsmc(su)) == 0);
  CHECK(allocations_of_updates(ch09::ftdo_ntsmc(su)) == 0);
  CHECK(allocations_of_updates(ch09::ftdo_ntsmc_matched(su)) == 0);
  // a non-finite measurement is rejected by the loop and does not poison the observer
  {
    auto loop = ch09::ftdo_ntsmc(su);
    loop.start(0.0);
    loop.update(0.0, Eigen::Vector2d(1.0, -1.0), 0.0);
    loop.update(1e-3, Eigen::Vector2d(std::nan(""), -1.0), 0.0);
    CHECK(loop.rejected_samples() == 1);
    const auto& u = loop.update(2e-3, Eigen::Vector2d(1.0, -1.0), 0.0);
    CHECK(std::isfinite(u(0)) && dobc::validate::all_finite(loop.controller().observer().state()));
  }

  // ---- the run-time contract (issue 27 item 3) ------------------------------------------
  {
    using dobc::StepStatus;
    using V1 = Eigen::Matrix<double, 1, 1>;
    const double Ts = 1e-3;
    std::vector<Eigen::Vector2d> xs;
    for (int k = 0; k < 80; ++k)
      xs.emplace_back(0.3 * std::cos(0.02 * k), -0.2 + 0.1 * std::sin(0.03 * k));
    const Eigen::Vector2d x_max(DBL_MAX, 0.0), x_nan(std::nan(""), 0.0);
    // x2 = 1e307: the NDO (l = 6) stays finite, c (x2 + d̂) with c = 20 overflows
    const Eigen::Vector2d x_law(0.0, 1e307);
    const V1 u0 = V1::Zero();
    const dobc::Smc<ch09::Plant1> smc(m1, 5.0, 3.0);
    dobc_test::check_bad_sample_skipped("Smc DBL_MAX", smc, u0, Ts, xs, 0.0, 30, x_max,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Smc NaN", smc, u0, Ts, xs, 0.0, 30, x_nan,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Smc", smc, u0, Ts, xs, 0.0, 40);
    const dobc::Ntsmc<ch09::Plant2> nt(ch09::Plant2{}, su.ntsmc);
    dobc_test::check_bad_sample_skipped("Ntsmc DBL_MAX", nt, u0, Ts, xs, 0.0, 30, x_max,
                                        StepStatus::rejected_nonfinite);
    // IntegralSmc: item 3's example, ∫x1 must not take the DBL_MAX sample
    const dobc::IntegralSmc<ch09::Plant1> is(m1, 5.0, 6.0, 3.0);
    dobc_test::check_bad_sample_skipped("IntegralSmc DBL_MAX", is, u0, Ts, xs, 0.0, 30, x_max,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("IntegralSmc NaN", is, u0, Ts, xs, 0.0, 30, x_nan,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("IntegralSmc", is, u0, Ts, xs, 0.0, 40);
    {  // the integral itself: exactly the trapezoid sum of the accepted samples
      auto c = is;
      c.start(0.0, u0);
      V1 u = c.update(0.0, 0.0, xs[0], 0.0, u0);
      u = c.update(Ts, Ts, xs[1], 0.0, u);
      const double eta1 = 0.5 * Ts * (xs[0](0) + xs[1](0));
      CHECK(c.integral() == eta1);
      const V1 held = c.update(2 * Ts, Ts, x_max, 0.0, u);
      CHECK(c.integral() == eta1 && held(0) == u(0));
      CHECK(c.status() == StepStatus::rejected_nonfinite);
      c.update(3 * Ts, 2 * Ts, xs[3], 0.0, u);
      CHECK(c.status() == StepStatus::ok);
      CHECK(c.integral() == eta1 + 0.5 * (2 * Ts) * (xs[1](0) + xs[3](0)));
    }
    // DobSmc over the NDO (9.10)
    const auto dobsmc = dobc::make_dob_smc(ch09::make_ndo(6.0, xs[0]), m1, 20.0, 3.0);
    auto obs_accepted = [](const auto& c) {
      return c.last_observer_status() == StepStatus::ok;
    };
    auto obs_rejected = [](const auto& c) {
      return c.last_observer_status() == StepStatus::rejected_nonfinite;
    };
    dobc_test::check_bad_sample_skipped("DobSmc DBL_MAX", dobsmc, u0, Ts, xs, 0.0, 30, x_max,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("DobSmc law overflow", dobsmc, u0, Ts, xs, 0.0, 30, x_law,
                                        StepStatus::rejected_nonfinite, obs_accepted,
                                        "the NDO accepted the step (the restore path)");
    dobc_test::check_bad_sample_skipped("DobSmc NaN", dobsmc, u0, Ts, xs, 0.0, 30, x_nan,
                                        StepStatus::rejected_nonfinite, obs_rejected,
                                        "the NDO rejected the step");
    dobc_test::check_save_restore("DobSmc", dobsmc, u0, Ts, xs, 0.0, 40);
    // FtdoNtsmc over the FTDO (9.31): x2 = 1e307 gives s = x1 + x2^{5/3} = inf
    const auto ft = dobc::make_ftdo_ntsmc(ch09::make_ftdo<1>(xs[0], su.L), ch09::Plant2{},
                                          su.ntsmc, su.alpha);
    dobc_test::check_bad_sample_skipped("FtdoNtsmc DBL_MAX", ft, u0, Ts, xs, 0.0, 30, x_max,
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("FtdoNtsmc law overflow", ft, u0, Ts, xs, 0.0, 30, x_law,
                                        StepStatus::rejected_nonfinite, obs_accepted,
                                        "the FTDO accepted the step (the restore path)");
    dobc_test::check_bad_sample_skipped("FtdoNtsmc NaN", ft, u0, Ts, xs, 0.0, 30, x_nan,
                                        StepStatus::rejected_nonfinite, obs_rejected,
                                        "the FTDO rejected the step");
    dobc_test::check_save_restore("FtdoNtsmc", ft, u0, Ts, xs, 0.0, 40);
    // a rejected sample counts; the observer-based laws check their observer's Ts
    {
      auto c = dobsmc;
      c.start(0.0, u0);
      V1 u = c.update(0.0, 0.0, xs[0], 0.0, u0);
      c.update(Ts, Ts, x_law, 0.0, u);
      CHECK(c.rejected_samples() == 1 && c.status() == StepStatus::rejected_nonfinite);
      c.update(Ts, -Ts, xs[1], 0.0, u);  // dt < 0
      CHECK(c.rejected_samples() == 2 && c.status() == StepStatus::rejected_nonfinite);
      c.start(0.0, u0);
      CHECK(c.rejected_samples() == 0 && c.status() == StepStatus::ok);
    }
  }

  // ---- bad gains, named -----------------------------------------------------------------
  using S = dobc::Smc<ch09::Plant1>;
  using IS = dobc::IntegralSmc<ch09::Plant1>;
  using NT = dobc::Ntsmc<ch09::Plant1>;
  CHECK_THROWS_NAMING(S(m1, 0.0, 3.0), "c");
  CHECK_THROWS_NAMING(S(m1, -1.0, 3.0), "c");
  CHECK_THROWS_NAMING(S(m1, std::nan(""), 3.0), "c");
  CHECK_THROWS_NAMING(S(m1, 5.0, 0.0), "k");
  CHECK_THROWS_NAMING(S(m1, 5.0, std::numeric_limits<double>::infinity()), "k");
  CHECK_THROWS_NAMING(S(m1, 5.0, 3.0, -0.1), "boundary_layer");
  CHECK_THROWS_NAMING(IS(m1, 5.0, 0.0, 3.0), "c2");
  CHECK_THROWS_NAMING(IS(m1, -5.0, 6.0, 3.0), "c1");
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 7, 3, 3.0}), "p/q");  // 7/3 > 2
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 3, 3, 3.0}), "p/q");  // 1
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 3, 5, 3.0}), "p/q");  // 3/5 < 1
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 4, 3, 3.0}), "p");    // even
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 5, -3, 3.0}), "q");
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{0.0, 5, 3, 3.0}), "beta");
  CHECK_THROWS_NAMING(NT(m1, dobc::NtsmcGains{1.0, 5, 3, -1.0}), "k");
  const auto ftdo = ch09::make_ftdo<1>(ch09::x0_926());
  const dobc::NtsmcGains g{1.0, 5, 3, 3.0};
  CHECK_THROWS_NAMING(dobc::make_ftdo_ntsmc(ftdo, ch09::Plant2{}, g, 1.0), "alpha");
  CHECK_THROWS_NAMING(dobc::make_ftdo_ntsmc(ftdo, ch09::Plant2{}, g, 0.0), "alpha");
  CHECK_THROWS_NAMING(dobc::make_ftdo_ntsmc(ftdo, ch09::Plant2{}, g, std::nan("")), "alpha");
  CHECK_THROWS_NAMING(dobc::make_ftdo_ntsmc(ftdo, ch09::Plant2{}, g, 0.5, true), "matched");
  // Theorem 9.1: k > (c + l g2) e_d*; with c = 5, l = 6 and e_d* = 0.5 (the step of scenario 1
  // before the observer has converged) k = 3 is not enough, e_d* = 0.25 it is (3 > 2.75)
  const auto ndo = ch09::make_ndo(6.0, s1.x0);
  CHECK_THROWS_NAMING(dobc::make_dob_smc(ndo, m1, 5.0, 3.0, 0.0, dobc::SmcErrorBound{6.0, 0.5}), "k");
  CHECK_THROWS_NAMING(dobc::make_dob_smc(ndo, m1, 5.0, 3.0, 0.0, dobc::SmcErrorBound{-6.0, 0.1}), "lg2");
  CHECK_THROWS_NAMING(dobc::make_dob_smc(ndo, m1, 5.0, 3.0, 0.0, dobc::SmcErrorBound{6.0, -1.0}), "ed_max");
  CHECK_THROWS_NAMING(dobc::make_dob_smc(ndo, m1, 0.0, 3.0), "c");
  bool ok = true;
  try {
    (void)dobc::make_dob_smc(ndo, m1, 5.0, 3.0, 0.0, dobc::SmcErrorBound{6.0, 0.25});
  } catch (...) {
    ok = false;
  }
  CHECK(ok);
  return dobc_test::report("test_sliding_mode");
}
