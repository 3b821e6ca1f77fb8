#pragma once
/// @file
/// The exact equivalent linear controller of a linear composition (issue 30): a composite
/// dobc::Dobc (controllers/composite.hpp) of a linear observer (LinearEso, FrequencyDob,
/// LinearDo, GeneralizedEso) and a linear baseline (StateFeedback,
/// StateFeedbackOutputReference, StateFeedbackIntegral, IntegralControl (the PI of (1.4)), or
/// a dobc::Law whose callable is linear in (y, r): the ADRC law of controllers/adrc.hpp, the
/// law of (2.31)), written as one LTI system from [y; r] to u. Documentation: docs/analysis.md.
/// The models are built by dynamic-size kernels (core/config.hpp), compiled once into
/// dobc::compiled when it is linked.
///
/// **Sampled composition** (the observer discretised, `sample_time() = Ts > 0`): the system is
/// discrete-time at Ts and reproduces `Dobc::update()` sample for sample in the unsaturated
/// loop (the applied input is the previous command). With the controller state
/// @f$ X_k = [x_{O}; x_{B}; u_{k-1}; \hat d_{k-1}] @f$ (observer, baseline, the previous
/// command that the observer is fed, the previous estimate in the baseline's share
/// @f$ u_{k-1} - K_d \hat d_{k-1} @f$ of the applied input), one sample of Dobc is
/// @f[ [\hat d_k; \hat x_k] = C_O x_O + D_O [u_{k-1}; y_k],\quad
///     u_k = C_B x_B + D_B [y_{b,k}; r_k; u_{k-1} - K_d\hat d_{k-1}] + K_d \hat d_k , @f]
/// @f[ x_O^+ = A_O x_O + B_O [u_{k-1}; y_k],\quad x_B^+ = A_B x_B + B_B [\dots],\quad
///     u_{k-1}^+ = u_k,\quad \hat d_{k-1}^+ = \hat d_k , @f]
/// with @f$ y_b = y @f$ (feedback::measured) or @f$ \hat x @f$ (feedback::estimated).
/// The observer models use the observers' own discretised matrices (accessors):
/// - LinearEso, exact ZOH: @f$ z_k = (I - L_c C)(A_d z_{k-1} + B_d u_{k-1}) + L_c y_k @f$;
///   forward Euler: @f$ z_k = (I + T(A - \beta C)) z_{k-1} + T b_0 e_n u_{k-1} + T\beta y_k @f$;
///   @f$ \hat d = z_{n+1} @f$, @f$ \hat x = z_{1..n} @f$.
/// - FrequencyDob: state @f$ [z_y; z_u; y_{k-1}; u_{early}; u_{k-1} \dots u_{k-m}] @f$ (the
///   first-order hold on y, the delayed ZOH on u with m whole samples and the fractional rest,
///   lti::c2d_hold and lti::c2d_zoh_delayed, the same calls FrequencyDob::discretize() makes);
///   @f$ \hat d_k = C_y z_{y,k} + D_y y_k - C_u z_{u,k} @f$.
/// - LinearDo (2.22): state [z; x_{k-1}] (the first-order hold on the measured state),
///   @f$ \hat d_k = z_k + L x_k @f$.
/// - GeneralizedEso (6.12): state [z; y_{k-1}] (the first-order hold on y), z = [x̂; d̂].
/// The IntegralControl baseline's sampled model has the state [η_{k-1}; e_{k-1}; u_{b,k-1}]
/// (the trapezoid and the anti-windup term k_t (share − u_{b,k−1}) of its update()).
/// The first sample after `start()` (dt = 0: the observer is not stepped) is not part of the
/// LTI recursion: the equivalence holds from the second sample on, from the state the
/// composition has then (tests/test_analysis.cpp starts both from zero).
///
/// **Continuous composition** (`sample_time() = 0`): the same interconnection of the
/// continuous forms, @f$ \dot z = A_O z + B_O [u; y] @f$, with u substituted (an observer
/// whose estimate has feed-through from u is refused, naming "observer"); the baseline's share
/// is @f$ u - K_d \hat d = u_b @f$. A continuous FrequencyDob with a delay is refused (its
/// u-path has e^{-τs}, not a finite-dimensional system).
///
/// A linear dobc::Law is identified by evaluating its callable at the unit vectors (at t = 0)
/// and then checked at random points and at t = 1: a law that is not linear and
/// time-invariant (to 1e-9 relative) is refused with an error naming "baseline"; compositions
/// with other observers or baselines do not compile (no model overload).
/// Design-time code (allocates); the run-time components are not touched.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <string>
#include <type_traits>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/core/config.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/geso.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"

