#pragma once
/// @file
/// Adapter of SUNDIALS' CVODE (variable-order, variable-step BDF and Adams-Moulton multistep
/// methods with error control) to dobc's integrator interface: the same right-hand sides as
/// `dobc::Euler`, `dobc::Heun` and `dobc::Rk4` (see core/integrators.hpp),
///
///   - `f(t, x)` returning dx/dt, or
///   - `f(t, x, dxdt)` writing dx/dt into `dxdt`,
///
/// with the state `x` a `double`, a fixed-size or a dynamic-size Eigen column vector of
/// `double`. It integrates the initial-value problem
/// @f[ \dot x = f(t, x), \qquad x(t_0) = x_0 @f]
/// keeping the local error `e` of each step within the weighted root-mean-square norm
/// @f[ \sqrt{\frac{1}{n}\sum_{i=1}^{n}\Big(\frac{e_i}{\mathrm{rtol}\,|x_i| +
///     \mathrm{atol}_i}\Big)^2} \le 1 @f]
/// (one step size for all components, so the tightest weight drives it; the global error is
/// not bounded by the tolerances, only typically of their order: tests/test_sundials_cvode.cpp
/// measures it against analytic solutions, and the per-component effect of `atol_i`).
///
/// This is a *reference* tool (accuracy, stiff problems, checking the fixed-step integrators),
/// not a real-time one: construction, `advance_to()` and the helpers may allocate, and
/// run-time failures of CVODE are reported by throwing `std::runtime_error` with CVODE's flag
/// name. Configuration errors throw `dobc::invalid_argument` through `dobc::validate`.
///
/// Requires the `dobc::sundials` CMake target (SUNDIALS >= 6.0 with `SUNContext`; built and
/// tested with Debian's 6.4.1). Not included by `dobc/dobc.hpp`.
///
/// Linear algebra: the state is copied into a serial `N_Vector`. With `Method::bdf` (and
/// `Method::adams` with `NonlinearSolver::newton`) the implicit corrector equations are solved
/// by a Newton iteration with a dense `SUNMatrix` and the dense direct `SUNLinearSolver`; the
/// Jacobian is CVODE's internal difference-quotient approximation. With `Method::adams` the
/// default is the fixed-point (functional) iteration, which needs no Jacobian and suits
/// non-stiff problems only.
///
/// Discontinuities in time (e.g. a disturbance switched on at t = 6 s): CVODE in its normal
/// mode steps *past* the requested output time and interpolates back, so it evaluates `f`
/// beyond it. Integrate piecewise instead: set a stop time at the switching instant (CVODE then
/// never evaluates `f` beyond it), change the right-hand side's data, then `reinit()` there.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "dobc/core/integrators.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace sundials {

static_assert(std::is_same<sunrealtype, double>::value,
              "dobc::sundials needs SUNDIALS built in double precision (sunrealtype = double)");

/// Linear multistep family used by CVODE.
///  - `bdf`: backward differentiation formulas, orders 1-5, A(alpha)-stable: for stiff problems.
///  - `adams`: Adams-Moulton, orders 1-12: for non-stiff problems (fewer rhs evaluations per
///    step at high accuracy).
enum class Method { bdf, adams };

/// Iteration that solves the implicit corrector equation of each step.
///  - `automatic`: Newton (dense direct linear solver) for BDF, fixed point for Adams.
///  - `newton`: Newton iteration, dense SUNMatrix + dense SUNLinearSolver, difference-quotient
///    Jacobian.
///  - `fixed_point`: functional iteration without Jacobian (non-stiff problems only).
enum class NonlinearSolver { automatic, newton, fixed_point };

