// Chapter 16: the fixed-step plant integration of the figures against CVODE. The sampled
// NDOBC loop of Fig. 16.1 (examples/scenarios/ch16.hpp: Ts = 0.01 s, the runner's RK4 with
// 10 sub-steps, h = 1 ms) against the same dobc::Loop with the plant integrated by CVODE
// (Adams, rtol = atol = 1e-11 on the states scaled to their size) over every sample interval
// (held input; the disturbance jumps at 30 s and 60 s are sample instants), 0-90 s: both
// jumps, the prefiltered commands, the sinusoidal w2; the baseline (NDI) loop the same way.
// Then the integration alone (issue 26): CVODE over every sample interval of the fixed-step
// NDOBC run, from that run's state with its input, against its next state (no loop to amplify
// differences),
// and the NDOBC loop's own spread between two fixed steps (RK4 h = 1 ms and 0.5 ms): the
// closed-loop NDOBC comparison is limited by the sampled FTDO's sensitivity, not by the
// integration (docs/chapters/ch16.md, "CVODE reference").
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

// The integration alone: over every sample interval of the fixed-step run `fixed`, CVODE
// from that run's state x_k with its input u_k (held) against the run's x_{k+1} (the plant is
// open-loop unstable, so a replay of the whole input sequence from x_0 would measure the
// instability, not the integrator; restarting at every sample measures the integration)
Agreement per_sample(const ch16::Setup& su, const ch16::Trace& fixed, double T) {
  const ch16::Plant plant = ch16::true_plant(su);
  const ch16::Disturbance16 dist{su.disturbed, su.w2_sinusoid};
  const X scale = (X() << 1e4, 1.0, 1e5, 1.0, 1.0, 1.0, 1.0).finished();
  sd::Options o;
  o.method = sd::Method::adams;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.max_steps = 1000000;
  const long n = static_cast<long>(std::lround(T / su.Ts));
  const char* names[7] = {"V", "gamma", "h", "alpha", "q", "beta", "betadot"};
  const std::vector<double>* col[7];
  for (int i = 0; i < 7; ++i) col[i] = &fixed.log.column(names[i]);
  const auto& bc = fixed.log.column("beta_c");
  const auto& de = fixed.log.column("delta_e");
  CHECK(static_cast<long>(bc.size()) == n + 1);
  Agreement a;
  for (long k = 0; k < n && k + 1 < static_cast<long>(bc.size()); ++k) {
    X x0, x1;
    for (int i = 0; i < 7; ++i) {
      x0(i) = (*col[i])[k];
      x1(i) = (*col[i])[k + 1];
    }
    X xs = x0.cwiseQuotient(scale);
    const ch16::U u(bc[k], de[k]);
    auto f = [&](double tt, const X& z, X& dz) {
      dz = plant.derivative(tt, X(z.cwiseProduct(scale)), u, dist(tt)).cwiseQuotient(scale);
    };
    sd::integrate_cvode(f, k * su.Ts, (k + 1) * su.Ts, xs, o);
    const X xc = xs.cwiseProduct(scale);
    a.dV = std::max(a.dV, std::abs(xc(0) - x1(0)));
    a.dh = std::max(a.dh, std::abs(xc(2) - x1(2)));
  }
  std::printf("ndobc run, each sample interval from the run's state and input: RK4 (h = 1 ms) vs "
              "CVODE over 0-%.0f s: max |dV| = %.3g ft/s, max |dh| = %.3g ft\n", T, a.dV, a.dh);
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
  // the NDOBC's integration: every sample interval of the NDOBC run, restarted from its state
  // with its input, agrees with CVODE to 5e-14 relative
  const ch16::Trace nd = ch16::run(su, ch16::Method::ndobc, T);
  const Agreement r = per_sample(su, nd, T);
  CHECK(r.dV < 1e-8);  // measured 7.0e-10 ft/s (5e-14 of V)
  CHECK(r.dh < 1e-7);  // measured 2.4e-8 ft (2e-13 of h)
  // the NDOBC loop: the sampled FTDO's sign and fractional-power terms (not Lipschitz at zero
  // error) turn state differences of 1e-9 into differences of its chattering layer, so two
  // correct integrations of the loop differ by that much: RK4 h = 1 ms against h = 0.5 ms
  // differs as much as RK4 against CVODE does (measured 1.2e-3 ft/s, 8.4e-3 ft; 4.7e-3 ft/s,
  // 4.9e-4 ft against CVODE); both below 1e-4 of the command steps (120 ft/s, 2000 ft)
  const Agreement d = compare(su, ch16::Method::ndobc,
                              [](const ch16::Setup& s) { return ch16::make_ndobc_loop(s); }, T);
  ch16::Setup fine = su;
  fine.substeps = 20;
  const ch16::Trace nd2 = ch16::run(fine, ch16::Method::ndobc, T);
  Agreement rk;
  for (std::size_t i = 0; i < std::min(nd.log.rows(), nd2.log.rows()); ++i) {
    rk.dV = std::max(rk.dV, std::abs(nd.log.column("V")[i] - nd2.log.column("V")[i]));
    rk.dh = std::max(rk.dh, std::abs(nd.log.column("h")[i] - nd2.log.column("h")[i]));
  }
  std::printf("ndobc: RK4 h = 1 ms vs h = 0.5 ms (closed loop): max |dV| = %.3g ft/s, max |dh| = "
              "%.3g ft\n", rk.dV, rk.dh);
  CHECK(d.dV < 1e-4 * (su.Vc - su.V0) && d.dh < 1e-4 * (su.hc - su.h0));
  CHECK(rk.dV < 1e-4 * (su.Vc - su.V0) && rk.dh < 1e-4 * (su.hc - su.h0));
  // the loop's spread dwarfs the integration error: it is the observer, not the integrator
  CHECK(std::min(rk.dV, d.dV) > 1e4 * r.dV);
  return dobc_test::report("test_sundials_ch16");
}
