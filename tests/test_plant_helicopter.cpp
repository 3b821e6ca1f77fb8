// The Chapter 14 helicopter (plants/helicopter.hpp; every derivative PROPOSED, parameters.md
// item g) against the library's Lie derivatives (dobc/core/lie.hpp, Taylor mode, through
// dobc::ArbitraryDegreeDesign of Chapter 8):
//  - the vector relative degree of (x, y, z, ψ) with the input [δ_lat, δ_lon, δ̈_col, δ_ped] is
//    [4 4 4 2] (book l.5196), found from f, g1, h; the disturbance relative degrees are
//    [2 2 2 2] (d_x, d_y, d_z reach the accelerations, d_ped the yaw acceleration);
//  - the hand-written output derivatives (14.18)-(14.25) that the ENMPC uses, Ȳ, the drift b
//    and A(x, d_f), equal L_f^k h, L_f^ρ h and L_g L_f^{ρ-1} h of the drift with the force
//    disturbance folded in (f + g2 d, d constant) to 1e-9 relative at random states;
//  - derivative() = f(x) + g1 u + g2 d.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/core/lie.hpp"
#include "dobc/plants/helicopter.hpp"
#include "support/check.hpp"

namespace {

using Plant = dobc::plants::Helicopter;
using X = Plant::State;
using D = Plant::Disturbance;

/// f(x) + g2 d with the disturbance d held constant (generic, for the Lie derivatives).
struct Fd {
  Plant::F f;
  Plant::G2 g2;
  D d;
  template <class Xv>
  Eigen::Matrix<typename Xv::Scalar, 14, 1> operator()(const Xv& x) const {
    Eigen::Matrix<typename Xv::Scalar, 14, 1> r = f(x);
    const Eigen::Matrix<typename Xv::Scalar, 14, 6> g = g2(x);
    for (int i = 0; i < 14; ++i)
      for (int j = 0; j < 6; ++j)
        r(i) += g(i, j) * d(j);
    return r;
  }
};

double rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

}  // namespace

int main() {
  const Plant plant;
  std::mt19937 gen(14);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto random_state = [&] {
    X x;
    for (int i = 0; i < 14; ++i) x(i) = U(gen);
    x(Plant::PHI) *= 0.5;
    x(Plant::THETA) *= 0.5;
    x(Plant::PSI) *= 3.0;
    x(Plant::COL) *= 0.3;
    return x;
  };
  const std::vector<std::vector<double>> c{{1697.142857, 707.142857, 141.428571, 16.5},
                                           {1697.142857, 707.142857, 141.428571, 16.5},
                                           {1697.142857, 707.142857, 141.428571, 16.5},
                                           {42.0, 10.5}};
  using Design = dobc::ArbitraryDegreeDesign<14, 4, 6, 4, Fd, Plant::G1, Plant::G2, Plant::H>;

  // ---- relative degrees at hover (found, not typed in) -------------------------------------
  {
    const Design des(Fd{plant.f(), plant.g2(), D::Zero()}, plant.g1(), plant.g2(), Plant::H{},
                     X::Zero(), c);
    const auto& s = des.input_relative_degrees();
    std::printf("relative degrees: [%d %d %d %d]\n", s[0], s[1], s[2], s[3]);
    CHECK(s[0] == 4 && s[1] == 4 && s[2] == 4 && s[3] == 2);
    const auto& nu = des.disturbance_relative_degrees();
    CHECK(nu[0] == 2 && nu[1] == 2 && nu[2] == 2 && nu[3] == 2);
  }

  // ---- hand-written derivatives vs the Lie derivatives ------------------------------------
  double worst_Y = 0.0, worst_b = 0.0, worst_A = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    const X x = random_state();
    D d = D::Zero();
    if (trial > 0)
      for (int j = 0; j < 3; ++j) d(j) = 0.7 * U(gen);  // force disturbances d_f
    const Fd fd{plant.f(), plant.g2(), d};
    Plant::Derivatives hand;
    plant.output_derivatives(x, d, hand);
    const auto L = dobc::lie::lie_derivatives<3>(fd, Plant::H{}, x);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) worst_Y = std::max(worst_Y, rel(hand.Y(4 * i + k), L[k](i)));
    worst_Y = std::max(worst_Y, rel(hand.Y(12), L[0](3)));
    worst_Y = std::max(worst_Y, rel(hand.Y(13), L[1](3)));
    // A and b from the Chapter 8 design (decoupling matrix (8.35), b_i = L_f^{σ_i} h_i)
    const Design des(fd, plant.g1(), plant.g2(), Plant::H{}, X::Zero(), c);
    const auto terms = des.terms(x, Eigen::Vector4d::Zero());
    for (int i = 0; i < 4; ++i) {
      worst_b = std::max(worst_b, rel(hand.b(i), terms.b(i)));
      for (int j = 0; j < 4; ++j) worst_A = std::max(worst_A, rel(hand.A(i, j), terms.A(i, j)));
    }
  }
  std::printf("hand-written vs Lie: Y %.3g, b %.3g, A %.3g\n", worst_Y, worst_b, worst_A);
  CHECK(worst_Y < 1e-9);
  CHECK(worst_b < 1e-9);
  CHECK(worst_A < 1e-9);

  // ---- derivative() = f + g1 u + g2 d ------------------------------------------------------
  {
    double worst = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      const X x = random_state();
      Plant::Input u;
      D d;
      for (int k = 0; k < 4; ++k) u(k) = U(gen);
      for (int k = 0; k < 6; ++k) d(k) = U(gen);
      const X a = plant.derivative(0.0, x, u, d);
      const X b = X(plant.f()(x)) + plant.g1()(x) * u + plant.g2()(x) * d;
      worst = std::max(worst, (a - b).cwiseAbs().maxCoeff());
    }
    CHECK(worst < 1e-12);
    // hover trim: at rest, level, δ_col = 0 the state does not move (T = -g balances gravity)
    CHECK(plant.derivative(0.0, X::Zero(), Plant::Input::Zero(), D::Zero()).cwiseAbs().maxCoeff() <
          1e-15);
  }
  // ---- named errors ---------------------------------------------------------------------
  {
    Plant::Params p;
    p.L_b = std::nan("");
    CHECK_THROWS_NAMING(Plant{p}, "L_b");
    p = Plant::Params();
    p.N_ped = INFINITY;
    CHECK_THROWS_NAMING(Plant{p}, "N_ped");
  }
  return dobc_test::report("test_plant_helicopter");
}