/// Configuration of a `Cvode` solver; every field is checked at construction (the message
/// names the field).
struct Options {
  Method method = Method::bdf;
  NonlinearSolver nonlinear_solver = NonlinearSolver::automatic;
  /// Relative tolerance, finite and > 0.
  double rtol = 1e-8;
  /// Scalar absolute tolerance, finite and >= 0 (used when `atol_vector` is empty).
  double atol = 1e-10;
  /// Per-component absolute tolerances (size = state size, entries finite and >= 0); empty
  /// means "use the scalar `atol`".
  Eigen::VectorXd atol_vector;
  /// Maximum number of internal steps per `advance_to()` call (CVodeSetMaxNumSteps), > 0.
  long max_steps = 100000;
  /// First internal step size; 0 lets CVODE estimate it (CVodeSetInitStep). >= 0.
  double initial_step = 0.0;
  /// Upper bound on the internal step size; 0 means unbounded (CVodeSetMaxStep). >= 0.
  double max_step = 0.0;
  /// Time CVODE must not step past (CVodeSetStopTime); +inf means none. Must be > t0.
  double stop_time = std::numeric_limits<double>::infinity();
  /// Maximum method order (CVodeSetMaxOrd); 0 means the method's maximum (BDF 5, Adams 12).
  int max_order = 0;
};

/// Counters of the work done since construction (they keep counting across `reinit()`:
/// CVODE resets its own counters there, the adapter accumulates them).
struct Statistics {
  long steps = 0;                    ///< internal steps taken
  long rhs_evals = 0;                ///< calls of f by the integrator (CVodeGetNumRhsEvals)
  long rhs_evals_jacobian = 0;       ///< calls of f for the difference-quotient Jacobian
  long jacobian_evals = 0;           ///< Jacobian evaluations
  long linear_setups = 0;            ///< linear solver setups (Newton matrix factorisations)
  long error_test_failures = 0;      ///< steps rejected by the local error test
  long nonlinear_iterations = 0;     ///< corrector iterations
  long nonlinear_failures = 0;       ///< corrector convergence failures
  int last_order = 0;                ///< order of the last internal step
  double last_step = 0.0;            ///< size of the last internal step
  /// All calls of f: rhs_evals + rhs_evals_jacobian.
  /// @return rhs_evals + rhs_evals_jacobian; never throws
  long total_rhs_evals() const { return rhs_evals + rhs_evals_jacobian; }
};

namespace detail {

/// Copying a state to and from a serial N_Vector's data.
template <class X, class Enable = void>
struct StateTraits;

template <>
struct StateTraits<double, void> {
  static std::int64_t size(const double&) { return 1; }
  static void to(const double& x, double* p) { p[0] = x; }
  static void from(const double* p, double& x) { x = p[0]; }
};

template <class X>
struct StateTraits<X, std::enable_if_t<std::is_base_of<Eigen::MatrixBase<X>, X>::value>> {
  static_assert(X::ColsAtCompileTime == 1,
                "dobc::sundials::Cvode: the state must be a double or an Eigen column vector");
  static_assert(std::is_same<typename X::Scalar, double>::value,
                "dobc::sundials::Cvode: the state's scalar type must be double");
  static std::int64_t size(const X& x) { return static_cast<std::int64_t>(x.size()); }
  static void to(const X& x, double* p) {
    Eigen::Map<Eigen::VectorXd>(p, x.size()) = x;
  }
  static void from(const double* p, X& x) {
    x = Eigen::Map<const Eigen::VectorXd>(p, x.size());
  }
};

inline std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(static_cast<long>(flag));
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

}  // namespace detail

/// CVODE solver for `dx/dt = f(t, x)` with state type `X` (`double`, `Eigen::Vector<double,N>`
/// or `Eigen::VectorXd`). Owns its SUNDIALS objects (RAII); movable, not copyable.
///
/// @code
///   auto f = [](double t, const Eigen::Vector2d& x) { return Eigen::Vector2d(x(1), -x(0)); };
///   dobc::sundials::Options o;  o.rtol = 1e-10;  o.atol = 1e-12;
///   dobc::sundials::Cvode<Eigen::Vector2d> s(f, 0.0, Eigen::Vector2d(1, 0), o);
///   Eigen::Vector2d x3 = s.advance_to(3.0);      // ~ (cos 3, -sin 3)
/// @endcode
template <class X>
class Cvode {
  using Traits = detail::StateTraits<X>;

 public:
  using State = X;
  /// The type-erased right-hand side (in-place form).
  using Rhs = std::function<void(double, const X&, X&)>;
  /// The type-erased Jacobian df/dx (writes the n x n matrix into its third argument).
  using Jacobian = std::function<void(double, const X&, Eigen::MatrixXd&)>;