namespace dobc {
namespace analysis {

/// An LTI model of one part: x+ = A x + B w (or dx/dt), out = C x + D w, with the sizes of its
/// input and output groups. Dynamic size, design time.
struct PartModel {
  Eigen::MatrixXd A, B, C, D;
  double Ts = 0.0;  ///< 0: continuous
};

namespace detail {
/// The inputs first .. first + n - 1 of a model (the other inputs dropped).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
lti::StateSpaceXd input_columns(const lti::StateSpaceXd& ss, Eigen::Index first, Eigen::Index n) {
  lti::StateSpaceXd k = ss;
  k.B = ss.B.middleCols(first, n);
  k.D = ss.D.middleCols(first, n);
  return k;
}
#else
DOBC_KERNEL
lti::StateSpaceXd input_columns(const lti::StateSpaceXd& ss, Eigen::Index first, Eigen::Index n);
#endif
}  // namespace detail

/// The equivalent linear controller u = K(y, r) of a composition: `ss` has the inputs
/// [y (ny); r (nr)] and the output u (nu); discrete-time at Ts when Ts > 0.
struct LinearController {
  lti::StateSpaceXd ss;  ///< inputs [y; r], output u
  double Ts = 0.0;       ///< 0: continuous-time
  Eigen::Index ny = 0;   ///< measured channels (the first ny inputs)
  Eigen::Index nr = 0;   ///< reference channels (the last nr inputs)
  /// @return the feedback part y -> u (columns 0..ny-1 of B and D); never throws beyond
  ///         std::bad_alloc
  DOBC_LAZY
  lti::StateSpaceXd feedback() const { return detail::input_columns(ss, 0, ny); }
  /// @return the reference part r -> u; never throws beyond std::bad_alloc
  DOBC_LAZY
  lti::StateSpaceXd reference() const { return detail::input_columns(ss, ny, nr); }
};

// ---- observer models: inputs [u (nu); y (ny)], outputs [d_hat (nd); x_hat (n or 0)] -------
// The models are built by dynamic-size kernels (core/config.hpp: compiled once into
// dobc::compiled when it is linked); the templates below only read the observers' accessors.

namespace detail {
/// The LinearEso model of observer_model(const LinearEso&) from its gains and sampled matrices
/// (Ad, Bd, Lc unused when `discrete` is false; Lc unused for forward Euler).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel eso_part_model(const Eigen::VectorXd& beta, double b0, double Ts, bool discrete,
                         bool exact_zoh, const Eigen::MatrixXd& Ad, const Eigen::VectorXd& Bd,
                         const Eigen::VectorXd& Lc) {
  const Eigen::Index n1 = beta.size();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n1, n1);  // [f_hat; x_hat] = E z
  E(0, n1 - 1) = 1.0;
  for (Eigen::Index i = 0; i + 1 < n1; ++i) E(i + 1, i) = 1.0;
  PartModel m;
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(n1, n1);  // A - beta C
  for (Eigen::Index i = 0; i + 1 < n1; ++i) Ac(i, i + 1) = 1.0;
  Ac.col(0) -= beta;
  Eigen::MatrixXd Bc = Eigen::MatrixXd::Zero(n1, 2);
  Bc(n1 - 2, 0) = b0;
  Bc.col(1) = beta;
  if (!discrete) {
    m.A = Ac;
    m.B = Bc;
    m.C = E;
    m.D = Eigen::MatrixXd::Zero(n1, 2);
    return m;
  }
  validate::require(Ts > 0.0, "observer",
                    "the ESO is not discretised (sample_time() = 0): no sampled model");
  Eigen::MatrixXd Ao(n1, n1), Bo(n1, 2);
  if (exact_zoh) {
    Eigen::MatrixXd IL = Eigen::MatrixXd::Identity(n1, n1);
    IL.col(0) -= Lc;  // I - Lc C
    Ao = IL * Ad;
    Bo.col(0) = IL * Bd;
    Bo.col(1) = Lc;
  } else {
    Ao = Eigen::MatrixXd::Identity(n1, n1) + Ts * Ac;
    Bo = Ts * Bc;
  }
  m.A = Ao;
  m.B = Bo;
  m.C = E * Ao;  // the estimates of the new state
  m.D = E * Bo;
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel eso_part_model(const Eigen::VectorXd& beta, double b0, double Ts, bool discrete,
                         bool exact_zoh, const Eigen::MatrixXd& Ad, const Eigen::VectorXd& Bd,
                         const Eigen::VectorXd& Lc);
#endif

/// The FrequencyDob model of observer_model(const FrequencyDob&) from its two filters.
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel frequency_dob_part_model(const lti::StateSpaceXd& sy, const lti::StateSpaceXd& su,
                                   double delay, double Ts, bool discrete) {
  const Eigen::Index ny = sy.nx(), nu = su.nx();
  PartModel m;
  if (!discrete) {
    validate::require(delay == 0.0, "observer",
                      "a FrequencyDob with a delay has no finite-dimensional continuous model "
                      "(use its sampled form)");
    m.A = Eigen::MatrixXd::Zero(ny + nu, ny + nu);
    m.A.topLeftCorner(ny, ny) = sy.A;
    m.A.bottomRightCorner(nu, nu) = su.A;
    m.B = Eigen::MatrixXd::Zero(ny + nu, 2);
    m.B.block(0, 1, ny, 1) = sy.B;
    m.B.block(ny, 0, nu, 1) = su.B;
    m.C.resize(1, ny + nu);
    m.C << sy.C, -su.C;
    m.D = Eigen::MatrixXd::Zero(1, 2);
    m.D(0, 1) = sy.D(0, 0);
    return m;
  }
  validate::require(Ts > 0.0, "observer",
                    "the FrequencyDob is not discretised (sample_time() = 0): no sampled model");
  // the discretisation FrequencyDob::discretize() computes, from the same calls
  const lti::HoldDiscretization hy =
      lti::c2d_hold(Eigen::MatrixXd(sy.A), Eigen::MatrixXd(ny, 0), Eigen::MatrixXd(sy.B), Ts);
  const lti::DelayedZohDiscretization du =
      lti::c2d_zoh_delayed(Eigen::MatrixXd(su.A), Eigen::MatrixXd(su.B), Ts, delay);
  const Eigen::VectorXd Gy0 = hy.Gamma_w_previous().col(0), Ly = hy.Lambda_w.col(0);
  const Eigen::VectorXd Ge = du.Gamma_early.col(0), Gl = du.Gamma_late.col(0);
  const Eigen::Index md = static_cast<Eigen::Index>(du.m);
  // state [z_y; z_u; y_prev; u_early; line (md: u_{k-1} .. u_{k-md})]
  const Eigen::Index iy = ny, ie = ny + nu + 1, il = ny + nu + 2, nx = il + md;
  const Eigen::Index iyp = ny + nu;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nx, nx), B = Eigen::MatrixXd::Zero(nx, 2);
  // u_late: the input md samples ago (the line's oldest), or the current input (md = 0)
  Eigen::RowVectorXd late_x = Eigen::RowVectorXd::Zero(nx), late_w = Eigen::RowVectorXd::Zero(2);
  if (md == 0)
    late_w(0) = 1.0;
  else
    late_x(il + md - 1) = 1.0;
  A.topLeftCorner(ny, ny) = hy.Phi;
  A.block(0, iyp, ny, 1) = Gy0;
  B.block(0, 1, ny, 1) = Ly;
  A.block(iy, iy, nu, nu) = du.Phi;
  A.block(iy, ie, nu, 1) = Ge;
  A.block(iy, 0, nu, nx) += Gl * late_x;
  B.block(iy, 0, nu, 2) += Gl * late_w;
  B(iyp, 1) = 1.0;     // y_prev+ = y
  A.row(ie) = late_x;  // u_early+ = u_late
  B.row(ie) = late_w;
  if (md > 0) {
    B(il, 0) = 1.0;  // line+ = [u, line(0 .. md-2)]
    for (Eigen::Index i = 1; i < md; ++i) A(il + i, il + i - 1) = 1.0;
  }
  Eigen::RowVectorXd E = Eigen::RowVectorXd::Zero(nx);  // d_hat = Cy z_y+ - Cu z_u+ + Dy y
  E.head(ny) = sy.C.row(0);
  E.segment(iy, nu) = -su.C.row(0);
  m.A = A;
  m.B = B;
  m.C = E * A;
  m.D = E * B;
  m.D(0, 1) += sy.D(0, 0);
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel frequency_dob_part_model(const lti::StateSpaceXd& sy, const lti::StateSpaceXd& su,
                                   double delay, double Ts, bool discrete);
#endif

/// The LinearDo model of observer_model(const LinearDo&) from its matrices (the sampled ones
/// unused when `discrete` is false).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel linear_do_part_model(const Eigen::MatrixXd& F, const Eigen::MatrixXd& L,
                               const Eigen::MatrixXd& Gu, const Eigen::MatrixXd& Gx,
                               const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gam,
                               const Eigen::MatrixXd& G0, const Eigen::MatrixXd& Lam, double Ts,
                               bool discrete) {
  const Eigen::Index nd = F.rows(), nx = L.cols(), nu = Gu.cols();
  PartModel m;
  if (!discrete) {
    m.A = F;
    m.B.resize(nd, nu + nx);
    m.B << Gu, Gx;
    m.C = Eigen::MatrixXd::Identity(nd, nd);
    m.D = Eigen::MatrixXd::Zero(nd, nu + nx);
    m.D.rightCols(nx) = L;
    return m;
  }
  validate::require(Ts > 0.0, "observer",
                    "the LinearDo is not discretised (sample_time() = 0): no sampled model");
  // state [z; x_prev]
  m.A = Eigen::MatrixXd::Zero(nd + nx, nd + nx);
  m.A.topLeftCorner(nd, nd) = Phi;
  m.A.topRightCorner(nd, nx) = G0;
  m.B = Eigen::MatrixXd::Zero(nd + nx, nu + nx);
  m.B.topLeftCorner(nd, nu) = Gam;
  m.B.topRightCorner(nd, nx) = Lam;
  m.B.bottomRightCorner(nx, nx).setIdentity();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nd, nd + nx);  // d_hat = z_k + L x_k
  E.leftCols(nd).setIdentity();
  m.C = E * m.A;
  m.D = E * m.B;
  m.D.rightCols(nx) += L;
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel linear_do_part_model(const Eigen::MatrixXd& F, const Eigen::MatrixXd& L,
                               const Eigen::MatrixXd& Gu, const Eigen::MatrixXd& Gx,
                               const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gam,
                               const Eigen::MatrixXd& G0, const Eigen::MatrixXd& Lam, double Ts,
                               bool discrete);
#endif

/// The GeneralizedEso model of observer_model(const GeneralizedEso&): z = [x_hat; d_hat],
/// continuous dz = A_e z + Bbar_u u + L y; sampled (state [z; y_{k-1}]) from the first-order
/// hold on y that GeneralizedEso::discretize() computes (the same call).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel geso_part_model(const Eigen::MatrixXd& Ae, const Eigen::MatrixXd& Bbar,
                          const Eigen::MatrixXd& L, Eigen::Index n, double Ts, bool discrete) {
  const Eigen::Index nz = Ae.rows(), q = nz - n, nu = Bbar.cols(), ny = L.cols();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nz, nz);  // [d_hat; x_hat] = E z
  E.topRightCorner(q, q).setIdentity();
  E.bottomLeftCorner(n, n).setIdentity();
  PartModel m;
  if (!discrete) {
    m.A = Ae;
    m.B.resize(nz, nu + ny);
    m.B << Bbar, L;
    m.C = E;
    m.D = Eigen::MatrixXd::Zero(nz, nu + ny);
    return m;
  }
  validate::require(Ts > 0.0, "observer",
                    "the GeneralizedEso is not discretised (sample_time() = 0): no sampled model");
  const lti::HoldDiscretization h = lti::c2d_hold(Ae, Bbar, L, Ts);
  m.A = Eigen::MatrixXd::Zero(nz + ny, nz + ny);  // state [z; y_prev]
  m.A.topLeftCorner(nz, nz) = h.Phi;
  m.A.topRightCorner(nz, ny) = h.Gamma_w_previous();
  m.B = Eigen::MatrixXd::Zero(nz + ny, nu + ny);
  m.B.topLeftCorner(nz, nu) = h.Gamma_u;
  m.B.topRightCorner(nz, ny) = h.Lambda_w;
  m.B.bottomRightCorner(ny, ny).setIdentity();
  Eigen::MatrixXd Ez = Eigen::MatrixXd::Zero(nz, nz + ny);  // the estimates of the new z
  Ez.leftCols(nz) = E;
  m.C = Ez * m.A;
  m.D = Ez * m.B;
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel geso_part_model(const Eigen::MatrixXd& Ae, const Eigen::MatrixXd& Bbar,
                          const Eigen::MatrixXd& L, Eigen::Index n, double Ts, bool discrete);
