#pragma once
/// @file
/// Static state (or output) feedback as a controller of the concept, in the book's sign
/// convention u = K x (Chapters 6, 12, 15: u = K_x x):
/// @f[ u = K\,(y - r) @f]
/// with y the measured state (or the observer's state estimate inside dobc::Dobc with
/// feedback::estimated) and r a state reference (zero for regulation). The baseline of the
/// MAGLEV DOBC (12.20) and of the LQR comparisons. Sizes fixed or Eigen::Dynamic; update()
/// allocates nothing in either case.
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// u = K (y - r); K is Nu x Ny.
template <int Nu = Eigen::Dynamic, int Ny = Eigen::Dynamic>
class StateFeedback {
 public:
  static constexpr int nc = 0;
  using Input = Eigen::Matrix<double, Nu, 1>;
  using Measurement = Eigen::Matrix<double, Ny, 1>;
  using Reference = Measurement;
  using State = NoState;
  using Gain = Eigen::Matrix<double, Nu, Ny>;

  /// @param K the gain, Nu x Ny (nonempty)
  /// @throws dobc::invalid_argument naming "K" (not finite, empty, or of a size other than
  ///         Nu x Ny)
  template <class DK>
  explicit StateFeedback(const Eigen::MatrixBase<DK>& K) {
    validate::finite(K, "K");
    validate::require((Nu == Eigen::Dynamic || K.rows() == Nu) &&
                          (Ny == Eigen::Dynamic || K.cols() == Ny) && K.size() > 0,
                      "K", "must be Nu x Ny");
    K_ = K;
    e_ = Measurement::Zero(K_.cols());
    u_ = Input::Zero(K_.rows());
  }

  /// Sampled form: nothing to initialise (no state). Never throws.
  void start(double, const Input&) {}
  /// One sample: u = K (y - r).
  /// @param y         measured (or estimated) state
  /// @param r         state reference
  /// @return the command, valid until the next update(); never throws (noexcept), allocates
  ///         nothing
  const Input& update(double, double, const Measurement& y, const Reference& r,
                      const Input&) noexcept {
    e_ = y - r;
    u_.noalias() = K_ * e_;
    return u_;
  }
  /// @return the empty state; never throws
  State state() const { return State(); }
  /// Continuous form: nothing to write back (no state); never throws.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous form: u = K (y - r).
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @return the command; never throws (beyond std::bad_alloc for dynamic sizes)
  Input output(double, const State&, const Measurement& y, const Reference& r) const {
    return Input(K_ * (y - r));
  }
  /// Continuous form: no state, dc is left unchanged; never throws.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}
  /// @return K; never throws
  const Gain& gain() const { return K_; }

 private:
  Gain K_;
  Measurement e_;
  Input u_;
};

/// u = K (y - r), sizes taken from K's compile-time sizes.
/// @param K the gain, Nu x Ny (nonempty)
/// @return the controller
/// @throws dobc::invalid_argument naming "K" (not finite or empty)
template <class DK>
StateFeedback<DK::RowsAtCompileTime, DK::ColsAtCompileTime> state_feedback(
    const Eigen::MatrixBase<DK>& K) {
  return StateFeedback<DK::RowsAtCompileTime, DK::ColsAtCompileTime>(K);
}

/// State feedback with integral action on selected outputs (the LQR+I baseline of Chapter
/// 12, designed by design::lqr_integral()), in the book's sign convention:
/// @f[ u = K_x (y - r) + K_i\,\eta , \qquad \dot\eta = C_i (y - r) , @f]
/// with y the measured state, r a state reference (zero for regulation) and η (n_i) the
/// integral of the selected outputs C_i(y − r) — controller state (the runner integrates it in
/// continuous mode; the sampled form uses the trapezoidal rule between samples). For the
/// augmented LQR gain K_a = [K_x K_i] of lqr_integral (book sign, u = K_a [x; ∫Cx]), C_i is
/// the C of the design. update() allocates nothing and never throws.
template <int Nu = Eigen::Dynamic, int Ny = Eigen::Dynamic, int Ni = Eigen::Dynamic>
class StateFeedbackIntegral {
 public:
  static constexpr int nc = Ni;
  using Input = Eigen::Matrix<double, Nu, 1>;
  using Measurement = Eigen::Matrix<double, Ny, 1>;
  using Reference = Measurement;
  using State = Eigen::Matrix<double, Ni, 1>;
  using GainX = Eigen::Matrix<double, Nu, Ny>;
  using GainI = Eigen::Matrix<double, Nu, Ni>;
  using Selector = Eigen::Matrix<double, Ni, Ny>;

