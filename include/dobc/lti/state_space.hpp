#pragma once
/// @file
/// Continuous- (or discrete-) time linear time-invariant systems in state-space form
/// @f[ \dot x = A x + B u, \qquad y = C x + D u @f]
/// (for a discrete-time model, from c2d_zoh() or c2d_tustin(), read
/// @f$ x_{k+1} = A x_k + B u_k,\; y_k = C x_k + D u_k @f$).
///
/// Sizes are template parameters (`Eigen::Dynamic` allowed, e.g. `StateSpaceXd`). The validating
/// constructor checks that the sizes are consistent and every coefficient is finite; the
/// message names the offending matrix ("dobc: B: must be 3x1 (got 2x1)").
/// tests/test_lti_state_space.cpp verifies every formula of this header.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <limits>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace lti {

namespace detail {
/// The DC gain D - C A^-1 B (continuous) or D + C (I - A)^-1 B (discrete) of a model with
/// nx >= 1, in dynamic size (StateSpace::dc_gain's kernel; dobc/core/config.hpp). Throws naming
/// "A" when A (or I - A) is singular.
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
Eigen::MatrixXd dc_gain_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& C, const Eigen::MatrixXd& D, bool discrete) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd M = discrete ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - A) : A;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  // an exactly zero pivot is singular whatever the estimate says (the dynamic-size estimate of
  // rcond is not 0 for diag(0.5, 0): tests/test_lti_state_space.cpp)
  const bool zero_pivot = (lu.matrixLU().diagonal().array() == 0.0).any();
  validate::require(!zero_pivot && lu.rcond() > 16.0 * Eigen::NumTraits<double>::epsilon(), "A",
                    discrete ? "has an eigenvalue at z = 1: the discrete DC gain is not finite"
                             : "is singular (pole at s = 0): the DC gain is not finite");
  Eigen::MatrixXd g = D;
  if (discrete)
    g.noalias() += C * lu.solve(B);
  else
    g.noalias() -= C * lu.solve(B);
  return g;
}
#else
DOBC_KERNEL
Eigen::MatrixXd dc_gain_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& C, const Eigen::MatrixXd& D, bool discrete);
#endif
}  // namespace detail

/// The quadruple (A, B, C, D) of an LTI system with `Nx` states, `Nu` inputs and `Ny` outputs.
/// Members are public (a plain value type); construct through the validating constructor (or
/// call validate() after editing the members by hand).
template <int Nx, int Nu, int Ny>
struct StateSpace {
  static_assert(Nx == Eigen::Dynamic || Nx >= 0, "dobc::lti::StateSpace: Nx must be >= 0 or Dynamic");
  static_assert(Nu == Eigen::Dynamic || Nu >= 1, "dobc::lti::StateSpace: Nu must be >= 1 or Dynamic");
  static_assert(Ny == Eigen::Dynamic || Ny >= 1, "dobc::lti::StateSpace: Ny must be >= 1 or Dynamic");

  static constexpr int nx_at_compile_time = Nx;
  static constexpr int nu_at_compile_time = Nu;
  static constexpr int ny_at_compile_time = Ny;

  using MatrixA = Eigen::Matrix<double, Nx, Nx>;
  using MatrixB = Eigen::Matrix<double, Nx, Nu>;
  using MatrixC = Eigen::Matrix<double, Ny, Nx>;
  using MatrixD = Eigen::Matrix<double, Ny, Nu>;

  MatrixA A;
  MatrixB B;
  MatrixC C;
  MatrixD D;

  /// All-zero matrices for fixed sizes; empty (0x0) matrices for dynamic sizes.
  StateSpace() {
    A.setZero();
    B.setZero();
    C.setZero();
    D.setZero();
  }

  /// Validating constructor: A square (nx x nx), B nx x nu, C ny x nx, D ny x nu, all finite.
  /// @param a state matrix A (nx x nx)
  /// @param b input matrix B (nx x nu, nu >= 1)
  /// @param c output matrix C (ny x nx, ny >= 1)
  /// @param d feed-through matrix D (ny x nu)
  /// @throws dobc::invalid_argument naming "A", "B", "C" or "D" (inconsistent size, non-finite)
  StateSpace(const MatrixA& a, const MatrixB& b, const MatrixC& c, const MatrixD& d)
      : A(a), B(b), C(c), D(d) {
    validate();
  }

  /// Converting constructor between fixed and dynamic sizes (validates the run-time sizes).
  /// Two different fixed sizes are rejected at compile time.
  /// @param other the model to convert
  /// @throws dobc::invalid_argument naming "A", "B", "C" or "D" if `other` is invalid or its
  ///         run-time sizes do not fit the fixed sizes of this type
  template <int Mx, int Mu, int My>
  explicit StateSpace(const StateSpace<Mx, Mu, My>& other) {
    // Size mismatches between two fixed sizes are caught here at compile time.
    static_assert(Nx == Eigen::Dynamic || Mx == Eigen::Dynamic || Nx == Mx,
                  "dobc::lti::StateSpace: state dimensions differ");
    static_assert(Nu == Eigen::Dynamic || Mu == Eigen::Dynamic || Nu == Mu,
                  "dobc::lti::StateSpace: input dimensions differ");
    static_assert(Ny == Eigen::Dynamic || My == Eigen::Dynamic || Ny == My,
                  "dobc::lti::StateSpace: output dimensions differ");
    other.validate();
    if (Nx != Eigen::Dynamic) validate::shape(other.A, Nx, Nx, "A");
    if (Nu != Eigen::Dynamic) validate::shape(other.B, other.B.rows(), Nu, "B");
    if (Ny != Eigen::Dynamic) validate::shape(other.C, Ny, other.C.cols(), "C");
    A = other.A;
    B = other.B;
    C = other.C;
    D = other.D;
    validate();
  }

