// Chapter 14 end to end (helicopter, explicit NMPC + disturbance observer; every helicopter
// derivative PROPOSED, parameters.md item g), from the same scenario code as
// examples/ch14_helicopter.cpp:
//  - the ENMPC gains of the scenario (r = 2, T = 1: K = [11880/7 4950/7 990/7 16.5], [42 10.5]);
//  - nominal ENMPC on the disturbance-free plant (continuous form): every channel's tracking
//    error obeys the linear error dynamics e^(ρ) = −K [e .. e^(ρ-1)] of the theorem, from the
//    initial errors of the model's derivatives, to 1e-7 (x, y, z, ψ on the circle);
//  - zero disturbance: ENMPC + DO = nominal ENMPC (nominal performance recovery) to 1e-9;
//  - constant force disturbances and trim errors at a hover set-point: ENMPC + DO has zero
//    steady position and yaw error (< 1e-7 at 40 s); ENMPC alone settles at the closed-loop
//    equilibrium computed by Newton's method from f(x) + g1 ũ(x) + g2 d = 0 (to 1e-6), an
//    offset of centimetres; the estimates equal d (to 1e-7);
//  - trim attitude forces (14.75): with θ0 = φ0 = 0.01 rad the hover attitude is θ0, φ0 and the
//    observer's d̂_x = g sin θ, d̂_y = −g cos θ sin φ (≈ 0.098, −0.098 m/s², the book's
//    "0.1 and −0.1");
//  - the circle with wind (Figures 14.4-14.6): ENMPC + DO tracks to 1e-5, ENMPC alone keeps
//    an error above 1 cm; curves inside the book's axes (x, y in ±2.5 m; δ_lat, δ_lon in ±0.4);
//  - hover (Figures 14.7-14.10): ENMPC alone at its computed equilibrium before 25 s, the DO
//    switched in removes the offset before and after the wind of 60 s, (14.75) at 60 s, the
//    curves inside the book's axes; pirouette (14.11-14.12): tracks a line at 120 deg/s yaw to
//    1 cm with the controls inside ±0.5;
//  - A(x, d) singular (zero thrust): rejected_singular, the command held, the observer as it
//    was; run-time contract (bad sample, save/restore, no allocation per update);
//  - named errors.
#include <cfloat>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "../examples/scenarios/ch14.hpp"
#include "dobc/core/integrators.hpp"
#include "support/alloc_counter.hpp"
#include "support/axis_range.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {

using ch14::D;
using ch14::Plant;
using ch14::Ref;
using ch14::U;
using ch14::X;

// Solution of e^(ρ) = −K_0 e − ... − K_{ρ-1} e^(ρ-1) at time t from e0 = [e, ė, ..] (RK4, 1e-3)
std::vector<double> error_solution(const Eigen::VectorXd& K, Eigen::VectorXd e0,
                                   const std::vector<double>& times) {
  const int n = static_cast<int>(K.size());
  auto f = [&](double, const Eigen::VectorXd& e) {
    Eigen::VectorXd de(n);
    for (int k = 0; k + 1 < n; ++k) de(k) = e(k + 1);
    de(n - 1) = -K.dot(e);
    return de;
  };
  std::vector<double> out;
  double t = 0.0;
  for (double tt : times) {
    dobc::integrate<dobc::Rk4>(f, t, tt, e0, 1e-3);
    t = tt;
    out.push_back(e0(0));
  }
  return out;
}

}  // namespace

// update() is noexcept (the run-time contract): the nominal controller and the composite
static_assert(noexcept(std::declval<dobc::Enmpc<Plant>&>().update(0.0, 0.0, std::declval<const X&>(),
                                                                   std::declval<const Ref&>(),
                                                                   std::declval<const U&>())),
              "Enmpc::update must be noexcept");
using Composite = decltype(dobc::make_enmpc_dobc(std::declval<ch14::Ndo>(), std::declval<ch14::Law>(),
                                                 ch14::trim_gain()));