  /// Sets up CVODE for `f` from `(t0, x0)`. Throws dobc::invalid_argument naming `t0`, `x0`,
  /// `rtol`, `atol`, `atol_vector`, `max_steps`, `initial_step`, `max_step`, `stop_time` or
  /// `max_order` when invalid, std::runtime_error if SUNDIALS fails to allocate.
  /// @param f    the right-hand side, f(t, x) returning dx/dt or f(t, x, dxdt) in place
  /// @param t0   initial time, finite
  /// @param x0   initial state, finite, at least one component
  /// @param opts the solver configuration (checked)
  /// @throws dobc::invalid_argument naming "t0" (not finite), "x0" (not finite, no component),
  ///         "rtol", "atol", "atol_vector", "max_steps", "initial_step", "max_step",
  ///         "stop_time" or "max_order" (see Options); std::runtime_error if SUNDIALS fails
  template <class F>
  Cvode(F f, double t0, const X& x0, const Options& opts = Options())
      : impl_(std::make_unique<Impl>()) {
    validate::finite(t0, "t0");
    validate::finite(x0, "x0");
    const std::int64_t n = Traits::size(x0);
    validate::require(n >= 1, "x0", "must have at least one component");
    check_options(opts, n, t0);
    Impl& s = *impl_;
    s.f = [g = std::move(f)](double t, const X& x, X& dx) mutable {
      ::dobc::detail::eval_rhs(g, t, x, dx);
    };
    s.opts = opts;
    s.n = n;
    s.t = t0;
    s.x = x0;
    s.x_tmp = x0;
    s.dx_tmp = x0;
    s.stop_time = opts.stop_time;
    s.stop_active = std::isfinite(opts.stop_time);
    s.create(t0);
  }

  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
  Cvode(Cvode&&) noexcept = default;
  Cvode& operator=(Cvode&&) noexcept = default;
  ~Cvode() = default;

  /// Integrates to time `t` (>= time()) and returns the state there. If a stop time
  /// `ts < t` is active, the integration stops at `ts` exactly and `time()` reports it (the
  /// stop time is then consumed). Throws dobc::invalid_argument naming `t` if `t` is not
  /// finite or lies before `time()`; std::runtime_error with CVODE's flag (e.g.
  /// CV_TOO_MUCH_WORK, CV_CONV_FAILURE, CV_RHSFUNC_FAIL) if CVODE fails, after moving
  /// `time()`/`state()` to the last point CVODE reached; exceptions thrown by `f` propagate.
  /// @param t the output time, finite and >= time()
  /// @return the state at time() (t, or an active stop time before t)
  /// @throws dobc::invalid_argument naming "t" (not finite, or before time());
  ///         std::runtime_error if CVODE fails; whatever f or the Jacobian throws
  const X& advance_to(double t) {
    Impl& s = *impl_;
    validate::finite(t, "t");
    if (!(t >= s.t)) {
      std::ostringstream os;
      os << "must be >= the current time " << s.t << " (got " << t << ")";
      validate::fail("t", os.str());
    }
    if (t == s.t) return s.x;
    double tret = s.t;
    s.last_message.clear();
    const int flag = CVode(s.mem, t, s.y, &tret, CV_NORMAL);
    Traits::from(N_VGetArrayPointer(s.y), s.x);
    s.t = tret;
    if (s.pending) {
      std::exception_ptr e = s.pending;
      s.pending = nullptr;
      std::rethrow_exception(e);
    }
    if (flag < 0) {
      std::ostringstream os;
      os << "dobc::sundials::Cvode: CVode failed with " << detail::flag_name(flag) << " ("
         << flag << ") while integrating to t = " << t << ", stopped at t = " << tret;
      if (!s.last_message.empty()) os << ": " << s.last_message;
      throw std::runtime_error(os.str());
    }
    if (flag == CV_TSTOP_RETURN) s.stop_active = false;
    return s.x;
  }

