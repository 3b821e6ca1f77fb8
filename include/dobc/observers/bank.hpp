#pragma once
/// @file
/// Composition of observers: an ObserverBank runs several observers side by side as one
/// observer of the concept (docs/design.md), each on its own channels of the loop's input and
/// measurement — two SISO DOBs of a 2x2 process (Chapter 11), the speed and current ESOs of a
/// motor drive (Chapter 13). Its disturbance estimate is the concatenation
/// @f$ \hat d = [\hat d_1; \dots; \hat d_m] @f$, its state @f$ z = [z_1; \dots; z_m] @f$;
/// `step()` steps every observer (allocation-free for fixed sizes) and returns the first
/// status that is not ok (each observer holds its own state when it rejects its data).
#include <array>
#include <tuple>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// Selector of a whole vector (the default: the observer sees all channels).
struct AllChannels {
  /// @param v the vector
  /// @return v itself; never throws
  template <class V>
  const V& operator()(const V& v) const noexcept {
    return v;
  }
};
/// Selector of the entries I... of a vector, as a fixed-size vector.
template <int... I>
struct Channels {
  static constexpr int size = static_cast<int>(sizeof...(I));
  /// @param v the vector (at least max(I...) + 1 entries)
  /// @return [v(I)...]; never throws
  template <class V>
  Eigen::Matrix<double, size, 1> operator()(const V& v) const noexcept {
    Eigen::Matrix<double, size, 1> out;
    int k = 0;
    ((out(k++) = v(I)), ...);
    return out;
  }
};

/// One observer of a bank with its input and measurement selectors.
template <class Observer, class InputSel = AllChannels, class MeasSel = AllChannels>
struct Channel {
  Observer observer;
  InputSel input{};
  MeasSel measurement{};
};
/// `dobc::channel(obs, dobc::Channels<0>{}, dobc::Channels<1>{})`.
/// @param obs the observer
/// @param u   selector of the entries of the loop's input the observer sees (all by default)
/// @param y   selector of the entries of the measurement the observer sees (all by default)
/// @return the Channel; throws only what moving the observer throws
template <class Observer, class InputSel = AllChannels, class MeasSel = AllChannels>
Channel<Observer, InputSel, MeasSel> channel(Observer obs, InputSel u = {}, MeasSel y = {}) {
  return Channel<Observer, InputSel, MeasSel>{std::move(obs), u, y};
}

/// Several observers as one (file comment). `Input_` and `Measurement_` are the loop's full
/// input and measurement types; each Channel selects what its observer sees.
template <class Input_, class Measurement_, class... Chans>
class ObserverBank {
  static_assert(sizeof...(Chans) >= 1, "dobc::ObserverBank: give at least one observer");
  static constexpr std::array<int, sizeof...(Chans)> nzs{{decltype(Chans::observer)::nz...}};
  static constexpr std::array<int, sizeof...(Chans)> nds{
      {decltype(Chans::observer)::Disturbance::RowsAtCompileTime...}};
  static constexpr int sum(const std::array<int, sizeof...(Chans)>& a) {
    int s = 0;
    for (int v : a) {
      if (v == Eigen::Dynamic) return Eigen::Dynamic;
      s += v;
    }
    return s;
  }
  template <std::size_t K>
  static constexpr int offset(const std::array<int, sizeof...(Chans)>& a) {
    int s = 0;
    for (std::size_t i = 0; i < K; ++i) s += a[i];
    return s;
  }

 public:
  static constexpr int nz = sum(nzs);
  static constexpr int nd = sum(nds);
  static_assert(nz != Eigen::Dynamic && nd != Eigen::Dynamic,
                "dobc::ObserverBank: the observers must have fixed sizes");
  using Input = Input_;
  using Measurement = Measurement_;
  using State = Eigen::Matrix<double, nz, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;

  /// @param chans the observers with their selectors (dobc::channel())
  /// @throws only what moving the observers throws
  explicit ObserverBank(Chans... chans) : ch_(std::move(chans)...) { refresh(); }

