// dobc::Dmc, dynamic matrix control (mpc/dmc.hpp), (10.12)-(10.14):
//  - the free response equals the step-response convolution with the output correction
//    computed by hand from the move history (to 1e-12), and the unconstrained move equals the
//    first move of the least-squares problem min ||We^½(Y_f + A ΔU - R)||² + ||Wu^½ ΔU||² solved
//    independently by a QR factorisation of the stacked matrix (to 1e-10); 2 x 2, P = 20, M = 2;
//  - in closed loop with a first-order-plus-dead-time process (the model exact, the delay a
//    fraction of a sample) under a constant load the output returns to the set-point
//    (DMC's output correction is integral action): error < 1e-8 after 120 s, still above 1e-5
//    after 40 s (the open-loop mode of the process: why the book adds the DOB);
//  - with input magnitude and rate limits active the limits hold at every sample, and the QP
//    move equals the unconstrained one whenever no constraint is active;
//  - infeasible output constraints fall back to the input-constrained QP (counted);
//  - update() allocates nothing (2 x 2, P = 20, M = 2, constraints active); bad horizons,
//    weights, bounds and model sizes are rejected with named errors;
//  - issue 27: no false optimal through the QP (u_max = 1, r = 1e300: the input is held, the
//    QP says inaccurate; item 6); an input outside its bounds by more than one rate move
//    returns at the rate limit and the QP is optimal again after ceil(distance / du_max)
//    samples (item 7); u_min = +inf, u_max = -inf, an all-zero model and a horizon no move
//    reaches are named errors (item 13); the run-time contract: status(), the catch-up
//    dt = m Ts (the same command and history as updates at every held sample), rejected
//    samples (NaN, wrong dt, wrong size, non-finite command) leave every state bit for bit,
//    Snapshot / save / restore, allocation-free update() on all these paths (fixed and
//    dynamic sizes).
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "dobc/loop/loop.hpp"
#include "dobc/mpc/dmc.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
using dobc::lti::make_tf;
using dobc::lti::TransferFunction;
using V2 = Eigen::Vector2d;
using V1 = Eigen::Matrix<double, 1, 1>;

std::vector<std::vector<TransferFunction>> plant_2x2() {
  return {{make_tf({1.2}, {8.0, 1.0}, 1.3), make_tf({-0.4}, {5.0, 1.0}, 0.5)},
          {make_tf({0.6}, {10.0, 1.0}, 2.2), make_tf({1.5}, {6.0, 1.0}, 0.7)}};
}

// K e^{-θs}/(τs + 1) with the load on the input: τ x' = -x + K (u(t - θ) + d), y = x
struct Fopdt {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = V1;
  using Input = V1;
  using Disturbance = V1;
  using Output = V1;
  double K = 2.0, tau = 5.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State((-x(0) + K * (u(0) + d(0))) / tau);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};
}  // namespace