  /// Restarts the integration from `(t0, x0)` (CVodeReInit), keeping `f`, the options and the
  /// accumulated statistics; the use is a restart after a discontinuity of `f`. A previously
  /// set stop time stays active if it lies after `t0`.
  /// @param t0 the new initial time, finite
  /// @param x0 the new initial state, finite, of the solver's size
  /// @throws dobc::invalid_argument naming "t0" (not finite) or "x0" (not finite, other size);
  ///         std::runtime_error if SUNDIALS fails
  void reinit(double t0, const X& x0) {
    Impl& s = *impl_;
    validate::finite(t0, "t0");
    validate::finite(x0, "x0");
    validate::require(Traits::size(x0) == s.n, "x0", "must keep the solver's state size");
    s.x = x0;
    s.t = t0;
    if (s.stop_active && !(s.stop_time > t0)) {
      // A stop time at or before the new start cannot be honoured, and SUNDIALS 6.4 has no
      // CVodeClearStopTime: rebuild the SUNDIALS objects without it.
      s.stop_active = false;
      s.rebuild(t0);
      return;
    }
    s.accumulate();
    Traits::to(x0, N_VGetArrayPointer(s.y));
    s.check(CVodeReInit(s.mem, t0, s.y), "CVodeReInit");
    if (s.stop_active) s.check(CVodeSetStopTime(s.mem, s.stop_time), "CVodeSetStopTime");
  }

  /// Supplies the Jacobian @f$ J(t, x) = \partial f / \partial x @f$ (n x n) to the Newton
  /// iteration instead of CVODE's difference quotients: `jac(t, x, J)` with
  /// `Eigen::MatrixXd& J` pre-sized n x n (for a `double` state, 1 x 1). Only with a Newton
  /// iteration (`Method::bdf` with `automatic`, or `NonlinearSolver::newton`); otherwise throws
  /// dobc::invalid_argument naming `jacobian`. Exceptions thrown by `jac` propagate from
  /// `advance_to()` like those of `f`.
  /// @param jac the Jacobian, callable as jac(t, x, J) with Eigen::MatrixXd& J (n x n)
  /// @throws dobc::invalid_argument naming "jacobian" (no Newton iteration);
  ///         std::runtime_error if SUNDIALS fails
  template <class J>
  void set_jacobian(J jac) {
    Impl& s = *impl_;
    validate::require(s.LS != nullptr, "jacobian",
                      "needs a Newton iteration (Method::bdf or NonlinearSolver::newton)");
    s.jac = Jacobian(std::move(jac));
    s.check(CVodeSetJacFn(s.mem, &Impl::jacobian), "CVodeSetJacFn");
  }

  /// Sets (or moves) the stop time: CVODE will not step past `t_stop` (> time()).
  /// @param t_stop the stop time, finite and > time()
  /// @throws dobc::invalid_argument naming "t_stop" (not finite, or not after time());
  ///         std::runtime_error if SUNDIALS fails
  void set_stop_time(double t_stop) {
    Impl& s = *impl_;
    validate::finite(t_stop, "t_stop");
    validate::require(t_stop > s.t, "t_stop", "must be after the current time");
    s.check(CVodeSetStopTime(s.mem, t_stop), "CVodeSetStopTime");
    s.stop_time = t_stop;
    s.stop_active = true;
  }

  /// State at `time()`.
  /// @return the state; never throws
  const X& state() const { return impl_->x; }
  /// Time of `state()` (the last output time, not CVODE's internal time).
  /// @return the time; never throws
  double time() const { return impl_->t; }
  /// Number of state components.
  /// @return n; never throws
  Eigen::Index size() const { return static_cast<Eigen::Index>(impl_->n); }
  /// Options the solver was built with.
  /// @return the options; never throws
  const Options& options() const { return impl_->opts; }

  /// Work counters since construction (accumulated over `reinit()`).
  /// @return the accumulated counters; never throws (it only calls CVODE's C getters)
  Statistics statistics() const {
    Statistics st = impl_->current();
    const Statistics& a = impl_->acc;
    st.steps += a.steps;
    st.rhs_evals += a.rhs_evals;
    st.rhs_evals_jacobian += a.rhs_evals_jacobian;
    st.jacobian_evals += a.jacobian_evals;
    st.linear_setups += a.linear_setups;
    st.error_test_failures += a.error_test_failures;
    st.nonlinear_iterations += a.nonlinear_iterations;
    st.nonlinear_failures += a.nonlinear_failures;
    return st;
  }

