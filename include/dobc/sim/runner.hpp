#pragma once
/// @file
/// The closed-loop simulator: a plant driven by the deployable dobc::Loop (loop/loop.hpp),
/// with a disturbance signal, a reference signal, a sensor slot (a measurement map separate
/// from the performance output, optional seeded measurement noise, per-channel measurement dead
/// time in whole samples) and an actuator slot
/// (per-channel input dead time; the magnitude and rate limits belong to the loop, which
/// knows what it applied). See docs/runner.md.
///
/// - **Sampled-data mode** (`run_sampled`, what a target does): at t_k = t0 + k Ts the sensor
///   measures y_k (with the input acting on the plant just before t_k), the loop's
///   `update(t_k, y_k, r_k)` returns u_k (its controller steps its observers with u_{k-1}), u_k
///   is held (ZOH) and, after its dead time, drives the plant, integrated with `substeps`
///   fixed steps per sample. The loop is started with `start(t0, u_prev)`: observers keep their
///   configured state and operating point.
/// - **Continuous mode** (`run_continuous`): plant and controller states (observers included)
///   are stacked, s = [x; c], and integrated together:
///   @f[ \dot x = f(t, x, u, d),\quad \dot c = \kappa_c(t, c, y_m, r, u),\quad
///       u = \mathrm{sat}(\kappa_u(t, c, y_m, r)),\quad y_m = h_m(t, x, u^-, d) @f]
///   where u⁻ is the applied input of the last stage of the previous integration step (a
///   measurement with feedthrough is an algebraic loop; the performance output uses the exact
///   u, and at every recorded sample u⁻ is the exact u). Rate limits,
///   dead time and noise have no continuous form: use run_sampled.
///
/// Both modes land a step exactly on every breakpoint of the disturbance, the reference and
/// the plant (`next_breakpoint(t)`, signals.hpp) and on every switch of a delayed input, and
/// evaluate the step ending there with the left limit. Both stop at the first non-finite plant
/// or controller state and say so in the RunResult.
///
/// Runs repeat: every run starts from the loop's run-time state as it was when the first run
/// of this Simulation began (the configured state, a Loop::Snapshot), so two runs of one
/// object give the same numbers. `resume()` makes the next run continue from the state the
/// last run ended in instead; `reconfigure()` takes the loop's present state as the new
/// configured state (after changing it through loop()).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dobc/core/entries.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/sim/discontinuity.hpp"
#include "dobc/sim/signals.hpp"

namespace dobc {

namespace sim {

/// The default sensor: the plant's own output, y_m = plant.output(t, x, u, d).
struct PlantOutput {};

/// How a run ended.
enum class RunStatus { ok, nonfinite_state };

/// What a run returns: the final plant state and what happened.
template <class X>
struct RunResult {
  X x;                       ///< plant state at the end (or at the last finite sample)
  RunStatus status = RunStatus::ok;
  double t_end = 0.0;        ///< time of the last recorded sample
  double t_nonfinite = std::numeric_limits<double>::quiet_NaN();  ///< first non-finite state
  long samples = 0;          ///< samples recorded
  /// check_discontinuities(true) only: the start t of the first integration step whose local
  /// error estimate jumped by orders of magnitude (a discontinuity that no breakpoint declared,
  /// in [t, t + h]; NaN if none), and the number of such steps (sim/discontinuity.hpp)
  double t_suspected_discontinuity = std::numeric_limits<double>::quiet_NaN();
  long suspected_discontinuities = 0;  ///< see t_suspected_discontinuity
  /// samples the loop rejected (a non-finite measurement, an observer's wrong sample time, a
  /// non-finite command, ...: Loop::status())
  long rejected_samples = 0;
  /// @return true if the run reached tf with finite states and the loop rejected no sample;
  ///         never throws
  bool ok() const { return status == RunStatus::ok && rejected_samples == 0; }
  /// @return true if the run reached tf with finite states (rejected samples or not); never
  ///         throws
  bool finished() const { return status == RunStatus::ok; }
};

/// What the runner reports at every recorded time.
template <class Plant, class LoopT>
struct Sample {
  using Measurement = typename LoopT::Measurement;
  using Reference = typename LoopT::Reference;
  double t = 0.0;
  typename Plant::State x;
  typename Plant::Output y;     ///< performance output, plant.output(t, x, u_plant, d)
  Measurement y_meas;           ///< what the loop measured (sensor map, noise)
  Reference r{};                ///< reference
  typename Plant::Input u_cmd;  ///< controller command (before the limits)
  typename Plant::Input u;      ///< input applied by the loop (after the limits)
  typename Plant::Input u_plant;  ///< input acting on the plant (after the dead time)
  typename Plant::Disturbance d;
  const LoopT* loop = nullptr;  ///< the loop, its controller and observers at time t
};

/// Plant + loop + disturbance + reference (+ sensor map), held by value.
template <class Plant, class LoopT, class Dist, class Ref, class Sensor = PlantOutput,
          class Stepper = Rk4>
class Simulation {
 public:
  using X = typename Plant::State;
  using U = typename Plant::Input;
  using Yp = typename Plant::Output;
  using D = typename Plant::Disturbance;
  using Y = typename LoopT::Measurement;
  using R = typename LoopT::Reference;
  using C = typename LoopT::State;
  static constexpr int nx = Plant::nx;
  static constexpr int nc = LoopT::nc;
  static constexpr int ns = detail::size_sum(nx, nc);
  using S = Eigen::Matrix<double, ns, 1>;
  using SampleT = Sample<Plant, LoopT>;
  /// Run-time sizes somewhere: the runner's steps then go through storage sized once per run
  /// and the in-place forms of the parts (plant derivative(t, x, u, d, dx) and
  /// output(t, x, u, d, y), the loop's output and derivative into pre-sized vectors: no
  /// allocation per step or sample); with fixed sizes through locals.
  static constexpr bool runtime_sized = detail::any_runtime_sized<X, U, Yp, D, Y, R, C>();

