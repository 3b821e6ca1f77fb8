// The ENMPC design kernels (design/enmpc.hpp, Chapter 14 (14.38)-(14.44)):
//  - T1, T2, T3 in closed form equal the Gauss-Legendre quadrature of T_f(τ)^T Q T_f(τ), ... built
//    literally from (14.16), (14.17), (14.32), (14.33), to 1e-12 relative, for ρ ∈ {1, 2, 3, 4},
//    r = 0..3, T ∈ {0.5, 1, 2}, and for the multi-channel ρ = [4 4 4 2] of the helicopter;
//  - K from the closed form equals K from the quadrature matrices to 1e-9 (relative);
//  - K at T = 1 equals the table of parameters.md item g (FOUND/derived: exact rationals, e.g.
//    ρ = 4, r = 2: [1697.14, 707.143, 141.429, 16.5]) and the exact values where they are
//    simple fractions (ρ = 2, r = 0: [10/3, 5/2]; ρ = 4, r = 0: [216/5, 36, 108/7, 9/2]);
//  - the scaling K_k(T) = K_k(1)/T^(ρ-k); K block diagonal and independent of the weights q;
//  - every error polynomial s^ρ + K_{ρ-1} s^{ρ-1} + ... + K_0 Hurwitz for ρ ∈ {2, 4}, r = 0..3;
//    ρ = 5 with r = 0 is not (Chen, Ballance & Gawthrop 2003: r >= ρ - 4 is needed);
//  - named errors for ρ, r, T, q, nodes.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/polynomial.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/enmpc.hpp"
#include "support/check.hpp"

namespace {

double max_rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  const double scale = b.cwiseAbs().maxCoeff();
  return (a - b).cwiseAbs().maxCoeff() / (scale > 0.0 ? scale : 1.0);
}
// entry-wise relative difference of K (each entry against itself: the entries span 1e0..1e5)
double max_entry_rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double d = std::abs(a(i, j) - b(i, j)), s = std::abs(b(i, j));
      m = std::max(m, s > 0.0 ? d / s : d);
    }
  return m;
}
bool error_polynomial_hurwitz(const Eigen::MatrixXd& K, int rho) {
  Eigen::VectorXd c(rho + 1);  // highest power first
  c(0) = 1.0;
  for (int k = 0; k < rho; ++k) c(rho - k) = K(0, k);
  return dobc::is_hurwitz_polynomial(c);
}

}  // namespace

