#pragma once
/// @file
/// Dynamic matrix control (DMC; Cutler and Ramaker 1980), the model predictive controller of
/// Chapters 10 and 11, as a controller of the concept (controllers/controller.hpp), sampled
/// form only.
///
/// Model: the step-response coefficients a_1..a_N (ny x nu, lti/step_response.hpp), a_i = a_N
/// for i > N. Prediction (10.13) with the correction ξ(t) = y(t) − ŷ(t) from the measured
/// output: the free response (no future moves) at t + i is
/// @f[ y_f(t+i) = y(t) + \sum_{k=1}^{N-1} (a_{k+i} - a_k)\,\Delta u(t-k), \quad
///     i = o + 1..o + P , @f]
/// and the prediction with the moves ΔU = [Δu(t); ..; Δu(t+M−1)] is Y = Y_f + A ΔU, A the
/// dynamic matrix (P ny x M nu, block (i, j) = a_{o+i−j+1}, zero where o + i − j + 1 < 1);
/// the horizon offset o (default 0) skips the instants within a dead time. Cost (10.14):
/// @f[ J = \sum_{j=o+1}^{o+P} e^T(t+j) W_e e(t+j) + \sum_{j=0}^{M-1} \Delta u^T(t+j) W_u
///     \Delta u(t+j),\qquad e = \hat y - r , @f]
/// the reference held over the horizon. Without constraints the minimiser is the closed form
/// @f[ \Delta U^* = (A^T \bar W_e A + \bar W_u)^{-1} A^T \bar W_e (R - Y_f) , @f]
/// and the controller applies its first move, Δu(t) = K (R − Y_f) (`unconstrained_gain()`, K
/// the first nu rows). With constraints — input magnitude u_min <= u <= u_max, rate
/// |Δu| <= Δu_max, output y_min <= ŷ(t+j) <= y_max, each optional per channel (infinite bounds
/// are dropped) — ΔU solves the QP min ½ΔUᵀHΔU + gᵀΔU, H = AᵀW̄_eA + W̄_u,
/// g = AᵀW̄_e(Y_f − R), by dobc::DenseQp (warm-started from the previous sample's active set).
///
/// Fallback (documented behaviour when the QP does not return `optimal`; `last_fallback()`
/// says which one the newest update took):
///  - `input_constraints_only`: the output constraints are dropped and the QP with the input
///    constraints only is solved (without input constraints: the unconstrained move);
///  - when that is not optimal either: `toward_bounds` if the applied input is outside
///    [u_min, u_max] on some channel (then both QPs are infeasible whenever it is farther out
///    than one rate move): each channel moves towards its bounds by at most Δu_max,
///    Δu = clamp(clamp(u, u_min, u_max) − u, −Δu_max, Δu_max), so the input is back within its
///    bounds after ceil(distance / Δu_max) samples (the last move the QP's);
///  - else `hold`: the applied input is held (Δu = 0, within its bounds and rate limits).
/// `fallbacks()` counts the input_constraints_only samples, `holds()` the samples on which no
/// QP answer was used (toward_bounds or hold); `last_qp_status()` is the full QP's status.
///
/// The controller keeps the past N − 1 moves, computed from the input that was really applied
/// (`u_applied`, after the loop's limits: no windup). Run-time contract (docs/design.md, "The
/// run-time contract"): update() at dt = 0 (the first sample after start()) moves from the
/// held history; at dt > 0 dt must be m Ts for a whole m in [1, max_catch_up_samples]
/// (detail::whole_samples; run DMC at a slower rate than the loop with dobc::Decimated): the
/// loop held the input over the m − 1 samples it rejected, so the history shifts by m, the
/// previous move at lag m and zero moves for the held samples. A sample with another dt
/// (`rejected_sample_time`), a non-finite measurement, reference or applied input, or a
/// non-finite command (`rejected_nonfinite`), or wrongly sized run-time-sized data
/// (`rejected_size`) is rejected whole: the move history, the QPs' warm starts, the held
/// command and the diagnostics stay as they were (candidates are computed into pre-sized
/// storage and committed at the end), update() returns the held command, `status()` says why
/// and rejected_samples() counts it. Snapshot / save / restore roll the run-time state back.
/// After construction update() allocates nothing and never throws. (tests/test_dmc.cpp.)
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/step_response.hpp"
#include "dobc/mpc/qp.hpp"

