// DmcSettings::fold_gain (mpc/dmc.hpp): the unconstrained DMC move from the gain folded into
// the free response, du = K_r (r - y) - (K F) dU_past, against the default Dmc, which forms Y_f
// = 1 (x) y + F dU_past and then du = -K (Y_f - R):
//  - on a 2 x 2 model (the plant of test_dmc) with random measurements and applied inputs, at
//    horizon offsets 0 and 3: the commands agree to 1e-12 relative (only the order of the sums
//    differs), the move history bit for bit, free_response() (formed on request) to 1e-12;
//  - the catch-up dt = m Ts (m = 3 and m = 130 > N: the whole history replaced) as the default;
//  - rejected samples (NaN y, r or applied input, dt = 1.5 Ts, wrong run-time sizes) return the
//    held command, count, say why, allocate nothing and leave the state as it was: the next
//    sample equals, bit for bit, that of a copy taken before the rejected one;
//  - save / restore (tests/support/controller_contract.hpp), no allocation per update;
//  - with constraints fold_gain is ignored (folded() false, the same bits as without it);
//  - run-time sizes (Dmc<>) give the same bits as Dmc<2, 2>.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "dobc/mpc/dmc.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {
using dobc::lti::make_tf;
using dobc::lti::TransferFunction;
using V2 = Eigen::Vector2d;

std::vector<std::vector<TransferFunction>> plant_2x2() {
  return {{make_tf({1.2}, {8.0, 1.0}, 1.3), make_tf({-0.4}, {5.0, 1.0}, 0.5)},
          {make_tf({0.6}, {10.0, 1.0}, 2.2), make_tf({1.5}, {6.0, 1.0}, 0.7)}};
}
dobc::DmcSettings settings(int off, bool fold) {
  dobc::DmcSettings s;
  s.P = 20;
  s.M = 2;
  s.horizon_offset = off;
  s.We = Eigen::Matrix2d(Eigen::Vector2d(1.0, 2.0).asDiagonal());
  s.Wu = 0.3 * Eigen::Matrix2d::Identity();
  s.fold_gain = fold;
  return s;
}
double rel(const V2& a, const V2& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}
}  // namespace