int main() {
  namespace de = dobc::design;

  // ---- closed form vs quadrature, single channel ---------------------------------------
  for (int rho : {1, 2, 3, 4})
    for (int r = 0; r <= 3; ++r)
      for (double T : {0.5, 1.0, 2.0}) {
        const auto hc = de::enmpc_horizon_matrices({rho}, r, T);
        const auto hq = de::enmpc_horizon_matrices_by_quadrature({rho}, r, T);
        CHECK(max_rel_diff(hc.T1, hq.T1) < 1e-12);
        CHECK(max_rel_diff(hc.T2, hq.T2) < 1e-12);
        CHECK(max_rel_diff(hc.T3, hq.T3) < 1e-12);
        const Eigen::MatrixXd Kc = de::enmpc_gain(hc, 1), Kq = de::enmpc_gain(hq, 1);
        CHECK(Kc.rows() == 1 && Kc.cols() == rho);
        CHECK(max_entry_rel(Kq, Kc) < 1e-9);
        // scaling with the horizon: K_k(T) = K_k(1) / T^(rho - k)
        const Eigen::MatrixXd K1 = de::enmpc_gain({rho}, r, 1.0);
        for (int k = 0; k < rho; ++k) CHECK_REL(Kc(0, k), K1(0, k) / std::pow(T, rho - k), 1e-10);
      }
  // a quadrature with too few nodes is not exact: it differs (the check can fail)
  {
    const auto hc = de::enmpc_horizon_matrices({4}, 3, 1.0);
    const auto hq = de::enmpc_horizon_matrices_by_quadrature({4}, 3, 1.0, Eigen::VectorXd(), 3);
    CHECK(max_rel_diff(hc.T3, hq.T3) > 1e-6);
  }

  // ---- the table of parameters.md item g (K at T = 1) ----------------------------------
  struct Row {
    int rho, r;
    std::vector<double> K;
  };
  const Row table[] = {
      {4, 0, {43.2, 36.0, 15.4286, 4.5}},      {4, 1, {360.0, 205.714, 57.857, 10.0}},
      {4, 2, {1697.14, 707.143, 141.429, 16.5}}, {4, 3, {5940.0, 1885.71, 282.857, 24.0}},
      {2, 0, {3.3333, 2.5}},                    {2, 1, {15.0, 6.0}},
      {2, 2, {42.0, 10.5}},                     {2, 3, {93.333, 16.0}}};
  for (const Row& row : table) {
    const Eigen::MatrixXd K = de::enmpc_gain({row.rho}, row.r, 1.0);
    for (int k = 0; k < row.rho; ++k) CHECK_REL(K(0, k), row.K[k], 5e-5);  // printed digits
    CHECK(error_polynomial_hurwitz(K, row.rho));
  }
  {  // exact fractions
    const Eigen::MatrixXd K20 = de::enmpc_gain({2}, 0, 1.0);
    CHECK_REL(K20(0, 0), 10.0 / 3.0, 1e-13);
    CHECK_REL(K20(0, 1), 2.5, 1e-13);
    const Eigen::MatrixXd K40 = de::enmpc_gain({4}, 0, 1.0);
    CHECK_REL(K40(0, 0), 216.0 / 5.0, 1e-12);
    CHECK_REL(K40(0, 1), 36.0, 1e-12);
    CHECK_REL(K40(0, 2), 108.0 / 7.0, 1e-12);
    CHECK_REL(K40(0, 3), 4.5, 1e-12);
    const Eigen::MatrixXd K21 = de::enmpc_gain({2}, 1, 1.0);
    CHECK_REL(K21(0, 0), 15.0, 1e-12);
    CHECK_REL(K21(0, 1), 6.0, 1e-12);
  }
  // Hurwitz for rho in {2, 4}, every r and T of the grid; rho = 5, r = 0 is not
  for (int rho : {2, 4})
    for (int r = 0; r <= 3; ++r)
      for (double T : {0.5, 1.0, 2.0}) CHECK(error_polynomial_hurwitz(de::enmpc_gain({rho}, r, T), rho));
  CHECK(!error_polynomial_hurwitz(de::enmpc_gain({5}, 0, 1.0), 5));
  CHECK(error_polynomial_hurwitz(de::enmpc_gain({5}, 1, 1.0), 5));

  // ---- the helicopter's vector relative degree [4 4 4 2], r = 2, T = 1 (parameters.md g) -
  {
    const std::vector<int> rho{4, 4, 4, 2};
    const Eigen::VectorXd q = (Eigen::VectorXd(4) << 1.0, 3.0, 0.2, 7.0).finished();
    for (int r = 0; r <= 3; ++r) {
      const auto hc = de::enmpc_horizon_matrices(rho, r, 1.0, q);
      const auto hq = de::enmpc_horizon_matrices_by_quadrature(rho, r, 1.0, q);
      CHECK(hc.T2.rows() == 14 && hc.T2.cols() == 4 * (r + 1) && hc.T3.rows() == 4 * (r + 1));
      CHECK(max_rel_diff(hc.T2, hq.T2) < 1e-12);
      CHECK(max_rel_diff(hc.T3, hq.T3) < 1e-12);
      const Eigen::MatrixXd K = de::enmpc_gain(hc, 4), Kq = de::enmpc_gain(hq, 4);
      const Eigen::MatrixXd KI = de::enmpc_gain(rho, r, 1.0);  // Q = I: the weights cancel
      CHECK(K.rows() == 4 && K.cols() == 14);
      CHECK(max_entry_rel(Kq, K) < 1e-9);
      CHECK(max_entry_rel(KI, K) < 1e-10);
      // block diagonal: channel i's row is zero outside its block, equal to the 1-channel K
      const int off[] = {0, 4, 8, 12, 14};
      for (int i = 0; i < 4; ++i) {
        const Eigen::MatrixXd Ki = de::enmpc_gain({rho[i]}, r, 1.0);
        for (int c = 0; c < 14; ++c) {
          if (c >= off[i] && c < off[i + 1]) CHECK_REL(K(i, c), Ki(0, c - off[i]), 1e-10);
          else CHECK(std::abs(K(i, c)) < 1e-9 * Ki.cwiseAbs().maxCoeff());
        }
      }
    }
    const Eigen::MatrixXd K = de::enmpc_gain(rho, 2, 1.0);
    CHECK_REL(K(0, 0), 1697.142857142857, 1e-10);  // 11880/7
    CHECK_REL(K(0, 1), 707.1428571428571, 1e-10);  // 4950/7
    CHECK_REL(K(3, 12), 42.0, 1e-12);
    CHECK_REL(K(3, 13), 10.5, 1e-12);
  }

  // ---- named errors ---------------------------------------------------------------------
  CHECK_THROWS_NAMING(de::enmpc_gain({4}, 2, 0.0), "T");
  CHECK_THROWS_NAMING(de::enmpc_gain({4}, 2, -1.0), "T");
  CHECK_THROWS_NAMING(de::enmpc_gain({4}, 2, std::nan("")), "T");
  CHECK_THROWS_NAMING(de::enmpc_gain({4}, -1, 1.0), "r");
  CHECK_THROWS_NAMING(de::enmpc_gain({0, 2}, 1, 1.0), "rho");
  CHECK_THROWS_NAMING(de::enmpc_gain(std::vector<int>{}, 1, 1.0), "rho");
  CHECK_THROWS_NAMING(de::enmpc_gain({4, 2}, 1, 1.0, Eigen::VectorXd::Ones(3)), "q");
  CHECK_THROWS_NAMING(de::enmpc_gain({4, 2}, 1, 1.0, Eigen::Vector2d(1.0, 0.0)), "q");
  CHECK_THROWS_NAMING(
      de::enmpc_horizon_matrices_by_quadrature({4}, 1, 1.0, Eigen::VectorXd(), 100), "nodes");
  CHECK_THROWS_NAMING(de::enmpc_gain(de::enmpc_horizon_matrices({4}, 1, 1.0), 3), "m");
  return dobc_test::report("test_design_enmpc");
}
