// µs per ENMPC + DO update (Chapter 14 helicopter, examples/scenarios/ch14.hpp: ρ = [4 4 4 2],
// r = 2, T = 1 s, the NDO (14.47) with −l g2 = −diag(2, 2, 2, 5, 5, 5), Ts = 0.01 s) beside a
// hand-written equivalent of the same math in the same binary (docs/benchmarks.md keeps the
// table): the NDO step (RK4 over the sample, the measured state interpolated linearly, three
// model evaluations), then ũ = −A(x, d̂)⁻¹(K M_ρ + M₁) − û₀ with the plant's hand-written output
// derivatives, K from the library (computed once). The measurements are the states of a
// recorded closed-loop run (the circle with wind, 20 s); a consistency line prints the largest
// difference of the two command sequences. Also the nominal ENMPC alone, and the absolute cost
// against a 100 Hz and a 1 kHz flight-control rate.
//
// Usage: bench_enmpc [--repeats N] [--scale S]
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "../examples/scenarios/ch14.hpp"
#include "bench.hpp"

namespace {
using ch14::D;
using ch14::Plant;
using ch14::Ref;
using ch14::U;
using ch14::X;

// The same math written out: constant-gain NDO (RK4, interpolated x) + ENMPC law.
struct HandWritten {
  Plant plant;
  ch14::Mat6x14 l;
  Eigen::Matrix<double, 6, 6> lg2;
  Eigen::Matrix<double, 4, 14> K;
  Eigen::Matrix<double, 6, 1> z;
  X x_prev;
  U u_out = U::Zero();
  bool first = true;
  Eigen::Matrix<double, 6, 1> zdot(const Eigen::Matrix<double, 6, 1>& zz, const X& x,
                                   const U& u) const {
    const Eigen::Matrix<double, 6, 1> p = l * x;
    X r = plant.f()(x);
    r += plant.g1()(x) * u;
    r += plant.g2()(x) * (zz + p);
    return -l * r;
  }
  const U& update(double dt, const X& x, const Ref& w, const U& u_applied) {
    if (!first && dt > 0.0) {
      const X xm = 0.5 * (x_prev + x);
      const auto k1 = zdot(z, x_prev, u_applied);
      const auto k2 = zdot(z + 0.5 * dt * k1, xm, u_applied);
      const auto k3 = zdot(z + 0.5 * dt * k2, xm, u_applied);
      const auto k4 = zdot(z + dt * k3, x, u_applied);
      z += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    first = false;
    x_prev = x;
    const D dh = z + l * x;
    Plant::Derivatives der;
    plant.output_derivatives(x, dh, der);
    Eigen::Matrix<double, 14, 1> Mr;
    Eigen::Vector4d M1;
    const int rho[4] = {4, 4, 4, 2}, off[4] = {0, 4, 8, 12};
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < rho[i]; ++k) Mr(off[i] + k) = der.Y(off[i] + k) - w(off[i] + i + k);
      M1(i) = der.b(i) - w(off[i] + i + rho[i]);
    }
    const Eigen::Vector4d rhs = K * Mr + M1;
    u_out = -der.A.partialPivLu().solve(rhs);
    u_out(0) -= dh(3);
    u_out(1) -= dh(4);
    u_out(3) -= dh(5);
    return u_out;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const ch14::Setup su;
  const X x0 = ch14::circle_start(su);
  // the recorded measurements and references
  std::vector<X> xs;
  std::vector<Ref> ws;
  {
    auto sim = dobc::sim::simulate(Plant(su.params), ch14::make_enmpc_do_loop(su, x0),
                                   ch14::constant_disturbance(su.d), ch14::circle_reference(su));
    sim.run_sampled(0.0, 20.0 * args.scale, su.Ts, su.substeps, x0, [&](const auto& s) {
      xs.push_back(s.x);
      ws.push_back(s.r);
    });
  }
  const long n = static_cast<long>(xs.size());
  const auto lib0 = dobc::make_enmpc_dobc(ch14::make_ndo(su, x0), ch14::make_law(su), ch14::trim_gain());
  const dobc::Enmpc<Plant> nom0(ch14::make_law(su));
  HandWritten hw0;
  hw0.plant = Plant(su.params);
  hw0.l = ch14::ndo_gain(su);
  hw0.K = ch14::make_law(su).gain();
  hw0.z = -hw0.l * x0;  // d̂(0) = 0
  std::vector<U> u_lib(xs.size()), u_hw(xs.size());

  auto r_lib = dobc_bench::measure(
      [&] {
        auto c = lib0;
        c.start(0.0, U::Zero());
        U u = U::Zero();
        for (long k = 0; k < n; ++k) u = u_lib[k] = c.update(k * su.Ts, k ? su.Ts : 0.0, xs[k], ws[k], u);
        dobc_bench::do_not_optimize(u);
      },
      n, args.repeats);
  auto r_hw = dobc_bench::measure(
      [&] {
        HandWritten c = hw0;
        U u = U::Zero();
        for (long k = 0; k < n; ++k) u = u_hw[k] = c.update(k ? su.Ts : 0.0, xs[k], ws[k], u);
        dobc_bench::do_not_optimize(u);
      },
      n, args.repeats);
  auto r_nom = dobc_bench::measure(
      [&] {
        auto c = nom0;
        c.start(0.0, U::Zero());
        U u = U::Zero();
        for (long k = 0; k < n; ++k) u = c.update(k * su.Ts, k ? su.Ts : 0.0, xs[k], ws[k], u);
        dobc_bench::do_not_optimize(u);
      },
      n, args.repeats);
  dobc_bench::print("ENMPC + DO update (dobc)", r_lib, "update");
  dobc_bench::print("ENMPC + DO update (hand-written)", r_hw, "update");
  dobc_bench::print("ENMPC update, nominal (dobc)", r_nom, "update");
  double diff = 0.0;
  for (long k = 0; k < n; ++k) diff = std::max(diff, (u_lib[k] - u_hw[k]).cwiseAbs().maxCoeff());
  std::printf("ratio dobc / hand-written: %.2f; max |u_dobc - u_hand| = %.3g over %ld updates\n",
              r_lib.median_ns / r_hw.median_ns, diff, n);
  std::printf("budget: %.3f %% of a 100 Hz sample (10 ms), %.2f %% of a 1 kHz sample (1 ms)\n",
              100.0 * r_lib.median_ns / 1e7, 100.0 * r_lib.median_ns / 1e6);
  return 0;
}
