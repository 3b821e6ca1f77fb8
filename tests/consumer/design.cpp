// Downstream use of the installed package's design-time functions, built twice by
// tests/consumer: header-only (dobc::dobc) and with the compiled library (dobc::compiled, where
// DOBC_CONSUMER_EXPECT_COMPILED checks that the headers only declared the kernels). The double
// integrator x1' = x2, x2' = u: placement, LQR, ZOH discretisation, Hurwitz check and the
// compensation gain against their closed forms.
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

#if defined(DOBC_CONSUMER_EXPECT_COMPILED)
static_assert(DOBC_DESIGN_DEFINITIONS == 0, "dobc::compiled must define DOBC_COMPILED_LIB");
#else
static_assert(DOBC_DESIGN_DEFINITIONS == 1, "header-only mode must define the kernels");
#endif

int main() {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, 0.0, 0.0;
  const Eigen::Vector2d B(0.0, 1.0);
  const Eigen::RowVector2d C(1.0, 0.0);
  double err = 0.0;
  // eig(A - B K) = {-1, -2}: K = [2 3]
  const Eigen::MatrixXd K = dobc::design::place(A, B, Eigen::Vector2d(-1.0, -2.0));
  err = std::max(err, (K - Eigen::RowVector2d(2.0, 3.0)).cwiseAbs().maxCoeff());
  // LQR, Q = I, R = 1: K = [1 sqrt(3)]
  const auto lq = dobc::design::lqr(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(1.0));
  err = std::max(err, (lq.K - Eigen::RowVector2d(1.0, std::sqrt(3.0))).cwiseAbs().maxCoeff());
  // ZOH, Ts = 0.1: Ad = [1 Ts; 0 1], Bd = [Ts^2/2; Ts]
  const auto ab = dobc::lti::c2d_zoh(A, B, 0.1);
  Eigen::Matrix2d Ad;
  Ad << 1.0, 0.1, 0.0, 1.0;
  err = std::max(err, (ab.Ad - Ad).cwiseAbs().maxCoeff());
  err = std::max(err, (ab.Bd - Eigen::Vector2d(0.005, 0.1)).cwiseAbs().maxCoeff());
  // A - B K Hurwitz with spectral abscissa -1
  const Eigen::Matrix2d Acl = A - B * K;
  dobc::validate::hurwitz(Acl, "K", "A - B K");
  err = std::max(err, std::abs(dobc::validate::spectral_abscissa(Acl) + 1.0));
  // matched disturbance (Bd = Bu): Kd = -1
  const Eigen::MatrixXd Kd = dobc::design::compensation_gain(A, B, C, Eigen::RowVector2d(-K), B);
  err = std::max(err, std::abs(Kd(0, 0) + 1.0));
  std::printf("dobc consumer (%s): design error %.3e\n",
              DOBC_DESIGN_DEFINITIONS ? "header-only" : "dobc::compiled", err);
  return err < 1e-9 ? 0 : 1;
}
