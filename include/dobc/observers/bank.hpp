#pragma once
/// @file
/// Composition of observers: an ObserverBank runs several observers side by side as one
/// observer of the concept (docs/design.md), each on its own channels of the loop's input and
/// measurement — two SISO DOBs of a 2x2 process (Chapter 11), the speed and current ESOs of a
/// motor drive (Chapter 13). Its disturbance estimate is the concatenation
/// @f$ \hat d = [\hat d_1; \dots; \hat d_m] @f$, its state @f$ z = [z_1; \dots; z_m] @f$;
/// `step()` steps every observer (allocation-free for fixed sizes) and accepts the sample
/// whole or rejects it whole (docs/design.md, the run-time contract): when an observer rejects,
/// the observers stepped before it are restored (their snapshots), so that every observer,
/// the stacked state and the estimate are as before the call, and its status is returned.
/// The selectors are checked: a `Channels<I...>` index beyond a fixed-size vector does not
/// compile (static_assert), and with run-time-sized loop vectors `step()` rejects a vector too
/// short for a selector (or, for `AllChannels`, not of the observer's size) with
/// `StepStatus::rejected_size` before anything is read.
#include <array>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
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
  /// Whether a vector of compile-time size N can feed an observer vector of size Want (both
  /// may be Eigen::Dynamic: checked at run time by fits()).
  template <int N, int Want>
  static constexpr bool fits_size() {
    return N == Eigen::Dynamic || Want == Eigen::Dynamic || N == Want;
  }
  /// @param v    the vector
  /// @param want the size of the observer's vector (Eigen::Dynamic: any)
  /// @return whether v has that size; never throws
  template <class V>
  static bool fits(const V& v, Eigen::Index want) noexcept {
    return want == Eigen::Dynamic || v.size() == want;
  }
};
/// Selector of the entries I... of a vector, as a fixed-size vector.
template <int... I>
struct Channels {
  static_assert(sizeof...(I) >= 1, "dobc::Channels<I...>: select at least one channel");
  static_assert(((I >= 0) && ...), "dobc::Channels<I...>: channel indices must be >= 0");
  static constexpr int size = static_cast<int>(sizeof...(I));
  /// The largest selected index.
  static constexpr int max_index() {
    int m = 0;
    ((m = I > m ? I : m), ...);
    return m;
  }
  /// Whether a vector of compile-time size N (Eigen::Dynamic: checked by fits()) has every
  /// selected channel.
  template <int N, int Want = size>
  static constexpr bool fits_size() {
    return N == Eigen::Dynamic || max_index() < N;
  }
  /// @param v the vector
  /// @return whether v has every selected channel (max(I...) < v.size()); never throws
  template <class V>
  static bool fits(const V& v, Eigen::Index = 0) noexcept {
    return max_index() < v.size();
  }
  /// @param v the vector (at least max(I...) + 1 entries; with a run-time size, a missing
  ///          channel reads as NaN, never out of bounds)
  /// @return [v(I)...] in v's scalar; never throws
  template <class V>
  Eigen::Matrix<typename V::Scalar, size, 1> operator()(const V& v) const noexcept {
    static_assert(fits_size<V::SizeAtCompileTime>(),
                  "dobc::Channels<I...>: a channel index is out of range of the vector it "
                  "selects from (every index must be below the vector's size)");
    using S = typename V::Scalar;
    Eigen::Matrix<S, size, 1> out;
    int k = 0;
    if constexpr (V::SizeAtCompileTime == Eigen::Dynamic) {
      const Eigen::Index n = v.size();
      ((out(k++) = I < n ? v(I) : std::numeric_limits<S>::quiet_NaN()), ...);
    } else {
      ((out(k++) = v(I)), ...);
    }
    return out;
  }
};