namespace dobc {

/// Horizons, weights and constraints of a DMC controller. Vectors of bounds have one entry per
/// channel (an empty vector: no bound); ±infinity drops a bound on one channel.
struct DmcSettings {
  int P = 10;            ///< prediction horizon (samples), >= 1
  int M = 2;             ///< control horizon (moves), 1..P
  /// samples skipped before the prediction horizon (>= 0): predictions at t + offset + 1 ..
  /// t + offset + P. With a dead time of d whole samples, offset = d leaves out the instants no
  /// move can reach (the Chapter 10 tank: θ/Ts = 10.8, P = 8 counts from t + 11).
  int horizon_offset = 0;
  Eigen::MatrixXd We;    ///< output error weight (ny x ny, symmetric positive definite; empty: I)
  Eigen::MatrixXd Wu;    ///< move weight (nu x nu, symmetric positive definite; empty: I)
  Eigen::VectorXd u_min, u_max;  ///< input magnitude bounds (nu entries each, or empty)
  Eigen::VectorXd du_max;        ///< rate bound |Δu| per sample (nu entries, > 0, or empty)
  Eigen::VectorXd y_min, y_max;  ///< output bounds over the horizon (ny entries, or empty)
  int max_iterations = 0;        ///< QP active-set change cap (0: DenseQp's default)
  /// Without constraints (none of the bounds above set): compute the move from the gain
  /// folded into the free response, Δu(t) = K_r (r − y) − (K F) ΔU_past with K_r the sum of
  /// K's P blocks (nu x ny) and K F (nu x (N − 1) nu) formed once at construction: 2 nu ny +
  /// (N − 1) nu² multiply-adds per sample instead of P ny (N − 1) nu for Y_f and then K. The
  /// same move up to rounding (the sums are taken in another order; not bit for bit the
  /// default). The move history is then kept in a mirrored ring buffer (a sample shifts
  /// nothing), and free_response() and past_moves() are formed when they are asked for (from
  /// the newest accepted sample's history and measurement). Ignored with constraints (the QP
  /// needs Y_f).
  bool fold_gain = false;
};

/// What a Dmc update did when the full QP was not optimal (file comment, "Fallback").
enum class DmcFallback { none, input_constraints_only, toward_bounds, hold };

/// @return the name of a fallback ("none", "input_constraints_only", "toward_bounds", "hold");
///         never throws
inline const char* to_string(DmcFallback f) noexcept {
  switch (f) {
    case DmcFallback::none: return "none";
    case DmcFallback::input_constraints_only: return "input_constraints_only";
    case DmcFallback::toward_bounds: return "toward_bounds";
    case DmcFallback::hold: return "hold";
  }
  return "unknown";
}

namespace detail {
/// The kinds of the DMC's constraint rows in ΔU (rate ±I, magnitude ±lower-triangular sums,
/// output ±A).
enum class DmcRowKind { rate_up, rate_down, u_up, u_down, y_up, y_down };
/// One constraint row of the DMC's QP.
struct DmcRow {
  DmcRowKind kind;
  int j;           // move index (input rows) or prediction index (output rows)
  Eigen::Index c;  // channel
  double bound;
};
/// Dmc's design-time part (everything its constructor computes once: the checks of the model
/// and the settings, the dynamic matrix A, the free-response matrix F, Aᵀ W̄_e, the
/// unconstrained gain, the constraint rows and the QPs), one dynamic-size kernel for every
/// Dmc<Ny, Nu> (dobc/core/config.hpp).
struct DmcDesign {
  Eigen::Index ny = 0, nu = 0, n_input_rows = 0;
  Eigen::MatrixXd A, F, AtWe, Kfull, H, C;
  std::vector<DmcRow> rows;
  std::vector<DenseQp<>> qp_all, qp_inputs;  // zero or one each
};
/// @param Ny_fixed, Nu_fixed the Dmc's compile-time sizes (Eigen::Dynamic: any)
/// @throws dobc::invalid_argument as Dmc's constructor
#if DOBC_DESIGN_DEFINITIONS
DOBC_KERNEL
DmcDesign dmc_design(const lti::StepResponseModel& model, const DmcSettings& s, int Ny_fixed,
                     int Nu_fixed) {
  const auto dmc_require_spd = [](const Eigen::MatrixXd& W, Eigen::Index n, const char* name) {
    validate::require(W.rows() == n && W.cols() == n, name, "has the wrong size");
    validate::finite(W, name);
    validate::require((W - W.transpose()).cwiseAbs().maxCoeff() <=
                          1e-12 * std::max(1.0, W.cwiseAbs().maxCoeff()),
                      name, "must be symmetric");
    const Eigen::LLT<Eigen::MatrixXd> llt(W);
    validate::require(llt.info() == Eigen::Success, name, "must be positive definite");
  };
  // side: -1 a lower bound (< +inf), +1 an upper bound (> -inf), 0 a rate bound (> 0)
  const auto dmc_check_bounds = [](const Eigen::VectorXd& v, Eigen::Index n, const char* name,
                                   int side) {
    if (v.size() == 0) return;
    validate::require(v.size() == n, name, "must have one entry per channel (or be empty)");
    validate::require(!v.array().isNaN().any(), name, "must not be NaN");
    const double inf = std::numeric_limits<double>::infinity();
    for (Eigen::Index c = 0; c < n; ++c) {
      if (side < 0)
        validate::require(v(c) < inf, name,
                          "a lower bound must be < +inf (-inf drops it), got +inf on channel " +
                              std::to_string(c));
      if (side > 0)
        validate::require(v(c) > -inf, name,
                          "an upper bound must be > -inf (+inf drops it), got -inf on channel " +
                              std::to_string(c));
    }
  };
  DmcDesign d;
  validate::require(model.horizon() >= 1, "model", "must have at least one coefficient");
  validate::positive(model.Ts, "model.Ts");
  d.ny = model.outputs();
  d.nu = model.inputs();
  validate::require(d.ny >= 1 && d.nu >= 1, "model", "must have at least one input and output");
  validate::require(Ny_fixed == Eigen::Dynamic || d.ny == Ny_fixed, "model", "must have Ny outputs");
  validate::require(Nu_fixed == Eigen::Dynamic || d.nu == Nu_fixed, "model", "must have Nu inputs");
  for (const auto& a : model.a) {
    validate::require(a.rows() == d.ny && a.cols() == d.nu, "model",
                      "all coefficients must have the same size");
    validate::finite(a, "model");
  }
  {
    bool moves = false;
    for (const auto& a : model.a) moves = moves || a.cwiseAbs().maxCoeff() > 0.0;
    validate::require(moves, "model",
                      "all step-response coefficients are zero: no input moves any output, "
                      "the controller cannot act");
  }
  validate::require(s.P >= 1 && s.P <= 10000, "P", "the prediction horizon must be in 1..10000");
  validate::require(s.M >= 1 && s.M <= s.P, "M", "the control horizon must be in 1..P");
  validate::require(s.horizon_offset >= 0 && s.horizon_offset <= 100000, "horizon_offset",
                    "must be in 0..100000");
  const Eigen::MatrixXd We =
      s.We.size() == 0 ? Eigen::MatrixXd::Identity(d.ny, d.ny) : s.We;
  const Eigen::MatrixXd Wu =
      s.Wu.size() == 0 ? Eigen::MatrixXd::Identity(d.nu, d.nu) : s.Wu;
  dmc_require_spd(We, d.ny, "We");
  dmc_require_spd(Wu, d.nu, "Wu");
  dmc_check_bounds(s.u_min, d.nu, "u_min", -1);
  dmc_check_bounds(s.u_max, d.nu, "u_max", +1);
  dmc_check_bounds(s.du_max, d.nu, "du_max", 0);
  dmc_check_bounds(s.y_min, d.ny, "y_min", -1);
  dmc_check_bounds(s.y_max, d.ny, "y_max", +1);
  if (s.u_min.size() && s.u_max.size())
    validate::require((s.u_min.array() <= s.u_max.array()).all(), "u_min",
                      "must be <= u_max");
  if (s.y_min.size() && s.y_max.size())
    validate::require((s.y_min.array() <= s.y_max.array()).all(), "y_min",
                      "must be <= y_max");
  if (s.du_max.size())
    validate::require((s.du_max.array() > 0.0).all(), "du_max", "must be > 0");
  validate::require(s.max_iterations >= 0, "max_iterations", "must be >= 0");

  const int N = model.horizon(), P = s.P, M = s.M, off = s.horizon_offset;
  const Eigen::Index nY = P * d.ny, nU = M * d.nu, nPast = (N - 1) * d.nu;
  // dynamic matrix A and free-response matrix F
  d.A = Eigen::MatrixXd::Zero(nY, nU);
  for (int i = 1; i <= P; ++i)
    for (int j = 1; j <= std::min(i + off, M); ++j)
      d.A.block((i - 1) * d.ny, (j - 1) * d.nu, d.ny, d.nu) = model.at(off + i - j + 1);
  validate::require(d.A.cwiseAbs().maxCoeff() > 0.0, "P",
                    "no move reaches the outputs within the prediction horizon (the dynamic "
                    "matrix is zero: the model's dead time is longer than horizon_offset + P "
                    "samples); increase P or horizon_offset");
  d.F = Eigen::MatrixXd::Zero(nY, nPast);
  for (int i = 1; i <= P; ++i)
    for (int k = 1; k <= N - 1; ++k)
      d.F.block((i - 1) * d.ny, (k - 1) * d.nu, d.ny, d.nu) =
          model.at(k + off + i) - model.at(k);
  Eigen::MatrixXd WeBar = Eigen::MatrixXd::Zero(nY, nY), WuBar = Eigen::MatrixXd::Zero(nU, nU);
  for (int i = 0; i < P; ++i) WeBar.block(i * d.ny, i * d.ny, d.ny, d.ny) = We;
  for (int j = 0; j < M; ++j) WuBar.block(j * d.nu, j * d.nu, d.nu, d.nu) = Wu;
  d.AtWe = d.A.transpose() * WeBar;
  Eigen::MatrixXd& H = d.H;
  H = d.AtWe * d.A + WuBar;
  H = (0.5 * (H + H.transpose())).eval();
  const Eigen::LLT<Eigen::MatrixXd> llt(H);
  validate::require(llt.info() == Eigen::Success, "Wu", "A^T We A + Wu must be positive definite");
  d.Kfull = llt.solve(d.AtWe);

  // constraint rows in ΔU: rate (±I), magnitude (±lower-triangular sums), output (±A)
  std::vector<DmcRow>& rows = d.rows;
  for (int j = 0; j < M; ++j)
    for (Eigen::Index c = 0; c < d.nu; ++c) {
      if (s.du_max.size() && std::isfinite(s.du_max(c))) {
        rows.push_back({DmcRowKind::rate_up, j, c, s.du_max(c)});
        rows.push_back({DmcRowKind::rate_down, j, c, s.du_max(c)});
      }
      if (s.u_max.size() && std::isfinite(s.u_max(c)))
        rows.push_back({DmcRowKind::u_up, j, c, s.u_max(c)});
      if (s.u_min.size() && std::isfinite(s.u_min(c)))
        rows.push_back({DmcRowKind::u_down, j, c, s.u_min(c)});
    }
  d.n_input_rows = static_cast<Eigen::Index>(rows.size());
  for (int i = 0; i < P; ++i)
    for (Eigen::Index c = 0; c < d.ny; ++c) {
      if (s.y_max.size() && std::isfinite(s.y_max(c)))
        rows.push_back({DmcRowKind::y_up, i, c, s.y_max(c)});
      if (s.y_min.size() && std::isfinite(s.y_min(c)))
        rows.push_back({DmcRowKind::y_down, i, c, s.y_min(c)});
    }
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd& C = d.C;
  C = Eigen::MatrixXd::Zero(m, nU);
  for (Eigen::Index r = 0; r < m; ++r) {
    const DmcRow& w = rows[r];
    switch (w.kind) {
      case DmcRowKind::rate_up: C(r, w.j * d.nu + w.c) = 1.0; break;
      case DmcRowKind::rate_down: C(r, w.j * d.nu + w.c) = -1.0; break;
      case DmcRowKind::u_up:
        for (int l = 0; l <= w.j; ++l) C(r, l * d.nu + w.c) = 1.0;
        break;
      case DmcRowKind::u_down:
        for (int l = 0; l <= w.j; ++l) C(r, l * d.nu + w.c) = -1.0;
        break;
      case DmcRowKind::y_up: C.row(r) = d.A.row(w.j * d.ny + w.c); break;
      case DmcRowKind::y_down: C.row(r) = -d.A.row(w.j * d.ny + w.c); break;
    }
  }
  if (m > 0) d.qp_all.emplace_back(H, C, s.max_iterations);
  if (d.n_input_rows > 0 && d.n_input_rows < m)
    d.qp_inputs.emplace_back(H, C.topRows(d.n_input_rows), s.max_iterations);
  return d;
}
#else
DOBC_KERNEL
DmcDesign dmc_design(const lti::StepResponseModel& model, const DmcSettings& s, int Ny_fixed,
                     int Nu_fixed);
#endif
}  // namespace detail

/// Dynamic matrix control (file comment). `Ny`, `Nu`: the numbers of outputs and inputs (fixed
/// or Eigen::Dynamic) of the controller's interface; the horizons are run-time sizes.
/// `Scalar` (default double): the scalar of the run-time path (the move history, the free
/// response, the gain product, the QP's iterations: dobc::DenseQp<..., Scalar>); the design
/// (detail::dmc_design, the QP's factorisation) is double, its matrices cast once
/// (docs/mpc/dmc.md, "The scalar").
template <int Ny = Eigen::Dynamic, int Nu = Eigen::Dynamic, class Scalar_ = double>
class Dmc {
 public:
  static_assert(std::is_floating_point<Scalar_>::value,
                "dobc::Dmc<Ny, Nu, Scalar>: Scalar must be a floating-point type");
  static constexpr int nc = 0;
  using Scalar = Scalar_;  ///< the run-time scalar
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Ny, 1>;
  using Reference = Eigen::Matrix<Scalar, Ny, 1>;
  using State = NoState;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;               ///< run-time vectors
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;  ///< run-time matrices
  using Qp = DenseQp<Eigen::Dynamic, Eigen::Dynamic, Scalar>;            ///< the QP solver

