#pragma once
/// @file
/// Disturbance-observer-based robust control (DOBRC) of a linear MIMO plant with lumped state
/// and output disturbances (Chapter 15, (15.7)-(15.23); the BTT missile autopilot):
/// @f[ \dot x = A_n x + B_n u + d_{lx}, \qquad y = C_n x + D_n u + d_{ly} \quad (15.7) @f]
/// with the whole state x and the outputs y measured (measurement [x; y]). Composed from
/// existing parts, nothing new per sample:
///  - the state disturbance observer (15.12)-(15.13), `dobc::LinearDo` with B_d = I and gain L
///    (−L Hurwitz), on the channels x of the measurement;
///  - the output-disturbance estimate (15.10), `dobc::OutputDo`, d̂_ly = y − C_n x − D_n u;
///  - both in one `dobc::ObserverBank` (estimate [d̂_lx; d̂_ly]);
///  - the baseline u_b = K_x x + N r (`dobc::StateFeedbackOutputReference` on [x; y], the y
///    part of its gain zero), K_x the LQR gain (book sign u = K_x x), N = −M^{-1} the reference
///    feedforward that makes the nominal DC gain from r to y the identity;
///  - the composite `dobc::Dobc` with K_d = [K_dx  K_dy] of (15.22)-(15.23),
///    design::output_compensation_gains() (B_d = I, D_d = I):
/// @f[ M = (C_n + D_n K_x)(A_n + B_n K_x)^{-1} B_n - D_n,\quad K_{dy} = M^{-1},\quad
///     K_{dx} = -K_{dy}(C_n + D_n K_x)(A_n + B_n K_x)^{-1} , @f]
/// so that u = K_x x + K_dx d̂_lx + K_dy (d̂_ly − r) (N = −K_dy: a command r enters as an
/// output disturbance −r), whose steady-state output equals r for constant lumped
/// disturbances (Theorem 15.1). With the formulas K_dx B_n + I + K_dy D_n = 0.
/// The LQR baseline alone is `make_linear_output_lqr()` (the same K_x and N, no observer).
/// Sampled form only (the output estimate needs the input acting at the measurement: see
/// observers/output_do.hpp). Documentation: docs/controllers/linear_dobrc.md.
///
/// The run-time scalar (docs/precision.md): `make_linear_dobrc<Nx, Nu, Ny, float>(...)` builds
/// the same controller from float parts (LinearDo's float increment form with the zoh_model
/// matrices, OutputDo and StateFeedbackOutputReference in float); the gains and the
/// discretisation are designed in double and cast once.
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/observers/bank.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/output_do.hpp"