  static_assert(detail::sizes_compatible(LoopT::Input::RowsAtCompileTime, Plant::nu),
                "dobc::sim::Simulation: the loop's Input must have the plant's nu channels");
  static_assert(!std::is_same_v<Sensor, PlantOutput> ||
                    detail::sizes_compatible(Y::RowsAtCompileTime, Plant::ny),
                "dobc::sim::Simulation: the loop's Measurement size must equal the plant output "
                "size ny (or give a sensor map)");
  // a jump the runner does not know of is integrated across (issue 27 item 14): a raw callable
  // must say how it treats breakpoints
  static_assert(signals::declares_breakpoints<Dist>,
                "dobc::sim::Simulation: the disturbance is a raw callable that does not say how it "
                "treats breakpoints: wrap it in signals::with_breakpoints(f, {t1, ...}) (the times "
                "of its jumps and kinks) or signals::smooth(f) (none)");
  static_assert(signals::declares_breakpoints<Ref>,
                "dobc::sim::Simulation: the reference is a raw callable that does not say how it "
                "treats breakpoints: wrap it in signals::with_breakpoints(f, {t1, ...}) (the times "
                "of its jumps and kinks) or signals::smooth(f) (none)");

  /// @param plant  the plant model
  /// @param loop   the deployable loop (controller configured, observers initialised)
  /// @param dist   the disturbance signal, d(t) (a double for nd = 1, or a Disturbance vector)
  /// @param ref    the reference signal, r(t)
  /// @param sensor the measurement map y_m = sensor(t, x, u, d) (PlantOutput by default)
  /// @throws only what moving the arguments throws
  Simulation(Plant plant, LoopT loop, Dist dist, Ref ref, Sensor sensor = Sensor())
      : plant_(std::move(plant)), loop_(std::move(loop)), dist_(std::move(dist)),
        ref_(std::move(ref)), sensor_(std::move(sensor)) {}

  /// @return the plant; never throws
  Plant& plant() { return plant_; }
  /// @return the plant; never throws
  const Plant& plant() const { return plant_; }
  /// @return the loop; never throws
  LoopT& loop() { return loop_; }
  /// @return the loop; never throws
  const LoopT& loop() const { return loop_; }
  /// The next run continues from the state the last run ended in (once; later runs start
  /// from the configured state again). Without it every run starts from the configured state.
  /// @return *this
  Simulation& resume() {
    resume_ = true;
    return *this;
  }
  /// Takes the loop's present run-time state (after changes made through loop()) as the
  /// configured state that every later run starts from.
  /// @return *this; throws only what copying the loop's state throws (run-time sizes)
  Simulation& reconfigure() {
    configured_.reset();
    return *this;
  }