  /// @param model the step-response model (lti::step_response_model), its Ts the sample time
  /// @param s     horizons, weights, constraints
  /// @throws dobc::invalid_argument naming "model" (empty, non-finite, sizes other than Ny x
  ///         Nu; all coefficients zero: no input moves any output), "P" (no move reaches the
  ///         outputs within the horizon: the dynamic matrix is zero), "M" (M > P or < 1),
  ///         "We", "Wu" (wrong size, not symmetric, not positive definite), "horizon_offset"
  ///         (negative), "u_min"/"u_max"/"du_max"/"y_min"/"y_max" (wrong size, NaN, a lower
  ///         bound +inf, an upper bound −inf, u_min > u_max, du_max <= 0) or "max_iterations"; a float
  ///         Dmc also "model" when the cast design (F, K, Aᵀ W̄_e) overflows float
  Dmc(const lti::StepResponseModel& model, const DmcSettings& s) {
    // the checks and the design: one dynamic-size kernel (detail::dmc_design)
    detail::DmcDesign d = detail::dmc_design(model, s, Ny, Nu);
    Ts_ = model.Ts;
    N_ = model.horizon();
    P_ = s.P;
    M_ = s.M;
    off_ = s.horizon_offset;
    ny_ = d.ny;
    nu_ = d.nu;
    n_input_rows_ = d.n_input_rows;
    const Eigen::Index nY = P_ * ny_, nU = M_ * nu_, nPast = (N_ - 1) * nu_;
    const Eigen::Index m = static_cast<Eigen::Index>(d.rows.size());
    A_ = std::move(d.A);
    Kfull_ = std::move(d.Kfull);
    fold_ = s.fold_gain && d.rows.empty();
    {
      // the matrices update() multiplies, in the scalar: formed in double, cast once (for double
      // the same operations as before the scalar parameter: the casts are no-ops)
      const Eigen::MatrixXd K = Kfull_.topRows(nu_);
      if (fold_) {
        KF_ = (K * d.F).template cast<Scalar>();
        Eigen::MatrixXd Kr = Eigen::MatrixXd::Zero(nu_, ny_);
        for (int i = 0; i < P_; ++i) Kr += K.middleCols(i * ny_, ny_);
        Kr_ = Kr.template cast<Scalar>();
      }
      K_ = K.template cast<Scalar>();
      if constexpr (std::is_same<Scalar, double>::value) {
        F_ = std::move(d.F);
        AtWe_ = std::move(d.AtWe);
      } else {
        F_ = d.F.template cast<Scalar>();
        AtWe_ = d.AtWe.template cast<Scalar>();
        validate::require(validate::all_finite(F_) && validate::all_finite(K_) &&
                              validate::all_finite(AtWe_) && validate::all_finite(KF_) &&
                              validate::all_finite(Kr_),
                          "model", "the design (F, K, A^T We) overflows the controller's scalar");
      }
    }
    rows_ = std::move(d.rows);
    bounds_ = Vector::Zero(static_cast<Eigen::Index>(rows_.size()));
    for (std::size_t r = 0; r < rows_.size(); ++r)
      bounds_(static_cast<Eigen::Index>(r)) = static_cast<Scalar>(rows_[r].bound);
    if constexpr (std::is_same<Scalar, double>::value) {
      qp_all_ = std::move(d.qp_all);
      qp_inputs_ = std::move(d.qp_inputs);
    } else {  // the QPs in the scalar, from the same (double) H and constraint rows
      if (!d.qp_all.empty()) qp_all_.emplace_back(d.H, d.C, s.max_iterations);
      if (!d.qp_inputs.empty())
        qp_inputs_.emplace_back(d.H, d.C.topRows(d.n_input_rows), s.max_iterations);
    }
    if (!qp_all_.empty()) qp_all_save_ = qp_all_[0].snapshot();
    if (!qp_inputs_.empty()) qp_inputs_save_ = qp_inputs_[0].snapshot();
    d_ = Vector::Zero(m);
    d_next_ = d_;
    past_ = Vector::Zero(nPast);
    past_next_ = past_;
    if (fold_) ring_ = Vector::Zero(2 * nPast);
    Yf_ = Vector::Zero(nY);
    Yf_next_ = Yf_;
    E_ = Vector::Zero(nY);
    g_ = Vector::Zero(nU);
    g_next_ = g_;
    u_ = Input::Zero(nu_);
    u_last_ = Input::Zero(nu_);
    u_next_ = Input::Zero(nu_);
    y_ = Measurement::Zero(ny_);
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    lo_ = Input::Constant(nu_, -inf);
    hi_ = Input::Constant(nu_, inf);
    rate_ = Input::Constant(nu_, inf);
    for (Eigen::Index c = 0; c < nu_; ++c) {
      if (s.u_min.size()) lo_(c) = static_cast<Scalar>(s.u_min(c));
      if (s.u_max.size()) hi_(c) = static_cast<Scalar>(s.u_max(c));
      if (s.du_max.size()) rate_(c) = static_cast<Scalar>(s.du_max(c));
    }
  }