namespace detail {
template <class Sel, class = void>
struct selector_checks : std::false_type {};
template <class Sel>
struct selector_checks<Sel, std::void_t<decltype(Sel::template fits_size<1, 1>())>>
    : std::true_type {};
/// A selector Sel on a vector type V for an observer vector type W fits at compile time
/// (selectors of the user's own types: always).
template <class Sel, class V, class W>
constexpr bool selector_fits() {
  if constexpr (selector_checks<Sel>::value)
    return Sel::template fits_size<V::SizeAtCompileTime, W::SizeAtCompileTime>();
  else return true;
}
/// The run-time check of a selector (selectors of the user's own types: always true).
template <class Sel, class W, class V>
bool selector_fits(const Sel& sel, const V& v) noexcept {
  if constexpr (selector_checks<Sel>::value) {
    (void)sel;
    return Sel::fits(v, W::SizeAtCompileTime);
  } else {
    (void)sel;
    (void)v;
    return true;
  }
}
}  // namespace detail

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
  /// the run-time scalar: that of the observers (double or float; a mix is a compile error)
  using Scalar = typename decltype(std::tuple_element_t<0, std::tuple<Chans...>>::observer)::State::Scalar;
  static_assert((std::is_same<typename decltype(Chans::observer)::State::Scalar, Scalar>::value && ...),
                "dobc::ObserverBank: the observers must have one scalar (all double or all float)");
  using State = Eigen::Matrix<Scalar, nz, 1>;
  using Disturbance = Eigen::Matrix<Scalar, nd, 1>;
  static_assert((detail::selector_fits<decltype(Chans::input), Input_,
                                       typename decltype(Chans::observer)::Input>() && ...),
                "dobc::ObserverBank: an input selector does not fit the loop's Input (a "
                "Channels<I...> index out of range, or AllChannels on a vector of another size "
                "than the observer's input)");
  static_assert((detail::selector_fits<decltype(Chans::measurement), Measurement_,
                                       typename decltype(Chans::observer)::Measurement>() && ...),
                "dobc::ObserverBank: a measurement selector does not fit the loop's Measurement "
                "(a Channels<I...> index out of range, or AllChannels on a vector of another "
                "size than the observer's measurement)");

  /// @param chans the observers with their selectors (dobc::channel())
  /// @throws only what moving the observers throws (std::bad_alloc for the rollback storage)
  explicit ObserverBank(Chans... chans)
      : ch_(std::move(chans)...), cp_(make_checkpoints(std::index_sequence_for<Chans...>{})) {
    refresh();
  }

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
  /// Steps every observer, all or nothing: when one rejects the sample, the observers stepped
  /// before it are restored and the bank is as before the call.
  /// @param dt sample time
  /// @param u  the loop's input applied over the interval
  /// @param y  the loop's measurement
  /// @return ok if every observer accepted the sample; rejected_size if u or y is too short
  ///         for a selector (run-time sizes; nothing stepped); else the status of the first
  ///         observer that rejected it; never throws (noexcept), allocation-free for fixed
  ///         sizes
  StepStatus step(double dt, const Input& u, const Measurement& y) noexcept {
    if (!sizes_fit(u, y)) return StepStatus::rejected_size;
    StepStatus st = StepStatus::ok;
    std::size_t stepped = 0;
    each_mut([&](auto k, auto& c) {
      constexpr std::size_t K = decltype(k)::value;
      using O = std::decay_t<decltype(c.observer)>;
      if (st != StepStatus::ok) return;
      if constexpr (K + 1 < sizeof...(Chans)) std::get<K>(cp_).save(c.observer);
      const StepStatus s = c.observer.step(dt, typename O::Input(c.input(u)),
                                           typename O::Measurement(c.measurement(y)));
      if (s == StepStatus::ok) ++stepped;
      else st = s;
    });
    if (st != StepStatus::ok) {
      each_mut([&](auto k, auto& c) {
        constexpr std::size_t K = decltype(k)::value;
        if constexpr (K + 1 < sizeof...(Chans))
          if (K < stepped) std::get<K>(cp_).restore(c.observer);
      });
      return st;
    }
    refresh();
    return st;
  }

  /// The run-time state of the bank: the snapshots of its observers (docs/design.md, the
  /// run-time contract, item 3); the stacked state and estimate follow from them.
  struct Snapshot {
    std::tuple<detail::Checkpoint<decltype(Chans::observer)>...> observers;
  };
  /// A snapshot sized for this bank (may allocate: take it at construction time).
  /// @return the snapshot; never throws (beyond std::bad_alloc)
  Snapshot snapshot() const { return Snapshot{make_checkpoints(std::index_sequence_for<Chans...>{})}; }
  /// Saves every observer's run-time state into s (a snapshot() of this bank: no allocation).
  /// @param s receives the observers' states; never throws
  void save(Snapshot& s) const noexcept {
    each([&](auto k, const auto& c) { std::get<decltype(k)::value>(s.observers).save(c.observer); });
  }
  /// Restores every observer from s; the stacked state and estimate follow (no allocation).
  /// @param s a snapshot of this bank; never throws
  void restore(const Snapshot& s) noexcept {
    each_mut([&](auto k, auto& c) { std::get<decltype(k)::value>(s.observers).restore(c.observer); });
    refresh();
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
  /// @throws dobc::invalid_argument naming "y" (run-time size too short for a selector; nothing
  ///         changed), or whatever the observers' set_state() throws
  void set_state(double t, const State& z, const Measurement& y) {
    validate::require(measurement_fits(y), "y", "is too short for the bank's channel selectors");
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
  template <std::size_t... K>
  std::tuple<detail::Checkpoint<decltype(Chans::observer)>...> make_checkpoints(
      std::index_sequence<K...>) const {
    return std::tuple<detail::Checkpoint<decltype(Chans::observer)>...>(
        detail::Checkpoint<decltype(Chans::observer)>(std::get<K>(ch_).observer)...);
  }
  bool measurement_fits(const Measurement& y) const noexcept {
    bool ok = true;
    each([&](auto, const auto& c) {
      using O = std::decay_t<decltype(c.observer)>;
      ok = ok && detail::selector_fits<std::decay_t<decltype(c.measurement)>,
                                       typename O::Measurement>(c.measurement, y);
    });
    return ok;
  }
  bool sizes_fit(const Input& u, const Measurement& y) const noexcept {
    if constexpr (Input::SizeAtCompileTime != Eigen::Dynamic &&
                  Measurement::SizeAtCompileTime != Eigen::Dynamic) {
      (void)u;
      (void)y;
      return true;  // checked at compile time (the static_asserts above)
    } else {
      bool ok = measurement_fits(y);
      each([&](auto, const auto& c) {
        using O = std::decay_t<decltype(c.observer)>;
        ok = ok && detail::selector_fits<std::decay_t<decltype(c.input)>, typename O::Input>(
                       c.input, u);
      });
      return ok;
    }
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
  std::tuple<detail::Checkpoint<decltype(Chans::observer)>...> cp_;  // step()'s rollback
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