  /// Per-channel input dead time θ_i >= 0 [s] (sampled mode; exact for the held input, any
  /// fractional delay).
  /// @param theta the dead time of each input channel, >= 0
  /// @return *this
  /// @throws dobc::invalid_argument naming "input_delay" (an entry negative or not finite)
  Simulation& input_delay(const U& theta) {
    for (Eigen::Index i = 0; i < theta.size(); ++i)
      validate::nonnegative(theta(i), "input_delay");
    delay_ = theta;
    delayed_ = theta.size() > 0 && theta.maxCoeff() > 0.0;
    return *this;
  }
  /// The same dead time θ >= 0 on every input channel.
  /// @param theta the dead time, >= 0
  /// @return *this
  /// @throws dobc::invalid_argument naming "input_delay" (negative or not finite)
  Simulation& input_delay(double theta) { return input_delay(U::Constant(plant_nu(), theta)); }
  /// Per-channel measurement dead time θ_i >= 0 [s] (sampled mode): the loop measures
  /// channel i as it was θ_i earlier, y_m,i(t_k) = y_m,i(t_k − θ_i), and before t0 + θ_i as at
  /// t0 (the process at rest before the run). Each θ_i must be a whole number of samples of the
  /// run's Ts (run_sampled() checks it). A transport delay between the plant's input and one
  /// measured output, e.g. the level of Chapter 10 behind a fast inner flow loop, whose
  /// measurement must not be delayed (input_delay() delays every loop through that input).
  /// @param theta the dead time of each measured channel, >= 0
  /// @return *this
  /// @throws dobc::invalid_argument naming "measurement_delay" (an entry negative or not
  ///         finite)
  Simulation& measurement_delay(const Y& theta) {
    for (Eigen::Index i = 0; i < theta.size(); ++i)
      validate::nonnegative(theta(i), "measurement_delay");
    y_delay_ = theta;
    y_delayed_ = theta.size() > 0 && theta.maxCoeff() > 0.0;
    return *this;
  }
  /// White Gaussian measurement noise, standard deviation sigma per channel, seeded: the same
  /// seed gives the same run (sampled mode).
  /// @param sigma the standard deviation of each measured channel, >= 0
  /// @param seed  the seed of the generator (reseeded at every run_sampled())
  /// @return *this
  /// @throws dobc::invalid_argument naming "noise_sigma" (an entry negative or not finite)
  Simulation& measurement_noise(const Y& sigma, std::uint64_t seed) {
    for (Eigen::Index i = 0; i < sigma.size(); ++i)
      validate::nonnegative(sigma(i), "noise_sigma");
    noise_sigma_ = sigma;
    noise_seed_ = seed;
    noisy_ = true;
    return *this;
  }

  /// The optional check for a discontinuity between breakpoints (off by default, and then
  /// one test per step): each integration step is taken a second time, by RK4 on a copy, and
  /// the second difference of its stages watched (sim/discontinuity.hpp); the RunResult
  /// reports the first step whose local error estimate jumps by orders of magnitude
  /// (t_suspected_discontinuity) and how many did (suspected_discontinuities).
  /// @param on check or not
  /// @return *this; never throws
  Simulation& check_discontinuities(bool on = true) noexcept {
    check_disc_ = on;
    return *this;
  }

  /// Disturbance at time t as a Disturbance vector.
  /// @param t the time
  /// @return d(t); throws only what the signal throws
  D disturbance(double t) const {
    using Rt = std::decay_t<decltype(dist_(t))>;
    if constexpr (detail::is_eigen_v<Rt>) {
      return D(dist_(t));
    } else {
      static_assert(Plant::nd == 1,
                    "dobc::sim: a scalar disturbance signal needs a plant with nd == 1; "
                    "give a signal returning a Disturbance vector");
      return D::Constant(1, static_cast<double>(dist_(t)));
    }
  }
  /// Reference at time t.
  /// @param t the time
  /// @return r(t) as the loop's Reference type; throws only what the signal throws
  R reference(double t) const { return detail_reference(t); }

