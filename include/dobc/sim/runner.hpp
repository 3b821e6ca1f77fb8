#pragma once
/// @file
/// The closed-loop runner: plant + observer + control law + disturbance, advanced by one
/// fixed-step integrator (see docs/design.md for the plant / observer / law concepts).
///
/// - Continuous mode (`run_continuous`): plant and observer states are stacked into one
///   vector s = [x; z] and integrated together:
///   @f[ \dot x = f(t, x, u, d(t)),\quad \dot z = \phi(t, z, u, y),\quad
///       y = h(t, x, 0, d),\quad u = \mathrm{sat}(\kappa(t, y, \hat d(z, y))) @f]
///   The control is algebraic, so the plant output must not depend on u (no feedthrough in
///   the measurement the law uses).
/// - Sampled-data mode (`run_sampled`): at every sample t_k = t0 + k Ts the measurement y_k is
///   taken, the observer's own `step(Ts, u_{k-1}, y_k)` runs with the input that was applied
///   over the last interval (after saturation), the law gives u_k, and u_k is held (ZOH) while
///   the plant is sub-stepped `substeps` times over [t_k, t_{k+1}].
///
/// The runner never writes files; `on_sample(const Sample&)` receives every recorded sample.
#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "dobc/core/integrators.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace sim {

/// The observer to use when a loop has none: no state, an empty estimate.
template <class Plant>
struct NoObserver {
  static constexpr int nz = 0;
  static constexpr int nd = 0;
  using State = Eigen::Matrix<double, 0, 1>;
  using Input = typename Plant::Input;
  using Measurement = typename Plant::Output;
  using Disturbance = Eigen::Matrix<double, 0, 1>;
  State derivative(double, const State&, const Input&, const Measurement&) const {
    return State();
  }
  Disturbance disturbance_output(const State&, const Measurement&) const { return Disturbance(); }
  StepStatus step(double, const Input&, const Measurement&) noexcept { return StepStatus::ok; }
  const Disturbance& disturbance_estimate() const { return est_; }
  const State& state() const { return z_; }
  void reset(const State& = State(), double = 0.0) {}

 private:
  State z_;
  Disturbance est_;
};

namespace detail {
/// What the law receives as its "estimate" (interim, until the runner is rewritten): the
/// disturbance estimate d̂, except for observers that also estimate plant states (a
/// `StateEstimate` type: the ESO and the extended high-gain observer), whose laws use the
/// whole observer state z = [x̂; d̂].
template <class Observer, class = void>
struct LawEstimate {
  using type = typename Observer::Disturbance;
  template <class Z, class Y>
  static type continuous(const Observer& o, const Z& z, const Y& y) {
    return o.disturbance_output(z, y);
  }
  static const type& sampled(const Observer& o) { return o.disturbance_estimate(); }
};
template <class Observer>
struct LawEstimate<Observer, std::void_t<typename Observer::StateEstimate>> {
  using type = typename Observer::State;
  template <class Z, class Y>
  static type continuous(const Observer&, const Z& z, const Y&) {
    return z;
  }
  static const type& sampled(const Observer& o) { return o.state(); }
};
}  // namespace detail

/// Identity input map (no saturation).
struct NoSaturation {
  template <class U>
  const U& operator()(const U& u) const {
    return u;
  }
};

/// Symmetric or asymmetric elementwise saturation of the input.
template <class Input>
struct Saturation {
  Input lo, hi;
  Input operator()(const Input& u) const { return u.cwiseMax(lo).cwiseMin(hi); }
};

/// What the runner reports at every recorded time.
template <class Plant, class Observer>
struct Sample {
  double t;
  typename Plant::State x;
  typename Observer::State z;
  typename Plant::Output y;
  typename Plant::Input u;  ///< the input applied to the plant (after saturation)
  typename Plant::Disturbance d;
  typename detail::LawEstimate<Observer>::type estimate;  ///< see detail::LawEstimate
};

/// A plant, an observer (or NoObserver), a control law `u = law(t, y, estimate)`, a
/// disturbance signal `d(t)` (a double for nd = 1, or a Disturbance vector) and an optional
/// input saturation, held by value.
template <class Plant, class Observer, class Law, class Dist, class Sat = NoSaturation,
          class Stepper = Rk4>
class ClosedLoop {
 public:
  using X = typename Plant::State;
  using Z = typename Observer::State;
  using U = typename Plant::Input;
  using Y = typename Plant::Output;
  using D = typename Plant::Disturbance;
  using Est = typename detail::LawEstimate<Observer>::type;
  static constexpr int nx = Plant::nx;
  static constexpr int nz = Observer::nz;
  static constexpr int ns =
      (nx == Eigen::Dynamic || nz == Eigen::Dynamic) ? Eigen::Dynamic : nx + nz;
  using S = Eigen::Matrix<double, ns, 1>;
  using SampleT = Sample<Plant, Observer>;

  static constexpr bool compatible(int a, int b) {
    return a == Eigen::Dynamic || b == Eigen::Dynamic || a == b;
  }
  static_assert(compatible(Observer::Measurement::RowsAtCompileTime, Plant::ny),
                "dobc: observer Measurement size must equal the plant output size ny");
  static_assert(compatible(Observer::Input::RowsAtCompileTime, Plant::nu),
                "dobc: observer Input size must equal the plant input size nu");

  ClosedLoop(Plant plant, Observer observer, Law law, Dist dist, Sat sat = Sat())
      : plant_(std::move(plant)),
        obs_(std::move(observer)),
        law_(std::move(law)),
        dist_(std::move(dist)),
        sat_(std::move(sat)) {}

  const Plant& plant() const { return plant_; }
  Observer& observer() { return obs_; }