 private:
  static void check_options(const Options& o, std::int64_t n, double t0) {
    validate::positive(o.rtol, "rtol");
    validate::nonnegative(o.atol, "atol");
    if (o.atol_vector.size() != 0) {
      validate::shape(o.atol_vector, static_cast<Eigen::Index>(n), 1, "atol_vector");
      validate::finite(o.atol_vector, "atol_vector");
      validate::require(o.atol_vector.minCoeff() >= 0.0, "atol_vector",
                        "entries must be >= 0");
    }
    validate::require(o.max_steps > 0, "max_steps", "must be > 0");
    validate::nonnegative(o.initial_step, "initial_step");
    validate::nonnegative(o.max_step, "max_step");
    validate::require(!std::isnan(o.stop_time), "stop_time", "must not be NaN");
    validate::require(o.stop_time > t0, "stop_time", "must be after t0 (or +inf for none)");
    const int qmax = o.method == Method::bdf ? 5 : 12;
    if (o.max_order != 0) {
      std::ostringstream os;
      os << "must be 0 (method's maximum) or in 1.." << qmax << " (got " << o.max_order << ")";
      validate::require(o.max_order >= 1 && o.max_order <= qmax, "max_order", os.str());
    }
  }

  // The SUNDIALS objects live at a fixed address (CVODE keeps a pointer to them as user data).
  struct Impl {
    Rhs f;
    Jacobian jac;
    Eigen::MatrixXd jac_tmp;
    Options opts;
    std::int64_t n = 0;
    double t = 0.0;
    X x{}, x_tmp{}, dx_tmp{};
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    N_Vector abstol = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    SUNNonlinearSolver NLS = nullptr;
    void* mem = nullptr;
    std::exception_ptr pending;
    std::string last_message;
    Statistics acc;
    double stop_time = std::numeric_limits<double>::infinity();
    bool stop_active = false;

    Impl() = default;
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;
    ~Impl() { destroy(); }

    void destroy() {
      if (mem) CVodeFree(&mem);
      if (NLS) SUNNonlinSolFree(NLS);
      if (LS) SUNLinSolFree(LS);
      if (A) SUNMatDestroy(A);
      if (abstol) N_VDestroy(abstol);
      if (y) N_VDestroy(y);
      if (ctx) SUNContext_Free(&ctx);
      mem = nullptr;
      NLS = nullptr;
      LS = nullptr;
      A = nullptr;
      abstol = nullptr;
      y = nullptr;
      ctx = nullptr;
    }

    void check(int flag, const char* call) {
      if (flag < 0) {
        std::ostringstream os;
        os << "dobc::sundials::Cvode: " << call << " failed with " << detail::flag_name(flag)
           << " (" << flag << ")";
        if (!last_message.empty()) os << ": " << last_message;
        throw std::runtime_error(os.str());
      }
    }
    void check_ptr(const void* p, const char* call) {
      if (!p) throw std::runtime_error(std::string("dobc::sundials::Cvode: ") + call +
                                       " returned NULL (out of memory?)");
    }

    void create(double t0) {
      try {
        build(t0);
      } catch (...) {
        destroy();
        throw;
      }
    }

    // Recreates all SUNDIALS objects from (t0, x) (used where SUNDIALS has no "clear").
    void rebuild(double t0) {
      accumulate();
      destroy();
      create(t0);
    }