  /// Continuous mode from t0 to tf, recording at t0 and at every `record_every`-th step of
  /// size h. The controller state starts from the loop's controller as configured; after the
  /// run the controller holds the final state. @throws dobc::invalid_argument naming "t0",
  /// "tf", "h" (not > 0, larger than the span, or more than 1e10 steps), "x0",
  /// "record_every", or "input_delay"/"noise"/"rate" (no continuous form).
  /// @param t0           start time
  /// @param tf           end time, > t0
  /// @param h            integration step, > 0 (rounded down so that the steps fill [t0, tf])
  /// @param x0           initial plant state
  /// @param on_sample    called as on_sample(const Sample&) at every recorded time
  /// @param record_every record every record_every-th step (>= 1; 1 by default)
  /// @return the final state and how the run ended (a non-finite state stops it: status
  ///         nonfinite_state, not an exception); exceptions of on_sample, the plant or the
  ///         signals propagate
  template <class OnSample>
  RunResult<X> run_continuous(double t0, double tf, double h, const X& x0, OnSample&& on_sample,
                              int record_every = 1) {
    check_run(t0, tf, h, x0);
    validate::require(record_every >= 1, "record_every", "must be >= 1");
    validate::require(!has_delay(), "input_delay", "has no continuous form: use run_sampled");
    validate::require(!y_delayed_, "measurement_delay", "has no continuous form: use run_sampled");
    validate::require(!noisy_, "noise", "has no continuous form: use run_sampled");
    validate::require(!loop_.rate_limited(), "rate",
                      "a rate limit has no continuous form: use run_sampled");
    begin_run();
    loop_.start(t0, zero_u());
    const C c0 = loop_.state();
    const Eigen::Index nxr = x0.size(), ncr = c0.size();
    S s(nxr + ncr);
    if constexpr (ns != Eigen::Dynamic) {
      // entry by entry: the comma initializer's run-time-sized blocks made GCC 12 -O3 report a
      // false -Warray-bounds on a vectorised copy of a 1-entry x0 (the Chapter 1 loop)
      for (Eigen::Index i = 0; i < nxr; ++i) s.coeffRef(i) = x0.coeff(i);
      for (Eigen::Index i = 0; i < ncr; ++i) s.coeffRef(nxr + i) = c0.coeff(i);
    } else {
      s << x0, c0;
    }
    // working storage (sized once; no allocation per step with fixed sizes)
    X x = x0;
    C c = c0, dc = c0;
    U cmd = zero_u(), ua = zero_u();
    U u_hold = zero_u();
    // run-time sizes: the stage's disturbance, reference, measurement and plant derivative
    D d_w;
    R r_w{};
    Y ym_w;
    X dx_w;
    if constexpr (runtime_sized) {
      d_w = disturbance(t0);
      r_w = reference(t0);
      ym_w = measure(t0, x0, u_hold, d_w);
      dx_w = x0;
    }
    // the right-hand side of the stacked state. With fixed sizes the stage values are locals
    // and the segments compile-time ones, so the compiler keeps a stage in registers; run-time
    // segments were written element by element and read back as one vector by the stepper,
    // a store-to-load forwarding stall per stage on the integration's dependency chain. With
    // run-time sizes the working storage sized once above (no allocation per stage). (One
    // stage function over both kinds of storage was tried: 28.5 -> 33.5 ns per step.)
    auto rhs = [&](double tau, const S& st, S& ds) DOBC_ALWAYS_INLINE {
      if constexpr (ns != Eigen::Dynamic) {
        const D d = disturbance(tau);
        const R r = reference(tau);
        X xs;
        C cs;
        detail::copy_entries<nx>(xs, 0, st, 0);
        detail::copy_entries<nc>(cs, 0, st, nx);
        const Y ym = measure(tau, xs, u_hold, d);
        loop_.output(tau, cs, ym, r, cmd, ua);
        const X dxs = plant_.derivative(tau, xs, ua, d);
        detail::copy_entries<nx>(ds, 0, dxs, 0);
        if constexpr (nc > 0) {
          C dcs;
          loop_.derivative(tau, cs, ym, r, ua, dcs);
          detail::copy_entries<nc>(ds, nx, dcs, 0);
        }
      } else {
        x = st.head(nxr);
        c = st.tail(ncr);
        disturbance_into(tau, d_w);
        reference_into(tau, r_w);
        measure_into(tau, x, u_hold, d_w, ym_w);
        loop_.output(tau, c, ym_w, r_w, cmd, ua);
        derivative_into(tau, x, ua, d_w, dx_w);
        ds.head(nxr) = dx_w;
        if (ncr > 0) {
          loop_.derivative(tau, c, ym_w, r_w, ua, dc);
          ds.tail(ncr) = dc;
        }
      }
    };
    const long n = static_cast<long>(std::ceil((tf - t0) / h - 1e-9));
    const double hk = (tf - t0) / static_cast<double>(n);
    StepScratch<S> scratch(s);
    SampleT smp;
    size_sample(smp, t0, x0);
    RunResult<X> res;
    auto emit = [&](double t) {
      if constexpr (ns != Eigen::Dynamic) {
        detail::copy_entries<nx>(x, 0, s, 0);
        detail::copy_entries<nc>(c, 0, s, nx);
      } else {
        x = s.head(nxr);
        c = s.tail(ncr);
      }
      smp.t = t;
      disturbance_into(t, smp.d);
      reference_into(t, smp.r);
      smp.x = x;
      measure_into(t, x, u_hold, smp.d, smp.y_meas);
      loop_.output(t, c, smp.y_meas, smp.r, smp.u_cmd, smp.u);
      u_hold = smp.u;
      smp.u_plant = smp.u;
      output_into(t, x, smp.u, smp.d, smp.y);
      loop_.set_state(t, c, smp.y_meas);
      smp.loop = &loop_;
      on_sample(static_cast<const SampleT&>(smp));
      res.t_end = t;
      ++res.samples;
    };
    auto bp = [this](double t) { return next_breakpoint(t); };
    // check_discontinuities: the step again on a copy, its stages to the monitor
    const bool check = check_disc_;
    std::optional<detail::DiscontinuityMonitor<S>> mon;
    if (check) mon.emplace(s);
    S s_probe = check ? s : S();
    StepScratch<S> probe_scratch = check ? StepScratch<S>(s) : StepScratch<S>();
    auto probe = [&](double ta, double tb) DOBC_COLD_NOINLINE {
      auto fm = [&](double tau, const S& st, S& ds) { rhs(tau, st, ds); mon->record(tau, ds); };
      s_probe = s;
      detail::advance<Rk4>(fm, ta, tb, s_probe, hk, probe_scratch, bp);
    };
    emit(t0);
    int to_record = record_every;  // steps until the next recorded one (no division per step)
    // A step with no breakpoint in (ta, tb] is one step of the stepper, taken here; one that
    // has goes through detail::advance. Both do the same arithmetic (advance takes one sub-step
    // of (tb - ta)/1; only where t0/h is of several million, so that tb - ta rounds above
    // h (1 + 1e-9), would it split the step in two). bp_next: the first breakpoint after the
    // last one passed, asked again only once a step has reached it.
    double bp_next = t0;
    // Small fixed sizes carry the state from one step to the next in plain doubles, which
    // the compiler keeps in registers; `s` (which emit and advance see) is a copy, written
    // at every step off the dependency chain. Stepping `s` itself, GCC kept the state in memory
    // (a store and a reload on the chain at every step).
    constexpr bool carry = detail::scalar_stages<S>();
    std::array<double, carry ? ns : 1> sc{};
    auto carry_from_s = [&] {
      if constexpr (carry)
        for (int i = 0; i < ns; ++i) sc[i] = s.coeff(i);
    };
    carry_from_s();
    for (long k = 0; k < n; ++k) {
      const double ta = t0 + static_cast<double>(k) * hk;
      const double tb = (k + 1 == n) ? tf : t0 + static_cast<double>(k + 1) * hk;
      if (!(bp_next > ta)) bp_next = next_breakpoint(ta);
      if (check) probe(ta, tb);
      if (bp_next > tb) {
        if constexpr (carry) {
          S sl;
          for (int i = 0; i < ns; ++i) sl.coeffRef(i) = sc[i];
          Stepper::step(rhs, ta, sl, tb - ta, scratch);
          for (int i = 0; i < ns; ++i) s.coeffRef(i) = sc[i] = sl.coeff(i);
        } else {
          Stepper::step(rhs, ta, s, tb - ta, scratch);
        }
      } else {
        detail::advance<Stepper>(rhs, ta, tb, s, hk, scratch, bp);
        carry_from_s();
      }
      if (!validate::all_finite(s)) {
        res.status = RunStatus::nonfinite_state;
        res.t_nonfinite = tb;
        break;
      }
      // u_hold: the applied input of the last stage (at the end of the step), used by the
      // measurement of the next step (feedthrough; no effect when y_m does not depend on u)
      u_hold = ua;
      if (--to_record == 0 || k + 1 == n) {
        emit(tb);
        to_record = record_every;
      }
    }
    if (res.ok()) {
      c = s.tail(ncr);
      loop_.set_state(res.t_end, c, smp.y_meas);
    }
    if (check) {
      res.t_suspected_discontinuity = mon->first();
      res.suspected_discontinuities = mon->count();
    }
    res.x = s.head(nxr);
    return res;
  }

