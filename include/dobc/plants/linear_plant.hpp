#pragma once
/// @file
/// A linear time-invariant plant with disturbance inputs, in the plant concept:
/// @f[ \dot x = A x + B_u u + B_d d, \qquad y = C x + D_u u + D_d d @f]
/// (the linear models of Chapters 2, 6, 12 and 15; D_u ≠ 0 is output feedthrough). Sizes
/// fixed or Eigen::Dynamic.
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

  /// @throws dobc::invalid_argument naming "A", "Bu", "Bd", "C", "Du" or "Dd" (shape, finite).
  LinearPlant(const Eigen::Matrix<double, Nx, Nx>& A, const Eigen::Matrix<double, Nx, Nu>& Bu,
              const Eigen::Matrix<double, Nx, Nd>& Bd, const Eigen::Matrix<double, Ny, Nx>& C)
      : LinearPlant(A, Bu, Bd, C, Eigen::Matrix<double, Ny, Nu>::Zero(C.rows(), Bu.cols()),
                    Eigen::Matrix<double, Ny, Nd>::Zero(C.rows(), Bd.cols())) {}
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

  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    State dx = A_ * x;
    dx.noalias() += Bu_ * u;
    dx.noalias() += Bd_ * d;
    return dx;
  }
  Output output(double, const State& x, const Input& u, const Disturbance& d) const {
    Output y = C_ * x;
    y.noalias() += Du_ * u;
    y.noalias() += Dd_ * d;
    return y;
  }
  Eigen::Index nu_runtime() const { return Bu_.cols(); }

  const Eigen::Matrix<double, Nx, Nx>& A() const { return A_; }
  const Eigen::Matrix<double, Nx, Nu>& Bu() const { return Bu_; }
  const Eigen::Matrix<double, Nx, Nd>& Bd() const { return Bd_; }
  const Eigen::Matrix<double, Ny, Nx>& C() const { return C_; }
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
