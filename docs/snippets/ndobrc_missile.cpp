// NDOBRC (7.50) on the pitch-axis missile of Chapter 7: prefilter -> NDIC (7.31) + β(x) d̂
// with β of (7.19) evaluated on line, NDO (7.2) with p(x) = 20 x. A mismatched disturbance
// d2 = 20 deg/s^2 (pitch channel; the fin acts through the actuator) from 1 s: the output
// returns to the reference. Built and run by ctest.
#include <cmath>
#include <cstdio>

#include <dobc/controllers/ndobc.hpp>
#include <dobc/controllers/ndobrc.hpp>
#include <dobc/loop/loop.hpp>
#include <dobc/observers/ndo.hpp>
#include <dobc/plants/missile_pitch.hpp>
#include <dobc/sim/runner.hpp>

namespace pl = dobc::plants;
using V3 = Eigen::Vector3d;

// the NDO's model callables (nominal missile) and p(x) = L x, l(x) = L
struct F { pl::MissilePitchModel m; V3 operator()(const V3& x) const { return m.f(x); } };
struct G1 { pl::MissilePitchModel m; V3 operator()(const V3& x) const { return m.g1(x); } };
struct G2 {
  pl::MissilePitchModel m;
  Eigen::Matrix3d operator()(const V3& x) const { return m.g2(x); }
};
struct P { V3 operator()(const V3& x) const { return 20.0 * x; } };
struct L { Eigen::Matrix3d operator()(const V3&) const { return 20.0 * Eigen::Matrix3d::Identity(); } };

struct D2Step {  // d = [0, 20, 0] from 1 s, with its breakpoint
  V3 operator()(double t) const { return V3(0.0, t >= 1.0 ? 20.0 : 0.0, 0.0); }
  double next_breakpoint(double t) const { return t < 1.0 ? 1.0 : INFINITY; }
};

int main() {
  const pl::MissilePitchModel model;  // FOUND data, nominal
  dobc::NonlinearDo<3, 1, 3, F, G1, G2, P, L> ndo(F{model}, G1{model}, G2{model}, P{}, L{});
  ndo.initialize(V3::Zero());  // d̂(0) = 0

  // u = u_ndic(x, [ω, ω̇, ω̈]) + β(x) d̂, k1 = 100, k2 = 20; the prefilter makes [ω, ω̇, ω̈]
  const dobc::Ndic<pl::MissilePitchModel> ndic(model, 100.0, 20.0);
  auto ctrl = dobc::cascade(dobc::SecondOrderPrefilter<V3>(6.0, 0.8),
                            dobc::make_ndobc<dobc::ReferenceTriple>(
                                ndo, dobc::NdobrcLaw<pl::MissilePitchModel>(ndic, V3::Zero())));

  auto sim = dobc::sim::simulate(pl::MissilePitch(), dobc::make_loop(ctrl), D2Step{},
                                 dobc::signals::constant(10.0), pl::MissileStateSensor{});
  double y = 0.0, d2_hat = 0.0;
  sim.run_continuous(0.0, 4.0, 1e-3, V3::Zero(), [&](const auto& s) {
    y = s.y(0);
    d2_hat = s.loop->controller().inner().disturbance_estimate()(1);
  });
  std::printf("y(4 s) = %.6f deg (reference 10), d2_hat = %.6f (d2 = 20)\n", y, d2_hat);
  return std::abs(y - 10.0) < 1e-3 && std::abs(d2_hat - 20.0) < 1e-3 ? 0 : 1;
}