  /// Sampled-data mode from t0 to tf with sample time Ts (the loop's base rate) and `substeps`
  /// plant integration steps per sample; `on_sample` is called at every sample. `u_prev` is the
  /// input applied before t0 (0 by default): it is the loop's previous input and fills the
  /// dead-time history.
  /// @param t0        start time
  /// @param tf        end time, > t0
  /// @param Ts        sample time, > 0
  /// @param substeps  plant integration steps per sample, in [1, 1e6]
  /// @param x0        initial plant state
  /// @param on_sample called as on_sample(const Sample&) at every sample
  /// @return the final state, how the run ended (a non-finite state stops it: status
  ///         nonfinite_state, not an exception) and the number of samples the loop rejected;
  ///         exceptions of on_sample, the plant or the signals propagate
  /// @throws dobc::invalid_argument naming "Ts" (not finite and > 0, or a component of the
  ///         loop discretised for another sample time or not at all: Loop::start(t0, u_prev,
  ///         Ts)), "input_delay" (more than 1e7 samples), "t0" (not finite), "tf"
  ///         (not finite and > t0), "h" (Ts larger than the span, or more than 1e10 samples),
  ///         "x0" (not finite, wrong size), "substeps" (not in [1, 1e6]) or "u_prev" (not finite)
  template <class OnSample>
  RunResult<X> run_sampled(double t0, double tf, double Ts, int substeps, const X& x0,
                           OnSample&& on_sample) {
    return run_sampled(t0, tf, Ts, substeps, x0, on_sample, zero_u());
  }
  /// Sampled-data mode with the input u_prev applied before t0 (see above).
  /// @param t0        start time
  /// @param tf        end time, > t0
  /// @param Ts        sample time, > 0
  /// @param substeps  plant integration steps per sample, in [1, 1e6]
  /// @param x0        initial plant state
  /// @param on_sample called as on_sample(const Sample&) at every sample
  /// @param u_prev    the input applied before t0
  /// @return as above
  /// @throws dobc::invalid_argument naming "Ts", "input_delay", "t0", "tf", "h", "x0",
  ///         "substeps" or "u_prev"
  ///         (as above)
  template <class OnSample>
  RunResult<X> run_sampled(double t0, double tf, double Ts, int substeps, const X& x0,
                           OnSample&& on_sample, const U& u_prev) {
    validate::positive(Ts, "Ts");
    check_run(t0, tf, Ts, x0);
    validate::require(substeps >= 1 && substeps <= 1000000, "substeps", "must be in [1, 1e6]");
    validate::finite(u_prev, "u_prev");
    if (has_delay())
      validate::require(delay_.maxCoeff() / Ts <= 1e7, "input_delay",
                        "must be at most 1e7 samples of Ts (the dead-time history holds every "
                        "input applied within the delay)");
    begin_run();
    loop_.start(t0, u_prev, Ts);  // checks the components' sample times (named error "Ts")
    noise_gen_.seed(noise_seed_);
    noise_dist_.reset();
    const long n = static_cast<long>(std::ceil((tf - t0) / Ts - 1e-9));
    const double h = Ts / substeps;
    const double tf_grid = t0 + static_cast<double>(n) * Ts;
    // dead-time history: (time the input was applied, input); capacity for the longest delay
    const double theta_max = has_delay() ? delay_.maxCoeff() : 0.0;
    const std::size_t cap = static_cast<std::size_t>(std::ceil(theta_max / Ts)) + 3;
    hist_t_.assign(cap, -std::numeric_limits<double>::infinity());
    hist_u_.assign(cap, u_prev);
    hist_head_ = 0;
    // measurement dead time: whole samples per channel, a ring of past measurements
    Eigen::Matrix<long, Eigen::Dynamic, 1> y_lag;
    std::vector<Y> y_hist;
    if (y_delayed_) {
      y_lag.resize(y_delay_.size());
      for (Eigen::Index i = 0; i < y_delay_.size(); ++i) {
        const double q = y_delay_(i) / Ts;
        y_lag(i) = std::lround(q);
        validate::require(std::abs(q - static_cast<double>(y_lag(i))) <= 1e-9 * std::max(1.0, q) &&
                              y_lag(i) <= 10000000L,
                          "measurement_delay",
                          "must be a whole number of samples of Ts (at most 1e7)");
      }
      y_hist.resize(static_cast<std::size_t>(y_lag.maxCoeff()) + 1);
    }
    X x = x0;
    StepScratch<X> scratch(x);
    SampleT smp;
    size_sample(smp, t0, x0);
    RunResult<X> res;
    U u_plant = u_prev;
    D d_w;  // run-time sizes: the stage's disturbance
    if constexpr (runtime_sized) d_w = smp.d;
    auto rhs = [&](double tau, const X& xx, X& dx) {
      plant_input_at(tau, u_plant);
      if constexpr (runtime_sized) {
        disturbance_into(tau, d_w);
        derivative_into(tau, xx, u_plant, d_w, dx);
      } else {
        dx = plant_.derivative(tau, xx, u_plant, disturbance(tau));
      }
    };
    auto bp = [&](double t) { return std::min(next_breakpoint(t), next_switch(t)); };
    // check_discontinuities: the sample's steps again on a copy, their stages to the monitor
    const bool check = check_disc_;
    std::optional<detail::DiscontinuityMonitor<X>> mon;
    if (check) mon.emplace(x);
    X x_probe = check ? x : X();
    StepScratch<X> probe_scratch = check ? StepScratch<X>(x) : StepScratch<X>();
    auto probe = [&](double ta, double tb) DOBC_COLD_NOINLINE {
      auto fm = [&](double tau, const X& xx, X& dx) { rhs(tau, xx, dx); mon->record(tau, dx); };
      x_probe = x;
      detail::advance<Rk4>(fm, ta, tb, x_probe, h, probe_scratch, bp);
    };
    for (long k = 0; k <= n; ++k) {
      const double t = (k == n) ? tf_grid : t0 + static_cast<double>(k) * Ts;
      smp.t = t;
      disturbance_into(t, smp.d);
      reference_into(t, smp.r);
      smp.x = x;
      // the measurement sees the input acting just before t (left limit)
      plant_input_at(std::nextafter(t, -std::numeric_limits<double>::infinity()), u_plant);
      measure_into(t, x, u_plant, smp.d, smp.y_meas);  // no allocation after the first sample
      add_noise(smp.y_meas);
      if (y_delayed_) {
        const std::size_t L = y_hist.size();
        if (k == 0)
          for (auto& v : y_hist) v = smp.y_meas;  // at rest before t0
        y_hist[static_cast<std::size_t>(k) % L] = smp.y_meas;
        for (Eigen::Index i = 0; i < y_lag.size(); ++i) {
          const long j = std::max(0L, k - y_lag(i));
          smp.y_meas(i) = y_hist[static_cast<std::size_t>(j) % L](i);
        }
      }
      const U& u = loop_.update(t, smp.y_meas, smp.r);
      smp.u_cmd = loop_.command();
      smp.u = u;
      push_input(t, u);
      plant_input_at(t, u_plant);
      smp.u_plant = u_plant;
      output_into(t, x, u_plant, smp.d, smp.y);
      smp.loop = &loop_;
      on_sample(static_cast<const SampleT&>(smp));
      res.t_end = t;
      ++res.samples;
      if (k == n) break;
      if (check) probe(t, t + Ts);
      detail::advance<Stepper>(rhs, t, t + Ts, x, h, scratch, bp);
      if (!validate::all_finite(x)) {
        res.status = RunStatus::nonfinite_state;
        res.t_nonfinite = t + Ts;
        break;
      }
    }
    res.rejected_samples = loop_.rejected_samples();
    if (check) {
      res.t_suspected_discontinuity = mon->first();
      res.suspected_discontinuities = mon->count();
    }
    res.x = x;
    return res;
  }