  /// The run-time state (docs/design.md, "The run-time contract", item 3): the move history,
  /// the held command, the last applied input, the QPs' warm starts, the statuses, the newest
  /// fallback and the counters. Not in it: the diagnostics of the newest computed sample
  /// (free_response(), qp_linear_term(), qp_bounds()).
  struct Snapshot {
    Vector past;
    Input u, u_last;
    typename Qp::Snapshot qp_all, qp_inputs;
    StepStatus status = StepStatus::ok;
    QpStatus last_qp = QpStatus::optimal;
    DmcFallback fallback = DmcFallback::none;
    long rejected = 0, fallbacks = 0, holds = 0;
  };
  /// @return a snapshot of the current run-time state (sized for this controller; allocates)
  Snapshot snapshot() const {
    Snapshot sn;
    sn.past = past_;
    sn.u = u_;
    sn.u_last = u_last_;
    if (!qp_all_.empty()) sn.qp_all = qp_all_[0].snapshot();
    if (!qp_inputs_.empty()) sn.qp_inputs = qp_inputs_[0].snapshot();
    save(sn);
    return sn;
  }
  /// @param sn overwritten with the current run-time state (no allocation into a snapshot of
  ///           this controller from snapshot()); never throws
  void save(Snapshot& sn) const noexcept {
    if (fold_) sn.past = window();
    else sn.past = past_;
    sn.u = u_;
    sn.u_last = u_last_;
    if (!qp_all_.empty()) qp_all_[0].save(sn.qp_all);
    if (!qp_inputs_.empty()) qp_inputs_[0].save(sn.qp_inputs);
    sn.status = status_;
    sn.last_qp = last_status_;
    sn.fallback = last_fallback_;
    sn.rejected = rejected_;
    sn.fallbacks = fallbacks_;
    sn.holds = holds_;
  }
  /// @param sn a snapshot of this controller; the run-time state becomes the saved one; never
  ///           throws
  void restore(const Snapshot& sn) noexcept {
    if (fold_) {
      const Eigen::Index np = past_.size();
      ring_.head(np) = sn.past;
      ring_.tail(np) = sn.past;
      pos_ = 0;
    } else {
      past_ = sn.past;
    }
    u_ = sn.u;
    u_last_ = sn.u_last;
    if (!qp_all_.empty()) qp_all_[0].restore(sn.qp_all);
    if (!qp_inputs_.empty()) qp_inputs_[0].restore(sn.qp_inputs);
    status_ = sn.status;
    last_status_ = sn.last_qp;
    last_fallback_ = sn.fallback;
    rejected_ = sn.rejected;
    fallbacks_ = sn.fallbacks;
    holds_ = sn.holds;
  }

