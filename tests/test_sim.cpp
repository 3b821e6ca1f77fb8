// Signals, metrics, Log/CSV and the closed-loop runner (continuous and sampled-data) against
// analytic results.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/sim/sim.hpp"
#include "support/check.hpp"

namespace sig = dobc::signals;
namespace met = dobc::sim::metrics;

namespace {
// x' = -a x + u + d, y = x (scalar plant for the runner tests)
struct Lag {
  static constexpr int nx = 1, nu = 1, nd = 1, ny = 1;
  using State = Eigen::Matrix<double, 1, 1>;
  using Input = State;
  using Disturbance = State;
  using Output = State;
  double a = 1.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(-a * x(0) + u(0) + d(0));
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};
// A controller of the concept written by hand: u = k (r - y), with state z = ∫ y (integrated
// by the runner in continuous mode; forward rectangle with the newest sample when sampled).
struct PWithIntegral {
  static constexpr int nc = 1;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Measurement = Input;
  using Reference = double;
  using State = Input;
  double k = 4.0;
  void start(double, const Input&) {}
  const Input& update(double, double dt, const Measurement& y, double r, const Input&) noexcept {
    z_ += dt * y;
    u_(0) = k * (r - y(0));
    return u_;
  }
  State state() const { return z_; }
  void set_state(double, const State& c, const Measurement&) { z_ = c; }
  Input output(double, const State&, const Measurement& y, double r) const { return Input(k * (r - y(0))); }
  template <class DC>
  void derivative(double, const State&, const Measurement& y, double, const Input&, DC& dc) const {
    dc(0) = y(0);
  }
  State z_ = State::Zero();
  Input u_ = Input::Zero();
};
// x1' = 1, x2' = 2 with y = x: ramps, to read off the measurement dead time
struct Ramps {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Vector2d;
  State derivative(double, const State&, const Input&, const Disturbance&) const {
    return State(1.0, 2.0);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};
}  // namespace

void signal_breakpoints();  // at the end of the file (issue 27 item 14)

int main() {
  // ---- signals
  CHECK(sig::step(1.0, 2.0)(0.999) == 0.0);
  CHECK(sig::step(1.0, 2.0)(1.0) == 2.0);
  CHECK_NEAR(sig::ramp(1.0, 3.0)(2.5), 4.5, 1e-15);
  CHECK_NEAR(sig::sine(2.0, 3.0, 0.5, 1.0)(0.7), 2.0 * std::sin(2.1 + 0.5) + 1.0, 1e-15);
  CHECK(sig::square(1.0, 0.5)(0.1) == 1.0);
  CHECK(sig::square(1.0, 0.5)(0.3) == -1.0);
  CHECK(sig::square(1.0, 0.5)(0.5) == 1.0);
  CHECK_NEAR(sig::sawtooth(-0.5, 1.5, 0.5)(0.125), 0.0, 1e-15);
  CHECK_NEAR(sig::sawtooth(-0.5, 1.5, 0.5)(0.6), -0.5 + 2.0 * 0.2, 1e-12);
  {
    auto p = sig::piecewise_linear({0.0, 1.0, 3.0}, {0.0, 2.0, -2.0});
    CHECK(p(-1.0) == 0.0);
    CHECK_NEAR(p(0.5), 1.0, 1e-15);
    CHECK_NEAR(p(2.0), 0.0, 1e-15);
    CHECK(p(4.0) == -2.0);
  }
  {
    // Chapter 1 disturbance: 2 from t = 10, plus 2 sin t from t = 20
    auto d = sig::step(10.0, 2.0) + sig::after(20.0, sig::sine(2.0, 1.0));
    CHECK(d(5.0) == 0.0);
    CHECK(d(15.0) == 2.0);
    CHECK_NEAR(d(21.0), 2.0 + 2.0 * std::sin(21.0), 1e-15);
    auto s = sig::shifted(sig::ramp(0.0, 1.0), 2.0);
    CHECK_NEAR(s(5.0), 3.0, 1e-15);
  }
  CHECK_THROWS_NAMING(sig::square(1.0, 0.0), "square.period");
  CHECK_THROWS_NAMING(sig::step(NAN, 1.0), "step.t0");
  CHECK_THROWS_NAMING(sig::piecewise_linear({0.0, 0.0}, {1.0, 2.0}), "piecewise_linear.times");

  // ---- metrics on y = 1 - e^{-t} sampled finely over [0, 10]
  {
    std::vector<double> t, e, y;
    for (int k = 0; k <= 100000; ++k) {
      const double tk = 1e-4 * k;
      t.push_back(tk);
      e.push_back(std::exp(-tk));
      y.push_back(1.0 - std::exp(-tk));
    }
    const double E10 = std::exp(-10.0);
    CHECK_NEAR(met::iae(t, e), 1.0 - E10, 1e-8);
    CHECK_NEAR(met::ise(t, e), 0.5 * (1.0 - E10 * E10), 1e-8);
    CHECK_NEAR(met::itae(t, e), 1.0 - 11.0 * E10, 1e-8);  // ∫ t e^{-t} = 1 - (1+T)e^{-T}
    CHECK_NEAR(met::overshoot_percent(t, y, 1.0), 0.0, 1e-12);
    CHECK_NEAR(met::settling_time(t, y, 1.0, 0.02), -std::log(0.02), 2e-4);
    CHECK_NEAR(met::settling_time(t, y, 1.0, 0.05), -std::log(0.05), 2e-4);
    CHECK_NEAR(met::max_abs_over(t, e, 5.0, 10.0), std::exp(-5.0), 1e-12);
    // underdamped: y = 1 - e^{-ζωt}(cos ωd t + ζ/sqrt(1-ζ²) sin ωd t), overshoot e^{-πζ/sqrt(1-ζ²)}
    const double z = 0.3, wd = std::sqrt(1 - z * z);
    std::vector<double> y2;
    for (double tk : t)
      y2.push_back(1.0 - std::exp(-z * tk) * (std::cos(wd * tk) + z / wd * std::sin(wd * tk)));
    CHECK_NEAR(met::overshoot_percent(t, y2, 1.0), 100.0 * std::exp(-M_PI * z / wd), 1e-4);
    CHECK_NEAR(met::total_variation({0.0, 1.0, -1.0, 2.0}), 6.0, 1e-15);
  }

  // ---- Log and CSV
  {
    dobc::sim::Log log{"a", "b"};
    log.record(0.0, {1.0, 2.0});
    log.record(0.5, {3.0, 0.1});
    CHECK(log.rows() == 2);
    CHECK(log.column("b")[1] == 0.1);
    CHECK_THROWS_NAMING(log.record(1.0, {1.0}), "values");
    CHECK_THROWS_NAMING(log.column("zz"), "name");
    const std::string path = "test_sim_log.csv";
    dobc::sim::write_csv(path, log);
    std::ifstream f(path);
    std::string header, row1, row2;
    std::getline(f, header);
    std::getline(f, row1);
    std::getline(f, row2);
    CHECK(header == "t,a,b");
    CHECK(row1 == "0,1,2");
    double t2, a2, b2;
    char c1, c2;
    std::istringstream(row2) >> t2 >> c1 >> a2 >> c2 >> b2;
    CHECK(t2 == 0.5 && a2 == 3.0 && b2 == 0.1);  // full precision round trip
    CHECK_THROWS_NAMING(dobc::sim::write_csv("/nonexistent/dir/x.csv", log), "path");
    // x_name renames the first column only (a frequency response: omega)
    dobc::sim::write_csv(path, log, "omega");
    std::ifstream g(path);
    std::getline(g, header);
    std::getline(g, row1);
    CHECK(header == "omega,a,b");
    CHECK(row1 == "0,1,2");
    // the figure's .meta file: the title line, then the lines verbatim
    const std::string mpath = "test_sim_log.meta";
    dobc::sim::write_meta(mpath, "Figure 0.1: a test", "ylabel.a = A\nylim.a = -1, 1\n");
    std::ifstream m(mpath);
    std::string m1, m2, m3, m4;
    std::getline(m, m1);
    std::getline(m, m2);
    std::getline(m, m3);
    CHECK(m1 == "title = Figure 0.1: a test");
    CHECK(m2 == "ylabel.a = A");
    CHECK(m3 == "ylim.a = -1, 1");
    CHECK(!std::getline(m, m4));
    CHECK_THROWS_NAMING(dobc::sim::write_meta("/nonexistent/dir/x.meta", "t"), "path");
  }

  // ---- runner, continuous: x' = -x + u + d, u = k (r - x), d = 1 from t = 0.
  // x(t) = x_inf (1 - e^{-(1+k)t}), x_inf = (k r + 1)/(1+k); z = ∫ x dt analytic too.
  {
    const double k = 4.0, r = 2.0;
    auto sim = dobc::sim::simulate(Lag{}, dobc::make_loop(PWithIntegral{}), sig::constant(1.0),
                                   sig::constant(r));
    double worst = 0.0, worst_z = 0.0, last_u = 0.0;
    const double xi = (k * r + 1.0) / (1.0 + k), p = 1.0 + k;
    const auto res = sim.run_continuous(0.0, 3.0, 1e-3, Lag::State::Zero(), [&](const auto& s) {
      const double xa = xi * (1 - std::exp(-p * s.t));
      const double za = xi * (s.t - (1 - std::exp(-p * s.t)) / p);
      worst = std::max(worst, std::abs(s.x(0) - xa));
      worst_z = std::max(worst_z, std::abs(s.loop->controller().state()(0) - za));
      last_u = s.u(0);
    });
    CHECK(worst < 1e-10);
    CHECK(worst_z < 1e-10);
    CHECK_NEAR(last_u, k * (r - xi), 1e-5);
    CHECK(res.ok() && res.samples == 3001);
    // after the run the controller holds the final state (written back)
    CHECK_NEAR(sim.loop().controller().state()(0), xi * (3.0 - (1 - std::exp(-p * 3.0)) / p), 1e-10);
  }
  // ---- runner, sampled-data with saturation: with a ZOH input u_k = k(r - x_k), the exact
  // sampled recursion is x_{k+1} = e^{-Ts} x_k + (1 - e^{-Ts})(u_k + d).
  {
    const double k = 4.0, r = 2.0, Ts = 0.1;
    auto sim = dobc::sim::simulate(Lag{}, dobc::make_loop(PWithIntegral{}, dobc::saturation(-5.0, 5.0)),
                                   sig::constant(1.0), sig::constant(r));
    double xr = 0.0, worst = 0.0, zr = 0.0, worst_z = 0.0;
    int n = 0;
    bool saturated_seen = false;
    sim.run_sampled(0.0, 2.0, Ts, 50, Lag::State::Zero(), [&](const auto& s) {
      worst = std::max(worst, std::abs(s.x(0) - xr));
      if (n > 0) zr += Ts * xr;  // the controller saw the newest sample
      worst_z = std::max(worst_z, std::abs(s.loop->controller().state()(0) - zr));
      const double uk = std::min(5.0, std::max(-5.0, k * (r - xr)));
      saturated_seen = saturated_seen || (uk == 5.0 && s.u(0) == 5.0 && s.u_cmd(0) > 5.0);
      CHECK_NEAR(s.u(0), uk, 1e-8);
      xr = std::exp(-Ts) * xr + (1 - std::exp(-Ts)) * (uk + 1.0);
      ++n;
    });
    CHECK(n == 21);
    CHECK(worst < 1e-9);
    CHECK(worst_z < 1e-9);
    CHECK(saturated_seen);
  }
  {
    auto sim = dobc::sim::simulate(Lag{}, dobc::make_loop(PWithIntegral{}), sig::constant(0.0),
                                   sig::constant(0.0));
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, 1.0, -0.1, Lag::State::Zero(), [](const auto&) {}), "h");
  }
  // ---- breakpoints of the signals
  {
    CHECK(sig::next_breakpoint(sig::step(1.0, 2.0), 0.0) == 1.0);
    CHECK(std::isinf(sig::next_breakpoint(sig::step(1.0, 2.0), 1.0)));
    CHECK(sig::next_breakpoint(sig::step(1.0, 2.0) + sig::after(0.5, sig::sine(1.0, 1.0)), 0.0) == 0.5);
    CHECK_NEAR(sig::next_breakpoint(sig::square(1.0, 0.5), 0.3), 0.5, 1e-15);
    CHECK_NEAR(sig::next_breakpoint(sig::shifted(sig::step(1.0, 1.0), 0.25), 0.0), 1.25, 1e-15);
    CHECK(std::isinf(sig::next_breakpoint([](double t) { return t; }, 0.0)));
    // integrate lands on the jump: x' = d(t), d = step at 0.30005 (inside a step of 1e-3):
    // x(1) = 1 - 0.30005 exactly (RK4 is exact for piecewise-constant right-hand sides)
    auto d = sig::step(0.30005, 1.0);
    Eigen::Matrix<double, 1, 1> x = Eigen::Matrix<double, 1, 1>::Zero();
    dobc::StepScratch<Eigen::Matrix<double, 1, 1>> scr(x);
    dobc::integrate<dobc::Rk4>([&](double t, const Eigen::Matrix<double, 1, 1>&) {
      return Eigen::Matrix<double, 1, 1>(d(t)); }, 0.0, 1.0, x, 1e-3, scr,
      [&](double t) { return sig::next_breakpoint(d, t); });
    CHECK_NEAR(x(0), 1.0 - 0.30005, 1e-13);
    Eigen::Matrix<double, 1, 1> x2 = Eigen::Matrix<double, 1, 1>::Zero();
    dobc::integrate<dobc::Rk4>([&](double t, const Eigen::Matrix<double, 1, 1>&) {
      return Eigen::Matrix<double, 1, 1>(d(t)); }, 0.0, 1.0, x2, 1e-3);
    CHECK(std::abs(x2(0) - (1.0 - 0.30005)) > 1e-6);  // without breakpoints: off by O(h)
  }
  // ---- measurement dead time: channel 2 lags 0.3 s = 3 samples, channel 1 is not delayed
  {
    using Y2 = Eigen::Vector2d;
    using U1 = Eigen::Matrix<double, 1, 1>;
    auto zero = dobc::law<U1, Y2, Y2>([](double, const Y2&, const Y2&) { return U1::Zero(); });
    auto sim = dobc::sim::simulate(Ramps{}, dobc::make_loop(zero), sig::constant(0.0),
                                   sig::smooth([](double) { return Y2::Zero(); }));
    sim.measurement_delay(Y2(0.0, 0.3));
    double worst = 0.0;
    long n = 0;
    sim.run_sampled(0.0, 2.0, 0.1, 4, Y2(0.5, 1.0), [&](const auto& smp) {
      const double t = smp.t;
      worst = std::max(worst, std::abs(smp.y_meas(0) - (0.5 + t)));
      // before 0.3 s the delayed channel reads the initial value (at rest before t0)
      worst = std::max(worst, std::abs(smp.y_meas(1) - (1.0 + 2.0 * std::max(0.0, t - 0.3))));
      worst = std::max(worst, std::abs(smp.y(1) - (1.0 + 2.0 * t)));  // the plant output is not
      ++n;
    });
    CHECK(n == 21);
    CHECK(worst < 1e-12);
    CHECK_THROWS_NAMING(sim.measurement_delay(Y2(0.0, -1.0)), "measurement_delay");
    sim.measurement_delay(Y2(0.0, 0.25));  // 2.5 samples of 0.1
    CHECK_THROWS_NAMING(sim.run_sampled(0.0, 1.0, 0.1, 4, Y2::Zero(), [](const auto&) {}),
                        "measurement_delay");
    CHECK_THROWS_NAMING(sim.run_continuous(0.0, 1.0, 0.01, Y2::Zero(), [](const auto&) {}),
                        "measurement_delay");
  }
  signal_breakpoints();
  return dobc_test::report("test_sim");
}

