// Signals, metrics, Log/CSV and the closed-loop runner (continuous and sampled-data) against
// analytic results.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Core>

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
// An "observer" slot that integrates its measurement: z' = y (tests that the runner stacks z).
struct YIntegral {
  static constexpr int nz = 1;
  static constexpr int nd = 1;
  using State = Eigen::Matrix<double, 1, 1>;
  using Input = State;
  using Measurement = State;
  using Disturbance = State;
  State derivative(double, const State&, const Input&, const Measurement& y) const { return y; }
  Disturbance disturbance_output(const State& z, const Measurement&) const { return z; }
  dobc::StepStatus step(double dt, const Input&, const Measurement& y) noexcept {
    z_ += dt * y;  // forward rectangle with the newest sample
    e_ = z_;
    return dobc::StepStatus::ok;
  }
  const Disturbance& disturbance_estimate() const { return e_; }
  const State& state() const { return z_; }
  void reset(const State& z0, double = 0.0) { z_ = z0; e_ = z0; }
  State z_ = State::Zero(), e_ = State::Zero();
};
}  // namespace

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
  }

  // ---- runner, continuous: x' = -x + u + d, u = k (r - x), d = 1 from t = 0.
  // x(t) = x_inf (1 - e^{-(1+k)t}), x_inf = (k r + 1)/(1+k); z = ∫ x dt analytic too.
  {
    const double k = 4.0, r = 2.0;
    auto law = [&](double, const Lag::Output& y, const YIntegral::Disturbance&) {
      return Lag::Input(k * (r - y(0)));
    };
    auto loop = dobc::sim::make_closed_loop(Lag{}, YIntegral{}, law, sig::constant(1.0));
    double worst = 0.0, worst_z = 0.0, last_u = 0.0;
    const double xi = (k * r + 1.0) / (1.0 + k), p = 1.0 + k;
    loop.run_continuous(0.0, 3.0, 1e-3, Lag::State::Zero(), YIntegral::State::Zero(),
                        [&](const auto& s) {
                          const double xa = xi * (1 - std::exp(-p * s.t));
                          const double za = xi * (s.t - (1 - std::exp(-p * s.t)) / p);
                          worst = std::max(worst, std::abs(s.x(0) - xa));
                          worst_z = std::max(worst_z, std::abs(s.z(0) - za));
                          last_u = s.u(0);
                        });
    CHECK(worst < 1e-10);
    CHECK(worst_z < 1e-10);
    CHECK_NEAR(last_u, k * (r - xi), 1e-5);
  }
  // ---- runner, sampled-data with saturation: with a ZOH input u_k = k(r - x_k), the exact
  // sampled recursion is x_{k+1} = e^{-Ts} x_k + (1 - e^{-Ts})(u_k + d).
  {
    const double k = 4.0, r = 2.0, Ts = 0.1;
    auto law = [&](double, const Lag::Output& y, const YIntegral::Disturbance&) {
      return Lag::Input(k * (r - y(0)));
    };
    dobc::sim::Saturation<Lag::Input> sat{Lag::Input(-5.0), Lag::Input(5.0)};
    auto loop = dobc::sim::make_closed_loop(Lag{}, YIntegral{}, law, sig::constant(1.0), sat);
    double xr = 0.0, worst = 0.0, zr = 0.0, worst_z = 0.0;
    int n = 0;
    bool saturated_seen = false;
    loop.run_sampled(0.0, 2.0, Ts, 50, Lag::State::Zero(), YIntegral::State::Zero(),
                     [&](const auto& s) {
                       worst = std::max(worst, std::abs(s.x(0) - xr));
                       if (n > 0) zr += Ts * xr;  // observer saw the newest sample
                       worst_z = std::max(worst_z, std::abs(s.z(0) - zr));
                       const double uk = std::min(5.0, std::max(-5.0, k * (r - xr)));
                       saturated_seen = saturated_seen || (uk == 5.0 && s.u(0) == 5.0);
                       CHECK_NEAR(s.u(0), uk, 1e-8);
                       xr = std::exp(-Ts) * xr + (1 - std::exp(-Ts)) * (uk + 1.0);
                       ++n;
                     });
    CHECK(n == 21);
    CHECK(worst < 1e-9);
    CHECK(worst_z < 1e-9);
    CHECK(saturated_seen);
  }
  CHECK_THROWS_NAMING(
      (dobc::sim::make_closed_loop(Lag{}, YIntegral{},
                                   [](double, const Lag::Output&, const YIntegral::Disturbance&) {
                                     return Lag::Input(0.0);
                                   },
                                   sig::constant(0.0))
           .run_continuous(0.0, 1.0, -0.1, Lag::State::Zero(), YIntegral::State::Zero(),
                           [](const auto&) {})),
      "h");
  return dobc_test::report("test_sim");
}