  /// Begins at t0: no past moves (the process at rest at the input u_prev).
  /// @param t0     start time
  /// @param u_prev input applied before t0 (the command until the first update)
  /// @throws dobc::invalid_argument naming "u_prev" (wrong size or not finite)
  void start(double, const Input& u_prev) {
    validate::require(u_prev.size() == nu_, "u_prev", "must have nu entries");
    validate::finite(u_prev, "u_prev");
    past_.setZero();
    if (fold_) {
      ring_.setZero();
      pos_ = 0;
    }
    u_ = u_prev;
    u_last_ = u_prev;
    rejected_ = fallbacks_ = holds_ = 0;
    for (auto& q : qp_all_) q.reset_active_set();
    for (auto& q : qp_inputs_) q.reset_active_set();
    last_status_ = QpStatus::optimal;
    status_ = StepStatus::ok;
    last_fallback_ = DmcFallback::none;
  }

  /// One DMC sample (file comment): record the applied moves, predict, optimise, apply the
  /// first move; all or nothing (file comment, run-time contract).
  /// @param dt        0 on the first sample after start(), else m Ts (m whole, 1..1000)
  /// @param y         measured outputs
  /// @param r         set-points (held over the horizon)
  /// @param u_applied input really applied over the last interval
  /// @return the command u = u_applied + Δu(t) (the held command when the sample is rejected:
  ///         status()); never throws, allocates nothing
  const Input& update(double, double dt, const Measurement& y, const Reference& r,
                      const Input& u_applied) noexcept {
    long m = 0;  // samples since the previous update (0: the first after start())
    if (dt != 0.0) {
      m = detail::whole_samples(dt, Ts_);
      if (m <= 0) return reject(detail::whole_samples_status(m));
    }
    if (y.size() != ny_ || r.size() != ny_ || u_applied.size() != nu_)
      return reject(StepStatus::rejected_size);
    if (!validate::all_finite(u_applied) || !validate::all_finite(y) ||
        !validate::all_finite(r))
      return reject(StepStatus::rejected_nonfinite);
    if (fold_) return update_folded(m, y, r, u_applied);
    // the move history of this sample: the previous move at lag m, zeros for the m - 1 held
    // samples (into pre-sized storage: committed at the end)
    const Vector* hist = &past_;
    if (m > 0) {
      shift_history(m, u_applied);
      hist = &past_next_;
    }
    // free response and the error to the reference over the horizon
    Yf_next_.noalias() = F_ * *hist;
    for (int i = 0; i < P_; ++i)
      for (Eigen::Index c = 0; c < ny_; ++c) {
        Yf_next_(i * ny_ + c) += y(c);
        E_(i * ny_ + c) = Yf_next_(i * ny_ + c) - r(c);
      }
    QpStatus qs = QpStatus::optimal;
    DmcFallback fb = DmcFallback::none;
    if (qp_all_.empty()) {
      for (Eigen::Index c = 0; c < nu_; ++c) u_next_(c) = u_applied(c) - K_.row(c).dot(E_);
    } else {
      g_next_.noalias() = AtWe_ * E_;
      fill_bounds(u_applied);
      qp_all_[0].save(qp_all_save_);
      qs = qp_all_[0].solve(g_next_, d_next_);
      if (qs == QpStatus::rejected_nonfinite) return reject(StepStatus::rejected_nonfinite);
      if (qs == QpStatus::optimal) {
        for (Eigen::Index c = 0; c < nu_; ++c)
          u_next_(c) = u_applied(c) + qp_all_[0].solution()(c);
      } else if (n_input_rows_ == 0) {  // no input constraints: the unconstrained move
        fb = DmcFallback::input_constraints_only;
        for (Eigen::Index c = 0; c < nu_; ++c) u_next_(c) = u_applied(c) - K_.row(c).dot(E_);
      } else {
        bool solved = false;
        if (!qp_inputs_.empty()) {
          qp_inputs_[0].save(qp_inputs_save_);
          solved = qp_inputs_[0].solve(g_next_, d_next_.head(n_input_rows_)) ==
                   QpStatus::optimal;
        }
        if (solved) {
          fb = DmcFallback::input_constraints_only;
          for (Eigen::Index c = 0; c < nu_; ++c)
            u_next_(c) = u_applied(c) + qp_inputs_[0].solution()(c);
        } else {  // towards the bounds at the rate limit, or hold
          fb = DmcFallback::hold;
          for (Eigen::Index c = 0; c < nu_; ++c) {
            const Scalar to = std::min(std::max(u_applied(c), lo_(c)), hi_(c)) - u_applied(c);
            const Scalar du = std::min(std::max(to, -rate_(c)), rate_(c));
            if (du != Scalar(0)) fb = DmcFallback::toward_bounds;
            u_next_(c) = u_applied(c) + du;
          }
        }
      }
    }
    if (!validate::all_finite(u_next_)) {  // the command would not be finite: undo the QPs
      if (!qp_all_.empty()) qp_all_[0].restore(qp_all_save_);
      if (fb != DmcFallback::none && !qp_inputs_.empty()) qp_inputs_[0].restore(qp_inputs_save_);
      return reject(StepStatus::rejected_nonfinite);
    }
    // commit
    if (m > 0) {
      past_.swap(past_next_);
      u_last_ = u_applied;
    }
    Yf_.swap(Yf_next_);
    y_ = y;
    if (!qp_all_.empty()) {
      g_.swap(g_next_);
      d_.swap(d_next_);
    }
    u_ = u_next_;
    last_status_ = qs;
    last_fallback_ = fb;
    if (fb == DmcFallback::input_constraints_only) ++fallbacks_;
    if (fb == DmcFallback::toward_bounds || fb == DmcFallback::hold) ++holds_;
    status_ = StepStatus::ok;
    return u_;
  }