// ---- issue 27 item 14: every discontinuity is a breakpoint --------------------------------
// A raw callable says how it treats breakpoints (smooth / with_breakpoints; a raw one does not
// compile: tests/fail/runner_raw_callable.cpp), a delayed signal carries its breakpoints shifted
// by the delay, and the optional check reports a jump hidden in smooth() at its time.
void signal_breakpoints() {
  auto jump = [](double t) { return t < 1.5 ? 0.0 : 1.0; };
  static_assert(!sig::declares_breakpoints<decltype(jump)>);
  static_assert(sig::declares_breakpoints<sig::Sine> && sig::declares_breakpoints<sig::Constant>);
  static_assert(sig::declares_breakpoints<decltype(sig::smooth(jump))>);
  {
    const auto w = sig::with_breakpoints(jump, {3.0, 1.5, 1.5});  // sorted, repeats once
    CHECK(w.breakpoints() == std::vector<double>({1.5, 3.0}));
    CHECK(w.next_breakpoint(0.0) == 1.5 && w.next_breakpoint(1.5) == 3.0);
    CHECK(std::isinf(w.next_breakpoint(3.0)));
    CHECK(w(1.4) == 0.0 && w(1.5) == 1.0);
    CHECK(std::isinf(sig::smooth(jump).next_breakpoint(0.0)) && sig::smooth(jump)(2.0) == 1.0);
    CHECK_THROWS_NAMING(sig::with_breakpoints(jump, {1.0, std::nan("")}), "with_breakpoints.times");
    // a delayed signal: value and breakpoints shifted by the dead time
    const auto d = sig::delayed(sig::step(1.0, 2.0), 0.25);
    CHECK(d.next_breakpoint(0.0) == 1.25 && std::isinf(d.next_breakpoint(1.25)));
    CHECK(d(1.25) == 2.0 && d(std::nextafter(1.25, 0.0)) == 0.0);
    CHECK_THROWS_NAMING(sig::delayed(sig::step(1.0, 2.0), -0.1), "delayed.theta");
    CHECK(sig::delayed(sig::after(0.0, sig::sine(1.0, 1.0)), 0.5).next_breakpoint(0.0) == 0.5);
    // a vector of signals: the values in channel order, the breakpoints of all
    const auto v = sig::stacked(sig::step(1.0, 1.0), sig::delayed(sig::step(2.0, 1.0), 0.5),
                                sig::constant(3.0));
    CHECK(v(1.2) == Eigen::Vector3d(1.0, 0.0, 3.0) && v(2.5) == Eigen::Vector3d(1.0, 1.0, 3.0));
    CHECK(v.next_breakpoint(0.0) == 1.0 && v.next_breakpoint(1.0) == 2.5);
    CHECK(std::isinf(v.next_breakpoint(2.5)));
  }
  // x' = -x + d, u = 0, d a unit jump at tj (off the grid of h = 1e-3): exactly
  // x(t) = 1 - e^{-(t - tj)} after tj
  using U1 = Eigen::Matrix<double, 1, 1>;
  const double tj = 0.50037, h = 1e-3, tf = 1.0;
  const double x_exact = 1.0 - std::exp(-(tf - tj));
  auto unit_jump = [tj](double t) { return t < tj ? 0.0 : 1.0; };
  auto zero = [] {
    return dobc::make_loop(
        dobc::law<U1, U1, double>([](double, const U1&, double) { return U1::Zero(); }));
  };
  {
    // declared: landed exactly, nothing suspected
    auto sim = dobc::sim::simulate(Lag{}, zero(), sig::with_breakpoints(unit_jump, {tj}),
                                   sig::constant(0.0));
    sim.check_discontinuities(true);
    const auto rc = sim.run_continuous(0.0, tf, h, Lag::State::Zero(), [](const auto&) {});
    CHECK_NEAR(rc.x(0), x_exact, 1e-12);
    CHECK(rc.suspected_discontinuities == 0 && std::isnan(rc.t_suspected_discontinuity));
    const auto rs = sim.run_sampled(0.0, tf, 0.01, 10, Lag::State::Zero(), [](const auto&) {});
    CHECK_NEAR(rs.x(0), x_exact, 1e-12);
    CHECK(rs.suspected_discontinuities == 0 && std::isnan(rs.t_suspected_discontinuity));
  }
  {
    // hidden in smooth(): integrated across (an O(h) error), and reported in the step that
    // holds it, [t, t + h] with t <= tj <= t + h, both modes
    auto sim = dobc::sim::simulate(Lag{}, zero(), sig::smooth(unit_jump), sig::constant(0.0));
    const auto off = sim.run_continuous(0.0, tf, h, Lag::State::Zero(), [](const auto&) {});
    CHECK(off.suspected_discontinuities == 0 && std::isnan(off.t_suspected_discontinuity));
    CHECK(std::abs(off.x(0) - x_exact) > 1e-5);  // the jump integrated across
    sim.check_discontinuities(true);
    const auto rc = sim.run_continuous(0.0, tf, h, Lag::State::Zero(), [](const auto&) {});
    std::printf("hidden jump at %.5f: suspected at %.5f (continuous, %ld step(s))\n", tj,
                rc.t_suspected_discontinuity, rc.suspected_discontinuities);
    CHECK(rc.suspected_discontinuities == 1);
    CHECK(rc.t_suspected_discontinuity <= tj && rc.t_suspected_discontinuity >= tj - h * (1 + 1e-9));
    CHECK(rc.x(0) == off.x(0));  // the check does not change the run
    const auto rs = sim.run_sampled(0.0, tf, 0.01, 10, Lag::State::Zero(), [](const auto&) {});
    std::printf("hidden jump at %.5f: suspected at %.5f (sampled, %ld step(s))\n", tj,
                rs.t_suspected_discontinuity, rs.suspected_discontinuities);
    CHECK(rs.suspected_discontinuities == 1);
    CHECK(rs.t_suspected_discontinuity <= tj && rs.t_suspected_discontinuity >= tj - h * (1 + 1e-9));
  }
  {
    // smooth signals (a sine, a declared step) are not reported, both modes
    auto sim = dobc::sim::simulate(Lag{}, zero(), sig::sine(1.0, 5.0) + sig::step(0.3, 1.0),
                                   sig::constant(0.0));
    sim.check_discontinuities();
    const auto rc = sim.run_continuous(0.0, 3.0, h, Lag::State::Zero(), [](const auto&) {});
    const auto rs = sim.run_sampled(0.0, 3.0, 0.01, 10, Lag::State::Zero(), [](const auto&) {});
    CHECK(rc.suspected_discontinuities == 0 && rs.suspected_discontinuities == 0);
    CHECK(std::isnan(rc.t_suspected_discontinuity) && std::isnan(rs.t_suspected_discontinuity));
  }
}