 private:
  Eigen::Index plant_nu() const {
    if constexpr (Plant::nu == Eigen::Dynamic) return plant_.nu_runtime();
    else return Plant::nu;
  }
  U zero_u() const { return U::Zero(plant_nu()); }
  bool has_delay() const { return delayed_; }

  void check_run(double t0, double tf, double h, const X& x0) const {
    validate::finite(t0, "t0");
    validate::require(std::isfinite(tf) && tf > t0, "tf", "must be finite and > t0");
    validate::require(std::isfinite(tf - t0), "tf", "the span tf - t0 must be finite");
    validate::positive(h, "h");
    validate::require(h <= (tf - t0) * (1.0 + 1e-12), "h", "must not exceed the span tf - t0");
    validate::require((tf - t0) / h <= 1e10, "h", "is too small for the span (more than 1e10 steps)");
    validate::finite(x0, "x0");
    if constexpr (nx != Eigen::Dynamic) validate::require(x0.size() == nx, "x0", "wrong size");
  }

  R detail_reference(double t) const {
    using Rt = std::decay_t<decltype(ref_(t))>;
    if constexpr (std::is_arithmetic_v<R>) {
      if constexpr (detail::is_eigen_v<Rt>) return static_cast<R>(ref_(t)(0));
      else return static_cast<R>(ref_(t));
    } else if constexpr (detail::is_eigen_v<Rt>) {
      return R(ref_(t));
    } else {
      return detail::to_vector<R>(static_cast<double>(ref_(t)));
    }
  }

