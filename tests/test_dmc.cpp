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
//    weights, bounds and model sizes are rejected with named errors.
#include <cmath>
#include <cstdio>
#include <random>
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
  return dobc_test::report("test_dmc");
}
