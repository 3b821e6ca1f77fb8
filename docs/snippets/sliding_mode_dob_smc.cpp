// DOB-SMC (9.10)-(9.12) on example (9.25) against the conventional SMC (9.2): a controller
// template over the NDO, in the deployable loop, driven by the sampled-data simulator.
// Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/controllers/sliding_mode.hpp>
#include <dobc/dobc.hpp>
#include <dobc/plants/example_9_25.hpp>

using Plant = dobc::plants::Example9_25;  // x1' = x2 + d, x2' = a(x) + b u (a, b PROPOSED)
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;

// the NDO (9.10) in the form (3.5): f = [x2, a(x)], g1 = [0, b], g2 = [1, 0], p(x) = l x1
constexpr double l = 6.0;
struct F { V2 operator()(const V2& x) const { return V2(x(1), Plant{}.a(x)); } };
struct G1 { V2 operator()(const V2& x) const { return V2(0.0, Plant{}.b(x)); } };
struct G2 { V2 operator()(const V2&) const { return V2(1.0, 0.0); } };
struct P { V1 operator()(const V2& x) const { return V1(l * x(0)); } };
struct Lg { Eigen::Matrix<double, 1, 2> operator()(const V2&) const { return {l, 0.0}; } };

int main() {
  const V2 x0(-1.0, 1.0);
  const double c = 5.0, k = 3.0, Ts = 1e-3;
  dobc::NonlinearDo<2, 1, 1, F, G1, G2, P, Lg> ndo(F{}, G1{}, G2{}, P{}, Lg{});
  ndo.initialize(x0);  // d̂(0) = 0: DOB-SMC is SMC until a disturbance acts (Remark 9.4)
  auto dob = dobc::make_loop(dobc::make_dob_smc(ndo, Plant{}, c, k));
  auto smc = dobc::make_loop(dobc::Smc<Plant>(Plant{}, c, k));

  // mismatched step d = 0.5 at 6 s; 10 s at Ts = 1 ms (ZOH), 4 RK4 plant steps per sample
  double x1_dob = 0.0, x1_smc = 0.0, dhat = 0.0;
  dobc::sim::simulate(Plant{}, dob, dobc::signals::step(6.0, 0.5), dobc::signals::constant(0.0))
      .run_sampled(0.0, 10.0, Ts, 4, x0, [&](const auto& s) {
        x1_dob = s.x(0);
        dhat = s.loop->controller().disturbance_estimate();
      });
  dobc::sim::simulate(Plant{}, smc, dobc::signals::step(6.0, 0.5), dobc::signals::constant(0.0))
      .run_sampled(0.0, 10.0, Ts, 4, x0, [&](const auto& s) { x1_smc = s.x(0); });

  // SMC slides on x1' = -c x1 + d (9.4): offset d/c = 0.1; DOB-SMC: x1' = -c x1 + (d - d̂)
  std::printf("x1(10): DOB-SMC %.2e, SMC %.5f (d/c = %.5f); d_hat(10) = %.6f\n", x1_dob,
              x1_smc, 0.5 / c, dhat);
  const bool ok = std::abs(x1_dob) < 1e-4 && std::abs(x1_smc - 0.5 / c) < 2e-3 &&
                  std::abs(dhat - 0.5) < 1e-3;
  return ok ? 0 : 1;
}
