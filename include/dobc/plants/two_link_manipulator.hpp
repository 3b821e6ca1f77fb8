#pragma once
/// @file
/// Two-link planar robotic manipulator of Chapter 5 (book l.1560-1650; Chen, Ballance,
/// Gawthrop, O'Reilly, IEEE TIE 47(4), 2000; Chen, IEEE/ASME TMech 9(4), 2004), moving in a
/// vertical plane, with a disturbance torque d acting on link 2:
/// @f[ J(\theta)\,\ddot\theta + G(\theta, \dot\theta) = u + c_2\, d,\qquad
///     c_2 = \begin{bmatrix} 0 \\ 1 \end{bmatrix} @f]
/// (FOUND: the structure and c2, l.1585–1589). The book's inertia matrix and its parameters are
/// lost in the extraction; the model here is the standard arm with point masses m1, m2 at the
/// link ends (lengths l1, l2), angles measured from the horizontal (θ2 relative to link 1):
/// @f[ J(\theta) = \begin{bmatrix}
///       (m_1+m_2) l_1^2 + m_2 l_2^2 + 2 m_2 l_1 l_2 \cos\theta_2 & m_2 l_2^2 + m_2 l_1 l_2 \cos\theta_2 \\ \,
///       m_2 l_2^2 + m_2 l_1 l_2 \cos\theta_2 & m_2 l_2^2 \end{bmatrix} @f]
/// @f[ G(\theta, \dot\theta) = \begin{bmatrix}
///       -m_2 l_1 l_2 \sin\theta_2\,(2\dot\theta_1\dot\theta_2 + \dot\theta_2^2)
///         + (m_1+m_2) g l_1 \cos\theta_1 + m_2 g l_2 \cos(\theta_1+\theta_2) \\ \,
///       m_2 l_1 l_2 \sin\theta_2\,\dot\theta_1^2 + m_2 g l_2 \cos(\theta_1+\theta_2)
///     \end{bmatrix} @f]
/// (Coriolis/centrifugal plus gravity, the gradient of the potential
/// V = (m1+m2) g l1 sin θ1 + m2 g l2 sin(θ1+θ2)). PROPOSED values (docs/parameters.md,
/// Chapter 5): m1 = 10 kg, m2 = 2 kg, l1 = l2 = 1 m, g = 9.81 m/s^2.
///
/// State x = [θ1, θ2, θ̇1, θ̇2]^T, input u = joint torques [N m], disturbance d = the torque on
/// link 2 [N m], output y = x (the full state is measured, as the NDO needs). In the form (5.1)
/// of the book, ẋ = f(x) + g1(x) u + g2(x) d with
/// @f[ f = \begin{bmatrix}\dot\theta\\ -J^{-1}G\end{bmatrix},\quad
///     g_1 = \begin{bmatrix}0\\ J^{-1}\end{bmatrix},\quad
///     g_2 = \begin{bmatrix}0\\ J^{-1}c_2\end{bmatrix} . @f]
/// tests/test_ch05.cpp checks the model against energy conservation of the unforced arm
/// (E = ½ θ̇ᵀ J θ̇ + V constant with u = 0, d = 0). Documentation:
/// docs/plants/two_link_manipulator.md.
#include <cmath>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// Arm parameters (all PROPOSED: the book's values are lost; docs/parameters.md, Chapter 5).
struct TwoLinkParams {
  double m1 = 10.0;  ///< point mass at the end of link 1 [kg] (PROPOSED)
  double m2 = 2.0;   ///< point mass at the end of link 2 [kg] (PROPOSED)
  double l1 = 1.0;   ///< length of link 1 [m] (PROPOSED)
  double l2 = 1.0;   ///< length of link 2 [m] (PROPOSED)
  double g = 9.81;   ///< gravity [m/s^2] (PROPOSED; 0 for an arm in a horizontal plane)
};

/// Checks the parameters.
/// @param p the parameters
/// @throws dobc::invalid_argument naming "m1", "m2", "l1", "l2" (not finite and > 0) or "g"
///         (not finite and >= 0)
inline void validate_params(const TwoLinkParams& p) {
  validate::positive(p.m1, "m1");
  validate::positive(p.m2, "m2");
  validate::positive(p.l1, "l1");
  validate::positive(p.l2, "l2");
  validate::nonnegative(p.g, "g");
}

/// The two-link manipulator (file documentation).
class TwoLinkManipulator {
 public:
  static constexpr int nx = 4, nu = 2, nd = 1, ny = 4;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;
  using Vec2 = Eigen::Vector2d;
  using Mat2 = Eigen::Matrix2d;

  /// @param p the parameters (PROPOSED defaults)
  /// @throws dobc::invalid_argument naming the first bad parameter (validate_params)
  explicit TwoLinkManipulator(const TwoLinkParams& p = TwoLinkParams()) : p_(p) {
    validate_params(p_);
  }
  /// @return the parameters; never throws
  const TwoLinkParams& params() const { return p_; }