#endif
}  // namespace detail

/// The LTI model of a LinearEso (file comment), discrete at its sample time when
/// `discrete`, else its continuous form.
/// @param eso      the observer
/// @param discrete true: the sampled form at eso.sample_time() (must be > 0)
/// @return the model (inputs [u; y], outputs [f_hat; x_hat])
/// @throws dobc::invalid_argument naming "observer" (discrete form asked without a Ts)
template <int N>
PartModel observer_model(const LinearEso<N>& eso, bool discrete) {
  const double Ts = static_cast<double>(eso.sample_time());
  const bool zoh = eso.method() == EsoDiscretization::exact_zoh;
  const Eigen::VectorXd beta = eso.gains().template cast<double>();
  if (!discrete || !(Ts > 0.0))
    return detail::eso_part_model(beta, static_cast<double>(eso.b0()), Ts, discrete, zoh,
                                  Eigen::MatrixXd(), Eigen::VectorXd(), Eigen::VectorXd());
  return detail::eso_part_model(beta, static_cast<double>(eso.b0()), Ts, discrete, zoh,
                                eso.Ad().template cast<double>(), eso.Bd().template cast<double>(),
                                eso.discrete_gain().template cast<double>());
}

/// The LTI model of a FrequencyDob (file comment), discrete at its sample time when
/// `discrete`, else its continuous form (refused for a delayed model).
/// @param dob      the observer
/// @param discrete true: the sampled form at dob.sample_time() (must be > 0)
/// @return the model (inputs [u; y], output d_hat)
/// @throws dobc::invalid_argument naming "observer" (discrete form without a Ts, or the
///         continuous form of a delayed model)
template <int Ny_, int Nu_>
PartModel observer_model(const FrequencyDob<Ny_, Nu_>& dob, bool discrete) {
  return detail::frequency_dob_part_model(dob.y_filter(), dob.u_filter(), dob.delay(),
                                          dob.sample_time(), discrete);
}