  /// @return the empty controller state (sampled form only); never throws
  State state() const { return State(); }
  /// Nothing to write back (sampled form only); never throws.
  void set_state(double, const State&, const Measurement&) {}

  /// @return the first-move gain K (nu x P ny): Δu(t) = K (R − Y_f) without constraints (in
  ///         the scalar: what update() multiplies; the double design is the top rows of
  ///         unconstrained_gain_full())
  const Matrix& unconstrained_gain() const noexcept { return K_; }
  /// @return the full unconstrained gain (M nu x P ny): ΔU* = Kfull (R − Y_f)
  const Eigen::MatrixXd& unconstrained_gain_full() const noexcept { return Kfull_; }
  /// @return the dynamic matrix A (P ny x M nu)
  const Eigen::MatrixXd& dynamic_matrix() const noexcept { return A_; }
  /// @return the free-response matrix F (P ny x (N − 1) nu): Y_f = 1 ⊗ y + F ΔU_past (in the
  ///         scalar: what update() multiplies)
  const Matrix& free_response_matrix() const noexcept { return F_; }
  /// @return Y_f of the newest sample (P ny); with DmcSettings::fold_gain formed here, from the
  ///         newest accepted sample's history and measurement (no allocation; a const call
  ///         that writes the object's diagnostic storage: not for concurrent calls)
  const Vector& free_response() const noexcept {
    if (fold_) {
      Yf_.noalias() = F_ * window();
      for (int i = 0; i < P_; ++i)
        for (Eigen::Index c = 0; c < ny_; ++c) Yf_(i * ny_ + c) += y_(c);
    }
    return Yf_;
  }
  /// @return whether the move is computed from the folded gain (DmcSettings::fold_gain set and
  ///         no constraints); never throws
  bool folded() const noexcept { return fold_; }
  /// @return the past moves ΔU_past ((N − 1) nu entries, the newest first)
  /// (with DmcSettings::fold_gain formed here from the move ring: a const call that writes the
  /// object's diagnostic storage, not for concurrent calls)
  const Vector& past_moves() const noexcept {
    if (fold_) past_ = window();
    return past_;
  }
  /// @return the full QP (H, C) of the controller, or nullptr without constraints
  const Qp* qp() const noexcept { return qp_all_.empty() ? nullptr : &qp_all_[0]; }
  /// @return g of the newest sample's QP (M nu entries)
  const Vector& qp_linear_term() const noexcept { return g_; }
  /// @return d of the newest sample's QP (one entry per constraint row)
  const Vector& qp_bounds() const noexcept { return d_; }
  /// @return the status of the newest accepted sample's full QP (optimal without constraints)
  QpStatus last_qp_status() const noexcept { return last_status_; }
  /// @return what the newest accepted sample did instead of the full QP's answer (none when
  ///         it was optimal; file comment); never throws
  DmcFallback last_fallback() const noexcept { return last_fallback_; }
  /// @return samples that fell back to the input-constrained QP (input_constraints_only)
  long fallbacks() const noexcept { return fallbacks_; }
  /// @return samples on which no QP answer was used (toward_bounds or hold)
  long holds() const noexcept { return holds_; }
  /// @return samples rejected (wrong dt, non-finite or wrongly sized data, non-finite command)
  long rejected_samples() const noexcept { return rejected_; }
  /// @return the status of the newest update(): ok, rejected_nonfinite, rejected_sample_time
  ///         or rejected_size (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// @return the model's sample time Ts (update() accepts dt = m Ts); never throws
  double sample_time() const noexcept { return Ts_; }
  /// @return the number of constraint rows of the full QP
  Eigen::Index constraint_rows() const noexcept { return static_cast<Eigen::Index>(rows_.size()); }

