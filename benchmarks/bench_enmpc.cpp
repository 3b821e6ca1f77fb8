// µs per ENMPC + DO update (Chapter 14 helicopter, examples/scenarios/ch14.hpp: ρ = [4 4 4 2],
// r = 2, T = 1 s, the NDO (14.47) with −l g2 = −diag(2, 2, 2, 5, 5, 5), Ts = 0.01 s) beside a
// hand-written equivalent of the same math in the same binary (docs/benchmarks.md keeps the
// table): the NDO step (RK4 over the sample, the measured state interpolated linearly, three
// model evaluations), then ũ = −A(x, d̂)⁻¹(K M_ρ + M₁) − û₀ with the plant's hand-written output
// derivatives, K from the library (computed once), with the checks the run-time contract asks
// of the library (finite data, the sub-step rule, a singular A, the rollback of a rejected
// sample; docs/benchmarks.md). The measurements are the states of a
// recorded closed-loop run (the circle with wind, 20 s); a consistency line prints the largest
// difference of the two command sequences. Also the nominal ENMPC alone, and the absolute cost
// against a 100 Hz and a 1 kHz flight-control rate.
//
// Usage: bench_enmpc [--repeats N] [--scale S]
#include <cmath>
#include <cstdio>
#include <limits>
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

// The same math written out: constant-gain NDO (RK4, interpolated x) + ENMPC law, with what
// the run-time contract asks of the library's update (docs/design.md, "The run-time contract"):
// dt, the applied input, the measurement and the reference checked finite, the sub-step rule
// (h ρ <= 1 with ρ = ‖l g2‖∞; l and g2 are constant for this plant, so a hand-writer computes ρ
// once), the new observer state and estimate checked finite before they are kept, a singular
// A(x, d̂) detected (pivot ratio of the LU) and a non-finite command rejected, the previous
// command and observer state kept on a rejected sample.
struct HandWritten {
  Plant plant;
  ch14::Mat6x14 l;
  Eigen::Matrix<double, 4, 14> K;
  Eigen::Matrix<double, 6, 1> z;
  double rho = 0.0;  // ‖l g2‖∞ (constant)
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
  void rk4(Eigen::Matrix<double, 6, 1>& zz, double h, const X& xa, const X& xb, const U& u) const {
    const X xm = 0.5 * (xa + xb);
    const auto k1 = zdot(zz, xa, u);
    const auto k2 = zdot(zz + 0.5 * h * k1, xm, u);
    const auto k3 = zdot(zz + 0.5 * h * k2, xm, u);
    const auto k4 = zdot(zz + h * k3, xb, u);
    zz += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  const U& update(double dt, const X& x, const Ref& w, const U& u_applied) {
    if (!(dt >= 0.0 && dt <= std::numeric_limits<double>::max()) || !x.allFinite() ||
        !w.allFinite())
      return u_out;
    Eigen::Matrix<double, 6, 1> zn = z;
    if (!first && dt > 0.0) {
      if (!u_applied.allFinite()) return u_out;
      const double q = dt * rho;  // sub-steps h = dt / m with h ρ <= 1
      const long m = q <= 1.0 ? 1 : static_cast<long>(std::ceil(q));
      if (m > dobc::max_substeps) return u_out;
      if (m == 1) {
        rk4(zn, dt, x_prev, x, u_applied);
      } else {
        X xa = x_prev;
        for (long j = 0; j < m; ++j) {
          const X xb = j + 1 == m ? x : X(x_prev + (double(j + 1) / double(m)) * (x - x_prev));
          rk4(zn, dt / double(m), xa, xb, u_applied);
          xa = xb;
        }
      }
    }
    const D dh = zn + l * x;
    if (!dh.allFinite() || !zn.allFinite()) return u_out;
    Plant::Derivatives der;
    plant.output_derivatives(x, dh, der);
    Eigen::Matrix<double, 14, 1> Mr;
    Eigen::Vector4d M1;
    const int rho_i[4] = {4, 4, 4, 2}, off[4] = {0, 4, 8, 12};
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < rho_i[i]; ++k) Mr(off[i] + k) = der.Y(off[i] + k) - w(off[i] + i + k);
      M1(i) = der.b(i) - w(off[i] + i + rho_i[i]);
    }
    const Eigen::Vector4d rhs = K * Mr + M1;
    const Eigen::PartialPivLU<Eigen::Matrix4d> lu(der.A);
    const Eigen::Vector4d piv = lu.matrixLU().diagonal().cwiseAbs();
    if (!(piv.minCoeff() > 1e-9 * piv.maxCoeff())) return u_out;  // singular A(x, d̂)
    U cand = -lu.solve(rhs);
    cand(0) -= dh(3);
    cand(1) -= dh(4);
    cand(3) -= dh(5);
    if (!cand.allFinite()) return u_out;
    u_out = cand;
    z = zn;
    x_prev = x;
    first = false;
    return u_out;
  }
};

// One pass over the recorded samples per side, not inlined, so that callgrind reports each
// side's instructions on its own (inclusive Ir of pass_dobc / pass_hand / pass_nominal; one
// pass is xs.size() updates; docs/benchmarks.md "What bench_enmpc measures").
template <class C>
__attribute__((noinline)) void pass_dobc(const C& c0, const std::vector<X>& xs,
                                         const std::vector<Ref>& ws, double Ts, std::vector<U>& out) {
  C c = c0;
  c.start(0.0, U::Zero());
  U u = U::Zero();
  for (std::size_t k = 0; k < xs.size(); ++k)
    u = out[k] = c.update(static_cast<double>(k) * Ts, k ? Ts : 0.0, xs[k], ws[k], u);
  dobc_bench::do_not_optimize(u);
}
__attribute__((noinline)) void pass_hand(const HandWritten& c0, const std::vector<X>& xs,
                                         const std::vector<Ref>& ws, double Ts, std::vector<U>& out) {
  HandWritten c = c0;
  U u = U::Zero();
  for (std::size_t k = 0; k < xs.size(); ++k) u = out[k] = c.update(k ? Ts : 0.0, xs[k], ws[k], u);
  dobc_bench::do_not_optimize(u);
}
template <class C>
__attribute__((noinline)) void pass_nominal(const C& c0, const std::vector<X>& xs,
                                            const std::vector<Ref>& ws, double Ts) {
  C c = c0;
  c.start(0.0, U::Zero());
  U u = U::Zero();
  for (std::size_t k = 0; k < xs.size(); ++k)
    u = c.update(static_cast<double>(k) * Ts, k ? Ts : 0.0, xs[k], ws[k], u);
  dobc_bench::do_not_optimize(u);
}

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
  hw0.rho = dobc::detail::inf_norm(hw0.l * hw0.plant.g2()(x0));
  std::vector<U> u_lib(xs.size()), u_hw(xs.size());

  auto r_lib = dobc_bench::measure([&] { pass_dobc(lib0, xs, ws, su.Ts, u_lib); }, n, args.repeats);
  auto r_hw = dobc_bench::measure([&] { pass_hand(hw0, xs, ws, su.Ts, u_hw); }, n, args.repeats);
  auto r_nom = dobc_bench::measure([&] { pass_nominal(nom0, xs, ws, su.Ts); }, n, args.repeats);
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