  // continuous form
  /// Continuous form: the stacked derivative [dz_1; ...; dz_m].
  /// @param t time
  /// @param z the stacked state
  /// @param u the loop's input (each observer gets its selection)
  /// @param y the loop's measurement (each observer gets its selection)
  /// @return dz/dt; throws only what the observers' derivative() throws
  State derivative(double t, const State& z, const Input& u, const Measurement& y) const {
    State dz;
    each([&](auto k, const auto& c) {
      constexpr std::size_t K = decltype(k)::value;
      using O = std::decay_t<decltype(c.observer)>;
      dz.template segment<O::nz>(offset<K>(nzs)) = c.observer.derivative(
          t, typename O::State(z.template segment<O::nz>(offset<K>(nzs))),
          typename O::Input(c.input(u)), typename O::Measurement(c.measurement(y)));
    });
    return dz;
  }
  /// Continuous form: the stacked estimate [d̂_1(z_1, y_1); ...; d̂_m(z_m, y_m)].
  /// @param z the stacked state
  /// @param y the loop's measurement
  /// @return d̂; throws only what the observers' disturbance_output() throws
  Disturbance disturbance_output(const State& z, const Measurement& y) const {
    Disturbance d;
    each([&](auto k, const auto& c) {
      constexpr std::size_t K = decltype(k)::value;
      using O = std::decay_t<decltype(c.observer)>;
      d.template segment<O::Disturbance::RowsAtCompileTime>(offset<K>(nds)) =
          c.observer.disturbance_output(
              typename O::State(z.template segment<O::nz>(offset<K>(nzs))),
              typename O::Measurement(c.measurement(y)));
    });
    return d;
  }

  // sampled form
  /// Steps every observer; each holds its own state when it rejects its data.
  /// @param dt sample time
  /// @param u  the loop's input applied over the interval
  /// @param y  the loop's measurement
  /// @return the first status that is not ok (ok if all observers accepted the sample); never
  ///         throws (noexcept), allocation-free for fixed sizes
  StepStatus step(double dt, const Input& u, const Measurement& y) noexcept {
    StepStatus st = StepStatus::ok;
    each_mut([&](auto, auto& c) {
      using O = std::decay_t<decltype(c.observer)>;
      const StepStatus s = c.observer.step(dt, typename O::Input(c.input(u)),
                                           typename O::Measurement(c.measurement(y)));
      if (st == StepStatus::ok) st = s;
    });
    refresh();
    return st;
  }
  /// @return the stacked estimate d̂ at the newest sample; never throws
  const Disturbance& disturbance_estimate() const { return dist_; }
  /// @return the stacked state z; never throws
  const State& state() const { return z_; }
  /// @return the first observer's clock; never throws
  double time() const { return std::get<0>(ch_).observer.time(); }
  /// Sets every observer's clock.
  /// @param t the time
  /// @throws whatever the observers' set_time() throws
  void set_time(double t) {
    each_mut([&](auto, auto& c) { c.observer.set_time(t); });
  }
  /// Writes back the stacked state (continuous form).
  /// @param t time
  /// @param z the stacked state [z_1; ...; z_m]
  /// @param y the loop's measurement
  /// @throws whatever the observers' set_state() throws
  void set_state(double t, const State& z, const Measurement& y) {
    each_mut([&](auto k, auto& c) {
      constexpr std::size_t K = decltype(k)::value;
      using O = std::decay_t<decltype(c.observer)>;
      c.observer.set_state(t, typename O::State(z.template segment<O::nz>(offset<K>(nzs))),
                           typename O::Measurement(c.measurement(y)));
    });
    refresh();
  }

  /// The k-th observer.
  /// @return a reference to it; never throws
  template <std::size_t K>
  auto& observer() {
    return std::get<K>(ch_).observer;
  }
  /// The k-th observer (const).
  /// @return a reference to it; never throws
  template <std::size_t K>
  const auto& observer() const {
    return std::get<K>(ch_).observer;
  }

 private:
  template <class F>
  void each(F&& f) const {
    each_impl(f, std::index_sequence_for<Chans...>{});
  }
  template <class F>
  void each_mut(F&& f) {
    each_mut_impl(f, std::index_sequence_for<Chans...>{});
  }
  template <class F, std::size_t... K>
  void each_impl(F& f, std::index_sequence<K...>) const {
    (f(std::integral_constant<std::size_t, K>{}, std::get<K>(ch_)), ...);
  }
  template <class F, std::size_t... K>
  void each_mut_impl(F& f, std::index_sequence<K...>) {
    (f(std::integral_constant<std::size_t, K>{}, std::get<K>(ch_)), ...);
  }
  void refresh() noexcept {
    each([&](auto k, const auto& c) {
      constexpr std::size_t K = decltype(k)::value;
      using O = std::decay_t<decltype(c.observer)>;
      z_.template segment<O::nz>(offset<K>(nzs)) = c.observer.state();
      dist_.template segment<O::Disturbance::RowsAtCompileTime>(offset<K>(nds)) =
          c.observer.disturbance_estimate();
    });
  }

  std::tuple<Chans...> ch_;
  State z_;
  Disturbance dist_;
};

/// `auto bank = dobc::make_observer_bank<Input, Measurement>(dobc::channel(...), ...);`
/// @param chans the observers with their selectors (dobc::channel())
/// @return the bank; throws only what moving the observers throws
template <class Input, class Measurement, class... Chans>
ObserverBank<Input, Measurement, Chans...> make_observer_bank(Chans... chans) {
  return ObserverBank<Input, Measurement, Chans...>(std::move(chans)...);
}

}  // namespace dobc
