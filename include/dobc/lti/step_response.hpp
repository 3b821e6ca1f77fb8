#pragma once
/// @file
/// Sampled unit-step responses of transfer functions with dead time: the step-response models
/// of dynamic matrix control (DMC, (10.12)-(10.13), (11.1)).
///
/// For G(s) = num(s)/den(s) e^{-θs} and a sample time Ts, the model coefficients are the
/// continuous step response at the sample instants,
/// @f[ a_i = y(i T_s),\quad i = 1..N, \qquad
///     y(t) = C \int_0^{t-\theta} e^{A\sigma}\,d\sigma\, B + D \;\; (t \ge \theta),
///     \quad y(t) = 0 \;\; (t < \theta) , @f]
/// (A, B, C, D) the controllable canonical realisation of the rational part. The delay is
/// exact, not rounded to whole samples: with i₀ = ⌈θ/Ts⌉ the state at the first instant after
/// the delay is x(i₀Ts − θ) = B_d(i₀Ts − θ) (a ZOH over the fraction of a sample), and from
/// there x_{i+1} = A_d x_i + B_d with (A_d, B_d) the ZOH pair over Ts. (A rounded delay is
/// the caller's choice: pass round(θ/Ts)·Ts.) A MIMO model is a matrix of SISO transfer
/// functions; StepResponseModel holds its coefficients a_i as ny x nu matrices, the last one
/// standing for every later instant (the model horizon N must cover the settling time).
/// (tests/test_lti_step_response.cpp: first- and second-order closed forms with fractional
/// delays, MIMO assembly, validation.)
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/c2d.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace lti {

/// Unit-step response coefficients a_1..a_N of g (delay exact; file comment).
/// @param g  a proper transfer function (with or without dead time)
/// @param Ts sample time, finite and > 0
/// @param N  model horizon, number of coefficients (1..100000)
/// @return a (N entries), a(i - 1) = y(i Ts)
/// @throws dobc::invalid_argument naming "Ts", "N", "tf" (improper) or "num"/"den"/"delay"
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::VectorXd step_response(const TransferFunction& g, double Ts, int N) {
  g.validate();
  validate::positive(Ts, "Ts");
  validate::require(N >= 1 && N <= 100000, "N", "the model horizon must be in 1..100000");
  const StateSpaceXd ss = realize(g.rational_part());
  const double dc = ss.D(0, 0);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(N);
  const Eigen::Index n = ss.A.rows();
  // first instant at or after the delay, i0 = ceil(θ/Ts) (>= 1: a_0 = y(0) is not a coefficient)
  const double ratio = g.delay / Ts;
  long i0 = static_cast<long>(std::ceil(ratio - 1e-12 * std::max(1.0, ratio)));
  if (i0 < 1) i0 = 1;
  if (i0 > N) return a;
  const double frac = i0 * Ts - g.delay;  // in [0, Ts] (up to round-off)
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (n > 0 && frac > 0.0) x = c2d_zoh(ss.A, ss.B, frac).Bd.col(0);
  if (n == 0) {
    for (long i = i0; i <= N; ++i) a(i - 1) = dc;
    return a;
  }
  const auto ab = c2d_zoh(ss.A, ss.B, Ts);
  for (long i = i0; i <= N; ++i) {
    a(i - 1) = ss.C.row(0).dot(x) + dc;
    x = (ab.Ad * x + ab.Bd.col(0)).eval();
  }
  return a;
}
#else
DOBC_KERNEL
Eigen::VectorXd step_response(const TransferFunction& g, double Ts, int N);
#endif

/// A sampled step-response model of an ny x nu process: coefficient matrices a_1..a_N
/// (ny x nu), the last one held for every later instant.
struct StepResponseModel {
  double Ts = 0.0;                        ///< sample time
  std::vector<Eigen::MatrixXd> a;         ///< a[i - 1] = response at i Ts to unit input steps
  /// @return N, the model horizon; never throws
  int horizon() const noexcept { return static_cast<int>(a.size()); }
  /// @return ny; never throws (0 for an empty model)
  Eigen::Index outputs() const noexcept { return a.empty() ? 0 : a[0].rows(); }
  /// @return nu; never throws (0 for an empty model)
  Eigen::Index inputs() const noexcept { return a.empty() ? 0 : a[0].cols(); }
  /// The coefficient at instant i >= 1, a_min(i, N).
  /// @param i the instant (>= 1)
  /// @return a_i (ny x nu); never throws for i >= 1 on a non-empty model
  const Eigen::MatrixXd& at(long i) const noexcept {
    return a[static_cast<std::size_t>(std::min<long>(i, horizon()) - 1)];
  }
};

/// The step-response model of a matrix of transfer functions G[i][j] (output i, input j),
/// each with its own dead time.
/// @param G  ny rows of nu transfer functions (all rows the same length)
/// @param Ts sample time, finite and > 0
/// @param N  model horizon (1..100000)
/// @return the model
/// @throws dobc::invalid_argument naming "G" (empty or ragged), or as step_response()
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
StepResponseModel step_response_model(const std::vector<std::vector<TransferFunction>>& G,
                                      double Ts, int N) {
  validate::require(!G.empty() && !G[0].empty(), "G", "must have at least one row and column");
  const std::size_t ny = G.size(), nu = G[0].size();
  for (const auto& row : G)
    validate::require(row.size() == nu, "G", "all rows must have the same number of inputs");
  StepResponseModel m;
  m.Ts = Ts;
  m.a.assign(static_cast<std::size_t>(std::max(N, 0)), Eigen::MatrixXd::Zero(ny, nu));
  for (std::size_t i = 0; i < ny; ++i)
    for (std::size_t j = 0; j < nu; ++j) {
      const Eigen::VectorXd s = step_response(G[i][j], Ts, N);
      for (int k = 0; k < N; ++k) m.a[k](i, j) = s(k);
    }
  return m;
}
#else
DOBC_KERNEL
StepResponseModel step_response_model(const std::vector<std::vector<TransferFunction>>& G,
                                      double Ts, int N);
#endif

/// The SISO model of one transfer function.
/// @param g  the transfer function
/// @param Ts sample time
/// @param N  model horizon
/// @return the 1 x 1 model
/// @throws as step_response()
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
StepResponseModel step_response_model(const TransferFunction& g, double Ts, int N) {
  return step_response_model(std::vector<std::vector<TransferFunction>>{{g}}, Ts, N);
}
#else
DOBC_KERNEL
StepResponseModel step_response_model(const TransferFunction& g, double Ts, int N);
#endif

}  // namespace lti
}  // namespace dobc