static_assert(noexcept(std::declval<Composite&>().update(0.0, 0.0, std::declval<const X&>(),
                                                         std::declval<const Ref&>(),
                                                         std::declval<const U&>())),
              "the ENMPC + DO update must be noexcept");

int main() {
  const ch14::Setup su;
  const Plant plant(su.params);
  const ch14::Law law = ch14::make_law(su);

  // ---- gains of the scenario ------------------------------------------------------------
  CHECK_REL(law.gain()(0, 0), 11880.0 / 7.0, 1e-12);
  CHECK_REL(law.gain()(1, 5), 4950.0 / 7.0, 1e-12);
  CHECK_REL(law.gain()(2, 10), 990.0 / 7.0, 1e-12);
  CHECK_REL(law.gain()(2, 11), 16.5, 1e-12);
  CHECK_REL(law.gain()(3, 12), 42.0, 1e-12);
  CHECK_REL(law.gain()(3, 13), 10.5, 1e-12);
  CHECK(law.gain()(0, 4) == 0.0 && law.gain()(3, 0) == 0.0);

  // ---- nominal ENMPC, disturbance-free plant: the linear error dynamics of the theorem ----
  {
    X x0 = ch14::circle_start(su);
    x0(Plant::X) += 0.3;
    x0(Plant::Y) -= 0.2;
    x0(Plant::Z) += 0.1;
    x0(Plant::PSI) = 0.2;
    x0(Plant::U) = 0.1;
    const ch14::Circle circle{su.radius, 2.0 * 3.14159265358979323846 / su.lap, su.altitude};
    const Ref w0 = circle(0.0);
    Plant::Derivatives der;
    plant.output_derivatives(x0, D::Zero(), der);
    const std::vector<double> times{0.5, 1.0, 2.0, 4.0, 8.0};
    std::vector<std::vector<double>> expected(4);
    const int rho[4] = {4, 4, 4, 2}, off[4] = {0, 4, 8, 12};
    for (int i = 0; i < 4; ++i) {
      Eigen::VectorXd K(rho[i]), e0(rho[i]);
      for (int k = 0; k < rho[i]; ++k) {
        K(k) = law.gain()(i, off[i] + k);
        e0(k) = der.Y(off[i] + k) - w0(off[i] + i + k);
      }
      expected[i] = error_solution(K, e0, times);
    }
    auto sim = dobc::sim::simulate(plant, ch14::make_enmpc_loop(su), ch14::constant_disturbance(D::Zero()),
                                   ch14::circle_reference(su));
    std::vector<std::vector<double>> got(4);
    std::size_t next = 0;
    sim.run_continuous(0.0, 8.0, 1e-3, x0, [&](const auto& s) {
      if (next < times.size() && std::abs(s.t - times[next]) < 1e-9) {
        got[0].push_back(s.x(Plant::X) - s.r(0));
        got[1].push_back(s.x(Plant::Y) - s.r(5));
        got[2].push_back(s.x(Plant::Z) - s.r(10));
        got[3].push_back(s.x(Plant::PSI) - s.r(15));
        ++next;
      }
    });
    CHECK(next == times.size());
    double worst = 0.0;
    for (int i = 0; i < 4; ++i)
      for (std::size_t k = 0; k < got[i].size() && k < times.size(); ++k)
        worst = std::max(worst, std::abs(got[i][k] - expected[i][k]));
    std::printf("nominal ENMPC: max |e(t) - e_linear(t)| = %.3g\n", worst);
    CHECK(worst < 1e-7);
    CHECK(std::abs(expected[0][0]) > 1e-2);  // the errors are not trivially zero
  }

  // ---- zero disturbance: ENMPC + DO = nominal ENMPC -------------------------------------
  {
    // continuous form: d̂ stays 0 exactly in exact arithmetic (the NDO's error obeys ė = −l g2 e
    // from e(0) = 0), so the loops coincide to round-off
    const X x0 = ch14::circle_start(su);
    auto run_c = [&](auto loop) {
      std::vector<double> out;
      auto sim = dobc::sim::simulate(plant, std::move(loop), ch14::constant_disturbance(D::Zero()),
                                     ch14::circle_reference(su));
      sim.run_continuous(0.0, 10.0, 1e-3, x0, [&](const auto& s) {
        for (int k = 0; k < 4; ++k) out.push_back(s.u(k));
        for (int k : {0, 1, 2, 8}) out.push_back(s.x(k));
      });
      return out;
    };
    const auto a = run_c(ch14::make_enmpc_loop(su));
    const auto b = run_c(ch14::make_enmpc_do_loop(su, x0));
    double dmax = 0.0;
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) dmax = std::max(dmax, std::abs(a[i] - b[i]));
    std::printf("nominal recovery (continuous): max |ENMPC+DO - ENMPC| = %.3g\n", dmax);
    CHECK(a.size() == b.size() && a.size() > 1000);
    CHECK(dmax < 1e-9);
    // sampled form: the NDO's RK4 step over a sample with the measurement interpolated has an
    // O(Ts^2) estimate error, so the difference shrinks 4x when Ts is halved
    auto sampled_gap = [&](double Ts) {
      ch14::Setup s2 = su;
      s2.Ts = Ts;
      const auto ta = ch14::run(s2, ch14::make_enmpc_loop(s2), ch14::circle_reference(s2),
                                ch14::constant_disturbance(D::Zero()), x0, 5.0);
      const auto tb = ch14::run(s2, ch14::make_enmpc_do_loop(s2, x0), ch14::circle_reference(s2),
                                ch14::constant_disturbance(D::Zero()), x0, 5.0);
      double g = 0.0;
      for (std::size_t i = 0; i < ta.log.time().size(); ++i)
        for (const char* c : {"lat", "lon", "ped"})
          g = std::max(g, std::abs(ta.log.column(c)[i] - tb.log.column(c)[i]));
      return g;
    };
    const double g1 = sampled_gap(0.01), g2 = sampled_gap(0.005);
    std::printf("nominal recovery (sampled): Ts = 0.01: %.3g, Ts = 0.005: %.3g (ratio %.2f)\n", g1,
                g2, g1 / g2);
    CHECK(g1 < 1e-4);
    CHECK(g1 / g2 > 3.0 && g1 / g2 < 5.0);
  }

  // ---- constant disturbances at hover: zero offset with the DO, the computed one without --
  {
    const D d = (D() << 0.3, -0.2, 0.4, 0.05, 0.05, 0.03).finished();
    const Ref w = ch14::hover_reference(0.5, -0.5, -1.0, 0.3);
    const X x0 = ch14::hover_state(0.0, 0.0, -1.0);
    const auto a = ch14::run(su, ch14::make_enmpc_loop(su), dobc::signals::smooth([w](double) { return w; }),
                             ch14::constant_disturbance(d), x0, 40.0);
    const auto b = ch14::run(su, ch14::make_enmpc_do_loop(su, x0),
                             dobc::signals::smooth([w](double) { return w; }),
                             ch14::constant_disturbance(d), x0, 40.0);
    const double ex = b.log.column("x").back() - w(0), ey = b.log.column("y").back() - w(5),
                 ez = b.log.column("z").back() - w(10), ep = b.log.column("psi").back() - w(15);
    std::printf("ENMPC+DO steady errors: %.3g %.3g %.3g %.3g\n", ex, ey, ez, ep);
    CHECK(std::abs(ex) < 1e-7 && std::abs(ey) < 1e-7 && std::abs(ez) < 1e-7 &&
          std::abs(ep) < 1e-7);
    const char* dh[6] = {"dhx", "dhy", "dhz", "dhlat", "dhlon", "dhped"};
    for (int k = 0; k < 6; ++k) CHECK_NEAR(b.log.column(dh[k]).back(), d(k), 1e-7);
    // ENMPC alone: the closed-loop equilibrium
    const X xs = ch14::enmpc_equilibrium(su, w, d, ch14::hover_state(w(0), w(5), w(10)));
    const double off_x = xs(Plant::X) - w(0), off_y = xs(Plant::Y) - w(5),
                 off_z = xs(Plant::Z) - w(10), off_p = xs(Plant::PSI) - w(15);
    std::printf("ENMPC predicted offsets: %.6g %.6g %.6g %.6g; simulated %.6g %.6g %.6g %.6g\n",
                off_x, off_y, off_z, off_p, a.log.column("x").back() - w(0),
                a.log.column("y").back() - w(5), a.log.column("z").back() - w(10),
                a.log.column("psi").back() - w(15));
    CHECK_NEAR(a.log.column("x").back(), xs(Plant::X), 1e-6);
    CHECK_NEAR(a.log.column("y").back(), xs(Plant::Y), 1e-6);
    CHECK_NEAR(a.log.column("z").back(), xs(Plant::Z), 1e-6);
    CHECK_NEAR(a.log.column("psi").back(), xs(Plant::PSI), 1e-6);
    CHECK(std::abs(off_x) > 1e-3 && std::abs(off_y) > 1e-3 && std::abs(off_z) > 1e-3 &&
          std::abs(off_p) > 1e-3);
  }

  // ---- (14.75): trim attitudes of 0.01 rad seen as force disturbances ---------------------
  {
    const double th0 = 0.01, ph0 = 0.01, g = su.params.g;
    const D d = (D() << g * std::sin(th0), -g * std::cos(th0) * std::sin(ph0), 0.0, 0.0, 0.0,
                 0.0).finished();
    const Ref w = ch14::hover_reference(0.0, 0.0, -1.0);
    const X x0 = ch14::hover_state(0.0, 0.0, -1.0);
    const auto b = ch14::run(su, ch14::make_enmpc_do_loop(su, x0),
                             dobc::signals::smooth([w](double) { return w; }),
                             ch14::constant_disturbance(d), x0, 30.0);
    const double th = b.log.column("theta").back(), ph = b.log.column("phi").back();
    CHECK_NEAR(th, th0, 1e-8);
    CHECK_NEAR(ph, ph0, 1e-8);
    CHECK_NEAR(b.log.column("dhx").back(), g * std::sin(th), 1e-7);
    CHECK_NEAR(b.log.column("dhy").back(), -g * std::cos(th) * std::sin(ph), 1e-7);
    CHECK_NEAR(b.log.column("dhx").back(), 0.1, 0.005);  // the book's rough 0.1 and -0.1
    CHECK_NEAR(b.log.column("dhy").back(), -0.1, 0.005);
  }

  // ---- Figures 14.4-14.6: circle with wind ------------------------------------------------
  {
    const X x0 = ch14::circle_start(su);
    const auto a = ch14::run(su, ch14::make_enmpc_loop(su), ch14::circle_reference(su),
                             ch14::constant_disturbance(su.d), x0, su.t_end);
    const auto b = ch14::run(su, ch14::make_enmpc_do_loop(su, x0), ch14::circle_reference(su),
                             ch14::constant_disturbance(su.d), x0, su.t_end);
    CHECK(ch14::rms_xy_error(b, 25.0, 50.0) < 1e-5);
    CHECK(ch14::rms_xy_error(a, 25.0, 50.0) > 1e-2);
    for (const auto* tr : {&a, &b}) {
      CHECK_AXIS_RANGE("Fig 14.4 x", tr->log, -2.5, 2.5, "x", "xr");
      CHECK_AXIS_RANGE("Fig 14.4 y", tr->log, -2.5, 2.5, "y", "yr");
      CHECK_AXIS_RANGE("Fig 14.5 delta_lat", tr->log, -0.4, 0.4, "lat");
      CHECK_AXIS_RANGE("Fig 14.6 delta_lon", tr->log, -0.4, 0.4, "lon");
      CHECK(tr->log.column("rejected").back() == 0.0);
    }
  }

  // ---- Figures 14.7-14.10: hover, the DO switched in at 25 s, wind from 60 s ---------------
  {
    const ch14::Hover hv;
    const X xh = ch14::hover_state(0.0, 0.0, -1.0);
    const Ref wh = ch14::hover_reference(0.0, 0.0, -1.0);
    const auto h1 = ch14::run(su, ch14::make_switched_loop(su, xh, hv.t_on),
                              dobc::signals::smooth([wh](double) { return wh; }),
                              ch14::hover_disturbance(su, hv), xh, hv.t_end);
    // before 25 s: the nominal ENMPC's equilibrium under the hover disturbance
    D d0 = ch14::hover_disturbance(su, hv)(0.0);
    const X xs = ch14::enmpc_equilibrium(su, wh, d0, xh);
    const std::size_t i25 = ch14::index_at(h1, 24.99);
    CHECK_NEAR(h1.log.column("x")[i25], xs(Plant::X), 1e-5);
    CHECK_NEAR(h1.log.column("y")[i25], xs(Plant::Y), 1e-5);
    CHECK(std::abs(xs(Plant::X)) > 5e-3 && std::abs(xs(Plant::Y)) > 5e-3);
    // DO on: the offset removed before the wind, and again after it; (14.75) at 60 s
    const std::size_t i60 = ch14::index_at(h1, 59.99);
    CHECK(std::abs(h1.log.column("x")[i60]) < 1e-7 && std::abs(h1.log.column("y")[i60]) < 1e-7);
    CHECK(std::abs(h1.log.column("x").back()) < 1e-7 && std::abs(h1.log.column("y").back()) < 1e-7);
    const double th = h1.log.column("theta")[i60], ph = h1.log.column("phi")[i60];
    CHECK_NEAR(h1.log.column("dhx")[i60], su.params.g * std::sin(th), 1e-7);
    CHECK_NEAR(h1.log.column("dhy")[i60], -su.params.g * std::cos(th) * std::sin(ph), 1e-7);
    CHECK_NEAR(h1.log.column("dhx").back(), d0(0) + hv.wind, 1e-7);
    dobc::sim::Log pos{"x", "y", "zp1"};
    for (std::size_t i = 0; i < h1.log.time().size(); ++i)
      pos.record(h1.log.time()[i], {h1.log.column("x")[i], h1.log.column("y")[i],
                                    h1.log.column("z")[i] + 1.0});
    CHECK_AXIS_RANGE("Fig 14.7 position", pos, -1.0, 0.5, "x", "y", "zp1");
    CHECK_AXIS_RANGE("Fig 14.8 disturbances", h1.log, -1.0, 0.8, "dhx", "dhy", "dhz");
    CHECK_AXIS_RANGE("Fig 14.9 controls", h1.log, -0.2, 0.2, "lat", "lon", "ped", "col");
    CHECK_AXIS_RANGE("Fig 14.10 attitude", h1.log, -0.08, 0.08, "phi", "theta");
  }
  // ---- Figures 14.11-14.12: pirouette at 120 deg/s ---------------------------------------------
  {
    const ch14::Pirouette pr;
    const ch14::Hover hv;
    const D d0 = ch14::hover_disturbance(su, hv)(0.0);
    const X xp = ch14::pirouette_start(pr);
    const auto p1 = ch14::run(su, ch14::make_enmpc_do_loop(su, xp, pr.t0, d0),
                              dobc::signals::smooth([pr](double t) { return pr(t); }),
                              ch14::constant_disturbance(d0), xp, pr.t1, 1, pr.t0);
    CHECK(ch14::max_dev(p1, "x", "xr", pr.t0, pr.t1) < 1e-2);
    CHECK(ch14::max_dev(p1, "y", "yr", pr.t0, pr.t1) < 1e-2);
    CHECK_NEAR(p1.log.column("psi").back(), pr.yaw_rate * (pr.t1 - pr.t0), 1e-3);
    CHECK_AXIS_RANGE("Fig 14.11 y", p1.log, -1.0, 1.0, "y");
    CHECK_AXIS_RANGE("Fig 14.12 controls", p1.log, -0.5, 0.5, "lat", "lon", "ped");
    // Fig 14.12's δ_col axis, 0 ... 0.5, is the absolute collective δ_col,0 + δ_col, with
    // δ_col,0 = -g / Z_col the hover collective of a heave term linear through zero collective.
    const double col0 = su.params.hover_collective();
    CHECK_NEAR(col0, 9.81 / 30.0, 1e-15);
    CHECK_NEAR(su.params.Z_col * (col0 + 0.1), -su.params.g + su.params.Z_col * 0.1, 1e-14);
    const auto col = ch14::range_of(p1, "col", pr.t0, pr.t1);
    std::printf("  Fig 14.12 absolute collective in [%.4f, %.4f] (book axis 0 ... 0.5)\n",
                col0 + col.first, col0 + col.second);
    CHECK(col0 + col.first > 0.0 && col0 + col.second < 0.5);
    CHECK(p1.log.column("rejected").back() == 0.0);
  }

  // ---- singular A(x, d): zero thrust --------------------------------------------------------
  {
    X xz = ch14::hover_state(0.0, 0.0, -1.0);
    xz(Plant::COL) = su.params.g / su.params.Z_col;  // T = -g + Z_col δ_col = 0
    const Ref w = ch14::hover_reference(0.0, 0.0, -1.0);
    const X xh = ch14::hover_state(0.0, 0.0, -1.0);
    dobc::Enmpc<Plant> c(law);
    const U u_prev(0.01, -0.02, 0.03, 0.04);
    c.start(0.0, u_prev);
    const U u1 = c.update(0.0, 0.0, xh, w, u_prev);
    CHECK(c.status() == dobc::StepStatus::ok);
    U u2;
    long allocs = 0;
    {
      dobc_test::AllocGuard g;
      u2 = c.update(0.01, 0.01, xz, w, u1);
      allocs = g.count();
    }
    CHECK(allocs == 0);
    CHECK(c.status() == dobc::StepStatus::rejected_singular);
    CHECK(dobc::to_string(c.status()) == std::string("rejected_singular"));
    CHECK(u2 == u1);
    CHECK(c.rejected_samples() == 1);
    // the composite: its prediction uses d̂, so A(x, d̂) is singular where T + d̂_z = 0 (and
    // d̂_x = d̂_y = 0: level hover). d̂_z after one step is affine in the measured δ_col: find
    // the δ_col that makes the thrust vanish after the step, then check that the observer's
    // step is undone and the command held
    auto cd = dobc::make_enmpc_dobc(ch14::make_ndo(su, xh), law, ch14::trim_gain());
    cd.start(0.0, u_prev);
    const U v1 = cd.update(0.0, 0.0, xh, w, u_prev);
    auto dz_after = [&](double col) {
      auto tmp = cd;
      X xc = xh;
      xc(Plant::COL) = col;
      tmp.update(0.01, 0.01, xc, w, v1);
      return tmp.disturbance_estimate()(2);
    };
    const double a0 = dz_after(0.0), b0 = dz_after(-0.1) - a0;  // d̂_z = a0 + b0 (col / -0.1)
    const double col = (su.params.g - a0) / (su.params.Z_col + b0 / -0.1);
    X xs = xh;
    xs(Plant::COL) = col;
    const auto z_before = cd.observer().state();
    const D dh_before = cd.disturbance_estimate();
    U v2;
    {
      dobc_test::AllocGuard g;
      v2 = cd.update(0.01, 0.01, xs, w, v1);
      allocs = g.count();
    }
    CHECK(allocs == 0);
    CHECK(cd.status() == dobc::StepStatus::rejected_singular);
    CHECK(v2 == v1);
    CHECK(cd.observer().state() == z_before);
    CHECK(cd.disturbance_estimate() == dh_before);
    CHECK(cd.rejected_samples() == 1);
    // the next good sample continues (dt = 2 Ts)
    cd.update(0.02, 0.02, xh, w, v1);
    CHECK(cd.status() == dobc::StepStatus::ok);
    // and on the first sample (no observer step: d̂ = 0) the nominal zero-thrust state
    auto cd2 = dobc::make_enmpc_dobc(ch14::make_ndo(su, xh), law, ch14::trim_gain());
    cd2.start(0.0, u_prev);
    CHECK(cd2.update(0.0, 0.0, xz, w, u_prev) == u_prev);
    CHECK(cd2.status() == dobc::StepStatus::rejected_singular);
  }

  // ---- run-time contract ----------------------------------------------------------------
  {
    const X x0 = ch14::circle_start(su);
    // recorded states of a short closed-loop run as the measurements
    std::vector<X> ys;
    {
      auto sim = dobc::sim::simulate(plant, ch14::make_enmpc_do_loop(su, x0),
                                     ch14::constant_disturbance(su.d), ch14::circle_reference(su));
      sim.run_sampled(0.0, 0.3, su.Ts, su.substeps, x0, [&](const auto& s) { ys.push_back(s.x); });
    }
    const Ref w = ch14::Circle{su.radius, 2.0 * 3.14159265358979323846 / su.lap, su.altitude}(0.0);
    X y_nan = ys[5];
    y_nan(Plant::THETA) = std::nan("");
    X y_big = ys[5];
    y_big(Plant::U) = DBL_MAX;
    const dobc::Enmpc<Plant> c(law);
    const auto cd = dobc::make_enmpc_dobc(ch14::make_ndo(su, x0), law, ch14::trim_gain());
    dobc_test::check_bad_sample_skipped("Enmpc NaN", c, U::Zero(), su.Ts, ys, w, 5, y_nan,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Enmpc+DO NaN", cd, U::Zero(), su.Ts, ys, w, 5, y_nan,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Enmpc+DO DBL_MAX", cd, U::Zero(), su.Ts, ys, w, 5, y_big,
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Enmpc", c, U::Zero(), su.Ts, ys, w, 10);
    dobc_test::check_save_restore("Enmpc+DO", cd, U::Zero(), su.Ts, ys, w, 10);
    // no allocation per update
    auto c2 = cd;
    c2.start(0.0, U::Zero());
    U u = U::Zero();
    long allocs = 0;
    {
      dobc_test::AllocGuard g;
      for (std::size_t k = 0; k < ys.size(); ++k) u = c2.update(k * su.Ts, k ? su.Ts : 0.0, ys[k], w, u);
      allocs = g.count();
    }
    CHECK(allocs == 0);
    CHECK(c2.status() == dobc::StepStatus::ok);
  }

  // ---- named errors ---------------------------------------------------------------------
  {
    dobc::EnmpcSettings s;
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 4, 1}, s), "rho");
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 0, 6}, s), "rho");
    s.r = -1;
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 4, 2}, s), "r");
    s = dobc::EnmpcSettings();
    s.T = 0.0;
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 4, 2}, s), "T");
    s = dobc::EnmpcSettings();
    s.q = {1.0, 1.0};
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 4, 2}, s), "q");
    s = dobc::EnmpcSettings();
    s.singular_tolerance = 0.0;
    CHECK_THROWS_NAMING(ch14::Law(plant, {4, 4, 4, 2}, s), "singular_tolerance");
    Plant::Params p;
    p.Z_col = std::nan("");
    CHECK_THROWS_NAMING(Plant{p}, "Z_col");
    p = Plant::Params();
    p.tau = INFINITY;
    CHECK_THROWS_NAMING(Plant{p}, "tau");
    Eigen::Matrix<double, 4, 6> G = ch14::trim_gain();
    G(0, 0) = std::nan("");
    CHECK_THROWS_NAMING(dobc::make_enmpc_dobc(ch14::make_ndo(su, X::Zero()), law, G), "Gu");
  }
  return dobc_test::report("test_ch14");
}