 private:
  using Kind = detail::DmcRowKind;
  using Row = detail::DmcRow;
  void fill_bounds(const Input& u_last) noexcept {
    for (Eigen::Index r = 0; r < d_next_.size(); ++r) {
      const Row& w = rows_[static_cast<std::size_t>(r)];
      switch (w.kind) {
        case Kind::rate_up:
        case Kind::rate_down: d_next_(r) = bounds_(r); break;
        case Kind::u_up: d_next_(r) = bounds_(r) - u_last(w.c); break;
        case Kind::u_down: d_next_(r) = u_last(w.c) - bounds_(r); break;
        case Kind::y_up: d_next_(r) = bounds_(r) - Yf_next_(w.j * ny_ + w.c); break;
        case Kind::y_down: d_next_(r) = Yf_next_(w.j * ny_ + w.c) - bounds_(r); break;
      }
    }
  }
  // past_next_ = the history shifted by m samples: lags 1..m-1 zero (the held samples), lag m
  // the move applied at the previous sample, u_applied - u_last_
  void shift_history(long m, const Input& u_applied) noexcept {
    const Eigen::Index np = past_.size();
    const Eigen::Index sh = std::min<Eigen::Index>(np, static_cast<Eigen::Index>(m) * nu_);
    std::copy(past_.data(), past_.data() + (np - sh), past_next_.data() + sh);  // memmove
    std::fill(past_next_.data(), past_next_.data() + sh, Scalar(0));
    const Eigen::Index at = static_cast<Eigen::Index>(m - 1) * nu_;
    if (at + nu_ <= np)
      for (Eigen::Index c = 0; c < nu_; ++c) past_next_(at + c) = u_applied(c) - u_last_(c);
  }
  // DmcSettings::fold_gain: the committed history, newest first, is the window
  // [pos_, pos_ + np) of ring_, which holds every entry twice (at k and k + np, k < np), so the
  // window is one contiguous vector and a sample moves pos_ instead of shifting the history.
  Eigen::Map<const Vector> window() const noexcept {
    return Eigen::Map<const Vector>(ring_.data() + pos_, past_.size());
  }
  // DmcSettings::fold_gain, no constraints: u = u_applied + K_r (r - y) - (K F) h with h the
  // history of this sample, read from the committed one without forming it (lags 1..m-1
  // zero, lag m the previous move, then the committed history shifted by m); committed (the
  // m new lags written into the ring in front of the window) only when the command is finite.
  const Input& update_folded(long m, const Measurement& y, const Reference& r,
                             const Input& u_applied) noexcept {
    const Eigen::Index np = past_.size();
    const Eigen::Index sh = std::min<Eigen::Index>(np, static_cast<Eigen::Index>(m) * nu_);
    const Eigen::Index at = static_cast<Eigen::Index>(m - 1) * nu_;  // lag m (m > 0)
    const bool move_in = m > 0 && at + nu_ <= np;
    for (Eigen::Index c = 0; c < nu_; ++c) {
      Scalar s = 0;
      for (Eigen::Index j = 0; j < ny_; ++j) s += Kr_(c, j) * (r(j) - y(j));
      Scalar f = 0;
      if (m == 0) {
        f = KF_.row(c).dot(window());
      } else {
        if (sh < np) f = KF_.row(c).tail(np - sh).dot(window().head(np - sh));
        if (move_in)
          for (Eigen::Index i = 0; i < nu_; ++i) f += KF_(c, at + i) * (u_applied(i) - u_last_(i));
      }
      u_next_(c) = u_applied(c) + (s - f);
    }
    if (!validate::all_finite(u_next_)) return reject(StepStatus::rejected_nonfinite);
    if (m > 0) {
      // the window moves sh entries to the front (np and sh are multiples of nu); its first sh
      // entries, lags 1..m, are written (both copies): zeros, the previous move at lag m
      const Eigen::Index start = pos_ >= sh ? pos_ - sh : pos_ + np - sh;
      Scalar* q = ring_.data();
      for (Eigen::Index i = 0; i < sh; ++i) {
        const Eigen::Index k = start + i < np ? start + i : start + i - np;
        const Eigen::Index j = i - at;  // the lag-m block: i in [at, at + nu)
        const Scalar v = move_in && j >= 0 && j < nu_ ? Scalar(u_applied(j) - u_last_(j)) : Scalar(0);
        q[k] = v;
        q[k + np] = v;
      }
      pos_ = start;
      u_last_ = u_applied;
    }
    y_ = y;
    u_ = u_next_;
    last_status_ = QpStatus::optimal;
    last_fallback_ = DmcFallback::none;
    status_ = StepStatus::ok;
    return u_;
  }
  const Input& reject(StepStatus why) noexcept {
    ++rejected_;
    status_ = why;
    return u_;
  }