/// The LTI model of a LinearDo (2.22): continuous @f$ \dot z = F z + G_u u + G_x x @f$; sampled
/// @f$ z_k = \Phi z_{k-1} + \Gamma_u u_{k-1} + \Gamma_{x0} x_{k-1} + \Lambda_x x_k @f$ with the
/// state [z; x_{k-1}]; @f$ \hat d = z_k + L x_k @f$.
/// @param obs      the observer
/// @param discrete true: the sampled form at obs.sample_time() (must be > 0)
/// @return the model (inputs [u (n_u); x (n_x)], output d_hat)
/// @throws dobc::invalid_argument naming "observer" (discrete form without a Ts)
template <int Nx_, int Nu_, int Nd_>
PartModel observer_model(const LinearDo<Nx_, Nu_, Nd_>& obs, bool discrete) {
  const double Ts = static_cast<double>(obs.sample_time());
  const bool sampled = discrete && Ts > 0.0;
  const Eigen::MatrixXd none;
  return detail::linear_do_part_model(
      obs.error_matrix().template cast<double>(), obs.gain().template cast<double>(),
      obs.input_gain().template cast<double>(), obs.measurement_gain().template cast<double>(),
      sampled ? Eigen::MatrixXd(obs.transition().template cast<double>()) : none,
      sampled ? Eigen::MatrixXd(obs.sampled_input_gain().template cast<double>()) : none,
      sampled ? Eigen::MatrixXd(obs.sampled_previous_gain().template cast<double>()) : none,
      sampled ? Eigen::MatrixXd(obs.sampled_measurement_gain().template cast<double>()) : none,
      Ts, discrete);
}