  double next_breakpoint(double t) const {
    return std::min({signals::next_breakpoint(dist_, t), signals::next_breakpoint(ref_, t),
                     signals::next_breakpoint(plant_, t)});
  }

  Y measure(double t, const X& x, const U& u, const D& d) const {
    if constexpr (std::is_same_v<Sensor, PlantOutput>) return Y(plant_.output(t, x, u, d));
    else return Y(sensor_(t, x, u, d));
  }
  // the same into y (a run-time-sized y of the right size is not reallocated; with run-time
  // sizes the plant's in-place output where it has one: no temporary)
  void measure_into(double t, const X& x, const U& u, const D& d, Y& y) const {
    auto assign = [&y](const auto& v) {
      if constexpr (detail::is_eigen_v<std::decay_t<decltype(v)>>) y = v;
      else y = Y(v);
    };
    if constexpr (std::is_same_v<Sensor, PlantOutput>) {
      if constexpr (runtime_sized && detail::has_output_into<Plant>::value) {
        if constexpr (std::is_same_v<Y, Yp>) {
          plant_.output(t, x, u, d, y);
        } else {  // another vector type (a fixed-size measurement of a run-time-sized plant)
          plant_.output(t, x, u, d, yp_w_);
          y = yp_w_;
        }
      } else {
        assign(plant_.output(t, x, u, d));
      }
    } else {
      assign(sensor_(t, x, u, d));
    }
  }
  // the performance output into y (the same rule)
  void output_into(double t, const X& x, const U& u, const D& d, Yp& y) const {
    if constexpr (runtime_sized && detail::has_output_into<Plant>::value) plant_.output(t, x, u, d, y);
    else y = plant_.output(t, x, u, d);
  }
  // the plant's derivative into dx (the same rule)
  void derivative_into(double t, const X& x, const U& u, const D& d, X& dx) const {
    if constexpr (detail::has_derivative_into<Plant>::value) plant_.derivative(t, x, u, d, dx);
    else dx = plant_.derivative(t, x, u, d);
  }
  // d(t) into a pre-sized d (as disturbance(t), without the temporary for run-time sizes: a
  // signal returning a fixed-size vector or a double, as the library's signals do, is then
  // allocation-free)
  void disturbance_into(double t, D& d) const {
    using Rt = std::decay_t<decltype(dist_(t))>;
    if constexpr (runtime_sized && detail::is_eigen_v<Rt>) d = dist_(t);
    else d = disturbance(t);  // fixed sizes; or a double for nd == 1 (a fixed 1-vector)
  }
  // r(t) into a pre-sized r (the same rule)
  void reference_into(double t, R& r) const {
    using Rt = std::decay_t<decltype(ref_(t))>;
    if constexpr (!runtime_sized || std::is_arithmetic_v<R>) {
      r = detail_reference(t);
    } else if constexpr (detail::is_eigen_v<Rt>) {
      r = ref_(t);
    } else {
      if constexpr (R::RowsAtCompileTime == Eigen::Dynamic) {
        if (r.size() != 1) r.resize(1);  // a double is a one-entry reference (to_vector)
        r.coeffRef(0) = static_cast<double>(ref_(t));
      } else {
        r = detail_reference(t);
      }
    }
  }
  // the Sample's vectors sized before the first record (no allocation inside the run)
  void size_sample(SampleT& smp, double t0, const X& x0) const {
    if constexpr (!runtime_sized) return;
    smp.d = disturbance(t0);
    smp.r = reference(t0);
    smp.x = x0;
    smp.u_cmd = zero_u();
    smp.u = smp.u_cmd;
    smp.u_plant = smp.u_cmd;
    smp.y_meas = measure(t0, x0, smp.u, smp.d);
    smp.y = plant_.output(t0, x0, smp.u, smp.d);
    yp_w_ = smp.y;
  }
  void add_noise(Y& y) {
    if (!noisy_) return;
    for (Eigen::Index i = 0; i < y.size(); ++i) y(i) += noise_sigma_(i) * noise_dist_(noise_gen_);
  }