    void build(double t0) {
      if (SUNContext_Create(nullptr, &ctx) != 0) ctx = nullptr;
      check_ptr(ctx, "SUNContext_Create");
      y = N_VNew_Serial(static_cast<sunindextype>(n), ctx);
      check_ptr(y, "N_VNew_Serial");
      Traits::to(x, N_VGetArrayPointer(y));
      mem = CVodeCreate(opts.method == Method::bdf ? CV_BDF : CV_ADAMS, ctx);
      check_ptr(mem, "CVodeCreate");
      check(CVodeSetErrHandlerFn(mem, &Impl::on_error, this), "CVodeSetErrHandlerFn");
      check(CVodeInit(mem, &Impl::rhs, t0, y), "CVodeInit");
      check(CVodeSetUserData(mem, this), "CVodeSetUserData");
      if (opts.atol_vector.size() != 0) {
        abstol = N_VNew_Serial(static_cast<sunindextype>(n), ctx);
        check_ptr(abstol, "N_VNew_Serial");
        Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(abstol), n) = opts.atol_vector;
        check(CVodeSVtolerances(mem, opts.rtol, abstol), "CVodeSVtolerances");
      } else {
        check(CVodeSStolerances(mem, opts.rtol, opts.atol), "CVodeSStolerances");
      }
      const bool newton =
          opts.nonlinear_solver == NonlinearSolver::newton ||
          (opts.nonlinear_solver == NonlinearSolver::automatic && opts.method == Method::bdf);
      if (newton) {
        A = SUNDenseMatrix(static_cast<sunindextype>(n), static_cast<sunindextype>(n), ctx);
        check_ptr(A, "SUNDenseMatrix");
        LS = SUNLinSol_Dense(y, A, ctx);
        check_ptr(LS, "SUNLinSol_Dense");
        check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
        if (jac) check(CVodeSetJacFn(mem, &Impl::jacobian), "CVodeSetJacFn");
      } else {
        NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
        check_ptr(NLS, "SUNNonlinSol_FixedPoint");
        check(CVodeSetNonlinearSolver(mem, NLS), "CVodeSetNonlinearSolver");
      }
      check(CVodeSetMaxNumSteps(mem, opts.max_steps), "CVodeSetMaxNumSteps");
      if (opts.initial_step > 0.0) check(CVodeSetInitStep(mem, opts.initial_step), "CVodeSetInitStep");
      if (opts.max_step > 0.0) check(CVodeSetMaxStep(mem, opts.max_step), "CVodeSetMaxStep");
      if (opts.max_order > 0) check(CVodeSetMaxOrd(mem, opts.max_order), "CVodeSetMaxOrd");
      if (stop_active) check(CVodeSetStopTime(mem, stop_time), "CVodeSetStopTime");
    }

    Statistics current() const {
      Statistics st;
      long nsteps = 0, nfe = 0, nlinsetups = 0, netf = 0, nni = 0, nncf = 0;
      int qlast = 0, qcur = 0;
      double hinused = 0.0, hlast = 0.0, hcur = 0.0, tcur = 0.0;
      CVodeGetIntegratorStats(mem, &nsteps, &nfe, &nlinsetups, &netf, &qlast, &qcur, &hinused,
                              &hlast, &hcur, &tcur);
      CVodeGetNonlinSolvStats(mem, &nni, &nncf);
      st.steps = nsteps;
      st.rhs_evals = nfe;
      st.linear_setups = nlinsetups;
      st.error_test_failures = netf;
      st.nonlinear_iterations = nni;
      st.nonlinear_failures = nncf;
      st.last_order = qlast;
      st.last_step = hlast;
      if (LS) {
        long nje = 0, nfels = 0;
        CVodeGetNumJacEvals(mem, &nje);
        CVodeGetNumLinRhsEvals(mem, &nfels);
        st.jacobian_evals = nje;
        st.rhs_evals_jacobian = nfels;
      }
      return st;
    }

    void accumulate() {
      const Statistics c = current();
      acc.steps += c.steps;
      acc.rhs_evals += c.rhs_evals;
      acc.rhs_evals_jacobian += c.rhs_evals_jacobian;
      acc.jacobian_evals += c.jacobian_evals;
      acc.linear_setups += c.linear_setups;
      acc.error_test_failures += c.error_test_failures;
      acc.nonlinear_iterations += c.nonlinear_iterations;
      acc.nonlinear_failures += c.nonlinear_failures;
    }