/// The LTI model of a GeneralizedEso (6.12): continuous
/// @f$ \dot z = A_e z + \bar B_u u + L y @f$; sampled @f$ z_k = \Phi z_{k-1} + \Gamma_u u_{k-1}
/// + \Gamma_{y0} y_{k-1} + \Lambda_y y_k @f$ with the state [z; y_{k-1}];
/// @f$ \hat d @f$ the last q entries of z, @f$ \hat x @f$ the first n.
/// @param obs      the observer
/// @param discrete true: the sampled form at obs.sample_time() (must be > 0)
/// @return the model (inputs [u (m); y (r)], outputs [d_hat (q); x_hat (n)])
/// @throws dobc::invalid_argument naming "observer" (discrete form without a Ts)
template <int Nx_, int Nu_, int Nd_, int Ny_>
PartModel observer_model(const GeneralizedEso<Nx_, Nu_, Nd_, Ny_>& obs, bool discrete) {
  return detail::geso_part_model(Eigen::MatrixXd(obs.error_matrix()),
                                 Eigen::MatrixXd(obs.extended_Bu()), Eigen::MatrixXd(obs.gain()),
                                 obs.order(), obs.sample_time(), discrete);
}

// ---- baseline models: inputs [y_b; r; share], output u_b ----------------------------------

namespace detail {
/// u = Ky y_b + Kr r (no state): the static baselines. `error_form`: Kr = -Ky (u = K (y - r)).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel static_baseline_model(const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kr, double Ts,
                                Eigen::Index nyb, Eigen::Index nr, Eigen::Index nus) {
  validate::require(Ky.cols() == nyb && Kr.cols() == nr && Kr.rows() == Ky.rows(), "baseline",
                    "the gains do not match the measurement and reference sizes");
  PartModel m;
  m.A.resize(0, 0);
  m.B.resize(0, nyb + nr + nus);
  m.C.resize(Ky.rows(), 0);
  m.D = Eigen::MatrixXd::Zero(Ky.rows(), nyb + nr + nus);
  m.D.leftCols(nyb) = Ky;
  m.D.middleCols(nyb, nr) = Kr;
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel static_baseline_model(const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kr, double Ts,
                                Eigen::Index nyb, Eigen::Index nr, Eigen::Index nus);
#endif

/// The StateFeedbackIntegral model (baseline_model(const StateFeedbackIntegral&)).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel integral_baseline_model(const Eigen::MatrixXd& Kx, const Eigen::MatrixXd& Ki,
                                  const Eigen::MatrixXd& Ci, double Ts, Eigen::Index nyb,
                                  Eigen::Index nr, Eigen::Index nus) {
  validate::require(Kx.cols() == nyb && nr == nyb, "baseline",
                    "the gains do not match the measurement size");
  const Eigen::Index ni = Ki.cols(), nu = Kx.rows(), nw = nyb + nr + nus;
  Eigen::MatrixXd Ew = Eigen::MatrixXd::Zero(nyb, nw);  // e = y - r
  Ew.leftCols(nyb).setIdentity();
  Ew.middleCols(nyb, nr) = -Eigen::MatrixXd::Identity(nyb, nr);
  PartModel m;
  m.Ts = Ts;
  if (Ts <= 0.0) {
    m.A = Eigen::MatrixXd::Zero(ni, ni);
    m.B = Ci * Ew;
    m.C = Ki;
    m.D = Kx * Ew;
    return m;
  }
  m.A = Eigen::MatrixXd::Zero(2 * ni, 2 * ni);
  m.A.topLeftCorner(ni, ni).setIdentity();
  m.A.topRightCorner(ni, ni) = 0.5 * Ts * Eigen::MatrixXd::Identity(ni, ni);
  m.B = Eigen::MatrixXd::Zero(2 * ni, nw);
  m.B.topRows(ni) = 0.5 * Ts * Ci * Ew;
  m.B.bottomRows(ni) = Ci * Ew;
  m.C = Eigen::MatrixXd::Zero(nu, 2 * ni);
  m.C.leftCols(ni) = Ki;
  m.C.rightCols(ni) = 0.5 * Ts * Ki;
  m.D = Kx * Ew + 0.5 * Ts * Ki * Ci * Ew;
  return m;
}
#else
DOBC_KERNEL
PartModel integral_baseline_model(const Eigen::MatrixXd& Kx, const Eigen::MatrixXd& Ki,
                                  const Eigen::MatrixXd& Ci, double Ts, Eigen::Index nyb,
                                  Eigen::Index nr, Eigen::Index nus);
#endif

