#pragma once
/// @file
/// The sampled linear ESO's design (LinearEso::discretize): one dynamic-size kernel for every
/// plant order (dobc/core/config.hpp; compiled once into dobc::compiled when it is linked).
/// observers/linear_eso.hpp documents the formulas; tests/test_observers_linear_eso.cpp checks
/// them.
#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/ackermann.hpp"
#include "dobc/lti/c2d.hpp"

namespace dobc {
namespace detail {

/// The sampled ESO of an (n1)-chain: A_d, B_d and the current-estimator gain L_c (zero for
/// forward Euler).
struct EsoSampled {
  Eigen::MatrixXd Ad;
  Eigen::VectorXd Bd, Lc;
};

/// Error matrix of the sampled ESO: (I - L_c C) A_d (exact ZOH) or I + T (A - beta C)
/// (forward Euler), for the (n1)-chain A with C = e_1^T.
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd eso_discrete_error_matrix(const Eigen::VectorXd& beta, const EsoSampled& s,
                                          double Ts, bool exact_zoh) {
  const Eigen::Index n1 = beta.size();
  if (exact_zoh) {
    Eigen::MatrixXd M = s.Ad;
    M.noalias() -= s.Lc * s.Ad.row(0);
    return M;
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n1, n1);
  for (Eigen::Index i = 0; i + 1 < n1; ++i) M(i, i + 1) += Ts;
  M.col(0) -= Ts * beta;
  return M;
}
#else
DOBC_KERNEL
Eigen::MatrixXd eso_discrete_error_matrix(const Eigen::VectorXd& beta, const EsoSampled& s,
                                          double Ts, bool exact_zoh);
#endif

/// Designs and validates the sampled ESO (LinearEso::discretize; see observers/linear_eso.hpp):
/// beta the n + 1 continuous gains (A - beta C Hurwitz, checked by the caller), b0 the nominal
/// input gain, omega_o > 0 for bandwidth tuning (the discrete poles all at e^{-omega_o Ts}; 0:
/// the poles e^{p_i Ts} of eig(A - beta C)), Ts > 0 (checked by the caller).
/// @throws dobc::invalid_argument naming "Ts" (the sampled observer not finite, its pole
///         placement failed numerically, or (forward Euler) its error matrix has spectral
///         radius >= 1); nothing is changed by a throw (the caller stores the result only)
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
EsoSampled eso_discretize(const Eigen::VectorXd& beta, double b0, double omega_o, double Ts,
                          bool exact_zoh) {
  const Eigen::Index n1 = beta.size();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1, n1);
  for (Eigen::Index i = 0; i + 1 < n1; ++i) A(i, i + 1) = 1.0;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n1, 1);
  B(n1 - 2, 0) = b0;
  const Eigen::MatrixXd E = lti::detail::zoh_exponential(A, B, Ts);
  EsoSampled s;
  s.Ad = E.topLeftCorner(n1, n1);
  s.Bd = E.topRightCorner(n1, 1);
  s.Lc = Eigen::VectorXd::Zero(n1);
  Eigen::VectorXcd zroots(n1);
  if (exact_zoh) {
    // desired discrete poles e^{p_i Ts} (for bandwidth tuning all at e^{-omega_o Ts})
    if (omega_o > 0.0) {
      zroots.setConstant(std::exp(-omega_o * Ts));
    } else {
      Eigen::MatrixXd Ec = A;
      Ec.col(0) -= beta;
      zroots = (validate::detail::eigenvalues(Ec) * Ts).array().exp();
    }
    // Placement in the time-scaled coordinates x_s = S x, S = diag(1, Ts, .., Ts^n), where
    // S Ad S^-1 has the Ts-independent entries 1/(j-i)! and C S^-1 = C: well conditioned for
    // any Ts. L_p = S^-1 L_s gives eig(Ad - L_p C) = the poles; L_c = Ad^-1 L_p.
    Eigen::MatrixXd As = Eigen::MatrixXd::Zero(n1, n1);
    for (Eigen::Index i = 0; i < n1; ++i) {
      double f = 1.0;
      for (Eigen::Index j = i; j < n1; ++j) {
        if (j > i) f /= static_cast<double>(j - i);
        As(i, j) = f;
      }
    }
    Eigen::RowVectorXd C = Eigen::RowVectorXd::Zero(n1);
    C(0) = 1.0;
    const Eigen::VectorXd Ls = design::ackermann_observer(As, C, zroots);
    Eigen::VectorXd Lp(n1);
    for (Eigen::Index i = 0; i < n1; ++i) Lp(i) = Ls(i) / std::pow(Ts, static_cast<double>(i));
    s.Lc = s.Ad.partialPivLu().solve(Lp);
  }
  if (!validate::all_finite(s.Ad) || !validate::all_finite(s.Bd) || !validate::all_finite(s.Lc)) {
    validate::Message os;
    os << "the sampled ESO is not finite at Ts = " << Ts;
    validate::fail("Ts", os.str());
  }
  const Eigen::MatrixXd M = eso_discrete_error_matrix(beta, s, Ts, exact_zoh);
  if (exact_zoh) {
    // the poles e^{p_i Ts} are inside the unit circle by construction; check that they were
    // placed (an eigenvalue solver is too inaccurate for poles clustered near 1): the mismatch
    // between det(zI - M_s) of the realised scaled error matrix and prod (z - r_i) at three
    // points, relative to the size of the terms of that product, prod (|z| + |r_i|) (>= the
    // product itself). Relative to the product alone the check failed where a point lies near
    // the clustered roots: z = 0.5 and omega_o Ts = 0.691 (roots 0.501, product -1.2e-9) gave
    // "2.04e-8" for an absolute mismatch of 2.5e-17 (omega_o = 691 at Ts = 1 ms).
    Eigen::MatrixXd Ms = M;
    for (Eigen::Index i = 0; i < n1; ++i)
      for (Eigen::Index j = 0; j < n1; ++j)
        Ms(i, j) *= std::pow(Ts, static_cast<double>(i) - static_cast<double>(j));
    double worst = 0.0;
    for (double z : {-1.0, 0.5, 2.0}) {
      std::complex<double> ref(1.0, 0.0);
      double scale = 1.0;
      for (Eigen::Index i = 0; i < n1; ++i) {
        ref *= (z - zroots(i));
        scale *= std::abs(z) + std::abs(zroots(i));
      }
      const double got = (z * Eigen::MatrixXd::Identity(n1, n1) - Ms).partialPivLu().determinant();
      const double e = std::abs(got - ref.real()) / std::max(1e-300, scale);
      if (!(e <= worst)) worst = e;  // a NaN is kept (std::max would drop it)
    }
    if (!(worst < 1e-8)) {
      validate::Message os;
      os << "pole placement of the sampled ESO failed numerically (relative error " << worst
         << " at Ts = " << Ts << ")";
      validate::fail("Ts", os.str());
    }
    return s;
  }
  // Forward Euler: the eigenvalues of M = I + Ts (A - beta C) are 1 + Ts p_i. For bandwidth
  // tuning they are all 1 - omega_o Ts (an (n+1)-fold, defective eigenvalue), so the radius is
  // |1 - omega_o Ts| exactly. Otherwise the eigenvalues of the time-scaled M_s = S M S^-1,
  // S = diag(1, Ts, .., Ts^n), whose entries are the O(1) numbers Ts^(i+1) beta_(i+1) and 1:
  // an eigenvalue solver on M itself (entries up to Ts beta_{n+1} = (omega_o Ts)^{n+1}/Ts^n)
  // perturbs a clustered eigenvalue by (eps ||M||)^(1/(n+1)) -- 1.2e-3 at omega_o Ts = 1.999,
  // Ts = 1 ms, n = 2, where it reported a radius of 1.00116 for the true 0.999.
  double rho = 0.0;
  if (omega_o > 0.0) {
    rho = std::abs(1.0 - omega_o * Ts);
  } else {
    Eigen::MatrixXd Ms = M;
    for (Eigen::Index i = 0; i < n1; ++i)
      for (Eigen::Index j = 0; j < n1; ++j)
        Ms(i, j) *= std::pow(Ts, static_cast<double>(i) - static_cast<double>(j));
    rho = validate::detail::eigenvalues(Ms).cwiseAbs().maxCoeff();
  }
  if (!(rho < 1.0)) {
    validate::Message os;
    os << "the sampled ESO diverges: spectral radius of its error matrix = " << rho
       << " >= 1 at Ts = " << Ts;
    if (omega_o > 0.0) os << " (omega_o*Ts = " << omega_o * Ts << ")";
    os << "; forward Euler needs omega_o*Ts < 2 -- use EsoDiscretization::exact_zoh";
    validate::fail("Ts", os.str());
  }
  return s;
}
#else
DOBC_KERNEL
EsoSampled eso_discretize(const Eigen::VectorXd& beta, double b0, double omega_o, double Ts,
                          bool exact_zoh);
#endif

}  // namespace detail
}  // namespace dobc
