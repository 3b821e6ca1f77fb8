// Lyapunov A'X + XA + Q = 0 and Sylvester AX + XB = C (dobc/design/lyapunov.hpp): residuals,
// an analytic 2x2 solution, the integral form of the solution, the LQR cost-to-go identity,
// and the rejections (non-Hurwitz A, shapes, singular Sylvester).
#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "dobc/core/integrators.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/design/lyapunov.hpp"
#include "dobc/plants/maglev.hpp"
#include "support/check.hpp"

int main() {
  namespace dd = dobc::design;
  using Eigen::MatrixXd;

  // analytic: A = diag(-1, -2), Q = [[2, 1], [1, 4]]: X_ij = Q_ij / -(a_i + a_j)
  //   -> X = [[1, 1/3], [1/3, 1]]
  {
    MatrixXd A = Eigen::Vector2d(-1, -2).asDiagonal();
    MatrixXd Q(2, 2);
    Q << 2, 1, 1, 4;
    const MatrixXd X = dd::lyapunov(A, Q);
    CHECK_NEAR(X(0, 0), 1.0, 1e-14);
    CHECK_NEAR(X(0, 1), 1.0 / 3.0, 1e-14);
    CHECK_NEAR(X(1, 0), 1.0 / 3.0, 1e-14);
    CHECK_NEAR(X(1, 1), 1.0, 1e-14);
  }
  // damped oscillator A = [0 1; -k -c], Q = I: closed form (Ogata):
  //   x11 = (c^2 + k + k^2)/(2 c k), x12 = 1/(2k), x22 = (1 + k)/(2 c k)
  {
    const double k = 3.0, c = 0.7;
    MatrixXd A(2, 2);
    A << 0, 1, -k, -c;
    const MatrixXd X = dd::lyapunov(A, MatrixXd::Identity(2, 2));
    CHECK_REL(X(0, 0), (c * c + k + k * k) / (2 * c * k), 1e-13);
    CHECK_REL(X(0, 1), 1.0 / (2 * k), 1e-13);
    CHECK_REL(X(1, 1), (1 + k) / (2 * c * k), 1e-13);
    CHECK(X == X.transpose());
  }
  // non-symmetric 4x4 Hurwitz A with complex eigenvalues, non-symmetric Q: residual, and the
  // integral X = int_0^inf e^{A't} Q e^{At} dt by RK4 on dX/dt = A'X + XA + Q (X(0) = 0 ->
  // steady state = the solution)
  {
    MatrixXd A(4, 4);
    A << -1.0, 2.0, 0.3, 0.0, -2.0, -1.0, 0.0, 0.5, 0.1, 0.0, -3.0, 1.0, 0.0, -0.4, -1.0, -2.0;
    MatrixXd Q(4, 4);
    Q << 1, 0.2, 0, 0.1, 0.3, 2, 0.5, 0, 0, 0.1, 3, 0.2, 0.4, 0, 0, 1;
    const MatrixXd X = dd::lyapunov(A, Q);
    CHECK(dd::lyapunov_residual(A, Q, X) < 1e-13);
    CHECK(dd::lyapunov_relative_residual(A, Q, X) < 1e-15 * 100);
    MatrixXd Xi = MatrixXd::Zero(4, 4);
    auto f = [&](double, const MatrixXd& Y) { return MatrixXd(A.transpose() * Y + Y * A + Q); };
    dobc::integrate<dobc::Rk4>(f, 0.0, 40.0, Xi, 0.01);
    CHECK((Xi - X).cwiseAbs().maxCoeff() < 1e-9);
    // and via the matrix exponential: X - e^{A'T} X e^{AT} = int_0^T ... (T = 1)
    const MatrixXd E = A.exp();
    MatrixXd Xt = MatrixXd::Zero(4, 4);
    dobc::integrate<dobc::Rk4>(f, 0.0, 1.0, Xt, 0.001);
    CHECK((Xt - (X - E.transpose() * X * E)).cwiseAbs().maxCoeff() < 1e-10);
  }
  // LQR cost-to-go: P from the CARE solves (A-BK)'P + P(A-BK) + Q + K'RK = 0 (MAGLEV, Q=I, R=0.1)
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    const MatrixXd Q = MatrixXd::Identity(3, 3), R = MatrixXd::Constant(1, 1, 0.1);
    const dd::LqrResult r = dd::lqr(m.A, m.Bu, Q, R);
    const MatrixXd Acl = m.A - m.Bu * r.K;
    const MatrixXd X = dd::lyapunov(Acl, MatrixXd(Q + r.K.transpose() * R * r.K));
    CHECK((X - r.P).cwiseAbs().maxCoeff() < 1e-8 * r.P.cwiseAbs().maxCoeff());
  }
  // Sylvester A X + X B = C: residual and a diagonal closed form
  {
    MatrixXd A(3, 3), B(2, 2), C(3, 2);
    A << 1, 2, 0, 0, 3, 1, 1, 0, 2;
    B << 4, 1, -1, 5;
    C << 1, 2, 3, 4, 5, 6;
    const MatrixXd X = dd::sylvester(A, B, C);
    CHECK((A * X + X * B - C).norm() < 1e-13);
    MatrixXd Ad = Eigen::Vector2d(1, 2).asDiagonal(), Bd = Eigen::Vector2d(3, 5).asDiagonal();
    MatrixXd Cd(2, 2);
    Cd << 4, 6, 10, 14;
    const MatrixXd Xd = dd::sylvester(Ad, Bd, Cd);  // X_ij = C_ij / (a_i + b_j)
    CHECK_NEAR(Xd(0, 0), 1.0, 1e-14);
    CHECK_NEAR(Xd(0, 1), 1.0, 1e-14);
    CHECK_NEAR(Xd(1, 0), 2.0, 1e-14);
    CHECK_NEAR(Xd(1, 1), 2.0, 1e-14);
    // A and -B share eigenvalue 1: singular
    MatrixXd Bs = Eigen::Vector2d(-1, 7).asDiagonal();
    CHECK_THROWS_NAMING(dd::sylvester(Ad, Bs, Cd), "(A, B)");
    CHECK_THROWS_NAMING(dd::sylvester(Ad, Bd, MatrixXd::Zero(3, 2)), "C");
  }
  // rejections
  {
    MatrixXd Au(2, 2);
    Au << 0.1, 1, 0, -1;  // unstable eigenvalue 0.1
    CHECK_THROWS_NAMING(dd::lyapunov(Au, MatrixXd::Identity(2, 2)), "A");
    CHECK_THROWS_NAMING(dd::lyapunov(Au, MatrixXd::Identity(2, 2)), "not Hurwitz");
    MatrixXd Am(2, 2);
    Am << 0, 1, -1, 0;  // marginal
    CHECK_THROWS_NAMING(dd::lyapunov(Am, MatrixXd::Identity(2, 2)), "not Hurwitz");
    MatrixXd As = -MatrixXd::Identity(2, 2);
    CHECK_THROWS_NAMING(dd::lyapunov(As, MatrixXd::Identity(3, 3)), "Q");
    CHECK_THROWS_NAMING(dd::lyapunov(MatrixXd::Zero(2, 3), MatrixXd::Identity(2, 2)), "A");
    MatrixXd Qn = MatrixXd::Identity(2, 2);
    Qn(1, 0) = std::nan("");
    CHECK_THROWS_NAMING(dd::lyapunov(As, Qn), "Q");
  }
  return dobc_test::report("test_design_lyapunov");
}