  /// @param Kx n_u x n_y state gain, @param Ki n_u x n_i integral gain,
  /// @param Ci n_i x n_y selection of the integrated outputs.
  /// @throws dobc::invalid_argument naming "Kx", "Ki" or "Ci" (not finite or wrong size).
  template <class DX, class DI, class DC>
  StateFeedbackIntegral(const Eigen::MatrixBase<DX>& Kx, const Eigen::MatrixBase<DI>& Ki,
                        const Eigen::MatrixBase<DC>& Ci) {
    validate::finite(Kx, "Kx");
    validate::finite(Ki, "Ki");
    validate::finite(Ci, "Ci");
    validate::require((Nu == Eigen::Dynamic || Kx.rows() == Nu) &&
                          (Ny == Eigen::Dynamic || Kx.cols() == Ny) && Kx.size() > 0,
                      "Kx", "must be Nu x Ny");
    validate::require(Ki.rows() == Kx.rows() && (Ni == Eigen::Dynamic || Ki.cols() == Ni) &&
                          Ki.cols() > 0,
                      "Ki", "must be Nu x Ni (as many rows as Kx)");
    validate::require(Ci.rows() == Ki.cols() && Ci.cols() == Kx.cols(), "Ci",
                      "must be Ni x Ny (as many rows as Ki has columns, as many columns as Kx)");
    Kx_ = Kx;
    Ki_ = Ki;
    Ci_ = Ci;
    eta_ = State::Zero(Ki_.cols());
    ie_ = eta_;
    ie_prev_ = eta_;
    e_ = Measurement::Zero(Kx_.cols());
    u_ = Input::Zero(Kx_.rows());
  }

  // sampled form: trapezoidal integral of C_i (y - r) between samples
  /// Sampled form: the trapezoidal rule restarts (the first update() adds nothing to η, which
  /// is kept). The arguments (unnamed) are not used; never throws.
  void start(double, const Input&) { first_ = true; }
  /// One sample: η += dt (C_i e_prev + C_i e)/2 with e = y - r (when dt > 0, not on the first
  /// sample after start()), then u = K_x e + K_i η. The time and the applied input (unnamed)
  /// are not used.
  /// @param dt time since the previous sample
  /// @param y  measured (or estimated) state
  /// @param r  state reference
  /// @return the command, valid until the next update(); never throws (noexcept), allocates
  ///         nothing
  const Input& update(double, double dt, const Measurement& y, const Reference& r,
                      const Input&) noexcept {
    e_ = y - r;
    ie_.noalias() = Ci_ * e_;
    if (!first_ && dt > 0.0) eta_ += (0.5 * dt) * (ie_prev_ + ie_);
    first_ = false;
    ie_prev_ = ie_;
    u_.noalias() = Kx_ * e_;
    u_.noalias() += Ki_ * eta_;
    return u_;
  }
  // continuous form
  /// @return η; never throws (beyond std::bad_alloc for dynamic sizes)
  State state() const { return eta_; }
  /// Writes the integral back; y is taken as the previous sample with r = 0.
  /// The time (unnamed) is not used; sizes and finiteness are not checked.
  /// @param c the integral η
  /// @param y measured (or estimated) state; never throws (beyond std::bad_alloc for dynamic
  ///          sizes)
  void set_state(double, const State& c, const Measurement& y) {
    eta_ = c;
    ie_prev_.noalias() = Ci_ * y;
  }
  /// Continuous form: u = K_x (y - r) + K_i c. The time (unnamed) is not used.
  /// @param c the integral η
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @return the command; never throws (beyond std::bad_alloc for dynamic sizes)
  Input output(double, const State& c, const Measurement& y, const Reference& r) const {
    return Input(Kx_ * (y - r) + Ki_ * c);
  }
  /// Continuous form: dη/dt = C_i (y - r). The time, the state and the applied input (unnamed)
  /// are not used.
  /// @param y  measured (or estimated) state
  /// @param r  state reference
  /// @param dc receives dη/dt; never throws (beyond std::bad_alloc for dynamic sizes)
  template <class DCo>
  void derivative(double, const State&, const Measurement& y, const Reference& r, const Input&,
                  DCo& dc) const {
    dc = Ci_ * (y - r);
  }

  /// Sets the integral η (e.g. to start at a steady state).
  /// @param eta the integral, n_i entries
  /// @throws dobc::invalid_argument naming "eta" (not finite, or not n_i entries)
  void set_integral(const State& eta) {
    validate::finite(eta, "eta");
    validate::require(eta.size() == eta_.size(), "eta", "must have Ni entries");
    eta_ = eta;
  }
  /// @return η; never throws
  const State& integral() const { return eta_; }
  /// @return K_x; never throws
  const GainX& state_gain() const { return Kx_; }
  /// @return K_i; never throws
  const GainI& integral_gain() const { return Ki_; }
  /// @return C_i; never throws
  const Selector& selector() const { return Ci_; }

 private:
  GainX Kx_;
  GainI Ki_;
  Selector Ci_;
  State eta_, ie_, ie_prev_;
  Measurement e_;
  Input u_;
  bool first_ = true;
};

/// u = K_x (y - r) + K_i η, sizes taken from the gains' compile-time sizes.
/// @param Kx the state gain, n_u x n_y
/// @param Ki the integral gain, n_u x n_i
/// @param Ci the selection of the integrated outputs, n_i x n_y
/// @return the controller
/// @throws dobc::invalid_argument naming "Kx", "Ki" or "Ci" (not finite or wrong size)
template <class DX, class DI, class DC>
StateFeedbackIntegral<DX::RowsAtCompileTime, DX::ColsAtCompileTime, DI::ColsAtCompileTime>
state_feedback_integral(const Eigen::MatrixBase<DX>& Kx, const Eigen::MatrixBase<DI>& Ki,
                        const Eigen::MatrixBase<DC>& Ci) {
  return StateFeedbackIntegral<DX::RowsAtCompileTime, DX::ColsAtCompileTime,
                               DI::ColsAtCompileTime>(Kx, Ki, Ci);
}

}  // namespace dobc