  /// Disturbance at time t as a Disturbance vector.
  D disturbance(double t) const {
    using R = decltype(dist_(t));
    if constexpr (std::is_convertible_v<R, double> && !std::is_base_of_v<Eigen::EigenBase<R>, R>) {
      D d;
      d.setConstant(static_cast<double>(dist_(t)));
      return d;
    } else {
      return D(dist_(t));
    }
  }

  /// Continuous mode from t0 to tf with step h; `on_sample` is called at t0 and after every
  /// `record_every`-th step. Returns the final stacked state [x; z].
  template <class OnSample>
  S run_continuous(double t0, double tf, double h, const X& x0, const Z& z0,
                   OnSample&& on_sample, int record_every = 1) {
    validate::finite(t0, "t0");
    validate::require(std::isfinite(tf) && tf > t0, "tf", "must be finite and > t0");
    validate::positive(h, "h");
    validate::require(record_every >= 1, "record_every", "must be >= 1");
    validate::finite(x0, "x0");
    validate::finite(z0, "z0");
    S s(x0.size() + z0.size());
    s.head(x0.size()) = x0;
    s.tail(z0.size()) = z0;
    const Eigen::Index nxr = x0.size(), nzr = z0.size();
    auto signals_at = [&](double t, const S& st, X& x, Z& z, Y& y, U& u, D& d, Est& e) {
      x = st.head(nxr);
      z = st.tail(nzr);
      d = disturbance(t);
      U zero_u;
      zero_u.setZero(plant_input_size(x));
      y = plant_.output(t, x, zero_u, d);
      e = detail::LawEstimate<Observer>::continuous(obs_, z, y);
      u = sat_(law_(t, y, e));
    };
    auto rhs = [&](double t, const S& st) {
      X x;
      Z z;
      Y y;
      U u;
      D d;
      Est e;
      signals_at(t, st, x, z, y, u, d, e);
      S ds(st.size());
      ds.head(nxr) = plant_.derivative(t, x, u, d);
      ds.tail(nzr) = obs_.derivative(t, z, u, y);
      return ds;
    };
    const long n = static_cast<long>(std::ceil((tf - t0) / h - 1e-9));
    const double hk = (tf - t0) / static_cast<double>(n);
    StepScratch<S> scratch(s);
    SampleT smp;
    auto emit = [&](double t) {
      smp.t = t;
      signals_at(t, s, smp.x, smp.z, smp.y, smp.u, smp.d, smp.estimate);
      on_sample(static_cast<const SampleT&>(smp));
    };
    emit(t0);
    for (long k = 0; k < n; ++k) {
      const double t = t0 + static_cast<double>(k) * hk;
      Stepper::step(rhs, t, s, hk, scratch);
      if ((k + 1) % record_every == 0 || k + 1 == n) emit(t0 + static_cast<double>(k + 1) * hk);
    }
    return s;
  }

  /// Sampled-data mode from t0 to tf with sample time Ts; the plant is integrated with
  /// `substeps` steps per sample while u is held. The observer starts from z0 (reset) and
  /// runs its own step(). `on_sample` is called at every sample.
  template <class OnSample>
  X run_sampled(double t0, double tf, double Ts, int substeps, const X& x0, const Z& z0,
                OnSample&& on_sample) {
    validate::finite(t0, "t0");
    validate::require(std::isfinite(tf) && tf > t0, "tf", "must be finite and > t0");
    validate::positive(Ts, "Ts");
    validate::require(substeps >= 1, "substeps", "must be >= 1");
    validate::finite(x0, "x0");
    validate::finite(z0, "z0");
    obs_.reset(z0);
    X x = x0;
    const long n = static_cast<long>(std::ceil((tf - t0) / Ts - 1e-9));
    const double h = Ts / substeps;
    StepScratch<X> scratch(x);
    SampleT smp;
    U u;
    for (long k = 0; k <= n; ++k) {
      const double t = t0 + static_cast<double>(k) * Ts;
      smp.t = t;
      smp.d = disturbance(t);
      U u_prev = k == 0 ? U(U::Zero(plant_input_size(x))) : u;
      smp.y = plant_.output(t, x, u_prev, smp.d);
      if (k == 0) {
        smp.estimate = detail::LawEstimate<Observer>::continuous(obs_, obs_.state(), smp.y);
      } else {
        obs_.step(Ts, u_prev, smp.y);
        smp.estimate = detail::LawEstimate<Observer>::sampled(obs_);
      }
      u = sat_(law_(t, smp.y, smp.estimate));
      smp.x = x;
      smp.z = obs_.state();
      smp.u = u;
      on_sample(static_cast<const SampleT&>(smp));
      if (k == n) break;
      auto rhs = [&](double tt, const X& xx) { return plant_.derivative(tt, xx, u, disturbance(tt)); };
      for (int j = 0; j < substeps; ++j) Stepper::step(rhs, t + j * h, x, h, scratch);
    }
    return x;
  }

 private:
  Eigen::Index plant_input_size(const X&) const {
    if constexpr (Plant::nu == Eigen::Dynamic) return plant_.nu_runtime();
    else return Plant::nu;
  }
  Plant plant_;
  Observer obs_;
  Law law_;
  Dist dist_;
  Sat sat_;
};

/// Deduction helper: `auto loop = make_closed_loop(plant, observer, law, dist[, sat]);`
template <class Plant, class Observer, class Law, class Dist, class Sat = NoSaturation>
ClosedLoop<Plant, Observer, Law, Dist, Sat> make_closed_loop(Plant p, Observer o, Law l, Dist d,
                                                              Sat s = Sat()) {
  return ClosedLoop<Plant, Observer, Law, Dist, Sat>(std::move(p), std::move(o), std::move(l),
                                                      std::move(d), std::move(s));
}

}  // namespace sim
}  // namespace dobc
