// Chapter 16: the fixed-step plant integration of the figures against CVODE. The sampled
// NDOBC loop of Fig. 16.1 (examples/scenarios/ch16.hpp: Ts = 0.01 s, the runner's RK4 with
// 10 sub-steps, h = 1 ms) against the same dobc::Loop with the plant integrated by CVODE
// (Adams, rtol = atol = 1e-11 on the states scaled to their size) over every sample interval
// (held input; the disturbance jumps at 30 s and 60 s are sample instants), 0-90 s: both
// jumps, the prefiltered commands, the sinusoidal w2; the baseline (NDI) loop the same way.
// Built only with SUNDIALS.
// The agreement is printed and quoted in docs/chapters/ch16.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../examples/scenarios/ch16.hpp"
#include "dobc/sundials/cvode.hpp"
#include "support/check.hpp"

namespace sd = dobc::sundials;
using ch16::X;

namespace {


struct Agreement {
  double dV = 0.0, dh = 0.0;
};

// the loop made by `make` run with CVODE between samples, against the runner's RK4 run
template <class Make>
Agreement compare(const ch16::Setup& su, ch16::Method m, Make make, double T) {
  const auto fixed = ch16::run(su, m, T);
  const ch16::Plant plant = ch16::true_plant(su);
  const ch16::Disturbance16 dist{su.disturbed, su.w2_sinusoid};
  auto loop = make(su);
  const auto tr = ch16::trim(su);
  loop.start(0.0, tr.u, su.Ts);
  // states scaled to O(1) for the tolerances: V/1e4, γ, h/1e5, α, q, β, β̇
  const X scale = (X() << 1e4, 1.0, 1e5, 1.0, 1.0, 1.0, 1.0).finished();
  sd::Options o;
  o.method = sd::Method::adams;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.max_steps = 1000000;
  X xs = tr.x.cwiseQuotient(scale);
  const long n = static_cast<long>(std::lround(T / su.Ts));
  std::vector<double> V, h;
  for (long k = 0; k <= n; ++k) {
    const double t = k * su.Ts;
    const X x = xs.cwiseProduct(scale);
    const ch16::U u = loop.update(t, x, ch16::reference_at(su, t));
    V.push_back(x(0));
    h.push_back(x(2));
    if (k == n) break;
    auto f = [&](double tt, const X& z, X& dz) {
      dz = plant.derivative(tt, X(z.cwiseProduct(scale)), u, dist(tt)).cwiseQuotient(scale);
    };
    sd::integrate_cvode(f, t, (k + 1) * su.Ts, xs, o);
  }
  CHECK(loop.rejected_samples() == 0);
  const auto& Vf = fixed.log.column("V");
  const auto& hf = fixed.log.column("h");
  CHECK(Vf.size() == V.size());
  Agreement a;
  for (std::size_t i = 0; i < std::min(V.size(), Vf.size()); ++i) {
    a.dV = std::max(a.dV, std::abs(V[i] - Vf[i]));
    a.dh = std::max(a.dh, std::abs(h[i] - hf[i]));
  }
  std::printf("%s: RK4 (h = 1 ms) vs CVODE over 0-%.0f s: max |dV| = %.3g ft/s, max |dh| = %.3g ft\n",
              ch16::name(m), T, a.dV, a.dh);
  return a;
}

}  // namespace

int main() {
  const ch16::Setup su;
  const double T = 90.0;
  // the baseline (a smooth closed loop): the difference is the RK4 error
  const Agreement b = compare(su, ch16::Method::baseline,
                              [](const ch16::Setup& s) { return ch16::make_baseline_loop(s); }, T);
  CHECK(b.dV < 1e-6);
  CHECK(b.dh < 1e-5);
  // the NDOBC: the sampled FTDO (sign terms, a chattering layer) amplifies differences of
  // 1e-9 in the measured state into its layer; the runs agree to that layer (measured
  // 4.7e-3 ft/s and 4.9e-4 ft, 4e-5 and 2.4e-7 of the steps)
  const Agreement d = compare(su, ch16::Method::ndobc,
                              [](const ch16::Setup& s) { return ch16::make_ndobc_loop(s); }, T);
  CHECK(d.dV < 1e-2);
  CHECK(d.dh < 2e-3);
  return dobc_test::report("test_sundials_ch16");
}