int main() {
  const double Ts = 0.5;
  const auto model = dobc::lti::step_response_model(plant_2x2(), Ts, 120);
  // ---- free response and unconstrained move against independent computations, with the
  // ---- horizon starting at t + 1 and after an offset of 3 samples ----
  for (int off : {0, 3}) {
    dobc::DmcSettings s;
    s.P = 20;
    s.M = 2;
    s.horizon_offset = off;
    s.We = Eigen::Matrix2d(Eigen::Vector2d(1.0, 2.0).asDiagonal());
    s.Wu = 0.3 * Eigen::Matrix2d::Identity();
    dobc::Dmc<2, 2> dmc(model, s);
    const Eigen::MatrixXd We = s.We, Wu = s.Wu;
    std::mt19937 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    V2 u = V2(0.3, -0.2);
    dmc.start(0.0, u);
    std::vector<V2> moves;  // Δu(t-1), Δu(t-2), ... newest first
    double worst_yf = 0.0, worst_du = 0.0;
    for (int k = 0; k < 200; ++k) {
      V2 u_applied = u;
      if (k > 0) {
        u_applied = u + V2(0.1 * n01(rng), 0.1 * n01(rng));  // what the loop applied
      }
      const V2 y(n01(rng), n01(rng)), r(1.0, -0.5);
      const V2 cmd = dmc.update(k * Ts, k == 0 ? 0.0 : Ts, y, r, u_applied);
      if (k > 0) moves.insert(moves.begin(), u_applied - u);
      u = u_applied;
      // hand-made prediction: yhat(t+i) = sum_k a_{k+i} Δu(t-k), yhat(t) = sum_k a_k Δu(t-k)
      Eigen::VectorXd Yf(2 * s.P);
      for (int i = 1; i <= s.P; ++i) {
        V2 yi = y;
        for (std::size_t kk = 0; kk < moves.size(); ++kk) {
          const long lag = static_cast<long>(kk) + 1;
          yi += (model.at(lag + off + i) - model.at(lag)) * moves[kk];
        }
        Yf.segment(2 * (i - 1), 2) = yi;
      }
      worst_yf = std::max(worst_yf, (Yf - dmc.free_response()).cwiseAbs().maxCoeff());
      // least squares by QR: [We^½ A; Wu^½] ΔU ≈ [We^½ (R - Yf); 0]
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * s.P, 2 * s.M);
      for (int i = 1; i <= s.P; ++i)  // y(t + off + i) = ... + sum_j a_{off+i-j+1} Δu(t+j-1)
        for (int j = 1; j <= std::min(i + off, s.M); ++j)
          A.block(2 * (i - 1), 2 * (j - 1), 2, 2) = model.at(off + i - j + 1);
      Eigen::MatrixXd L(2 * s.P + 2 * s.M, 2 * s.M);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * s.P + 2 * s.M);
      const Eigen::Matrix2d we_h = We.cwiseSqrt(), wu_h = Wu.cwiseSqrt();  // diagonal weights
      L.setZero();
      for (int i = 0; i < s.P; ++i) {
        L.block(2 * i, 0, 2, 2 * s.M) = we_h * A.block(2 * i, 0, 2, 2 * s.M);
        b.segment(2 * i, 2) = we_h * (r - Yf.segment(2 * i, 2));
      }
      for (int j = 0; j < s.M; ++j) L.block(2 * s.P + 2 * j, 2 * j, 2, 2) = wu_h;
      const Eigen::VectorXd dU = L.colPivHouseholderQr().solve(b);
      worst_du = std::max(worst_du, (cmd - u_applied - dU.head(2)).cwiseAbs().maxCoeff());
    }
    std::printf("unconstrained DMC (offset %d): max |Y_f - hand| %.2e, max |du - du_LS| %.2e\n",
                off, worst_yf, worst_du);
    CHECK(worst_yf < 1e-12);
    CHECK(worst_du < 1e-10);
    CHECK(dmc.rejected_samples() == 0);
    CHECK(dmc.constraint_rows() == 0);
    CHECK(dmc.dynamic_matrix().rows() == 40 && dmc.dynamic_matrix().cols() == 4);
  }
  // ---- closed loop: FOPDT, exact model, constant load: offset-free ----
  {
    const Fopdt plant;
    const double theta = 1.3;  // 2.6 samples
    const auto m1 = dobc::lti::step_response_model(make_tf({plant.K}, {plant.tau, 1.0}, theta),
                                                   Ts, 80);
    dobc::DmcSettings s;
    s.P = 15;
    s.M = 2;
    s.Wu = 0.5 * Eigen::MatrixXd::Identity(1, 1);
    auto loop = dobc::make_loop(dobc::Dmc<1, 1>(m1, s));
    auto sim = dobc::sim::simulate(plant, loop, dobc::signals::step(30.0, 0.4),
                                   dobc::signals::constant(1.0));
    sim.input_delay(V1(theta));
    double y_end = 0.0, y70 = 0.0, peak_after_load = 0.0, y_before_load = 0.0;
    sim.run_sampled(0.0, 150.0, Ts, 20, V1::Zero(), [&](const auto& s) {
      y_end = s.y(0);
      if (std::abs(s.t - 30.0) < 1e-9) y_before_load = s.y(0);
      if (std::abs(s.t - 70.0) < 1e-9) y70 = s.y(0);
      if (s.t > 30.0) peak_after_load = std::max(peak_after_load, s.y(0) - 1.0);
    });
    std::printf("DMC closed loop: y(30) = %.10f, peak after the load %.4f, y(70) - 1 = %.3e, "
                "y(150) - 1 = %.3e\n",
                y_before_load, peak_after_load, y70 - 1.0, y_end - 1.0);
    CHECK(std::abs(y_before_load - 1.0) < 1e-6);  // the set-point is reached before the load
    CHECK(peak_after_load > 0.05);                // the load does disturb the output
    // the output correction removes the load's effect, but slowly: DMC treats the load as a
    // constant output offset, while an input load reaches the output through the process lag,
    // so the residual still has the open-loop mode e^{-t/τ} (τ = 5 s) -- the slow rejection
    // the book's DOB feed-forward is added for (Chapter 10)
    CHECK(std::abs(y70 - 1.0) > 1e-5);
    CHECK(std::abs(y_end - 1.0) < 1e-8);
  }
  // ---- constraints: magnitude and rate active, never violated ----
  {
    dobc::DmcSettings s;
    s.P = 20;
    s.M = 2;
    s.u_min = V2(-0.5, -0.4);
    s.u_max = V2(0.8, 0.6);
    s.du_max = V2(0.05, 0.08);
    dobc::Dmc<2, 2> dmc(model, s);
    CHECK(dmc.constraint_rows() == 2 * 2 * (2 + 2));
    V2 u = V2::Zero(), y = V2::Zero();
    dmc.start(0.0, u);
    double worst_rate = 0.0, worst_mag = 0.0, agree = 0.0;
    int active_samples = 0, free_samples = 0;
    for (int k = 0; k < 300; ++k) {
      const V2 r = k < 150 ? V2(3.0, -2.0) : V2(0.01, 0.02);
      const V2 cmd = dmc.update(k * Ts, k == 0 ? 0.0 : Ts, y, r, u);
      CHECK(dmc.last_qp_status() == dobc::QpStatus::optimal);
      const V2 du = cmd - u;
      worst_rate = std::max(worst_rate, (du.cwiseAbs() - s.du_max).maxCoeff());
      worst_mag = std::max(worst_mag, std::max((cmd - s.u_max).maxCoeff(),
                                               (s.u_min - cmd).maxCoeff()));
      // the unconstrained moves ΔU* = -Kfull (Y_f - R): if all M of them are feasible the QP
      // must return them
      Eigen::VectorXd E = dmc.free_response();
      for (int i = 0; i < s.P; ++i) E.segment(2 * i, 2) -= r;
      const Eigen::VectorXd dU = -dmc.unconstrained_gain_full() * E;
      bool feasible = true;
      V2 uj = u;
      for (int j = 0; j < s.M; ++j) {
        const V2 dj = dU.segment(2 * j, 2);
        uj += dj;
        feasible = feasible && (dj.cwiseAbs().array() <= s.du_max.array()).all() &&
                   (uj.array() <= s.u_max.array()).all() && (uj.array() >= s.u_min.array()).all();
      }
      if (feasible) {
        ++free_samples;
        agree = std::max(agree, (du - dU.head(2)).cwiseAbs().maxCoeff());
      } else {
        ++active_samples;
      }
      // the process: a first-order response toward the model's steady state of the input
      y += 0.2 * (model.at(1000) * cmd - y);
      u = cmd;
    }
    std::printf("constrained DMC: %d samples with active limits, %d free (QP = closed form to "
                "%.2e); max rate excess %.2e, max magnitude excess %.2e\n",
                active_samples, free_samples, agree, worst_rate, worst_mag);
    CHECK(active_samples > 50 && free_samples > 20);
    CHECK(agree < 1e-10);
    CHECK(worst_rate <= 1e-9);
    CHECK(worst_mag <= 1e-9);
    CHECK(dmc.fallbacks() == 0 && dmc.holds() == 0);
    // allocation-free update with constraints active
    const Eigen::Matrix2d G0 = model.at(1000);  // the steady-state gain (fixed size: no heap)
    long allocs = 0;
    int still_active = 0;
    for (int k = 300; k < 340; ++k) {
      dobc_test::AllocGuard g;
      const V2 cmd = dmc.update(k * Ts, Ts, y, V2(3.0, -2.0), u);
      allocs += g.count();
      if (dmc.last_qp_status() == dobc::QpStatus::optimal &&
          ((cmd - u).cwiseAbs() - s.du_max).cwiseAbs().minCoeff() < 1e-12)
        ++still_active;  // a rate limit binds
      u = cmd;
      y += 0.2 * (G0 * cmd - y);
    }
    CHECK(allocs == 0);
    CHECK(still_active > 10);
  }
  // ---- output constraints: infeasible ones fall back to the input-constrained QP ----
  {
    dobc::DmcSettings s;
    s.P = 10;
    s.M = 2;
    s.du_max = V2(0.01, 0.01);
    s.y_max = V2(-5.0, -5.0);  // cannot be reached with |Δu| <= 0.01 from y = 0
    dobc::Dmc<2, 2> dmc(model, s);
    V2 u = V2::Zero();
    dmc.start(0.0, u);
    for (int k = 0; k < 5; ++k) {
      const V2 cmd = dmc.update(k * Ts, k == 0 ? 0.0 : Ts, V2::Zero(), V2::Zero(), u);
      CHECK(((cmd - u).cwiseAbs().array() <= 0.01 + 1e-12).all());
      u = cmd;
    }
    CHECK(dmc.last_qp_status() == dobc::QpStatus::infeasible);
    CHECK(dmc.fallbacks() == 5);
    // a wrong sample time and a NaN measurement hold the command
    const V2 held = dmc.update(5 * Ts, 0.3, V2::Zero(), V2::Zero(), u);
    CHECK(dmc.rejected_samples() == 1);
    const V2 held2 = dmc.update(5 * Ts, Ts, V2(std::nan(""), 0.0), V2::Zero(), u);
    CHECK(dmc.rejected_samples() == 2 && held2 == held);
  }
  // ---- named errors ----
  {
    dobc::DmcSettings s;
    s.P = 5;
    s.M = 6;
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "M");
    s.P = 0;
    s.M = 1;
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "P");
    s.P = 5;
    s.We = Eigen::Matrix2d(Eigen::Vector2d(1.0, -1.0).asDiagonal());
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "We");
    s.We.resize(0, 0);
    s.Wu = Eigen::Matrix3d::Identity();
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "Wu");
    s.Wu.resize(0, 0);
    s.u_min = V2(1.0, 0.0);
    s.u_max = V2(0.0, 1.0);
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "u_min");
    s.u_min.resize(0);
    s.u_max.resize(0);
    s.du_max = V2(0.0, 1.0);
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "du_max");
    s.du_max.resize(0);
    s.horizon_offset = -1;
    CHECK_THROWS_NAMING((dobc::Dmc<>(model, s)), "horizon_offset");
    s.horizon_offset = 0;
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(model, s)), "model");  // a 2 x 2 model
    dobc::lti::StepResponseModel ragged = model;
    ragged.a[3] = Eigen::MatrixXd::Zero(2, 3);
    CHECK_THROWS_NAMING((dobc::Dmc<>(ragged, s)), "model");
  }
  // ---- issue 27 ----
  const auto fopdt = dobc::lti::step_response_model(make_tf({2.0}, {5.0, 1.0}, 1.3), Ts, 80);
  // item 6: u_max = 1, r = 1e300: before, "optimal" commands of -1.5e284; now the QP's answer
  // fails its KKT check (inaccurate) and the input is held within its bound
  {
    dobc::DmcSettings s;
    s.P = 15;
    s.M = 2;
    s.Wu = V1(0.5);
    s.u_max = V1(1.0);
    dobc::Dmc<1, 1> dmc(fopdt, s);
    V1 u = V1::Zero();
    dmc.start(0.0, u);
    for (int k = 0; k < 5; ++k) {
      u = dmc.update(k * Ts, k ? Ts : 0.0, V1(0.0), V1(1e300), u);
      CHECK(u(0) == 0.0);
      CHECK(dmc.last_qp_status() == dobc::QpStatus::inaccurate);
      CHECK(dmc.last_fallback() == dobc::DmcFallback::hold);
      CHECK(dmc.status() == dobc::StepStatus::ok);
    }
    CHECK(dmc.holds() == 5);
    // a reachable set-point: optimal again, the bound holds
    for (int k = 5; k < 40; ++k) {
      u = dmc.update(k * Ts, Ts, V1(0.0), V1(10.0), u);
      CHECK(dmc.last_qp_status() == dobc::QpStatus::optimal);
      CHECK(u(0) <= 1.0 + 1e-12);
    }
    CHECK_NEAR(u(0), 1.0, 1e-12);
  }
  // item 7: start(t0, 5) with |u| <= 1, |du| <= 0.3: both QPs infeasible; the fallback moves
  // towards the bound at the rate limit (before: held 5 for ever); after ceil(4 / 0.3) = 14
  // samples (13 fallback moves, the 14th the QP's) the input is at its bound, the QP optimal
  {
    dobc::DmcSettings s;
    s.P = 15;
    s.M = 2;
    s.Wu = V1(0.5);
    s.u_min = V1(-1.0);
    s.u_max = V1(1.0);
    s.du_max = V1(0.3);
    s.y_max = V1(50.0);  // an output row: the input-constrained QP is tried too
    dobc::Dmc<1, 1> dmc(fopdt, s);
    V1 u = V1(5.0);
    dmc.start(0.0, u);
    int k = 0;
    for (; k < 13; ++k) {
      const V1 cmd = dmc.update(k * Ts, k ? Ts : 0.0, V1(0.0), V1(1.0), u);
      CHECK(dmc.last_qp_status() == dobc::QpStatus::infeasible);
      CHECK(dmc.last_fallback() == dobc::DmcFallback::toward_bounds);
      CHECK_NEAR(cmd(0), u(0) - 0.3, 1e-15);
      u = cmd;
    }
    CHECK_NEAR(u(0), 1.1, 1e-12);
    CHECK(dmc.holds() == 13 && dmc.fallbacks() == 0);
    const V1 cmd = dmc.update(k * Ts, Ts, V1(0.0), V1(1.0), u);  // the 14th sample
    CHECK(dmc.last_qp_status() == dobc::QpStatus::optimal);
    CHECK(dmc.last_fallback() == dobc::DmcFallback::none);
    CHECK(cmd(0) <= 1.0 + 1e-12 && cmd(0) >= 1.0 - 0.3);
    CHECK_NEAR(cmd(0), 1.0, 1e-12);  // the set-point wants more: at the bound
    u = cmd;
    for (++k; k < 60; ++k) {
      u = dmc.update(k * Ts, Ts, V1(0.0), V1(1.0), u);
      CHECK(dmc.last_qp_status() == dobc::QpStatus::optimal);
      CHECK(u(0) <= 1.0 + 1e-12);
    }
    // below the lower bound, without output rows (one QP): the same at the rate limit upwards
    dobc::DmcSettings s2 = s;
    s2.y_max.resize(0);
    dobc::Dmc<1, 1> d2(fopdt, s2);
    u = V1(-2.0);
    d2.start(0.0, u);
    for (k = 0; k < 4; ++k) {  // distance 1: ceil(1 / 0.3) = 4 samples, 3 fallback moves
      u = d2.update(k * Ts, k ? Ts : 0.0, V1(0.0), V1(-10.0), u);
      CHECK(d2.last_fallback() ==
            (k < 3 ? dobc::DmcFallback::toward_bounds : dobc::DmcFallback::none));
    }
    CHECK_NEAR(u(0), -1.0, 1e-12);
    CHECK(std::string(dobc::to_string(dobc::DmcFallback::toward_bounds)) == "toward_bounds");
  }
  // item 13: infinite bounds on the wrong side, a model that moves nothing, a horizon that no
  // move reaches
  {
    const double inf = std::numeric_limits<double>::infinity();
    dobc::DmcSettings s;
    s.P = 5;
    s.M = 1;
    s.u_min = V1(inf);
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(fopdt, s)), "u_min");
    s.u_min = V1(-inf);  // -inf drops the bound: fine
    dobc::Dmc<1, 1> ok(fopdt, s);
    CHECK(ok.constraint_rows() == 0);
    s.u_max = V1(-inf);
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(fopdt, s)), "u_max");
    s.u_max.resize(0);
    s.u_min.resize(0);
    s.y_min = V1(inf);
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(fopdt, s)), "y_min");
    s.y_min.resize(0);
    s.y_max = V1(-inf);
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(fopdt, s)), "y_max");
    s.y_max.resize(0);
    dobc::lti::StepResponseModel zero = fopdt;
    for (auto& a : zero.a) a.setZero();
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(zero, s)), "model");
    // a dead time of 20 samples, P = 5 from t + 1: no move reaches the horizon
    const auto late = dobc::lti::step_response_model(make_tf({2.0}, {5.0, 1.0}, 10.0), Ts, 80);
    CHECK_THROWS_NAMING((dobc::Dmc<1, 1>(late, s)), "P");
    s.horizon_offset = 20;
    dobc::Dmc<1, 1> reaches(late, s);
    CHECK(reaches.dynamic_matrix().cwiseAbs().maxCoeff() > 0.0);
  }
  // the run-time contract: the catch-up dt = m Ts equals updates at every held sample (the
  // loop held the input: zero moves), bit for bit (unconstrained) / to 1e-12 (constrained)
  for (bool constrained : {false, true}) {
    dobc::DmcSettings s;
    s.P = 20;
    s.M = 2;
    s.Wu = 0.3 * Eigen::Matrix2d::Identity();
    if (constrained) {
      s.u_min = V2(-0.5, -0.4);
      s.u_max = V2(0.8, 0.6);
      s.du_max = V2(0.05, 0.08);
    }
    dobc::Dmc<2, 2> a(model, s), b(model, s);
    V2 ua = V2::Zero(), ub = V2::Zero();
    a.start(0.0, ua);
    b.start(0.0, ub);
    std::mt19937 rng(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    double worst = 0.0, worst_hist = 0.0;
    int k = 0;
    for (int burst = 0; burst < 12; ++burst) {
      const int m = 1 + burst % 4;  // 0, 1, 2, 3 rejected samples, then one good one
      V2 y(n01(rng), n01(rng));
      const V2 r(1.0, -0.5);
      const V2 ca = a.update(k * Ts, k ? Ts : 0.0, y, r, ua);
      const V2 cb = b.update(k * Ts, k ? Ts : 0.0, y, r, ub);
      ua = ca;
      ub = cb;
      // b is updated at the held samples (its commands are not applied: u held), a is not
      for (int h = 1; h < m; ++h) b.update((k + h) * Ts, Ts, y, r, ub);
      k += m;
      y = V2(n01(rng), n01(rng));
      const V2 ca2 = a.update(k * Ts, m * Ts, y, r, ua);
      const V2 cb2 = b.update(k * Ts, Ts, y, r, ub);
      CHECK(a.status() == dobc::StepStatus::ok);
      worst = std::max(worst, (ca2 - cb2).cwiseAbs().maxCoeff());
      worst_hist = std::max(worst_hist, (a.past_moves() - b.past_moves()).cwiseAbs().maxCoeff());
      ua = ca2;
      ub = cb2;
      ++k;
    }
    std::printf("catch-up dt = m Ts (%s): max |u_catch-up - u_every-sample| %.2e, history %.2e\n",
                constrained ? "constrained" : "unconstrained", worst, worst_hist);
    if (constrained) CHECK(worst < 1e-12 && worst_hist < 1e-12);  // warm starts differ
    else CHECK(worst == 0.0 && worst_hist == 0.0);
    CHECK(a.rejected_samples() == 0);
    // a gap longer than the model: the history is flushed (every move has settled)
    a.update(k * Ts, 200 * Ts, V2::Zero(), V2::Zero(), ua);
    CHECK(a.status() == dobc::StepStatus::ok);
    CHECK(a.past_moves().cwiseAbs().maxCoeff() == 0.0);
    // beyond max_catch_up_samples, or not a whole multiple: rejected_sample_time
    a.update(k * Ts, 1001 * Ts, V2::Zero(), V2::Zero(), ua);
    CHECK(a.status() == dobc::StepStatus::rejected_sample_time);
    a.update(k * Ts, 1.5 * Ts, V2::Zero(), V2::Zero(), ua);
    CHECK(a.status() == dobc::StepStatus::rejected_sample_time);
    CHECK(std::abs(a.sample_time() - Ts) == 0.0);
  }
  // all or nothing: a rejected sample leaves the history, the warm start, the held command
  // and the diagnostics exactly as they were (before: a NaN measurement after dt > 0 had
  // already shifted the history), and allocates nothing
  {
    dobc::DmcSettings s;
    s.P = 20;
    s.M = 2;
    s.u_min = V2(-0.5, -0.4);
    s.u_max = V2(0.8, 0.6);
    s.du_max = V2(0.05, 0.08);
    dobc::Dmc<2, 2> dmc(model, s);
    V2 u = V2::Zero();
    dmc.start(0.0, u);
    int k = 0;
    for (; k < 30; ++k) u = dmc.update(k * Ts, k ? Ts : 0.0, V2(0.1 * k, 0.0), V2(3.0, -2.0), u);
    CHECK(dmc.qp()->active_count() >= 1);
    const Eigen::VectorXd past = dmc.past_moves(), yf = dmc.free_response(),
                          g = dmc.qp_linear_term(), d = dmc.qp_bounds(),
                          x = dmc.qp()->solution();
    const Eigen::Index q = dmc.qp()->active_count();
    const V2 held = u;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double big = std::numeric_limits<double>::max();
    const V2 u_next = u + V2(0.01, -0.01);  // what the loop would apply
    dobc_test::AllocGuard ag;
    const V2 r1 = dmc.update(k * Ts, Ts, V2(nan, 0.0), V2(3.0, -2.0), u_next);
    const dobc::StepStatus s1 = dmc.status();
    const V2 r2 = dmc.update(k * Ts, Ts, V2(0.0, 0.0), V2(3.0, nan), u_next);
    const V2 r3 = dmc.update(k * Ts, 0.7 * Ts, V2(0.0, 0.0), V2(3.0, -2.0), u_next);
    const dobc::StepStatus s3 = dmc.status();
    const V2 r4 = dmc.update(k * Ts, Ts, V2(big, big), V2(3.0, -2.0), u_next);  // g overflows
    const dobc::StepStatus s4 = dmc.status();
    const V2 r5 = dmc.update(k * Ts, -Ts, V2(0.0, 0.0), V2(3.0, -2.0), u_next);
    const long allocs = ag.count();
    CHECK(allocs == 0);
    CHECK(s1 == dobc::StepStatus::rejected_nonfinite && s3 == dobc::StepStatus::rejected_sample_time);
    CHECK(s4 == dobc::StepStatus::rejected_nonfinite);
    CHECK(dmc.status() == dobc::StepStatus::rejected_nonfinite);  // dt < 0
    CHECK(r1 == held && r2 == held && r3 == held && r4 == held && r5 == held);
    CHECK(dmc.past_moves() == past && dmc.free_response() == yf);
    CHECK(dmc.qp_linear_term() == g && dmc.qp_bounds() == d);
    CHECK(dmc.qp()->solution() == x && dmc.qp()->active_count() == q);
    CHECK(dmc.rejected_samples() == 5);
    // the next good sample after the 5 rejected ones: dt = Ts since the last accepted one
    u = dmc.update(k * Ts, Ts, V2(0.1 * k, 0.0), V2(3.0, -2.0), u_next);
    CHECK(dmc.status() == dobc::StepStatus::ok);
    const Eigen::Index np = past.size();
    CHECK(dmc.past_moves().tail(np - 2) == past.head(np - 2));  // shifted by one sample
  }
  // a non-finite command after an optimal QP (only a loose output bound; the applied input
  // near DBL_MAX): rejected, the QP's state undone
  {
    dobc::DmcSettings s;
    s.P = 15;
    s.M = 2;
    s.y_max = V1(1e308);
    dobc::Dmc<1, 1> dmc(fopdt, s);
    V1 u = V1::Zero();
    dmc.start(0.0, u);
    u = dmc.update(0.0, 0.0, V1(0.0), V1(0.5), u);
    CHECK(dmc.last_qp_status() == dobc::QpStatus::optimal && u(0) > 0.0);
    const double x0 = dmc.qp()->solution()(0);
    const Eigen::VectorXd past = dmc.past_moves();
    const V1 held = u;
    const V1 c = dmc.update(Ts, Ts, V1(0.0), V1(1e300), V1(std::numeric_limits<double>::max()));
    CHECK(dmc.status() == dobc::StepStatus::rejected_nonfinite);
    CHECK(c == held && dmc.qp()->solution()(0) == x0 && dmc.past_moves() == past);
    CHECK(dmc.qp()->status() == dobc::QpStatus::optimal);
  }
  // Snapshot / save / restore: the same updates after a restore give the same commands
  {
    dobc::DmcSettings s;
    s.P = 20;
    s.M = 2;
    s.u_min = V2(-0.5, -0.4);
    s.u_max = V2(0.8, 0.6);
    s.du_max = V2(0.05, 0.08);
    dobc::Dmc<2, 2> dmc(model, s);
    V2 u = V2::Zero();
    dmc.start(0.0, u);
    for (int k = 0; k < 10; ++k) u = dmc.update(k * Ts, k ? Ts : 0.0, V2::Zero(), V2(3.0, -2.0), u);
    auto snap = dmc.snapshot();
    std::vector<V2> first, second;
    first.reserve(10);
    const V2 u0 = u;
    {
      dobc_test::AllocGuard ag;
      dmc.save(snap);
      for (int k = 10; k < 20; ++k) first.push_back(u = dmc.update(k * Ts, Ts, V2(0.02 * k, 0.0), V2(3.0, -2.0), u));
      dmc.restore(snap);
      CHECK(ag.count() == 0);
    }
    CHECK(dmc.rejected_samples() == 0);
    u = u0;
    for (int k = 10; k < 20; ++k) second.push_back(u = dmc.update(k * Ts, Ts, V2(0.02 * k, 0.0), V2(3.0, -2.0), u));
    bool same = true;
    for (std::size_t i = 0; i < first.size(); ++i) same = same && first[i] == second[i];
    CHECK(same);
  }
  // dynamic sizes: wrong sizes rejected (rejected_size), and update() allocation-free on the
  // accepted, rejected, catch-up and toward-bounds paths
  {
    dobc::DmcSettings s;
    s.P = 15;
    s.M = 2;
    s.u_min = Eigen::VectorXd::Constant(1, -1.0);
    s.u_max = Eigen::VectorXd::Constant(1, 1.0);
    s.du_max = Eigen::VectorXd::Constant(1, 0.3);
    dobc::Dmc<> dmc(fopdt, s);
    Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 3.0), y = Eigen::VectorXd::Zero(1),
                    r = Eigen::VectorXd::Constant(1, 1.0), y2 = Eigen::VectorXd::Zero(2),
                    cmd = u;
    dmc.start(0.0, u);
    long allocs = 0;
    int toward = 0;
    for (int k = 0; k < 30; ++k) {
      dobc_test::AllocGuard ag;
      const Eigen::VectorXd& c = dmc.update(k * Ts, k == 0 ? 0.0 : (k == 20 ? 3 * Ts : Ts), y, r, cmd);
      if (dmc.last_fallback() == dobc::DmcFallback::toward_bounds) ++toward;
      cmd = c;  // same size: no allocation
      dmc.update(k * Ts, Ts, y2, r, cmd);   // rejected_size
      CHECK(dmc.status() == dobc::StepStatus::rejected_size);
      allocs += ag.count();
    }
    CHECK(allocs == 0);
    CHECK(toward == 6);  // 3 -> 1: ceil(2 / 0.3) = 7 samples, 6 fallback moves
    CHECK(dmc.rejected_samples() == 30);
  }
  return dobc_test::report("test_dmc");
}