int main() {
  const double Ts = 0.5;
  const auto model = dobc::lti::step_response_model(plant_2x2(), Ts, 120);
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // ---- folded against the default on random data ----
  for (int off : {0, 3}) {
    dobc::Dmc<2, 2> a(model, settings(off, false)), b(model, settings(off, true));
    CHECK(!a.folded() && b.folded());
    std::mt19937 rng(7);
    std::normal_distribution<double> n01(0.0, 1.0);
    V2 u(0.3, -0.2);
    a.start(0.0, u);
    b.start(0.0, u);
    double worst = 0.0, worst_yf = 0.0, moves = 0.0;
    bool same_hist = true;
    long allocs = 0;
    for (int k = 0; k < 300; ++k) {
      const V2 ua = k == 0 ? u : V2(u + V2(0.1 * n01(rng), 0.1 * n01(rng)));
      const V2 y(n01(rng), n01(rng)), r(1.0, -0.5);
      // dt = 3 Ts at k = 100 and dt = 130 Ts (> N: the whole history replaced) at k = 200
      const double dt = k == 0 ? 0.0 : (k == 100 ? 3 * Ts : (k == 200 ? 130 * Ts : Ts));
      const V2 ca = a.update(k * Ts, dt, y, r, ua);
      V2 cb;
      {
        dobc_test::AllocGuard g;
        cb = b.update(k * Ts, dt, y, r, ua);
        allocs += g.count();
      }
      CHECK(a.status() == dobc::StepStatus::ok && b.status() == dobc::StepStatus::ok);
      worst = std::max(worst, rel(cb, ca));
      moves = std::max(moves, (ca - ua).cwiseAbs().maxCoeff());
      same_hist = same_hist && a.past_moves() == b.past_moves();
      worst_yf = std::max(worst_yf, (a.free_response() - b.free_response()).cwiseAbs().maxCoeff() /
                                        std::max(1.0, a.free_response().cwiseAbs().maxCoeff()));
      u = ca;
    }
    std::printf("offset %d: folded - default: commands %.2e (largest move %.3g), free response %.2e\n",
                off, worst, moves, worst_yf);
    CHECK(worst < 1e-12);
    CHECK(moves > 0.05);  // the moves are not trivially zero
    CHECK(worst_yf < 1e-12);
    CHECK(same_hist);
    CHECK(allocs == 0);
    CHECK(b.rejected_samples() == 0);
  }

  // ---- rejected samples leave the state as it was ----
  {
    dobc::Dmc<2, 2> d(model, settings(0, true));
    V2 u(0.1, 0.2);
    d.start(0.0, u);
    std::mt19937 rng(11);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (int k = 0; k < 50; ++k) {
      const V2 y(n01(rng), n01(rng));
      u = d.update(k * Ts, k == 0 ? 0.0 : Ts, y, V2(1.0, -0.5), V2(u + V2(0.05 * n01(rng), 0.0)));
    }
    const V2 held = u;
    struct Bad {
      double dt;
      V2 y, r, ua;
      dobc::StepStatus why;
    };
    const V2 y1(0.2, -0.1), r1(1.0, -0.5);
    const std::vector<Bad> bad = {
        {Ts, V2(nan, 0.0), r1, u, dobc::StepStatus::rejected_nonfinite},
        {Ts, y1, V2(0.0, std::numeric_limits<double>::infinity()), u, dobc::StepStatus::rejected_nonfinite},
        {Ts, y1, r1, V2(nan, 0.0), dobc::StepStatus::rejected_nonfinite},
        {1.5 * Ts, y1, r1, u, dobc::StepStatus::rejected_sample_time},
        {Ts, V2(std::numeric_limits<double>::max(), 0.0), r1, u, dobc::StepStatus::rejected_nonfinite}};
    const dobc::Dmc<2, 2> before = d;
    for (const Bad& b : bad) {
      dobc::Dmc<2, 2> copy = before;
      const Eigen::VectorXd past = d.past_moves();
      const long rej = d.rejected_samples();
      long allocs = 0;
      V2 c;
      {
        dobc_test::AllocGuard g;
        c = d.update(50 * Ts, b.dt, b.y, b.r, b.ua);
        allocs = g.count();
      }
      CHECK(c == held);
      CHECK(d.status() == b.why);
      CHECK(d.rejected_samples() == rej + 1);
      CHECK(d.past_moves() == past);
      CHECK(allocs == 0);
      // the next good sample (dt = 2 Ts) as on the copy that never saw the bad one
      const V2 ua = held + V2(0.01, -0.02);
      const V2 c1 = d.update(51 * Ts, 2 * Ts, y1, r1, ua), c2 = copy.update(51 * Ts, 2 * Ts, y1, r1, ua);
      CHECK(c1 == c2 && d.past_moves() == copy.past_moves());
      CHECK(d.free_response() == copy.free_response());
      d = before;  // the next case starts from the same state
    }
    // wrong run-time sizes
    dobc::Dmc<> dd(model, settings(0, true));
    CHECK(dd.folded());
    dd.start(0.0, Eigen::VectorXd::Zero(2));
    const Eigen::VectorXd c = dd.update(0.0, 0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2),
                                        Eigen::VectorXd::Zero(2));
    CHECK(dd.status() == dobc::StepStatus::rejected_size && c.size() == 2 && c.isZero(0.0));
  }

  // ---- save / restore (the controller contract) ----
  {
    dobc::Dmc<2, 2> d(model, settings(0, true));
    std::vector<V2> ys;
    for (int k = 0; k < 80; ++k) ys.push_back(V2(std::sin(0.1 * k), std::cos(0.07 * k)));
    dobc_test::check_save_restore("Dmc<2,2> fold_gain", d, V2(0.1, -0.1), Ts, ys, V2(1.0, -0.5), 40);
  }

  // ---- constraints: fold_gain ignored; run-time sizes: the same bits ----
  {
    dobc::DmcSettings sc = settings(0, false), scf = settings(0, true);
    for (dobc::DmcSettings* s : {&sc, &scf}) {
      s->du_max = V2(0.2, 0.2);
      s->u_max = V2(2.0, 2.0);
    }
    dobc::Dmc<2, 2> a(model, sc), b(model, scf), f(model, settings(0, true));
    dobc::Dmc<> g(model, settings(0, true));
    CHECK(!b.folded() && b.constraint_rows() > 0 && g.folded());
    V2 u = V2::Zero(), uf = V2::Zero();
    a.start(0.0, u);
    b.start(0.0, u);
    f.start(0.0, uf);
    g.start(0.0, Eigen::VectorXd(uf));
    bool same = true, same_dyn = true;
    for (int k = 0; k < 100; ++k) {
      const V2 y(std::sin(0.2 * k), 0.5 * std::cos(0.1 * k)), r(1.0, 0.5);
      const V2 ca = a.update(k * Ts, k == 0 ? 0.0 : Ts, y, r, u), cb = b.update(k * Ts, k == 0 ? 0.0 : Ts, y, r, u);
      same = same && ca == cb;
      u = ca;
      const V2 cf = f.update(k * Ts, k == 0 ? 0.0 : Ts, y, r, uf);
      const Eigen::VectorXd cg = g.update(k * Ts, k == 0 ? 0.0 : Ts, Eigen::VectorXd(y), Eigen::VectorXd(r),
                                          Eigen::VectorXd(uf));
      same_dyn = same_dyn && cg == Eigen::VectorXd(cf);
      uf = cf;
    }
    CHECK(same);
    CHECK(same_dyn);
  }
  return dobc_test::report("test_dmc_folded");
}
