// Chapter 13: which fixed RK4 step the PMSM figures need, measured against CVODE (BDF,
// rtol = 1e-11) on the current ESOC at 1000 rpm with the load step at 0.1 s (the scenario of
// Figs. 13.4-13.6, examples/scenarios/ch13.hpp). Built only with SUNDIALS.
//
// (1) Sampled-data loop (what the figures use): the same dobc::Loop, the plant between samples
//     integrated by the runner's RK4 with h = Ts/substeps, against CVODE over every sample
//     interval (the held input is piecewise constant; CVODE stops at every sample and at the
//     load step). The plant's own eigenvalues are about -Rs/L = -1600 rad/s and the coupled
//     iq-ω pair ±j sqrt(b np psi_f / L) ≈ ±j 714 rad/s: |λ| h ≈ 0.08 at h = Ts = 50 µs.
// (2) Continuous form of the same controllers (plant and controller states stacked): here the
//     current loop's pole kq/L ≈ 1.4e4 rad/s is part of the integrated system, and RK4 is
//     stable only for |λ| h < 2.785: the measurement shows the step where it breaks down.
// The numbers are printed and quoted in docs/chapters/ch13.md ("Integrator step").
#include <cmath>
#include <cstdio>
#include <vector>

#include "../examples/scenarios/ch13.hpp"
#include "dobc/sundials/cvode.hpp"
#include "support/check.hpp"

namespace sd = dobc::sundials;
using V3 = Eigen::Vector3d;

namespace {

sd::Options tight() {
  sd::Options o;
  o.method = sd::Method::bdf;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.max_steps = 1000000;
  return o;
}

// (1) the sampled loop with CVODE between samples: the speed [rpm] at every sample
std::vector<double> sampled_cvode(const ch13::Setup& su) {
  const ch13::Plant m(su.motor);
  auto loop = dobc::make_current_esoc(m, su.gains);
  const double w_ref = dobc::plants::rpm_to_rad_s(1000.0);
  const double Ts = su.gains.Ts;
  const long n = static_cast<long>(std::lround(su.T_sim / Ts));
  loop.start(0.0);
  V3 x = V3::Zero();
  std::vector<double> w;
  for (long k = 0; k <= n; ++k) {
    const double t = k * Ts;
    const Eigen::Vector2d u = loop.update(t, x, w_ref);
    w.push_back(dobc::plants::rad_s_to_rpm(x(2)));
    if (k == n) break;
    const double t1 = (k + 1) * Ts;
    auto piece = [&](double a, double b, double TL) {
      const ch13::Plant::Disturbance d(TL);
      auto f = [&](double tt, const V3& xx, V3& dx) { dx = m.derivative(tt, xx, u, d); };
      sd::integrate_cvode(f, a, b, x, tight());
    };
    // the load step at t_load is a sample instant of this grid (2000 Ts)
    piece(t, t1, t >= su.t_load - 1e-12 ? su.TL : 0.0);
  }
  return w;
}

std::vector<double> sampled_rk4(const ch13::Setup& su, int substeps) {
  const ch13::Trace tr = ch13::run(su, ch13::Method::current_esoc, 1000.0, false, substeps);
  return tr.log.column("w_rpm");
}

// (2) the continuous form: s = [x; c], recorded every 1 ms
template <class LoopT>
std::vector<double> continuous_cvode(const ch13::Setup& su, LoopT loop) {
  const ch13::Plant m(su.motor);
  const double w_ref = dobc::plants::rpm_to_rad_s(1000.0);
  loop.start(0.0);
  const auto c0 = loop.state();
  const Eigen::Index nc = c0.size();
  Eigen::VectorXd s(3 + nc);
  s << V3::Zero(), c0;
  auto f = [&](double t, const Eigen::VectorXd& st, Eigen::VectorXd& ds) {
    const V3 x = st.head<3>();
    const typename LoopT::State c = st.tail(nc);
    const ch13::Plant::Disturbance d(t >= su.t_load ? su.TL : 0.0);
    Eigen::Vector2d cmd, ua;
    loop.output(t, c, x, w_ref, cmd, ua);
    ds.resize(st.size());
    ds.head<3>() = m.derivative(t, x, ua, d);
    typename LoopT::State dc = c;
    loop.derivative(t, c, x, w_ref, ua, dc);
    ds.tail(nc) = dc;
  };
  std::vector<double> w{0.0};
  const int n = static_cast<int>(std::lround(su.T_sim / 1e-3));
  for (int k = 0; k < n; ++k) {
    sd::integrate_cvode(f, k * 1e-3, (k + 1) * 1e-3, s, tight());
    w.push_back(dobc::plants::rad_s_to_rpm(s(2)));
  }
  return w;
}

template <class LoopT>
std::vector<double> continuous_rk4(const ch13::Setup& su, LoopT loop, double h, bool& ok) {
  const ch13::Plant m(su.motor);
  auto sim = dobc::sim::simulate(m, std::move(loop), dobc::signals::step(su.t_load, su.TL),
                                 dobc::signals::constant(dobc::plants::rpm_to_rad_s(1000.0)));
  std::vector<double> w;
  const int every = static_cast<int>(std::lround(1e-3 / h));
  const auto res = sim.run_continuous(0.0, su.T_sim, h, V3::Zero(), [&](const auto& smp) {
    w.push_back(dobc::plants::rad_s_to_rpm(smp.x(2)));
  }, every);
  ok = res.ok();
  return w;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double e = std::abs(a[k] - b[k]);
    if (!(e <= m)) m = e;  // NaN propagates as "worse"
  }
  return m;
}

}  // namespace

int main() {
  const ch13::Setup su;
  // (1) sampled-data loop
  {
    const std::vector<double> ref = sampled_cvode(su);
    CHECK(ref.size() == 3001);
    double prev = INFINITY;
    for (int n : {1, 2, 4}) {
      const double e = max_diff(sampled_rk4(su, n), ref);
      std::printf("sampled loop, Ts = 50 us, RK4 h = Ts/%d = %.3g s: max |speed - CVODE| = %.3e rpm\n",
                  n, su.gains.Ts / n, e);
      // the figures need 0.01 rpm (the load dips are ~14 rpm, the axes 5 rpm per tick):
      // already one RK4 step per sample is far below that
      CHECK(e < 1e-4);
      // fourth order until the CVODE tolerance floor
      if (std::isfinite(prev) && prev > 1e-7) CHECK(e < prev / 8.0);
      prev = e;
    }
  }
  // (2) continuous form: the current loop's fast pole limits the RK4 step
  {
    const ch13::Plant m(su.motor);
    const std::vector<double> ref = continuous_cvode(su, dobc::make_current_esoc(m, su.gains));
    double e_fine = INFINITY;
    for (double h : {2e-4, 1e-4, 5e-5, 1e-5}) {
      bool ok = true;
      const double e = max_diff(continuous_rk4(su, dobc::make_current_esoc(m, su.gains), h, ok), ref);
      std::printf("continuous form, RK4 h = %.0e s (|kq/L| h = %.2f): %s, max |speed - CVODE| = %.3e rpm\n",
                  h, su.gains.kq / su.motor.L * h, ok ? "finite" : "diverged", e);
      if (h == 2e-4) CHECK(!ok || !(e < 1.0));   // |λ| h = 2.8 > 2.785: RK4 unstable
      if (h == 1e-5) e_fine = e;
    }
    CHECK(e_fine < 1e-3);
  }
  return dobc_test::report("test_sundials_pmsm");
}
