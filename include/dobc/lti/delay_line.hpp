#pragma once
/// @file
/// A pure dead time @f$ e^{-\theta s} @f$ in a sampled loop with period @f$ T_s @f$:
/// @f[ y_k = u_{k-n}, \qquad n = \mathrm{round}(\theta / T_s), @f]
/// with @f$ y_k = y_{\mathrm{init}} @f$ for @f$ k < n @f$ (the line is pre-filled). The delay
/// is rounded to the nearest whole number of samples (halves away from zero, `std::lround`
/// of the floating-point quotient), so the realised dead time @f$ n T_s @f$ differs from
/// @f$ \theta @f$ by at most @f$ T_s/2 @f$ (effective_delay() reports it); choose Ts so that
/// @f$ \theta/T_s @f$ is an integer when the delay must be exact (Chapter 10: theta = 1.8 min
/// with Ts = 1/6 min gives theta/Ts = 10.8, so n = 11 and n Ts = 1.8333 min).
///
/// `DelayLine<Capacity>` stores at most Capacity samples inline (no heap at all);
/// `DelayLine<>` (Capacity = Eigen::Dynamic) allocates its n samples once, in the constructor.
/// push() and reset() never allocate and never throw (nor does constructing a fixed-capacity
/// line with valid parameters). A delay of n = 0 passes the input
/// through. The line is a pure delay: it does not inspect its data (a NaN pushed now comes out
/// n samples later); check measurements before pushing them.
/// tests/test_lti_delay_line.cpp verifies y_k = u_{k-n}, the rounding, n = 0, the capacity
/// and the absence of allocation.
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace lti {

namespace detail {
template <int Capacity, class T = double>
struct DelayStorage {
  static_assert(Capacity >= 0, "dobc::lti::DelayLine: Capacity must be >= 0 or Eigen::Dynamic");
  std::array<T, (Capacity > 0 ? Capacity : 1)> buf{};
  void allocate(std::size_t) {}
  T* data() { return buf.data(); }
  const T* data() const { return buf.data(); }
  static constexpr long capacity() { return Capacity; }
};
template <class T>
struct DelayStorage<Eigen::Dynamic, T> {
  std::vector<T> buf;
  void allocate(std::size_t n) { buf.assign(n, T(0)); }
  T* data() { return buf.data(); }
  const T* data() const { return buf.data(); }
  static constexpr long capacity() { return -1; }
};
}  // namespace detail

/// Fixed-capacity sampled dead time (see the file comment). `Scalar` is the type of the
/// samples (double by default, or float); theta and Ts are double.
template <int Capacity = Eigen::Dynamic, class Scalar = double>
class DelayLine {
 public:
  using value_type = Scalar;  ///< the type of the samples
  /// Delay of theta seconds at sampling period Ts, n = round(theta/Ts) samples, pre-filled
  /// with `initial`.
  /// @param theta   the dead time, finite and >= 0 (same time unit as Ts)
  /// @param Ts      sampling period, finite and > 0
  /// @param initial the value the line is pre-filled with (the first n outputs)
  /// @throws dobc::invalid_argument naming "theta" (negative, not finite, n > Capacity, or
  ///         more than 1e7 samples), "Ts" or "initial"
  DelayLine(double theta, double Ts, double initial = 0.0) : ts_(Ts) {
    validate::nonnegative(theta, "theta");
    validate::positive(Ts, "Ts");
    validate::finite(initial, "initial");
    const double q = theta / Ts;
    // a longer line (more than 80 MB of history) is a units mistake, not a delay
    if (!(q <= 1e7)) validate::fail("theta", "theta/Ts is too large (more than 1e7 samples)");
    n_ = std::lround(q);
    if (Capacity != Eigen::Dynamic && n_ > static_cast<long>(Capacity)) {
      validate::Message os;
      os << "needs " << n_ << " samples (round(theta/Ts) with theta = " << theta << ", Ts = " << Ts
         << ") but the DelayLine capacity is " << Capacity;
      validate::fail("theta", os.str());
    }
    storage_.allocate(static_cast<std::size_t>(n_));
    reset(static_cast<Scalar>(initial));
  }

  /// Pushes the newest sample u_k and returns u_{k-n} (u_k itself when n = 0).
  /// @param in the newest sample u_k (not inspected: a NaN comes out n samples later)
  /// @return u_{k-n}; never allocates, never throws
  Scalar push(Scalar in) noexcept {
    if (n_ == 0) return in;
    Scalar* b = storage_.data();
    const Scalar out = b[head_];
    b[head_] = in;
    head_ = (head_ + 1 == n_) ? 0 : head_ + 1;
    return out;
  }

  /// The value the next push() will return (u_{k+1-n}); for n = 0 there is none stored and
  /// the value of the last reset is returned.
  Scalar next_output() const noexcept { return n_ == 0 ? fill_ : storage_.data()[head_]; }

  /// The value the (j+1)-th push from now returns when every push until then is `in`
  /// (without pushing): the stored u_{k+1+j-n} for j < n, else `in` (for n = 0: `in`).
  /// output_after(0, in) is the value push(in) would return. Used by a sampled observer to
  /// compute j catch-up samples before it commits them.
  /// @param j  the number of pushes before the one whose output is wanted, >= 0
  /// @param in the value of those pushes
  /// @return u_{k+1+j-n} or `in`; never allocates, never throws
  Scalar output_after(long j, Scalar in) const noexcept {
    if (j >= n_) return in;
    const long i = head_ + j;
    return storage_.data()[i >= n_ ? i - n_ : i];
  }

  /// Fills the whole line with `value` (the output of the next n pushes).
  /// @param value the fill value; never allocates, never throws
  void reset(Scalar value = Scalar(0)) noexcept {
    fill_ = value;
    Scalar* b = storage_.data();
    for (long i = 0; i < n_; ++i) b[i] = value;
    head_ = 0;
  }

  /// n, the delay in samples.
  long delay_samples() const noexcept { return n_; }
  /// n Ts, the realised delay in seconds.
  double effective_delay() const noexcept { return static_cast<double>(n_) * ts_; }
  /// Sampling period Ts.
  double sample_time() const noexcept { return ts_; }
  /// Maximum number of samples (Capacity), or -1 for a dynamic line.
  static constexpr long capacity() { return detail::DelayStorage<Capacity, Scalar>::capacity(); }

 private:
  detail::DelayStorage<Capacity, Scalar> storage_;
  double ts_ = 0.0;
  Scalar fill_ = Scalar(0);
  long n_ = 0;
  long head_ = 0;
};

}  // namespace lti
}  // namespace dobc
