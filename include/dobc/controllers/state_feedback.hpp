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

}  // namespace dobc
