#pragma once
/// @file
/// The output-disturbance estimate of Chapter 15 ((15.10), the DOBRC of the BTT missile):
/// for a plant whose state x and output y are both measured,
/// @f[ y = C_n x + D_n u + d_y , @f]
/// the lumped output disturbance is read off the measurement,
/// @f[ \hat d_y = y - C_n x - D_n u , @f]
/// exact at every sample (its error e_dy is zero, (15.11)) for the input u that acted when y
/// was measured. It has no dynamics: its "state" is the newest estimate.
///
/// Observer concept (docs/design.md): Measurement m = [x; y] (n_x + n_y), Input u (n_u),
/// Disturbance d̂_y (n_y), State z = d̂_y. `step(dt, u, m)` with u the input APPLIED over the
/// last interval (the one acting when y was measured: the loop's held input) sets
/// z = y − C_n x − D_n u; any dt > 0 is accepted (nothing is discretised: there is no
/// `sample_time()`); a non-finite or non-positive dt, a non-finite u or m or a non-finite
/// result is rejected with everything as before (StepStatus::rejected_nonfinite); run-time
/// sizes that do not match are rejected_size. `disturbance_output(z, m)` is z.
/// There is no continuous form (no `derivative()`): the estimate needs the input acting at
/// the measurement, which the continuous runner's observer outputs are not given, so
/// `run_continuous` with it does not compile rather than compute something else.
/// tests/test_ch15.cpp checks it (conformance suite, exactness, rejection).
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// (15.10): d̂_y = y − C_n x − D_n u from the measurement [x; y] (file comment).
/// @tparam Nx states, @tparam Nu inputs, @tparam Ny outputs (fixed sizes).
template <int Nx, int Nu, int Ny, class Scalar_ = double>
class OutputDo {
  static_assert(Nx >= 1 && Nu >= 1 && Ny >= 1,
                "dobc::OutputDo: Nx, Nu and Ny must be fixed sizes >= 1");
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::OutputDo<Nx, Nu, Ny, Scalar>: Scalar must be double or float");

 public:
  using Scalar = Scalar_;  ///< the run-time scalar (C and D given in double, cast once)
  static constexpr int nz = Ny;  ///< the state is the newest estimate
  static constexpr int nd = Ny;
  using State = Eigen::Matrix<Scalar, Ny, 1>;
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Nx + Ny, 1>;  ///< [x; y]
  using Disturbance = Eigen::Matrix<Scalar, Ny, 1>;
  using MatrixC = Eigen::Matrix<Scalar, Ny, Nx>;
  using MatrixD = Eigen::Matrix<Scalar, Ny, Nu>;

  /// @param C the nominal output matrix C_n, n_y x n_x
  /// @param D the nominal feedthrough D_n, n_y x n_u
  /// @throws dobc::invalid_argument naming "C" or "D" (wrong size, not finite)
  template <class DC, class DD>
  OutputDo(const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DD>& D) {
    validate::shape(C, Ny, Nx, "C");
    validate::shape(D, Ny, Nu, "D");
    validate::finite(C, "C");
    validate::finite(D, "D");
    C_ = C.template cast<Scalar>();
    D_ = D.template cast<Scalar>();
    z_.setZero();
    cand_.setZero();
  }

  /// One sample: z = y − C_n x − D_n u (file comment).
  /// @param dt time since the previous sample (finite, > 0)
  /// @param u  the input applied over the interval (acting when y was measured)
  /// @param m  the measurement [x; y]
  /// @return ok, or rejected_nonfinite with everything as before; never throws, allocates
  ///         nothing
  StepStatus step(double dt, const Input& u, const Measurement& m) noexcept {
    if (!(dt > 0.0) || !validate::all_finite(dt) || !validate::all_finite(u) ||
        !validate::all_finite(m))
      return StepStatus::rejected_nonfinite;
    cand_ = m.template tail<Ny>();
    cand_.noalias() -= C_ * m.template head<Nx>();
    cand_.noalias() -= D_ * u;
    if (!validate::all_finite(cand_)) return StepStatus::rejected_nonfinite;
    z_ = cand_;
    t_ += dt;
    return StepStatus::ok;
  }

  /// @param z the state (the estimate)
  /// @return z (the estimate is the state); never throws
  Disturbance disturbance_output(const State& z, const Measurement&) const { return z; }
  /// @return d̂_y at the newest sample; never throws
  const Disturbance& disturbance_estimate() const { return z_; }
  /// @return z = d̂_y; never throws
  const State& state() const { return z_; }
  /// @return the clock; never throws
  double time() const { return t_; }
  /// @param t the clock
  /// @throws dobc::invalid_argument naming "t" (not finite)
  void set_time(double t) {
    validate::finite(t, "t");
    t_ = t;
  }
  /// Sets the estimate to z0 and the clock to t0.
  /// @throws dobc::invalid_argument naming "z0" or "t0" (not finite); nothing changed then
  void reset(const State& z0, double t0 = 0.0) {
    validate::finite(z0, "z0");
    validate::finite(t0, "t0");
    z_ = z0;
    t_ = t0;
  }
  /// Starts with d̂_y = 0 at t0 (nominal performance recovery).
  /// @param m0 the first measurement [x0; y0]
  /// @param t0 the clock
  /// @throws dobc::invalid_argument naming "y0" or "t0" (not finite); nothing changed then
  void initialize(const Measurement& m0, double t0 = 0.0) {
    validate::finite(m0, "y0");
    validate::finite(t0, "t0");
    z_.setZero();
    t_ = t0;
  }
  /// Write-back: z and the clock.
  /// @throws dobc::invalid_argument naming "t", "z" or "y" (not finite); nothing changed then
  void set_state(double t, const State& z, const Measurement& m) {
    validate::finite(t, "t");
    validate::finite(z, "z");
    validate::finite(m, "y");
    z_ = z;
    t_ = t;
  }

  /// The run-time state (the estimate and the clock) for a one-level rollback.
  struct Snapshot {
    State z;
    double t = 0.0;
  };
  /// @return the snapshot; never throws
  Snapshot snapshot() const { return Snapshot{z_, t_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept {
    s.z = z_;
    s.t = t_;
  }
  /// @param s the saved run-time state; never throws
  void restore(const Snapshot& s) noexcept {
    z_ = s.z;
    t_ = s.t;
  }

  /// @return C_n; never throws
  const MatrixC& output_matrix() const { return C_; }
  /// @return D_n; never throws
  const MatrixD& feedthrough() const { return D_; }

 private:
  MatrixC C_;
  MatrixD D_;
  State z_, cand_;
  double t_ = 0.0;
};

}  // namespace dobc