  /// Inertia matrix J(θ) (depends on θ2 only).
  /// @param theta2 the relative angle of link 2 [rad]
  /// @return J; never throws
  Mat2 inertia(double theta2) const noexcept {
    const double a = (p_.m1 + p_.m2) * p_.l1 * p_.l1 + p_.m2 * p_.l2 * p_.l2;
    const double b = p_.m2 * p_.l1 * p_.l2;
    const double c = p_.m2 * p_.l2 * p_.l2;
    const double c2 = std::cos(theta2);
    Mat2 J;
    J << a + 2.0 * b * c2, c + b * c2, c + b * c2, c;
    return J;
  }
  /// The link-2 row of J(θ), c2ᵀ J(θ) = [m2 l2² + m2 l1 l2 cos θ2, m2 l2²].
  /// Generic in the scalar (for automatic differentiation).
  /// @param theta2 the relative angle of link 2 [rad]
  /// @return the row as (J21, J22); never throws
  template <class S>
  Eigen::Matrix<S, 2, 1> inertia_row2(const S& theta2) const {
    using std::cos;
    const double c = p_.m2 * p_.l2 * p_.l2;
    const double b = p_.m2 * p_.l1 * p_.l2;
    Eigen::Matrix<S, 2, 1> r;
    r(0) = c + b * cos(theta2);
    r(1) = S(c);
    return r;
  }
  /// Coriolis/centrifugal and gravity torques G(θ, θ̇).
  /// @param x the state [θ1, θ2, θ̇1, θ̇2]
  /// @return G; never throws
  Vec2 bias(const State& x) const noexcept {
    const double h = p_.m2 * p_.l1 * p_.l2 * std::sin(x(1));
    const double g12 = p_.m2 * p_.g * p_.l2 * std::cos(x(0) + x(1));
    const double w1 = x(2), w2 = x(3);
    return Vec2(-h * (2.0 * w1 * w2 + w2 * w2) + (p_.m1 + p_.m2) * p_.g * p_.l1 * std::cos(x(0)) + g12,
                h * w1 * w1 + g12);
  }
  /// Potential energy V(θ) = (m1+m2) g l1 sin θ1 + m2 g l2 sin(θ1+θ2).
  /// @param x the state
  /// @return V [J]; never throws
  double potential_energy(const State& x) const noexcept {
    return (p_.m1 + p_.m2) * p_.g * p_.l1 * std::sin(x(0)) +
           p_.m2 * p_.g * p_.l2 * std::sin(x(0) + x(1));
  }
  /// Total energy ½ θ̇ᵀ J(θ) θ̇ + V(θ) (conserved with u = 0, d = 0).
  /// @param x the state
  /// @return E [J]; never throws
  double energy(const State& x) const noexcept {
    const Vec2 w = x.tail<2>();
    return 0.5 * w.dot(inertia(x(1)) * w) + potential_energy(x);
  }

  /// f(x) = [θ̇; −J⁻¹ G] of the form (5.1).
  /// @param x the state
  /// @return f(x); never throws
  State f(const State& x) const noexcept {
    State r;
    r.head<2>() = x.tail<2>();
    r.tail<2>() = -inertia(x(1)).inverse() * bias(x);
    return r;
  }
  /// g1(x) = [0; J⁻¹] (4 x 2).
  /// @param x the state
  /// @return g1(x); never throws
  Eigen::Matrix<double, 4, 2> g1(const State& x) const noexcept {
    Eigen::Matrix<double, 4, 2> r;
    r.topRows<2>().setZero();
    r.bottomRows<2>() = inertia(x(1)).inverse();
    return r;
  }
  /// g2(x) = [0; J⁻¹ c2] (4 x 1).
  /// @param x the state
  /// @return g2(x); never throws
  State g2(const State& x) const noexcept {
    State r;
    r.head<2>().setZero();
    r.tail<2>() = inertia(x(1)).inverse().col(1);
    return r;
  }

  /// ẋ = [θ̇; J⁻¹(u + c2 d − G)]; the time (unnamed) is not used.
  /// @param x the state
  /// @param u the joint torques
  /// @param d the disturbance torque on link 2
  /// @return dx/dt; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const noexcept {
    Vec2 tau = u - bias(x);
    tau(1) += d(0);
    State r;
    r.head<2>() = x.tail<2>();
    r.tail<2>() = inertia(x(1)).inverse() * tau;
    return r;
  }
  /// The time, the input and the disturbance (unnamed) are not used.
  /// @param x the state
  /// @return y = x; never throws
  Output output(double, const State& x, const Input&, const Disturbance&) const noexcept {
    return x;
  }

 private:
  TwoLinkParams p_;
};

}  // namespace plants
}  // namespace dobc
