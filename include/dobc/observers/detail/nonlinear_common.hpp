#pragma once
/// @file
/// Internal helpers shared by the observers: the dt rule and the run-time size checks of the
/// discretised linear observers, and for the nonlinear observers of Chapters 3-4 (ndo.hpp,
/// high_order.hpp, high_gain.hpp, finite_time.hpp) the sampled-data RK4 step with the input
/// held and the measurement interpolated linearly between samples, the signed fractional
/// power, and the left pseudo-inverse F^+ = (F^T F)^{-1} F^T.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/power.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace detail {

/// One RK4 step of z' = rhs(t, z, y(t)) over [t, t+h], with y(t + s) = y0 + (s/h)(y1 - y0)
/// (linear interpolation between the previous sample y0 and the newest sample y1). `rhs` is
/// `State rhs(double t, const State& z, const Meas& y)`. Fixed sizes: allocates nothing.
template <class State, class Meas, class Rhs>
void rk4_interpolated(const Rhs& rhs, double t, double h, const Meas& y0, const Meas& y1,
                      State& z) {
  const double h2 = 0.5 * h;
  const Meas ym = 0.5 * (y0 + y1);
  const State k1 = rhs(t, z, y0);
  const State k2 = rhs(t + h2, State(z + h2 * k1), ym);
  const State k3 = rhs(t + h2, State(z + h2 * k2), ym);
  const State k4 = rhs(t + h, State(z + h * k3), y1);
  z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// The sampled step shared by the nonlinear observers (ndo.hpp, high_order.hpp,
/// high_gain.hpp): one RK4 step of `obs.derivative(t, z, u, y)` over [t, t+dt] with u held and
/// the measurement interpolated linearly from the previous sample `y_prev` to the newest `y`
/// (held at `y` when there is no previous sample). Writes the candidate state into `z` and
/// returns true only if dt > 0 and u, y and the result are finite; the caller commits it.
template <class Obs, class State, class Input, class Meas>
bool sampled_rk4_step(const Obs& obs, double t, double dt, const Input& u, const Meas& y_prev,
                      bool have_prev, const Meas& y, State& z) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt) || !validate::all_finite(u) || !validate::all_finite(y))
    return false;
  const Meas y0 = have_prev ? y_prev : y;
  auto rhs = [&](double tt, const State& zz, const Meas& yy) { return obs.derivative(tt, zz, u, yy); };
  rk4_interpolated(rhs, t, dt, y0, y, z);
  return validate::all_finite(z);
}

/// Relative tolerance with which an observer that was discretised for a sample time Ts
/// accepts a step(dt): |dt - Ts| <= sample_time_tolerance * Ts (a timer jitter of 1e-9 s at
/// Ts = 1 ms passes; a different sample time is rejected, never re-discretised in step()).
constexpr double sample_time_tolerance = 1e-6;

/// The dt rule shared by the discretised observers (LinearDo, LinearEso, FrequencyDob):
/// ok, rejected_nonfinite (dt not finite and > 0) or rejected_sample_time (Ts = 0, i.e.
/// continuous-only, or dt not within sample_time_tolerance of Ts).
inline StepStatus check_sample_time(double dt, double Ts) noexcept {
  if (!(std::isfinite(dt) && dt > 0.0)) return StepStatus::rejected_nonfinite;
  if (!(Ts > 0.0) || !(std::abs(dt - Ts) <= sample_time_tolerance * Ts))
    return StepStatus::rejected_sample_time;
  return StepStatus::ok;
}

/// Run-time size check of a step() argument: fixed sizes are checked at compile time (the
/// static_assert names the observer), dynamic ones here.
template <int Want, class D>
constexpr bool size_fits() {
  constexpr int r = D::RowsAtCompileTime, c = D::ColsAtCompileTime;
  return (c == 1 || c == Eigen::Dynamic) &&
         (r == Eigen::Dynamic || Want == Eigen::Dynamic || r == Want);
}
template <class D>
bool has_size(const Eigen::MatrixBase<D>& v, Eigen::Index n) noexcept {
  return v.rows() == n && v.cols() == 1;
}

/// out = M v (Accumulate = false) or out += M v (true), allocation-free. Fixed-size M: Eigen's
/// fixed-size product; run-time sizes: a plain loop (Eigen's general matrix-vector kernel has a
/// large constant cost for the small matrices of the observers). `out` must not alias `v`.
template <bool Accumulate, class DO, class DM, class DV>
void matvec(const Eigen::MatrixBase<DO>& out_, const Eigen::MatrixBase<DM>& M,
            const Eigen::MatrixBase<DV>& v) noexcept {
  Eigen::MatrixBase<DO>& out = const_cast<Eigen::MatrixBase<DO>&>(out_);
  if constexpr (DM::RowsAtCompileTime != Eigen::Dynamic && DM::ColsAtCompileTime != Eigen::Dynamic) {
    if constexpr (Accumulate) out.noalias() += M * v;
    else out.noalias() = M * v;
  } else {
    const Eigen::Index r = M.rows(), c = M.cols();
    if constexpr (!Accumulate)
      for (Eigen::Index i = 0; i < r; ++i) out.coeffRef(i) = 0.0;
    for (Eigen::Index j = 0; j < c; ++j) {
      const double vj = v.coeff(j);
      for (Eigen::Index i = 0; i < r; ++i) out.coeffRef(i) += M.coeff(i, j) * vj;
    }
  }
}

/// Signed power |e|^a sign(e), with sign(0) = 0: dobc::signed_power (core/power.hpp), the one
/// implementation.
inline double signed_pow(double e, double a) noexcept { return ::dobc::signed_power(e, a); }

/// Left pseudo-inverse (F^T F)^{-1} F^T of a full-column-rank F; throws naming `param` if F
/// is not finite or not of full column rank.
template <int Nx, int Nd>
Eigen::Matrix<double, Nd, Nx> left_pseudo_inverse(const Eigen::Matrix<double, Nx, Nd>& F,
                                                  const char* param) {
  validate::finite(F, param);
  const Eigen::Matrix<double, Nd, Nd> FtF = F.transpose() * F;
  Eigen::FullPivLU<Eigen::Matrix<double, Nd, Nd>> lu(FtF);
  validate::require(lu.rank() == Nd && F.norm() > 0.0, param,
                    "must have full column rank (rank(F) = number of disturbances)");
  return lu.solve(F.transpose());
}

}  // namespace detail
}  // namespace dobc