  // ---- dead time: ring buffer of (application time, input) -----------------------------
  void push_input(double t, const U& u) {
    hist_head_ = (hist_head_ + 1) % hist_t_.size();
    hist_t_[hist_head_] = t;
    hist_u_[hist_head_] = u;
  }
  // the input acting on the plant at time tau: per channel the newest entry with
  // t_j + theta_i <= tau
  void plant_input_at(double tau, U& out) const {
    const std::size_t m = hist_t_.size();
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      const double th = has_delay() ? delay_(i) : 0.0;
      std::size_t j = hist_head_;
      for (std::size_t k = 0; k < m; ++k) {
        if (hist_t_[j] + th <= tau) break;
        j = (j + m - 1) % m;
      }
      out(i) = hist_u_[j](i);
    }
  }
  // the first switch of a delayed input strictly after t
  double next_switch(double t) const {
    if (!has_delay()) return signals::never;
    double b = signals::never;
    for (std::size_t j = 0; j < hist_t_.size(); ++j)
      for (Eigen::Index i = 0; i < delay_.size(); ++i) {
        const double s = hist_t_[j] + delay_(i);
        if (s > t && s < b) b = s;
      }
    return b;
  }

  // every run starts from the configured state (taken at the first run), unless resume()
  void begin_run() {
    if (!configured_) configured_.emplace(detail::take_snapshot(loop_));
    else if (!resume_) detail::restore_snapshot(loop_, *configured_);
    resume_ = false;
  }

  Plant plant_;
  LoopT loop_;
  std::optional<detail::snapshot_t<LoopT>> configured_;
  bool resume_ = false;
  Dist dist_;
  Ref ref_;
  Sensor sensor_;
  U delay_;
  bool delayed_ = false;
  Y y_delay_;
  bool y_delayed_ = false;
  Y noise_sigma_;
  bool noisy_ = false;
  bool check_disc_ = false;  // check_discontinuities()
  std::uint64_t noise_seed_ = 0;
  std::mt19937_64 noise_gen_;
  std::normal_distribution<double> noise_dist_;
  std::vector<double> hist_t_;
  std::vector<U> hist_u_;
  mutable Yp yp_w_;  // run-time sizes: the plant's output before its conversion to Y
  std::size_t hist_head_ = 0;
};

/// `auto sim = dobc::sim::simulate(plant, loop, disturbance, reference[, sensor]);`
/// @param plant  the plant model
/// @param loop   the deployable loop
/// @param dist   the disturbance signal
/// @param ref    the reference signal
/// @param sensor the measurement map (PlantOutput by default)
/// @return the Simulation; throws only what moving the arguments throws
template <class Plant, class LoopT, class Dist, class Ref, class Sensor = PlantOutput>
Simulation<Plant, LoopT, Dist, Ref, Sensor> simulate(Plant plant, LoopT loop, Dist dist, Ref ref,
                                                     Sensor sensor = Sensor()) {
  return Simulation<Plant, LoopT, Dist, Ref, Sensor>(std::move(plant), std::move(loop),
                                                     std::move(dist), std::move(ref),
                                                     std::move(sensor));
}

}  // namespace sim
}  // namespace dobc
