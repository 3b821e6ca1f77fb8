// DOB-MPC (Chapters 10-11): the FOPDT disturbance observer with the delayed Q (Figure 10.2,
// (10.15)-(10.27)) as feed-forward around DMC, u = u_DMC - d̂, composed with the existing
// composite template: dobc::make_dobc(fopdt_dob(...), Dmc(...), -1). On a first-order-plus-
// dead-time process with an input load (through the runner with the dead time):
//  - before the load the composite follows the DMC loop up to the DOB's sampled y-path
//    interpolation error (nominal recovery), measured and bounded;
//  - after the load both are offset-free (11.20), but DOB-MPC rejects it faster: lower IAE
//    and peak, nominal and with model mismatch (gain +20 %, lag +20 %, dead time +15 %);
//  - the DMC's input limits hold at every sample (the DOB-MPC total input is limited by the
//    loop's actuator saturation, and the DMC is told its own share of the applied input);
//  - update() of the composite allocates nothing;
//  - Dmc's run-time contract as composites use it: status_of, Checkpoint (its Snapshot,
//    allocation-free), check_sample_time_of naming "Ts".
#include <cmath>
#include <cstdio>
#include <vector>

#include "dobc/controllers/composite.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/mpc/dmc.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
struct Fopdt {  // τ x' = -x + K (u(t - θ) + d), the dead time is the runner's input delay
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

const double Ts = 0.5, K = 2.0, T = 5.0, theta = 1.3;

dobc::Dmc<1, 1> make_dmc() {
  dobc::DmcSettings s;
  s.P = 15;
  s.M = 2;
  s.Wu = V1(0.5);
  s.u_min = V1(-1.5);
  s.u_max = V1(1.5);
  s.du_max = V1(0.3);
  return dobc::Dmc<1, 1>(
      dobc::lti::step_response_model(dobc::lti::make_tf({K}, {T, 1.0}, theta), Ts, 80), s);
}

struct Run {
  std::vector<double> t, y, u;
  double iae_after_load = 0.0, peak_after_load = 0.0;
};
template <class LoopT>
Run run(LoopT loop, const Fopdt& plant, double plant_theta) {
  // set-point 1, input load -0.4 from 40 s (the process runs 0.5 s samples, 20 substeps)
  auto sim = dobc::sim::simulate(plant, std::move(loop), dobc::signals::step(40.0, -0.4),
                                 dobc::signals::constant(1.0));
  sim.input_delay(V1(plant_theta));
  Run r;
  sim.run_sampled(0.0, 160.0, Ts, 20, V1::Zero(), [&](const auto& s) {
    r.t.push_back(s.t);
    r.y.push_back(s.y(0));
    r.u.push_back(s.u(0));
    if (s.t > 40.0) {
      r.iae_after_load += Ts * std::abs(s.y(0) - 1.0);
      r.peak_after_load = std::max(r.peak_after_load, std::abs(s.y(0) - 1.0));
    }
  });
  return r;
}
}  // namespace

