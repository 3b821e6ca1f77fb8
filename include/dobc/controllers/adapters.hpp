#pragma once
/// @file
/// Two small controller adapters of the controller concept (controllers/controller.hpp):
///
/// - dobc::OnChannel<C, I, Measurement>: runs a single-measurement controller C on channel I
///   of a wider measurement vector (the speed loop of Chapter 13 reads ω out of [id, iq, ω]),
///   so that it can sit in a dobc::Cascade with an inner controller reading the whole vector;
/// - dobc::Clamped<C>: limits C's command elementwise to [lo, hi] inside the controller (the
///   current reference limit |iq*| <= i_max of a speed loop). The clamped value is the
///   controller's output, so a dobc::Cascade passes it back as the "applied" input of the outer
///   controller: a composite law's observer is fed the limited reference.
///
/// Both have the sampled and the continuous form of C, allocate nothing in update() and never
/// throw there.
#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// Controller C on channel I of the measurement vector `Measurement_` (file comment).
template <class C, int I, class Measurement_>
class OnChannel {
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Measurement = Measurement_;
  using Reference = typename C::Reference;
  using State = typename C::State;
  using InnerMeasurement = typename C::Measurement;
  static_assert(I >= 0 && (Measurement::RowsAtCompileTime == Eigen::Dynamic ||
                           I < Measurement::RowsAtCompileTime),
                "dobc::OnChannel: the channel index I must be a channel of the Measurement");
  static_assert(InnerMeasurement::RowsAtCompileTime == 1,
                "dobc::OnChannel: C must read a single measured channel");

  explicit OnChannel(C c) : c_(std::move(c)) {}

  void start(double t0, const Input& u_prev) { c_.start(t0, u_prev); }
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    yc_(0) = y(I);
    return c_.update(t, dt, yc_, r, u_applied);
  }
  State state() const { return c_.state(); }
  void set_state(double t, const State& c, const Measurement& y) {
    c_.set_state(t, c, pick(y));
  }
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    return c_.output(t, c, pick(y), r);
  }
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    c_.derivative(t, c, pick(y), r, u, dc);
  }
  C& inner() { return c_; }
  const C& inner() const { return c_; }

 private:
  static InnerMeasurement pick(const Measurement& y) { return InnerMeasurement(y(I)); }
  C c_;
  InnerMeasurement yc_ = InnerMeasurement::Zero();
};
template <int I, class Measurement, class C>
OnChannel<C, I, Measurement> on_channel(C c) {
  return OnChannel<C, I, Measurement>(std::move(c));
}

/// C with its command clamped elementwise to [lo, hi] (file comment).
template <class C>
class Clamped {
 public:
  static constexpr int nc = C::nc;
  using Input = typename C::Input;
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using State = typename C::State;

  /// The same bounds on every channel. @throws dobc::invalid_argument naming "lo"/"hi" (NaN,
  /// or hi < lo).
  Clamped(C c, double lo, double hi) : c_(std::move(c)), lo_(lo), hi_(hi) {
    validate::require(!std::isnan(lo), "lo", "must not be NaN");
    validate::require(!std::isnan(hi) && hi >= lo, "hi", "must be >= lo");
  }
  void start(double t0, const Input& u_prev) { c_.start(t0, u_prev); }
  const Input& update(double t, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    u_ = c_.update(t, dt, y, r, u_applied);
    clamp(u_);
    return u_;
  }
  State state() const { return c_.state(); }
  void set_state(double t, const State& c, const Measurement& y) { c_.set_state(t, c, y); }
  Input output(double t, const State& c, const Measurement& y, const Reference& r) const {
    Input u = c_.output(t, c, y, r);
    clamp(u);
    return u;
  }
  template <class DC>
  void derivative(double t, const State& c, const Measurement& y, const Reference& r,
                  const Input& u, DC& dc) const {
    c_.derivative(t, c, y, r, u, dc);
  }
  double lo() const { return lo_; }
  double hi() const { return hi_; }
  C& inner() { return c_; }
  const C& inner() const { return c_; }

 private:
  void clamp(Input& u) const noexcept {
    for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = u(i) < lo_ ? lo_ : (u(i) > hi_ ? hi_ : u(i));
  }
  C c_;
  double lo_, hi_;
  Input u_ = Input::Zero(Input::RowsAtCompileTime == Eigen::Dynamic ? 0 : Input::RowsAtCompileTime);
};
template <class C>
Clamped<C> clamped(C c, double lo, double hi) {
  return Clamped<C>(std::move(c), lo, hi);
}

}  // namespace dobc
