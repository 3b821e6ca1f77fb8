// Chapter 8's NDOBC (8.51) on example (8.64): the relative degrees, the decoupling matrix and
// the compensation gain come from Lie derivatives of f, g, p, h (nested AutoDiff); the NDO
// (8.36) estimates w; the loop runs through dobc::Loop + sim::simulate. Under the constant
// disturbance w = (2, -3) from 2 s the outputs return to r = (10, 20).
#include <cmath>
#include <cstdio>

#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/core/lie.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/plants/example_8_64.hpp"
#include "dobc/sim/runner.hpp"

struct Lambda {  // NDO design function λ(x) = 10 (x1, x2): l(x) = ∂λ/∂x by AutoDiff
  template <class X>
  Eigen::Matrix<typename X::Scalar, 2, 1> operator()(const X& x) const {
    return Eigen::Matrix<typename X::Scalar, 2, 1>(10.0 * x(0), 10.0 * x(1));
  }
};

int main() {
  using Plant = dobc::plants::Example8_64;
  const Plant plant;
  const Plant::State x0 = Plant::State::Zero();

  // a Lie derivative on its own: L_g L_f h at x0 is the decoupling matrix diag(1, -1)
  const Eigen::Matrix2d LgLfh = dobc::lie_derivative<1>(Plant::G{}, plant.f(), Plant::H{}, x0);

  // the design: sizes Nx = 4, m = 2, Nd = 2, relative degrees searched up to 2;
  // p_0(s) = s^2 + 14 s + 49 for both outputs
  dobc::ArbitraryDegreeDesign<4, 2, 2, 2, Plant::F, Plant::G, Plant::P, Plant::H> design(
      plant.f(), Plant::G{}, Plant::P{}, Plant::H{}, x0, {{49.0, 14.0}, {49.0, 14.0}});
  const auto sigma = design.input_relative_degrees();       // (2, 2)
  const auto nu = design.disturbance_relative_degrees();    // (1, 1)
  const Eigen::Matrix2d Gamma = design.compensation_gain(x0);  // [-14 -1; 0 -14]

  dobc::NonlinearDo<4, 2, 2, Plant::F, Plant::G, Plant::P, Lambda> ndo(plant.f(), Plant::G{},
                                                                      Plant::P{}, Lambda{});
  ndo.initialize(x0);  // d_hat(0) = 0: nominal performance recovery
  auto loop = dobc::make_loop(dobc::make_arbitrary_degree_ndobc(ndo, design));

  const Eigen::Vector2d r(10.0, 20.0);
  // a jump at 2 s: declared, so that the runner lands a step on it
  auto w = dobc::signals::with_breakpoints(
      [](double t) { return t < 2.0 ? Eigen::Vector2d(0.0, 0.0) : Eigen::Vector2d(2.0, -3.0); }, {2.0});
  auto sim = dobc::sim::simulate(plant, loop, w, dobc::signals::smooth([r](double) { return r; }));
  Plant::State x = x0;
  sim.run_continuous(0.0, 8.0, 1e-3, x0, [&](const auto& s) { x = s.x; });

  std::printf("sigma = (%d, %d), nu = (%d, %d), A(x0) = [%g %g; %g %g], Gamma(x0) = [%g %g; %g %g]\n",
              sigma[0], sigma[1], nu[0], nu[1], LgLfh(0, 0), LgLfh(0, 1), LgLfh(1, 0), LgLfh(1, 1),
              Gamma(0, 0), Gamma(0, 1), Gamma(1, 0), Gamma(1, 1));
  std::printf("y(8 s) = (%.9f, %.9f)\n", x(0), x(1));
  const bool ok = sigma[0] == 2 && sigma[1] == 2 && nu[0] == 1 && nu[1] == 1 &&
                  std::abs(LgLfh(1, 1) + 1.0) < 1e-15 && std::abs(x(0) - 10.0) < 1e-6 &&
                  std::abs(x(1) - 20.0) < 1e-6;
  return ok ? 0 : 1;
}
