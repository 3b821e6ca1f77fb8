#pragma once
/// @file
/// The one validation helper of dobc: every constructor checks its parameters with these
/// functions, so that every message has the form "dobc: <parameter>: <what is wrong>".
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/core/config.hpp"
#include "dobc/core/error.hpp"
#include "dobc/core/format.hpp"

namespace dobc {
namespace validate {

/// Throws dobc::invalid_argument("dobc: <param>: <message>"); without exceptions
/// (DOBC_HAS_EXCEPTIONS == 0) hands that message to the error handler of core/error.hpp
/// (dobc::set_error_handler; default: the message to stderr, then std::abort), which does not
/// return.
/// The parameter and the message are string views (a literal, a std::string or a
/// Message::str()): nothing is built unless a check fails.
/// @param param   name of the offending parameter, as the user knows it (e.g. "Ts", "L")
/// @param message what is wrong with it
/// @throws dobc::invalid_argument always (with exceptions)
[[noreturn]] inline void fail(std::string_view param, std::string_view message) {
  std::string text;
  text.reserve(8 + param.size() + message.size());
  text.append("dobc: ").append(param.data(), param.size()).append(": ");
  text.append(message.data(), message.size());
  ::dobc::detail::raise_error(text);
}

/// Throws unless `condition` holds.
/// @param condition the requirement on the parameter
/// @param param     name of the parameter, used in the message
/// @param message   what is wrong when `condition` is false
/// @throws dobc::invalid_argument ("dobc: <param>: <message>") if `condition` is false
inline void require(bool condition, std::string_view param, std::string_view message) {
  if (!condition) fail(param, message);
}

/// True if a scalar is finite, tested in its own type (a float in float: no conversion to
/// double on a single-precision FPU); an integer is always finite.
/// @param v a scalar (float, double, long double, an integer)
/// @return false if `v` is NaN or +-Inf; never throws
template <class S, std::enable_if_t<std::is_arithmetic_v<S>, int> = 0>
bool all_finite(S v) noexcept {
  if constexpr (std::is_floating_point_v<S>) return std::isfinite(v);
  else return true;
}
/// True if every coefficient of the dense Eigen object `m` is finite, tested in its scalar
/// type (`Derived::Scalar`: float, double or long double; an integer matrix is finite).
/// @param m any dense Eigen expression
/// @return false if any entry is NaN or +-Inf; never throws
template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  using S = typename Derived::Scalar;
  // a floating-point scalar in its own type; an integer is finite; any other scalar type (one
  // that converts to double) through double, as before
  using T = std::conditional_t<std::is_floating_point_v<S>, S, double>;
  if constexpr (std::is_integral_v<S>) {
    return true;
  } else {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        if (!std::isfinite(static_cast<T>(m(i, j)))) return false;
    return true;
  }
}

/// Throws unless every entry of `v` is finite (tested in its own scalar type, see all_finite).
/// @param v     a scalar or a dense Eigen object
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` if an entry is NaN or Inf
template <class T>
void finite(const T& v, std::string_view param) {
  if (!all_finite(v)) fail(param, "must be finite (contains NaN or Inf)");
}

/// Throws unless v > 0 and finite (tested in v's own type).
/// @param v     the value (float, double, long double, an integer)
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` (with the value) if v <= 0, NaN or Inf
template <class S, std::enable_if_t<std::is_arithmetic_v<S>, int> = 0>
void positive(S v, std::string_view param) {
  if (!(all_finite(v) && v > S(0))) {
    Message os;
    os << "must be finite and > 0 (got " << v << ")";
    fail(param, os.str());
  }
}

/// Throws unless v >= 0 and finite (tested in v's own type).
/// @param v     the value (float, double, long double, an integer)
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` (with the value) if v < 0, NaN or Inf
template <class S, std::enable_if_t<std::is_arithmetic_v<S>, int> = 0>
void nonnegative(S v, std::string_view param) {
  if (!(all_finite(v) && v >= S(0))) {
    Message os;
    os << "must be finite and >= 0 (got " << v << ")";
    fail(param, os.str());
  }
}

/// Throws unless the double design value v keeps its meaning in the run-time scalar S, in which
/// a component stores it (cast once at construction): finite in S (a finite double beyond the
/// range of S becomes Inf) and nonzero in S when it is nonzero (one below the smallest subnormal
/// of S becomes 0). Nothing to check for S = double.
/// @tparam S the run-time scalar (float, double, long double)
/// @param v     the value in double (already checked for what the component needs of it)
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` (with the value) if S cannot hold v
template <class S>
void representable(double v, std::string_view param) {
  if constexpr (!std::is_same_v<S, double> && std::is_floating_point_v<S>) {
    const S s = static_cast<S>(v);
    const bool overflows = std::isfinite(v) && !all_finite(s);
    if (overflows || (v != 0.0 && s == S(0))) {
      Message os;
      os << "is " << v << ", which the run-time scalar ("
         << (std::is_same_v<S, float> ? "float" : "long double") << ") cannot hold: it "
         << (overflows ? "overflows to Inf" : "underflows to 0");
      fail(param, os.str());
    }
  }
}

/// Throws unless `m` has the given number of rows and columns (run-time sizes).
/// @param m     the matrix or vector
/// @param rows  required number of rows
/// @param cols  required number of columns
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` with both sizes if they differ
template <class Derived>
void shape(const Eigen::EigenBase<Derived>& m, Eigen::Index rows, Eigen::Index cols,
           std::string_view param) {
  if (m.rows() != rows || m.cols() != cols) {
    Message os;
    os << "must be " << rows << "x" << cols << " (got " << m.rows() << "x" << m.cols() << ")";
    fail(param, os.str());
  }
}

/// Throws unless the matrix is square.
/// @param m     the matrix
/// @param param name of the parameter, used in the message
/// @throws dobc::invalid_argument naming `param` if rows != cols
template <class Derived>
void square(const Eigen::EigenBase<Derived>& m, std::string_view param) {
  if (m.rows() != m.cols()) {
    Message os;
    os << "must be square (got " << m.rows() << "x" << m.cols() << ")";
    fail(param, os.str());
  }
}

/// Largest real part of the eigenvalues of a square matrix (the spectral abscissa).
/// @param a a square matrix (not checked: call `square()` first); 0x0 gives -infinity
/// @return max Re(eig a)
template <class Derived>
double spectral_abscissa(const Eigen::MatrixBase<Derived>& a);

namespace detail {
/// The eigenvalues of a square double matrix (Eigen::EigenSolver without eigenvectors): the
/// one eigenvalue computation of dobc's design-time code, in dynamic size for every size (a
/// kernel of dobc/core/config.hpp: compiled once into dobc::compiled when it is linked).
/// @param a a square matrix, n x n (not checked)
/// @return the n eigenvalues, in EigenSolver's order
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  return es.eigenvalues();
}
#else
DOBC_KERNEL
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a);
#endif

/// Largest real part of the eigenvalues of a square double matrix (spectral_abscissa's kernel).
/// @param a a square matrix (not checked); 0x0 gives -infinity
/// @return max Re(eig a)
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
double spectral_abscissa(const Eigen::MatrixXd& a) {
  if (a.rows() == 0) return -std::numeric_limits<double>::infinity();
  return eigenvalues(a).real().maxCoeff();
}
#else
DOBC_KERNEL
double spectral_abscissa(const Eigen::MatrixXd& a);
#endif
}  // namespace detail

template <class Derived>
double spectral_abscissa(const Eigen::MatrixBase<Derived>& a) {
  return detail::spectral_abscissa(Eigen::MatrixXd(a.template cast<double>()));
}

/// Throws unless the square matrix `a` is Hurwitz (all eigenvalues in Re < -margin).
/// `what` describes the matrix, e.g. "-L*Bd (error dynamics of the observer)".
/// @param a      the matrix
/// @param param  name of the parameter the matrix is computed from, used in the message
/// @param what   description of the matrix, used in the message
/// @param margin required stability margin (all Re(eig a) < -margin), default 0
/// @throws dobc::invalid_argument naming `param` if `a` is not square, not finite or not
///         Hurwitz with the margin (the message gives the spectral abscissa)
template <class Derived>
void hurwitz(const Eigen::MatrixBase<Derived>& a, std::string_view param,
             std::string_view what, double margin = 0.0) {
  square(a, param);
  finite(a, param);
  const double sa = spectral_abscissa(a);
  if (!(sa < -margin)) {
    Message os;
    os << what << " is not Hurwitz (largest real part of its eigenvalues = " << sa << ")";
    fail(param, os.str());
  }
}

}  // namespace validate
}  // namespace dobc