/// The IntegralControl model (baseline_model(const IntegralControl&)); w = [y; r; share].
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel integral_control_model(double k0, double k1, double a, double kt, double Ts) {
  Eigen::RowVectorXd Ee(3), Er(3), Es(3);  // e = r - y, r, share
  Ee << -1.0, 1.0, 0.0;
  Er << 0.0, 1.0, 0.0;
  Es << 0.0, 0.0, 1.0;
  PartModel m;
  m.Ts = Ts;
  if (Ts <= 0.0) {  // eta' = e + kt (share - u_b), u_b = k1 e + k0 eta + a r
    m.A = Eigen::MatrixXd::Constant(1, 1, -kt * k0);
    m.B = (1.0 - kt * k1) * Ee - kt * a * Er + kt * Es;
    m.C = Eigen::MatrixXd::Constant(1, 1, k0);
    m.D = k1 * Ee + a * Er;
    return m;
  }
  // state [eta_{k-1}; e_{k-1}; u_{b,k-1}]:
  // eta_k = eta_{k-1} + T (e_{k-1} + e_k)/2 + T kt (share_k - u_{b,k-1}),
  // u_{b,k} = k1 e_k + k0 eta_k + a r_k
  Eigen::RowVectorXd eta_x(3), eta_w(3);
  eta_x << 1.0, 0.5 * Ts, -Ts * kt;
  eta_w = 0.5 * Ts * Ee + Ts * kt * Es;
  m.C = k0 * eta_x;
  m.D = k0 * eta_w + k1 * Ee + a * Er;
  m.A = Eigen::MatrixXd::Zero(3, 3);
  m.A.row(0) = eta_x;
  m.A.row(2) = m.C;
  m.B = Eigen::MatrixXd::Zero(3, 3);
  m.B.row(0) = eta_w;
  m.B.row(1) = Ee;
  m.B.row(2) = m.D;
  return m;
}
#else
DOBC_KERNEL
PartModel integral_control_model(double k0, double k1, double a, double kt, double Ts);
#endif

/// Evaluates a law's callable: u(t, y, r) (ctx: the law).
using LawEvaluator = Eigen::VectorXd (*)(const void* ctx, double t, const Eigen::VectorXd& y,
                                         const Eigen::VectorXd& r);

/// Identifies a linear time-invariant law from its values at the unit vectors and checks it at
/// random points and at t = 1 (baseline_model(const Law&)).
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
PartModel linear_law_model(LawEvaluator eval, const void* ctx, double Ts, Eigen::Index nyb,
                           Eigen::Index nr, Eigen::Index nus) {
  const Eigen::VectorXd u0 =
      eval(ctx, 0.0, Eigen::VectorXd::Zero(nyb), Eigen::VectorXd::Zero(nr));
  const Eigen::Index nu = u0.size();
  Eigen::MatrixXd G(nu, nyb + nr);
  for (Eigen::Index j = 0; j < nyb + nr; ++j) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nyb + nr);
    w(j) = 1.0;
    G.col(j) = eval(ctx, 0.0, w.head(nyb), w.tail(nr)) - u0;
  }
  std::mt19937 gen(12345u);
  std::uniform_real_distribution<double> dist(-3.0, 3.0);
  bool linear = validate::all_finite(G) && u0.norm() <= 1e-12 * (1.0 + G.norm());
  for (int trial = 0; trial < 4 && linear; ++trial) {
    Eigen::VectorXd w(nyb + nr);
    for (Eigen::Index j = 0; j < w.size(); ++j) w(j) = dist(gen);
    const double t = trial % 2 == 0 ? 0.0 : 1.0;
    const Eigen::VectorXd got = eval(ctx, t, w.head(nyb), w.tail(nr)), want = G * w;
    linear = (got - want).norm() <= 1e-9 * (1.0 + want.norm() + G.norm() * w.norm());
  }
  validate::require(linear, "baseline",
                    "the law is not linear and time-invariant in (y, r): the composition has "
                    "no equivalent linear controller");
  PartModel m;
  m.A.resize(0, 0);
  m.B.resize(0, nyb + nr + nus);
  m.C.resize(nu, 0);
  m.D = Eigen::MatrixXd::Zero(nu, nyb + nr + nus);
  m.D.leftCols(nyb + nr) = G;
  m.Ts = Ts;
  return m;
}
#else
DOBC_KERNEL
PartModel linear_law_model(LawEvaluator eval, const void* ctx, double Ts, Eigen::Index nyb,
                           Eigen::Index nr, Eigen::Index nus);
#endif
}  // namespace detail

/// u = K (y - r).
/// @param b the baseline
/// @param Ts the sample time (unused: static)
/// @param nyb, nr, nus the sizes of the groups y_b, r and the share
/// @return the model (no state)
template <int Nu, int Ny>
PartModel baseline_model(const StateFeedback<Nu, Ny>& b, double Ts, Eigen::Index nyb,
                         Eigen::Index nr, Eigen::Index nus) {
  const Eigen::MatrixXd K = b.gain().template cast<double>();
  validate::require(K.cols() == nyb && nr == nyb, "baseline",
                    "the state feedback's gain does not match the measurement size");
  return detail::static_baseline_model(K, -K, Ts, nyb, nr, nus);
}

/// u = K x + N r.
/// @param b the baseline
/// @param Ts the sample time (unused: static)
/// @param nyb, nr, nus the sizes of the groups y_b, r and the share
/// @return the model (no state)
template <int Nu, int Ny, int Nr>
PartModel baseline_model(const StateFeedbackOutputReference<Nu, Ny, Nr>& b, double Ts,
                         Eigen::Index nyb, Eigen::Index nr, Eigen::Index nus) {
  return detail::static_baseline_model(b.gain().template cast<double>(),
                                       b.feedforward_gain().template cast<double>(), Ts, nyb, nr,
                                       nus);
}