    // CVODE's right-hand side callback. Exceptions must not cross the C code: they are stored
    // and rethrown by advance_to(). A non-finite derivative is a recoverable error (CVODE
    // retries with a smaller step and eventually fails with a flag).
    static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* user_data) {
      Impl& s = *static_cast<Impl*>(user_data);
      try {
        Traits::from(N_VGetArrayPointer(yv), s.x_tmp);
        s.f(t, s.x_tmp, s.dx_tmp);
        if (Traits::size(s.dx_tmp) != s.n) {
          throw ::dobc::invalid_argument("dobc: f: returned a derivative of the wrong size");
        }
        if (!validate::all_finite(s.dx_tmp)) return 1;
        Traits::to(s.dx_tmp, N_VGetArrayPointer(ydot));
        return 0;
      } catch (...) {
        s.pending = std::current_exception();
        return -1;
      }
    }

    // CVODE's dense Jacobian callback: J is column-major n x n with leading dimension n.
    static int jacobian(sunrealtype t, N_Vector yv, N_Vector, SUNMatrix J, void* user_data,
                        N_Vector, N_Vector, N_Vector) {
      Impl& s = *static_cast<Impl*>(user_data);
      try {
        Traits::from(N_VGetArrayPointer(yv), s.x_tmp);
        if (s.jac_tmp.rows() != s.n || s.jac_tmp.cols() != s.n) s.jac_tmp.resize(s.n, s.n);
        s.jac_tmp.setZero();
        s.jac(t, s.x_tmp, s.jac_tmp);
        if (s.jac_tmp.rows() != s.n || s.jac_tmp.cols() != s.n) {
          throw ::dobc::invalid_argument("dobc: jacobian: returned a matrix of the wrong size");
        }
        if (!validate::all_finite(s.jac_tmp)) return 1;
        Eigen::Map<Eigen::MatrixXd>(SM_DATA_D(J), s.n, s.n) = s.jac_tmp;
        return 0;
      } catch (...) {
        s.pending = std::current_exception();
        return -1;
      }
    }

    static void on_error(int, const char* module, const char* function, char* msg,
                         void* data) {
      Impl& s = *static_cast<Impl*>(data);
      s.last_message = std::string(module ? module : "") + "::" + (function ? function : "") +
                       ": " + (msg ? msg : "");
    }
  };

  std::unique_ptr<Impl> impl_;
};

/// Integrates `x` in place from `t0` to `t1` (> t0) with CVODE, with a stop time at `t1` (so
/// `f` is never evaluated beyond `t1`: safe for piecewise integration across
/// discontinuities). Returns the work statistics. Throws like `Cvode`.
/// @param f    the right-hand side, f(t, x) or f(t, x, dxdt)
/// @param t0   initial time, finite
/// @param t1   final time, finite and > t0
/// @param x    the state: x(t0) on entry, x(t1) on return
/// @param opts the solver configuration (its stop time is lowered to t1)
/// @return the work statistics
/// @throws dobc::invalid_argument naming "t1" (not finite, or not after t0) or as the Cvode
///         constructor; std::runtime_error if CVODE fails; whatever f throws
template <class F, class X>
Statistics integrate_cvode(F&& f, double t0, double t1, X& x, const Options& opts = Options()) {
  validate::finite(t1, "t1");
  validate::require(t1 > t0, "t1", "must be after t0");
  Options o = opts;
  if (!(o.stop_time < t1)) o.stop_time = t1;
  Cvode<X> s(std::forward<F>(f), t0, x, o);
  x = s.advance_to(t1);
  return s.statistics();
}

/// A sampled trajectory: `x[k]` is the state at `t[k]`.
template <class X>
struct Trajectory {
  std::vector<double> t;
  std::vector<X> x;
  Statistics stats;
};

/// Samples the solution of `x' = f(t, x)`, `x(t0) = x0` at `times` (non-decreasing, >= t0;
/// a sample at t0 returns x0). One CVODE run; the samples are CVODE's interpolated outputs
/// (CV_NORMAL), so the step sizes do not depend on the sampling. Throws like `Cvode`, and
/// dobc::invalid_argument naming `times` if they are not finite or decrease.
/// @param f     the right-hand side, f(t, x) or f(t, x, dxdt)
/// @param t0    initial time, finite
/// @param x0    initial state
/// @param times the sample times, finite, non-decreasing and >= t0
/// @param opts  the solver configuration
/// @return the samples (t = times, x the states there) and the work statistics
/// @throws dobc::invalid_argument naming "times" (not finite, decreasing, or before t0) or as
///         the Cvode constructor; std::runtime_error if CVODE fails; whatever f throws
template <class F, class X>
Trajectory<X> solve_at(F&& f, double t0, const X& x0, const std::vector<double>& times,
                       const Options& opts = Options()) {
  double prev = t0;
  for (double tk : times) {
    validate::require(std::isfinite(tk), "times", "must be finite");
    validate::require(tk >= prev, "times", "must be non-decreasing and >= t0");
    prev = tk;
  }
  Cvode<X> s(std::forward<F>(f), t0, x0, opts);
  Trajectory<X> out;
  out.t = times;
  out.x.reserve(times.size());
  for (double tk : times) out.x.push_back(s.advance_to(tk));
  out.stats = s.statistics();
  return out;
}

}  // namespace sundials
}  // namespace dobc