int main() {
  const double lambda = 1.0;  // Q = 1/(λ s + 1)
  auto dob_mpc = [&] {
    return dobc::make_loop(dobc::make_dobc(dobc::fopdt_dob(K, T, theta, lambda, Ts), make_dmc(), -1.0),
                           dobc::saturation(-1.5, 1.5));
  };
  auto mpc = [&] { return dobc::make_loop(make_dmc(), dobc::saturation(-1.5, 1.5)); };
  // ---- nominal plant ----
  {
    const Fopdt plant;
    const Run a = run(mpc(), plant, theta), b = run(dob_mpc(), plant, theta);
    double before = 0.0;
    for (std::size_t k = 0; k < a.t.size() && a.t[k] < 40.0; ++k)
      before = std::max(before, std::abs(a.y[k] - b.y[k]));
    std::printf("nominal: before the load max |y_DOBMPC - y_MPC| = %.2e; after it IAE %.4f "
                "(MPC) vs %.4f (DOB-MPC), peak %.4f vs %.4f, y(160) - 1 = %.1e / %.1e\n",
                before, a.iae_after_load, b.iae_after_load, a.peak_after_load,
                b.peak_after_load, a.y.back() - 1.0, b.y.back() - 1.0);
    CHECK(before < 0.02);  // the DOB's y path interpolates y between samples: not exact
    CHECK(b.iae_after_load < 0.6 * a.iae_after_load);
    CHECK(b.peak_after_load < a.peak_after_load);
    CHECK(std::abs(a.y.back() - 1.0) < 1e-6 && std::abs(b.y.back() - 1.0) < 1e-6);
    for (double u : b.u) CHECK(std::abs(u) <= 1.5 + 1e-12);
  }
  // ---- mismatch: gain +20 %, lag +20 %, dead time +15 % ----
  {
    Fopdt plant;
    plant.K = 2.4;
    plant.tau = 6.0;
    const Run a = run(mpc(), plant, 1.5), b = run(dob_mpc(), plant, 1.5);
    std::printf("mismatch: IAE after the load %.4f (MPC) vs %.4f (DOB-MPC), y(160) - 1 = %.1e / "
                "%.1e\n",
                a.iae_after_load, b.iae_after_load, a.y.back() - 1.0, b.y.back() - 1.0);
    CHECK(b.iae_after_load < a.iae_after_load);
    CHECK(std::abs(a.y.back() - 1.0) < 1e-5 && std::abs(b.y.back() - 1.0) < 1e-5);
  }
  // ---- allocation-free composite update ----
  {
    auto c = dobc::make_dobc(dobc::fopdt_dob(K, T, theta, lambda, Ts), make_dmc(), -1.0);
    V1 u = V1::Zero();
    c.start(0.0, u);
    u = c.update(0.0, 0.0, V1(0.0), V1(1.0), u);
    double y = 0.0;
    dobc_test::AllocGuard g;
    for (int k = 1; k < 100; ++k) {
      y += 0.1 * (K * u(0) - y);
      u = c.update(k * Ts, Ts, V1(y), V1(1.0), u);
    }
    CHECK(g.count() == 0);
    CHECK(c.rejected_samples() == 0);
  }
  // ---- the run-time contract of the baseline: composites see Dmc's status and roll it back
  // ---- through its Snapshot (detail::Checkpoint), allocation-free ----
  {
    static_assert(dobc::detail::has_status<dobc::Dmc<1, 1>>::value, "Dmc::status()");
    static_assert(dobc::detail::has_snapshot<dobc::Dmc<1, 1>>::value, "Dmc::Snapshot");
    static_assert(dobc::detail::has_sample_time<dobc::Dmc<1, 1>>::value, "Dmc::sample_time()");
    dobc::Dmc<1, 1> dmc = make_dmc();
    V1 u = V1::Zero();
    dmc.start(0.0, u);
    for (int k = 0; k < 10; ++k) u = dmc.update(k * Ts, k ? Ts : 0.0, V1(0.1 * k), V1(1.0), u);
    dobc::detail::Checkpoint<dobc::Dmc<1, 1>> cp(dmc);
    const Eigen::VectorXd past = dmc.past_moves();
    dobc_test::AllocGuard g;
    cp.save(dmc);
    const V1 c1 = dmc.update(10 * Ts, Ts, V1(1.0), V1(1.0), u);
    cp.restore(dmc);
    const V1 c2 = dmc.update(10 * Ts, Ts, V1(1.0), V1(1.0), u);
    CHECK(g.count() == 0);
    CHECK(c1 == c2 && dmc.past_moves().tail(past.size() - 1) == past.head(past.size() - 1));
    CHECK(dobc::detail::status_of(dmc) == dobc::StepStatus::ok);
    dobc::detail::check_sample_time_of(dmc, Ts, "Dmc");  // no throw: the model's Ts
    CHECK_THROWS_NAMING(dobc::detail::check_sample_time_of(dmc, 0.25, "Dmc"), "Ts");
  }
  return dobc_test::report("test_dob_mpc");
}