  double Ts_ = 0.0;
  int N_ = 0, P_ = 0, M_ = 0, off_ = 0;
  Eigen::Index ny_ = 0, nu_ = 0, n_input_rows_ = 0;
  Eigen::MatrixXd A_, Kfull_;  // the design (double)
  Matrix F_, AtWe_, K_;         // what update() multiplies (in the scalar; cast once)
  // DmcSettings::fold_gain: K F (row-major: a row is one contiguous dot product) and the sum
  // of K's blocks
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> KF_;
  Matrix Kr_;
  bool fold_ = false;
  std::vector<Row> rows_;
  Vector bounds_;                       // the rows' bounds in the scalar
  std::vector<Qp> qp_all_, qp_inputs_;  // zero or one each
  typename Qp::Snapshot qp_all_save_, qp_inputs_save_;  // undo of the QPs of a rejected sample
  // committed state and diagnostics; *_next_: the candidates of the sample being computed
  Vector d_, E_, g_, d_next_, past_next_, Yf_next_, g_next_;
  mutable Vector past_;  // (with fold_gain formed by past_moves() from ring_)
  Vector ring_;          // fold_gain: the move history, mirrored (window())
  Eigen::Index pos_ = 0;
  mutable Vector Yf_;  // (formed by free_response() with fold_gain)
  Input u_, u_last_, u_next_, lo_, hi_, rate_;
  Measurement y_;  // the measurement of the newest accepted sample
  long rejected_ = 0, fallbacks_ = 0, holds_ = 0;
  QpStatus last_status_ = QpStatus::optimal;
  StepStatus status_ = StepStatus::ok;
  DmcFallback last_fallback_ = DmcFallback::none;
};

}  // namespace dobc
