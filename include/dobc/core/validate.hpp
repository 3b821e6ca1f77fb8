#pragma once
/// @file
/// The one validation helper of dobc: every constructor checks its parameters with these
/// functions, so that every message has the form "dobc: <parameter>: <what is wrong>".
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/error.hpp"

namespace dobc {
namespace validate {

/// Throws dobc::invalid_argument("dobc: <param>: <message>").
[[noreturn]] inline void fail(const std::string& param, const std::string& message) {
  throw ::dobc::invalid_argument("dobc: " + param + ": " + message);
}

/// Throws unless `condition` holds.
inline void require(bool condition, const std::string& param, const std::string& message) {
  if (!condition) fail(param, message);
}

/// True if every coefficient of a scalar or an Eigen object is finite.
inline bool all_finite(double v) { return std::isfinite(v); }
template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(static_cast<double>(m(i, j)))) return false;
  return true;
}

/// Throws unless every entry of `v` is finite.
template <class T>
void finite(const T& v, const std::string& param) {
  if (!all_finite(v)) fail(param, "must be finite (contains NaN or Inf)");
}

/// Throws unless v > 0 and finite.
inline void positive(double v, const std::string& param) {
  if (!(std::isfinite(v) && v > 0.0)) {
    std::ostringstream os;
    os << "must be finite and > 0 (got " << v << ")";
    fail(param, os.str());
  }
}

/// Throws unless v >= 0 and finite.
inline void nonnegative(double v, const std::string& param) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    std::ostringstream os;
    os << "must be finite and >= 0 (got " << v << ")";
    fail(param, os.str());
  }
}

/// Throws unless `m` has the given number of rows and columns (run-time sizes).
template <class Derived>
void shape(const Eigen::EigenBase<Derived>& m, Eigen::Index rows, Eigen::Index cols,
           const std::string& param) {
  if (m.rows() != rows || m.cols() != cols) {
    std::ostringstream os;
    os << "must be " << rows << "x" << cols << " (got " << m.rows() << "x" << m.cols() << ")";
    fail(param, os.str());
  }
}

/// Throws unless the square matrix is square.
template <class Derived>
void square(const Eigen::EigenBase<Derived>& m, const std::string& param) {
  if (m.rows() != m.cols()) {
    std::ostringstream os;
    os << "must be square (got " << m.rows() << "x" << m.cols() << ")";
    fail(param, os.str());
  }
}

/// Largest real part of the eigenvalues of a square matrix (the spectral abscissa).
template <class Derived>
double spectral_abscissa(const Eigen::MatrixBase<Derived>& a) {
  using M = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;
  if (a.rows() == 0) return -std::numeric_limits<double>::infinity();
  Eigen::EigenSolver<M> es(M(a.template cast<double>()), false);
  return es.eigenvalues().real().maxCoeff();
}

/// Throws unless the square matrix `a` is Hurwitz (all eigenvalues in Re < -margin).
/// `what` describes the matrix, e.g. "-L*Bd (error dynamics of the observer)".
template <class Derived>
void hurwitz(const Eigen::MatrixBase<Derived>& a, const std::string& param,
             const std::string& what, double margin = 0.0) {
  square(a, param);
  finite(a, param);
  const double sa = spectral_abscissa(a);
  if (!(sa < -margin)) {
    std::ostringstream os;
    os << what << " is not Hurwitz (largest real part of its eigenvalues = " << sa << ")";
    fail(param, os.str());
  }
}

}  // namespace validate
}  // namespace dobc