namespace dobc {

namespace detail {
template <class Seq>
struct channels_of_seq;
template <int... I>
struct channels_of_seq<std::integer_sequence<int, I...>> {
  using type = Channels<I...>;
};
}  // namespace detail

/// The gains of the DOBRC (file comment), dynamic-size (design time).
struct LinearDobrcGains {
  Eigen::MatrixXd Kx;   ///< n_u x n_x, u = K_x x
  Eigen::MatrixXd Kdx;  ///< n_u x n_x (15.22)
  Eigen::MatrixXd Kdy;  ///< n_u x n_y (15.23)
  Eigen::MatrixXd N;    ///< n_u x n_y, reference feedforward −M^{-1} = −K_dy
};

/// K_dx, K_dy (15.22)-(15.23) and N = −K_dy for the lumped disturbances (B_d = I, D_d = I).
/// @param A  A_n, n_x x n_x
/// @param Bu B_n, n_x x n_u
/// @param C  C_n, n_y x n_x (n_y = n_u)
/// @param Du D_n, n_y x n_u
/// @param Kx the state-feedback gain, n_u x n_x (book sign: A_n + B_n K_x Hurwitz)
/// @return the gains
/// @throws dobc::invalid_argument as design::output_compensation_gains(): naming "A", "Bu",
///         "C", "Du", "Kx" (size, not finite), "A + Bu*Kx" (not Hurwitz) or
///         "(C + Du*Kx)*(A + Bu*Kx)^-1*Bu - Du" (M not square, or singular)
template <class DA, class DB, class DC, class DD, class DK>
LinearDobrcGains linear_dobrc_gains(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& Bu,
                                    const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DD>& Du,
                                    const Eigen::MatrixBase<DK>& Kx) {
  const Eigen::Index n = A.rows(), p = C.rows();
  const design::OutputCompensationGains g = design::output_compensation_gains(
      A, Bu, Eigen::MatrixXd::Identity(n, n), C, Du, Eigen::MatrixXd::Identity(p, p), Kx);
  LinearDobrcGains r;
  r.Kx = Kx;
  r.Kdx = g.Kdx;
  r.Kdy = g.Kdy;
  r.N = -g.Kdy;  // M^{-1} (-I): the command r acts as the output disturbance -r
  return r;
}

/// The types of the DOBRC of a plant with Nx states, Nu inputs and Ny = Nu outputs, in the
/// run-time scalar Scalar (double or float).
template <int Nx, int Nu, int Ny, class Scalar = double>
struct LinearDobrcTypes {
  static_assert(Nx >= 1 && Nu >= 1 && Ny == Nu,
                "dobc::LinearDobrc: fixed sizes, as many outputs as inputs (M must be square)");
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Nx + Ny, 1>;  ///< [x; y]
  using Reference = Eigen::Matrix<Scalar, Ny, 1>;
  using StateObserver = LinearDo<Nx, Nu, Nx, Scalar>;
  using OutputObserver = OutputDo<Nx, Nu, Ny, Scalar>;
  using StateChannels = typename detail::channels_of_seq<std::make_integer_sequence<int, Nx>>::type;
  using Bank = ObserverBank<Input, Measurement, Channel<StateObserver, AllChannels, StateChannels>,
                            Channel<OutputObserver, AllChannels, AllChannels>>;
  using Baseline = StateFeedbackOutputReference<Nu, Nx + Ny, Ny, Scalar>;
  using Controller = Dobc<Bank, Baseline>;
};
/// The DOBRC controller type (Dobc over the observer bank and the LQR baseline).
template <int Nx, int Nu, int Ny, class Scalar = double>
using LinearDobrc = typename LinearDobrcTypes<Nx, Nu, Ny, Scalar>::Controller;
/// The LQR baseline type (u = K_x x + N r on the measurement [x; y]).
template <int Nx, int Nu, int Ny, class Scalar = double>
using LinearOutputLqr = typename LinearDobrcTypes<Nx, Nu, Ny, Scalar>::Baseline;

/// The LQR baseline u = K_x x + N r, reading the measurement [x; y] (y unused).
/// @tparam Scalar the run-time scalar (the gains cast once)
/// @param g the gains (linear_dobrc_gains())
/// @return the controller
/// @throws dobc::invalid_argument naming "K" or "N" (sizes other than Nu x Nx, Nu x Ny)
template <int Nx, int Nu, int Ny, class Scalar = double>
LinearOutputLqr<Nx, Nu, Ny, Scalar> make_linear_output_lqr(const LinearDobrcGains& g) {
  validate::shape(g.Kx, Nu, Nx, "Kx");
  Eigen::Matrix<double, Nu, Nx + Ny> K = Eigen::Matrix<double, Nu, Nx + Ny>::Zero();
  K.template leftCols<Nx>() = g.Kx;
  return LinearOutputLqr<Nx, Nu, Ny, Scalar>(K, g.N);
}

/// The DOBRC (15.17) (file comment): the state DO (15.12) with gain L on the model (A_n, B_n),
/// the output estimate (15.10) on (C_n, D_n), the baseline K_x x + N r, K_d = [K_dx K_dy].
/// The observers start from x0 with d̂ = 0 (nominal performance recovery).
/// @param A  A_n, @param Bu B_n, @param C C_n, @param Du D_n (the nominal model)
/// @param g  the gains (linear_dobrc_gains() on the same model)
/// @param L  the state DO gain, n_x x n_x (−L Hurwitz)
/// @tparam Scalar the run-time scalar (double, or float: the same design in double, cast once)
/// @param Ts the sample time of the loop (> 0)
/// @param x0 the first measured state (zero by default; rounded to Scalar)
/// @return the controller
/// @throws dobc::invalid_argument naming "A", "Bu", "L", "Ts" (LinearDo), "C", "D" (OutputDo),
///         "Kx", "Kdx", "Kdy", "N" (sizes)
template <int Nx, int Nu, int Ny, class Scalar = double, class DA, class DB, class DC, class DD, class DL>
LinearDobrc<Nx, Nu, Ny, Scalar> make_linear_dobrc(const Eigen::MatrixBase<DA>& A,
                                          const Eigen::MatrixBase<DB>& Bu,
                                          const Eigen::MatrixBase<DC>& C,
                                          const Eigen::MatrixBase<DD>& Du, const LinearDobrcGains& g,
                                          const Eigen::MatrixBase<DL>& L, double Ts,
                                          const Eigen::Matrix<double, Nx, 1>& x0 =
                                              Eigen::Matrix<double, Nx, 1>::Zero()) {
  using T = LinearDobrcTypes<Nx, Nu, Ny, Scalar>;
  validate::positive(Ts, "Ts");
  validate::shape(g.Kdx, Nu, Nx, "Kdx");
  validate::shape(g.Kdy, Nu, Ny, "Kdy");
  validate::shape(g.N, Nu, Ny, "N");
  typename T::StateObserver sdo(A, Bu, Eigen::Matrix<double, Nx, Nx>::Identity(), L, Ts,
                                LinearDoHold::zoh_model);
  sdo.initialize(x0.template cast<Scalar>());
  typename T::OutputObserver ydo(C, Du);
  typename T::Bank bank(channel(std::move(sdo), AllChannels{}, typename T::StateChannels{}),
                        channel(std::move(ydo)));
  Eigen::Matrix<double, Nu, Nx + Ny> Kd;
  Kd << g.Kdx, g.Kdy;
  return LinearDobrc<Nx, Nu, Ny, Scalar>(std::move(bank), make_linear_output_lqr<Nx, Nu, Ny, Scalar>(g), Kd);
}

}  // namespace dobc