  /// Number of states, inputs and outputs (run-time values).
  Eigen::Index nx() const { return A.rows(); }
  Eigen::Index nu() const { return B.cols(); }
  Eigen::Index ny() const { return C.rows(); }

  /// Checks the sizes and finiteness of the members (what the constructor does).
  /// @throws dobc::invalid_argument naming "A", "B", "C" or "D"
  void validate() const {
    validate::square(A, "A");
    const Eigen::Index n = A.rows();
    validate::shape(B, n, B.cols(), "B");
    validate::require(B.cols() >= 1, "B", "must have at least one column (input)");
    validate::shape(C, C.rows(), n, "C");
    validate::require(C.rows() >= 1, "C", "must have at least one row (output)");
    validate::shape(D, C.rows(), B.cols(), "D");
    validate::finite(A, "A");
    validate::finite(B, "B");
    validate::finite(C, "C");
    validate::finite(D, "D");
  }

  /// Steady-state (DC) gain of the continuous-time system
  /// @f[ G(0) = D - C A^{-1} B . @f]
  /// @return G(0), ny x nu (D when there are no states)
  /// @throws dobc::invalid_argument naming "A" if A is singular (a pole at s = 0: the DC gain
  ///         is infinite or undefined)
  MatrixD dc_gain() const {
    if (nx() == 0) return D;
    return MatrixD(detail::dc_gain_solve(Eigen::MatrixXd(A), Eigen::MatrixXd(B),
                                         Eigen::MatrixXd(C), Eigen::MatrixXd(D), false));
  }

  /// Steady-state gain of the discrete-time system (when (A, B, C, D) is a sampled model)
  /// @f[ G(z{=}1) = D + C (I - A)^{-1} B . @f]
  /// @return G(1), ny x nu (D when there are no states)
  /// @throws dobc::invalid_argument naming "A" if I - A is singular (a pole at z = 1)
  MatrixD dc_gain_discrete() const {
    if (nx() == 0) return D;
    return MatrixD(detail::dc_gain_solve(Eigen::MatrixXd(A), Eigen::MatrixXd(B),
                                         Eigen::MatrixXd(C), Eigen::MatrixXd(D), true));
  }

  /// Eigenvalues of A (the poles, including uncontrollable/unobservable modes).
  /// @return nx complex eigenvalues (empty without states); never throws
  Eigen::VectorXcd poles() const {
    if (nx() == 0) return Eigen::VectorXcd(0);
    return validate::detail::eigenvalues(Eigen::MatrixXd(A));
  }

  /// Continuous-time asymptotic stability: every eigenvalue of A has a real part < 0
  /// (A is Hurwitz). A system with no states is stable. Never throws.
  bool is_stable() const {
    if (nx() == 0) return true;
    return validate::spectral_abscissa(A) < 0.0;
  }

  /// Discrete-time asymptotic stability: every eigenvalue of A has modulus < 1 (A is Schur).
  /// A system with no states is stable. Never throws.
  bool is_stable_discrete() const {
    if (nx() == 0) return true;
    return poles().cwiseAbs().maxCoeff() < 1.0;
  }
};

/// A state-space model whose sizes are all chosen at run time.
using StateSpaceXd = StateSpace<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

/// Factory that deduces the sizes from the matrices (fixed or dynamic) and validates.
/// @param a state matrix A (nx x nx)
/// @param b input matrix B (nx x nu)
/// @param c output matrix C (ny x nx)
/// @param d feed-through matrix D (ny x nu)
/// @return the validated model, sizes taken from the argument types
/// @throws dobc::invalid_argument naming "A", "B", "C" or "D" (inconsistent size, non-finite)
template <class DA, class DB, class DC, class DD>
StateSpace<DA::RowsAtCompileTime, DB::ColsAtCompileTime, DC::RowsAtCompileTime> make_state_space(
    const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b, const Eigen::MatrixBase<DC>& c,
    const Eigen::MatrixBase<DD>& d) {
  using SS = StateSpace<DA::RowsAtCompileTime, DB::ColsAtCompileTime, DC::RowsAtCompileTime>;
  // Check run-time shapes before the conversion to the member types (a fixed-size member
  // cannot hold a mismatching dynamic argument).
  validate::square(a, "A");
  validate::shape(b, a.rows(), b.cols(), "B");
  validate::shape(c, c.rows(), a.rows(), "C");
  validate::shape(d, c.rows(), b.cols(), "D");
  return SS(typename SS::MatrixA(a), typename SS::MatrixB(b), typename SS::MatrixC(c),
            typename SS::MatrixD(d));
}

}  // namespace lti
}  // namespace dobc