/// u = K_x e + K_i η, η' = C_i e (continuous) or the trapezoidal rule of the sampled form,
/// state [η_{k-1}; C_i e_{k-1}]: η_k = η_{k-1} + T/2 (C_i e_{k-1} + C_i e_k).
/// @param b the baseline
/// @param Ts the sample time (0: continuous)
/// @param nyb, nr, nus the sizes of the groups y_b, r and the share
/// @return the model
template <int Nu, int Ny, int Ni>
PartModel baseline_model(const StateFeedbackIntegral<Nu, Ny, Ni>& b, double Ts, Eigen::Index nyb,
                         Eigen::Index nr, Eigen::Index nus) {
  return detail::integral_baseline_model(
      b.state_gain().template cast<double>(), b.integral_gain().template cast<double>(),
      b.selector().template cast<double>(), Ts, nyb, nr, nus);
}

/// Integral control (1.4) (controllers/setpoint_control.hpp), e = r - y: continuous
/// @f$ \dot\eta = e + k_t (u_{share} - u_b) @f$; sampled, the trapezoidal rule of
/// IntegralControl::update() with the state [η_{k-1}; e_{k-1}; u_{b,k-1}], u_b = k_1 e + k_0 η + a r.
/// @param b the baseline
/// @param Ts the sample time (0: continuous)
/// @param nyb, nr, nus the sizes of the groups y_b, r and the share (1 each)
/// @return the model
/// @throws dobc::invalid_argument naming "baseline" (not one channel each)
DOBC_LAZY
PartModel baseline_model(const IntegralControl& b, double Ts, Eigen::Index nyb,
                         Eigen::Index nr, Eigen::Index nus) {
  validate::require(nyb == 1 && nr == 1 && nus == 1, "baseline",
                    "IntegralControl is SISO: one measurement, reference and input");
  return detail::integral_control_model(b.k0(), b.k1(), b.a(), b.kt(), Ts);
}

/// A dobc::Law whose callable is linear and time-invariant in (y, r), identified by its
/// values at the unit vectors and checked at random points (file comment).
/// @param b the baseline
/// @param Ts the sample time (unused: static)
/// @param nyb, nr, nus the sizes of the groups y_b, r and the share
/// @return the model (no state)
/// @throws dobc::invalid_argument naming "baseline" when the law is not linear in (y, r), or
///         depends on t
template <class In, class Meas, class Ref, class F>
PartModel baseline_model(const Law<In, Meas, Ref, F>& b, double Ts, Eigen::Index nyb,
                         Eigen::Index nr, Eigen::Index nus) {
  using LawT = Law<In, Meas, Ref, F>;
  constexpr bool scalar_r = !::dobc::detail::is_eigen_v<Ref>;
  validate::require(!scalar_r || nr == 1, "baseline", "a scalar reference has one channel");
  const detail::LawEvaluator eval = [](const void* ctx, double t, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& r) -> Eigen::VectorXd {
    const LawT& law = *static_cast<const LawT*>(ctx);
    Meas ym = y;
    Ref rr;
    if constexpr (scalar_r)
      rr = static_cast<Ref>(r(0));
    else
      rr = r;
    return Eigen::VectorXd(law.output(t, typename LawT::State(), ym, rr));
  };
  return detail::linear_law_model(eval, &b, Ts, nyb, nr, nus);
}

