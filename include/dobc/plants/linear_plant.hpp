#pragma once
/// @file
/// A linear time-invariant plant with disturbance inputs, in the plant concept:
/// @f[ \dot x = A x + B_u u + B_d d, \qquad y = C x + D_u u + D_d d @f]
/// (the linear models of Chapters 2, 6, 12 and 15; D_u ≠ 0 is output feedthrough). Sizes
/// fixed or Eigen::Dynamic. Besides the concept's by-value derivative() and output() it has
/// the in-place forms derivative(t, x, u, d, dx) and output(t, x, u, d, y), which the simulator
/// uses with run-time sizes (no allocation per step).
#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

template <int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic, int Nd = Eigen::Dynamic,
          int Ny = Eigen::Dynamic>
class LinearPlant {
 public:
  static constexpr int nx = Nx, nu = Nu, nd = Nd, ny = Ny;
  using State = Eigen::Matrix<double, Nx, 1>;
  using Input = Eigen::Matrix<double, Nu, 1>;
  using Disturbance = Eigen::Matrix<double, Nd, 1>;
  using Output = Eigen::Matrix<double, Ny, 1>;

  /// With Du = 0 and Dd = 0.
  /// @param A  n_x x n_x
  /// @param Bu n_x x n_u
  /// @param Bd n_x x n_d
  /// @param C  n_y x n_x
  /// @throws dobc::invalid_argument naming "A", "Bu", "Bd" or "C" (shape, finite; the zero Du
  ///         and Dd built here always pass).
  LinearPlant(const Eigen::Matrix<double, Nx, Nx>& A, const Eigen::Matrix<double, Nx, Nu>& Bu,
              const Eigen::Matrix<double, Nx, Nd>& Bd, const Eigen::Matrix<double, Ny, Nx>& C)
      : LinearPlant(A, Bu, Bd, C, Eigen::Matrix<double, Ny, Nu>::Zero(C.rows(), Bu.cols()),
                    Eigen::Matrix<double, Ny, Nd>::Zero(C.rows(), Bd.cols())) {}
  /// @param A  n_x x n_x
  /// @param Bu n_x x n_u
  /// @param Bd n_x x n_d
  /// @param C  n_y x n_x
  /// @param Du n_y x n_u
  /// @param Dd n_y x n_d
  /// @throws dobc::invalid_argument naming "A" (not square), "Bu" or "Bd" (not n_x rows), "C"
  ///         (not n_x columns), "Du" or "Dd" (not n_y x n_u, n_y x n_d); once the shapes pass,
  ///         the first of "A", "Bu", "Bd", "C", "Du", "Dd" that is not finite
  LinearPlant(const Eigen::Matrix<double, Nx, Nx>& A, const Eigen::Matrix<double, Nx, Nu>& Bu,
              const Eigen::Matrix<double, Nx, Nd>& Bd, const Eigen::Matrix<double, Ny, Nx>& C,
              const Eigen::Matrix<double, Ny, Nu>& Du, const Eigen::Matrix<double, Ny, Nd>& Dd)
      : A_(A), Bu_(Bu), Bd_(Bd), C_(C), Du_(Du), Dd_(Dd) {
    validate::square(A, "A");
    const Eigen::Index n = A.rows();
    validate::shape(Bu, n, Bu.cols(), "Bu");
    validate::shape(Bd, n, Bd.cols(), "Bd");
    validate::shape(C, C.rows(), n, "C");
    validate::shape(Du, C.rows(), Bu.cols(), "Du");
    validate::shape(Dd, C.rows(), Bd.cols(), "Dd");
    validate::finite(A, "A");
    validate::finite(Bu, "Bu");
    validate::finite(Bd, "Bd");
    validate::finite(C, "C");
    validate::finite(Du, "Du");
    validate::finite(Dd, "Dd");
  }

  /// dx/dt = A x + Bu u + Bd d; the time (unnamed) is not used; sizes are not checked.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @return dx/dt; never throws (beyond std::bad_alloc for dynamic sizes)
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    State dx = A_ * x;
    dx.noalias() += Bu_ * u;
    dx.noalias() += Bd_ * d;
    return dx;
  }
  /// y = C x + Du u + Dd d; the time (unnamed) is not used; sizes are not checked.
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @return y; never throws (beyond std::bad_alloc for dynamic sizes)
  Output output(double, const State& x, const Input& u, const Disturbance& d) const {
    Output y = C_ * x;
    y.noalias() += Du_ * u;
    y.noalias() += Dd_ * d;
    return y;
  }
  /// In-place dx/dt = A x + Bu u + Bd d (the same operations as derivative(t, x, u, d); what
  /// the simulator calls with run-time sizes: no allocation).
  /// @param x  the state
  /// @param u  the input
  /// @param d  the disturbance
  /// @param dx receives dx/dt (n_x entries; resized only if it has another size); throws
  ///           only std::bad_alloc, and only when dx must be resized
  void derivative(double, const State& x, const Input& u, const Disturbance& d,
                  State& dx) const {
    dx.noalias() = A_ * x;
    dx.noalias() += Bu_ * u;
    dx.noalias() += Bd_ * d;
  }
  /// In-place y = C x + Du u + Dd d (the same operations as output(t, x, u, d); no
  /// allocation with run-time sizes).
  /// @param x the state
  /// @param u the input
  /// @param d the disturbance
  /// @param y receives y (n_y entries; resized only if it has another size); throws only
  ///          std::bad_alloc, and only when y must be resized
  void output(double, const State& x, const Input& u, const Disturbance& d, Output& y) const {
    y.noalias() = C_ * x;
    y.noalias() += Du_ * u;
    y.noalias() += Dd_ * d;
  }
  /// @return the number of inputs n_u (run time); never throws
  Eigen::Index nu_runtime() const { return Bu_.cols(); }

  /// @return A; never throws
  const Eigen::Matrix<double, Nx, Nx>& A() const { return A_; }
  /// @return Bu; never throws
  const Eigen::Matrix<double, Nx, Nu>& Bu() const { return Bu_; }
  /// @return Bd; never throws
  const Eigen::Matrix<double, Nx, Nd>& Bd() const { return Bd_; }
  /// @return C; never throws
  const Eigen::Matrix<double, Ny, Nx>& C() const { return C_; }
  /// @return Du; never throws
  const Eigen::Matrix<double, Ny, Nu>& Du() const { return Du_; }

 private:
  Eigen::Matrix<double, Nx, Nx> A_;
  Eigen::Matrix<double, Nx, Nu> Bu_;
  Eigen::Matrix<double, Nx, Nd> Bd_;
  Eigen::Matrix<double, Ny, Nx> C_;
  Eigen::Matrix<double, Ny, Nu> Du_;
  Eigen::Matrix<double, Ny, Nd> Dd_;
};

}  // namespace plants
}  // namespace dobc