namespace detail {
/// The interconnection of the file comment, in dynamic size (design time).
/// O: inputs [u (nu); y (ny)], outputs [d_hat (nd); x_hat (nxh)]; B: inputs [y_b; r; share].
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
LinearController interconnect(const PartModel& O, const PartModel& Bm, const Eigen::MatrixXd& Kd,
                              Eigen::Index ny, Eigen::Index nr, bool estimated, double Ts) {
  const Eigen::Index nu = Kd.rows(), nd = Kd.cols();
  const Eigen::Index nO = O.A.rows(), nB = Bm.A.rows();
  const Eigen::Index nxh = O.C.rows() - nd;
  const Eigen::Index nyb = estimated ? nxh : ny;
  const bool discrete = Ts > 0.0;
  const Eigen::Index nX = nO + nB + (discrete ? nu + nd : 0);
  const Eigen::Index nxi = nX + ny + nr;  // xi = [X; y; r]
  const Eigen::Index iO = 0, iB = nO, iU = nO + nB, iD = iU + nu, iy = nX, ir = nX + ny;
  auto sel = [&](Eigen::Index at, Eigen::Index n) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, nxi);
    S.middleCols(at, n).setIdentity();
    return S;
  };
  const Eigen::MatrixXd Xo = sel(iO, nO), Xb = sel(iB, nB), Y = sel(iy, ny), R = sel(ir, nr);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nX, nX), Bk = Eigen::MatrixXd::Zero(nX, ny + nr);
  Eigen::MatrixXd C, D;
  const Eigen::MatrixXd DBy = Bm.D.leftCols(nyb), DBr = Bm.D.middleCols(nyb, nr),
                        DBs = Bm.D.rightCols(nu);
  const Eigen::MatrixXd BBy = Bm.B.leftCols(nyb), BBr = Bm.B.middleCols(nyb, nr),
                        BBs = Bm.B.rightCols(nu);
  Eigen::MatrixXd next(nX, nxi);
  Eigen::MatrixXd u;
  if (discrete) {
    const Eigen::MatrixXd V = sel(iU, nu), Dp = sel(iD, nd);
    Eigen::MatrixXd W(nu + ny, nxi);
    W << V, Y;
    const Eigen::MatrixXd est = O.C * Xo + O.D * W;  // [d_hat; x_hat]
    const Eigen::MatrixXd dhat = est.topRows(nd);
    const Eigen::MatrixXd yb = estimated ? Eigen::MatrixXd(est.bottomRows(nxh)) : Y;
    const Eigen::MatrixXd share = V - Kd * Dp;
    const Eigen::MatrixXd ub = Bm.C * Xb + DBy * yb + DBr * R + DBs * share;
    u = ub + Kd * dhat;
    next << O.A * Xo + O.B * W, Bm.A * Xb + BBy * yb + BBr * R + BBs * share, u, dhat;
  } else {
    const Eigen::MatrixXd Du = O.D.leftCols(nu);
    validate::require(Du.cwiseAbs().maxCoeff() == 0.0, "observer",
                      "its estimate has feed-through from u: the continuous composition has an "
                      "algebraic loop");
    const Eigen::MatrixXd est = O.C * Xo + O.D.rightCols(ny) * Y;
    const Eigen::MatrixXd dhat = est.topRows(nd);
    const Eigen::MatrixXd yb = estimated ? Eigen::MatrixXd(est.bottomRows(nxh)) : Y;
    // share = u - Kd d_hat = u_b: u_b = C_B x_B + D_By y_b + D_Br r + D_Bs u_b
    const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(nu, nu) - DBs;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
    validate::require(lu.isInvertible(), "baseline",
                      "I - D_share is singular: the continuous composition has an algebraic loop");
    const Eigen::MatrixXd ub = lu.solve(Eigen::MatrixXd(Bm.C * Xb + DBy * yb + DBr * R));
    u = ub + Kd * dhat;
    Eigen::MatrixXd W(nu + ny, nxi);
    W << u, Y;
    next << O.A * Xo + O.B * W, Bm.A * Xb + BBy * yb + BBr * R + BBs * ub;
  }
  A = next.leftCols(nX);
  Bk = next.rightCols(ny + nr);
  C = u.leftCols(nX);
  D = u.rightCols(ny + nr);
  LinearController k;
  k.ss = lti::StateSpaceXd(A, Bk, C, D);
  k.Ts = discrete ? Ts : 0.0;
  k.ny = ny;
  k.nr = nr;
  return k;
}
#else
DOBC_KERNEL
LinearController interconnect(const PartModel& O, const PartModel& Bm, const Eigen::MatrixXd& Kd,
                              Eigen::Index ny, Eigen::Index nr, bool estimated, double Ts);
#endif

template <class T>
struct is_dobc : std::false_type {};
template <class O, class B, class F>
struct is_dobc<Dobc<O, B, F>> : std::true_type {};
}  // namespace detail

/// The equivalent linear controller of a composite (file comment): discrete at the
/// observer's sample time when it is discretised, continuous otherwise.
/// @param c the composite controller (its gains; its run-time state is not read)
/// @return the LTI controller [y; r] -> u
/// @throws dobc::invalid_argument naming "observer" or "baseline" for a composition without
///         an equivalent linear controller (file comment)
template <class O, class B, class F>
LinearController equivalent_controller(const Dobc<O, B, F>& c) {
  using D = Dobc<O, B, F>;
  const O& obs = c.observer();
  const double Ts = obs.sample_time();
  const bool discrete = Ts > 0.0;
  const PartModel om = observer_model(obs, discrete);
  const Eigen::MatrixXd Kd = c.compensation_gain();
  const Eigen::Index nu = Kd.rows(), nd = Kd.cols();
  const Eigen::Index ny = om.B.cols() - nu;
  const Eigen::Index nyb = D::estimated ? om.C.rows() - nd : ny;
  using Ref = typename B::Reference;
  Eigen::Index nr = nyb;
  if constexpr (!::dobc::detail::is_eigen_v<Ref>) {
    nr = 1;
  } else {
    if constexpr (Ref::RowsAtCompileTime != Eigen::Dynamic) nr = Ref::RowsAtCompileTime;
  }
  const PartModel bm = baseline_model(c.baseline(), Ts, nyb, nr, nu);
  return detail::interconnect(om, bm, Kd, ny, nr, D::estimated, Ts);
}

/// The equivalent linear controller of the composite inside a dobc::Loop (the unsaturated
/// loop: the actuator limits are not part of the linear model).
/// @param loop the loop
/// @return the LTI controller [y; r] -> u
/// @throws as equivalent_controller(const Dobc&)
template <class C, class L>
LinearController equivalent_controller(const Loop<C, L>& loop) {
  static_assert(
      detail::is_dobc<C>::value,
      "dobc::analysis::equivalent_controller: the loop's controller must be a dobc::Dobc");
  return equivalent_controller(loop.controller());
}

}  // namespace analysis
}  // namespace dobc
