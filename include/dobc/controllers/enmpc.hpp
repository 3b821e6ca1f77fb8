#pragma once
/// @file
/// Explicit nonlinear model predictive control (ENMPC) of Chapter 14 ((14.10)-(14.46); Chen,
/// Ballance & Gawthrop, Automatica 39, 2003), for a square input-affine model with outputs of
/// any vector relative degree ρ = [ρ_1 .. ρ_m], control order r and horizon T, and its
/// composition with a disturbance observer (14.47)-(14.54).
///
/// **The law.** The receding-horizon cost (14.10) with the outputs and the control predicted
/// by Taylor expansion to order r + ρ_i (14.11)-(14.34) is quadratic in the free derivatives
/// Ỹ; its minimum (14.41) gives, for the current control only (τ = 0),
/// @f[ \tilde u = -A(x, d)^{-1}\left(K M_\rho + M_1\right) \qquad (14.44) @f]
/// with the gain K (m x Σρ_i, the first m rows of T3^{-1} T2^T, computed at construction by
/// design::enmpc_gain, design/enmpc.hpp: closed form, checked against the quadrature of
/// (14.38)-(14.40) by tests/test_design_enmpc.cpp),
/// @f$ M_\rho = \bar Y(x, d) - \bar W @f$ (the stacked errors [e_i, ė_i, .., e_i^{(ρ_i-1)}],
/// (14.45)) and @f$ M_1 = L_f^{\rho} h(x, d) - w^{(\rho)} @f$ (14.46). The higher Lie
/// derivatives of the prediction cancel out of the current control: the law needs the
/// derivatives up to ρ_i only. With a diagonal output weight Q the weights cancel; each channel's
/// error then obeys @f$ e_i^{(\rho_i)} + K_{i,\rho_i-1} e_i^{(\rho_i-1)} + .. + K_{i,0} e_i = 0 @f$
/// (Hurwitz for ρ_i <= 4 and any r: tests/test_design_enmpc.cpp).
///
/// **The model concept.** The ENMPC is a template over a model that provides, at a state x
/// and a disturbance (estimate) d that the prediction holds constant,
/// @code
/// struct Model {
///   using State = Eigen::Matrix<double, nx, 1>;  using Disturbance = Eigen::Matrix<double, nd, 1>;
///   struct Derivatives { Eigen::Matrix<double, SumRho, 1> Y; Eigen::Matrix<double, m, 1> b;
///                        Eigen::Matrix<double, m, m> A; };
///   void output_derivatives(const State& x, const Disturbance& d, Derivatives& out) const;
/// };
/// @endcode
/// with Ȳ = [y_1, ẏ_1, .., y_1^{(ρ_1-1)}, y_2, ..], b_i = L_f^{ρ_i} h_i(x, d) and A(x, d) the
/// decoupling matrix, so that y^{(ρ)} = b + A ũ (14.26) (plants::Helicopter is one; write the
/// derivatives by hand for speed and test them against dobc/core/lie.hpp, as
/// tests/test_plant_helicopter.cpp does). The reference stacks, channel by channel,
/// [w_i, ẇ_i, .., w_i^{(ρ_i)}] (Σρ_i + m entries).
///
/// **Singular A.** Where A(x, d) is singular (LU pivot ratio below `singular_tolerance`; zero
/// thrust for the helicopter) or not finite, no command exists: the law reports
/// StepStatus::rejected_singular (rejected_nonfinite for non-finite terms), the controller
/// holds its previous command and says so in status().
///
/// **Members.**
/// - `Enmpc<Model>`: the nominal ENMPC, a stateless controller of the controller concept
///   (measurement = the model's state, d = 0 in the prediction). Contract: update() allocates
///   nothing, never throws; a rejected sample (non-finite x or r, singular A) returns the held
///   command, status() says why.
/// - `EnmpcKappa<Model>`: the composite law with the estimate inside the prediction,
///   u = ũ(x, d̂) − G_u d̂ (14.54) (G_u maps the estimate of the input-channel disturbances,
///   the trim errors û0, to the inputs), as dobc::Ndobc's κ: `make_enmpc_dobc(observer,
///   enmpc, G_u)` is the ENMPC + DO controller of Figure 14.3 (the NDO (14.47) is
///   dobc::NonlinearDo). With d̂ = 0 it is the nominal ENMPC.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/ndobc.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/design/enmpc.hpp"

namespace dobc {

namespace detail {
/// Solves A x = b for the small fixed-size A of the ENMPC law (14.44) by Gaussian elimination
/// with complete pivoting, the pivots and the elimination of Eigen::FullPivLU (the largest
/// remaining entry is the pivot at each step; exact zero stops), written out for a compile-time
/// m: Eigen's FullPivLU spends most of the law's time on its generic bookkeeping at m = 4
/// (callgrind, docs/benchmarks.md "What bench_enmpc measures"). The singular test is the
/// law's: the smallest pivot modulus <= tol times the largest (|U_00|, the largest entry of A),
/// or a zero pivot. tests/test_enmpc_solve.cpp compares it with Eigen::FullPivLU.
/// In the run-time scalar S of the law (double by default, or float: full_pivot_solve<m, float>).
/// @param A   the matrix (copied: eliminated in place)
/// @param b   the right-hand side
/// @param tol the pivot-ratio tolerance, in (0, 1)
/// @param x   receives the solution (unchanged unless true)
/// @return false when A counts as singular (x untouched); never throws, allocates nothing
template <class S>
struct nondeduced {
  using type = S;
};
template <int M, class S = double>
bool full_pivot_solve(Eigen::Matrix<typename nondeduced<S>::type, M, M> A,
                      const Eigen::Matrix<typename nondeduced<S>::type, M, 1>& b,
                      typename nondeduced<S>::type tol,
                      Eigen::Matrix<typename nondeduced<S>::type, M, 1>& x) noexcept {
  int rp[M], cp[M];  // the row and column exchanged with k at step k
  S pmax = 0, pmin = 0;
  for (int k = 0; k < M; ++k) {
    int pi = k, pj = k;
    S big = -1;
    for (int j = k; j < M; ++j)
      for (int i = k; i < M; ++i) {
        const S a = std::abs(A(i, j));
        if (a > big) {
          big = a;
          pi = i;
          pj = j;
        }
      }
    if (!(big > 0.0)) return false;  // zero (or NaN) remaining block: rank < M
    if (k == 0) pmax = pmin = big;
    else pmin = std::min(pmin, big);
    rp[k] = pi;
    cp[k] = pj;
    if (pi != k)
      for (int j = 0; j < M; ++j) std::swap(A(k, j), A(pi, j));
    if (pj != k)
      for (int i = 0; i < M; ++i) std::swap(A(i, k), A(i, pj));
    const S piv = A(k, k);
    for (int i = k + 1; i < M; ++i) A(i, k) /= piv;
    for (int j = k + 1; j < M; ++j)
      for (int i = k + 1; i < M; ++i) A(i, j) -= A(i, k) * A(k, j);
  }
  if (!(pmin > tol * pmax)) return false;
  Eigen::Matrix<S, M, 1> c = b;
  for (int k = 0; k < M; ++k)
    if (rp[k] != k) std::swap(c(k), c(rp[k]));
  for (int j = 0; j < M; ++j)  // L (unit lower), column by column
    for (int i = j + 1; i < M; ++i) c(i) -= A(i, j) * c(j);
  for (int j = M - 1; j >= 0; --j) {  // U, column by column
    c(j) /= A(j, j);
    for (int i = 0; i < j; ++i) c(i) -= A(i, j) * c(j);
  }
  for (int k = M - 1; k >= 0; --k)
    if (cp[k] != k) std::swap(c(k), c(cp[k]));
  x = c;
  return true;
}
/// True if every entry of the fixed-size vectors and matrices vs is finite (no NaN, no ±Inf):
/// v − v is exactly 0 for a finite entry and NaN otherwise, so the sum of all of them is 0 iff
/// all are finite. The same answer as validate::all_finite on each, without a branch per entry
/// (vectorised; the law checks 72 entries per update).
template <class... V>
DOBC_ALWAYS_INLINE inline bool all_finite_sum(const V&... vs) noexcept {
  using S = typename std::common_type_t<typename V::Scalar...>;
  const S total = (S(0) + ... + (vs - vs).sum());
  return total == S(0);
}
}  // namespace detail

/// Settings of the explicit NMPC (file comment).
struct EnmpcSettings {
  int r = 2;                         ///< control order r >= 0
  double T = 1.0;                    ///< prediction horizon [s], > 0
  std::vector<double> q;             ///< output weights (empty: Q = I; they cancel)
  double singular_tolerance = 1e-9;  ///< A(x, d) counts as singular below this pivot ratio
                                     ///< (a float law: at least √ε_f, EnmpcLaw::pivot_tolerance)
};

namespace detail {
/// The model's derivatives in the law's run-time scalar S: `Model::Derivatives` for double,
/// `Model::DerivativesOf<S>` otherwise (a model written for both scalars, e.g.
/// plants::Helicopter; its output_derivatives then takes x and d in S).
template <class Model, class S, bool = std::is_same_v<S, double>>
struct enmpc_derivatives {
  using type = typename Model::Derivatives;
};
template <class Model, class S>
struct enmpc_derivatives<Model, S, false> {
  using type = typename Model::template DerivativesOf<S>;
};
}  // namespace detail

/// The ENMPC law (14.44) over a model (file comment): gains at construction, the command at
/// run time.
/// `Scalar_` is the scalar of the run-time path (double by default, or float;
/// docs/precision.md "The ENMPC law in float"): the prediction, A(x, d) and its solve, the
/// command. The gain K (design::enmpc_gain) and the singular tolerance are computed in double
/// and cast once. A float law needs a model with `template <class S> struct DerivativesOf`
/// (Y, b, A in S) and an output_derivatives that takes a float state and disturbance.
template <class Model, class Scalar_ = double>
class EnmpcLaw {
  static_assert(std::is_same_v<Scalar_, double> || std::is_same_v<Scalar_, float>,
                "dobc::EnmpcLaw: Scalar must be double or float");

 public:
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  using Derivatives = typename detail::enmpc_derivatives<Model, Scalar>::type;
  using State = Eigen::Matrix<Scalar, Model::State::RowsAtCompileTime, 1>;
  using Disturbance = Eigen::Matrix<Scalar, Model::Disturbance::RowsAtCompileTime, 1>;
  static constexpr int sum_rho = decltype(Derivatives::Y)::RowsAtCompileTime;
  static constexpr int m = decltype(Derivatives::b)::RowsAtCompileTime;
  static_assert(sum_rho > 0 && m > 0 && sum_rho >= m,
                "dobc::EnmpcLaw: the model's Derivatives need fixed sizes Y (sum of the "
                "relative degrees) and b (outputs)");
  static_assert(std::is_same_v<typename decltype(Derivatives::Y)::Scalar, Scalar> &&
                    std::is_same_v<typename decltype(Derivatives::A)::Scalar, Scalar>,
                "dobc::EnmpcLaw: the model's Derivatives must hold the law's Scalar");
  using Input = Eigen::Matrix<Scalar, m, 1>;
  using Reference = Eigen::Matrix<Scalar, sum_rho + m, 1>;
  using Gain = Eigen::Matrix<Scalar, m, sum_rho>;

  /// @param model the model (copied)
  /// @param rho   the vector relative degree (each >= 1, summing to the size of Ȳ)
  /// @param s     r, T, weights, singular tolerance
  /// @throws dobc::invalid_argument naming "rho" (not >= 1, wrong sum), "r" (< 0), "T"
  ///         (not > 0), "q" (size, not > 0) or "singular_tolerance" (not in (0, 1))
  EnmpcLaw(Model model, const std::array<int, m>& rho, const EnmpcSettings& s = EnmpcSettings())
      : model_(std::move(model)), rho_(rho), r_(s.r), T_(s.T), tol_(s.singular_tolerance),
        tol_s_(singular_floor(s.singular_tolerance)) {
    int sum = 0;
    for (int i = 0; i < m; ++i) {
      validate::require(rho[i] >= 1, "rho",
                        "relative degree of output " + std::to_string(i + 1) + " must be >= 1");
      off_[i] = sum;
      sum += rho[i];
    }
    validate::require(sum == sum_rho, "rho",
                      "the relative degrees sum to " + std::to_string(sum) +
                          ", the model's Y has " + std::to_string(sum_rho) + " entries");
    validate::require(std::isfinite(tol_) && tol_ > 0.0 && tol_ < 1.0, "singular_tolerance",
                      "must be in (0, 1)");
    Eigen::VectorXd q = Eigen::VectorXd::Ones(m);
    if (!s.q.empty()) {
      validate::require(static_cast<int>(s.q.size()) == m, "q",
                        "needs one weight per output (" + std::to_string(m) + ")");
      for (int i = 0; i < m; ++i) q(i) = s.q[i];
    }
    const Eigen::MatrixXd K =
        design::enmpc_gain(std::vector<int>(rho.begin(), rho.end()), s.r, s.T, q);
    K_ = K.cast<Scalar>();
    if constexpr (!std::is_same_v<Scalar, double>)
      validate::finite(K_, "T");  // float: a gain beyond FLT_MAX (K ~ T^-rho, a tiny horizon)
  }

  /// The command ũ of (14.44) at the state x, the reference derivatives w and the
  /// disturbance d used in the prediction.
  /// @param x  the state
  /// @param w  the reference, per channel [w_i, ẇ_i, .., w_i^{(ρ_i)}]
  /// @param d  the disturbance (estimate) of the prediction (zero: the nominal ENMPC)
  /// @param u  receives ũ (unchanged unless ok)
  /// @return ok, rejected_singular (A(x, d) singular) or rejected_nonfinite (x, w, d or the
  ///         result not finite); never throws, allocates nothing
  template <class D>
  StepStatus control(const State& x, const Reference& w, const Eigen::MatrixBase<D>& d,
                     Input& u) const noexcept {
    if (!detail::all_finite_sum(x, w, d.derived())) return StepStatus::rejected_nonfinite;
    Derivatives der;
    model_.output_derivatives(x, d, der);
    Eigen::Matrix<Scalar, sum_rho, 1> Mrho;
    Input M1;
    for (int i = 0; i < m; ++i) {
      const int wo = off_[i] + i;  // channel i's block of w: rho_i + 1 entries
      for (int k = 0; k < rho_[i]; ++k) Mrho(off_[i] + k) = der.Y(off_[i] + k) - w(wo + k);
      M1(i) = der.b(i) - w(wo + rho_[i]);
    }
    if (!detail::all_finite_sum(der.A, Mrho, M1)) return StepStatus::rejected_nonfinite;
    const Input rhs = K_ * Mrho + M1;
    Input sol;
    if (!detail::full_pivot_solve<m, Scalar>(der.A, rhs, tol_s_, sol))
      return StepStatus::rejected_singular;
    const Input cand = -sol;
    if (!validate::all_finite(cand)) return StepStatus::rejected_nonfinite;
    u = cand;
    return StepStatus::ok;
  }
  /// The pivot-ratio tolerance of the run-time solve: `singular_tolerance` cast once; in float
  /// at least √ε_f = 3.5e-4 (docs/precision.md "The ENMPC law in float": the computed pivots
  /// of an exactly singular A(x, d) carry the rounding of A's terms, for the helicopter at zero
  /// thrust about 1e-5 of the largest pivot in float, so a smaller ratio is rounding, not data).
  /// @return the tolerance in the run-time scalar; never throws
  Scalar pivot_tolerance() const noexcept { return tol_s_; }
  /// @return K (m x Σρ_i, block diagonal); never throws
  const Gain& gain() const noexcept { return K_; }
  /// @return the relative degrees; never throws
  const std::array<int, m>& relative_degrees() const noexcept { return rho_; }
  /// @return the control order r; never throws
  int control_order() const noexcept { return r_; }
  /// @return the horizon T [s]; never throws
  double horizon() const noexcept { return T_; }
  /// @return the model; never throws
  const Model& model() const noexcept { return model_; }

 private:
  Model model_;
  std::array<int, m> rho_;
  std::array<int, m> off_{};
  int r_;
  double T_, tol_;
  Scalar tol_s_;  // the run-time pivot tolerance (pivot_tolerance())
  static Scalar singular_floor(double tol) {
    if constexpr (std::is_same_v<Scalar, double>) {
      return tol;
    } else {
      const Scalar f = std::sqrt(std::numeric_limits<Scalar>::epsilon());
      return std::max(static_cast<Scalar>(tol), f);
    }
  }
  Gain K_;
};

/// The nominal ENMPC as a stateless controller (file comment): the measurement is the model's
/// state, the prediction has d = 0. `Scalar`: the law's run-time scalar (double or float).
template <class Model, class Scalar_ = double>
class Enmpc {
 public:
  using Law = EnmpcLaw<Model, Scalar_>;
  using Scalar = typename Law::Scalar;
  using Input = typename Law::Input;
  using Measurement = typename Law::State;
  using Reference = typename Law::Reference;
  static constexpr int nc = 0;
  using State = Eigen::Matrix<Scalar, 0, 1>;

  /// @param law the ENMPC law
  explicit Enmpc(Law law) : law_(std::move(law)) { u_.setZero(); }
  /// @param t0 start time (unused)
  /// @param u_prev the input applied before (held until the first accepted update). Never
  ///        throws.
  void start(double, const Input& u_prev) {
    u_ = u_prev;
    status_ = StepStatus::ok;
    rejected_ = 0;
  }
  /// One sample: ũ(x, w, 0) (14.44). Rejected (the held command returned, status() says why,
  /// counted): x or w not finite, A(x, 0) singular.
  /// @param x the measured state
  /// @param w the reference derivatives
  /// @return the command; never throws, allocates nothing
  const Input& update(double, double, const Measurement& x, const Reference& w,
                      const Input&) noexcept {
    const StepStatus st = law_.control(x, w, Law::Disturbance::Zero(), u_);
    status_ = st;
    if (st != StepStatus::ok) ++rejected_;
    return u_;
  }
  /// @return the status of the newest update (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// @return samples rejected since start(); never throws
  long rejected_samples() const noexcept { return rejected_; }
  /// The run-time state: the held command, the status, the count.
  struct Snapshot {
    Input u;            ///< the held command
    StepStatus status;  ///< status()
    long rejected;      ///< rejected_samples()
  };
  /// @return the run-time state; never throws
  Snapshot snapshot() const { return Snapshot{u_, status_, rejected_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{u_, status_, rejected_}; }
  /// @param s the saved state; never throws
  void restore(const Snapshot& s) noexcept {
    u_ = s.u;
    status_ = s.status;
    rejected_ = s.rejected;
  }
  // ---- continuous form (no state) -----------------------------------------------------
  /// @return the empty state
  State state() const { return State(); }
  /// Nothing to write back.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous-form output: ũ(x, w, 0), or the held command where A is singular.
  /// @param x the state
  /// @param w the reference
  /// @return the command; never throws
  Input output(double, const State&, const Measurement& x, const Reference& w) const {
    Input u = u_;
    law_.control(x, w, Law::Disturbance::Zero(), u);
    return u;
  }
  /// No state: nothing to integrate.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}
  /// @return the law; never throws
  const Law& law() const noexcept { return law_; }

 private:
  Law law_;
  Input u_;
  StepStatus status_ = StepStatus::ok;
  long rejected_ = 0;
};

/// The composite law u = ũ(x, d̂) − G_u d̂ of (14.54) as dobc::Ndobc's κ (file comment), in
/// the law's run-time scalar.
template <class Model, class Scalar_ = double>
struct EnmpcKappa {
  using Law = EnmpcLaw<Model, Scalar_>;
  static constexpr int nd = Model::Disturbance::RowsAtCompileTime;
  Law law;                                                    ///< the ENMPC law
  Eigen::Matrix<typename Law::Scalar, Law::m, nd> input_gain;  ///< G_u: û0 = G_u d̂ (trims)
  /// @param x     the measured state
  /// @param w     the reference derivatives
  /// @param d_hat the disturbance estimate (inside the prediction: A(x, d̂), M_ρ, M_1)
  /// @param st    receives ok, rejected_singular or rejected_nonfinite
  /// @return u = ũ − G_u d̂ (NaN when st is not ok); never throws, allocates nothing
  template <class D>
  typename Law::Input operator()(double, const typename Law::State& x,
                                 const typename Law::Reference& w, const D& d_hat,
                                 StepStatus& st) const noexcept {
    typename Law::Input u;
    st = law.control(x, w, d_hat, u);
    if (st != StepStatus::ok) {
      u.setConstant(std::numeric_limits<typename Law::Scalar>::quiet_NaN());
      return u;
    }
    u.noalias() -= input_gain * d_hat;
    return u;
  }
};

/// ENMPC + DO (Figure 14.3): dobc::Ndobc over `observer` (an estimate of the model's
/// Disturbance from the full state, e.g. the NDO (14.47) = dobc::NonlinearDo) with the
/// composite law (14.54).
/// @param observer the disturbance observer (configured and initialised: d̂(t0) = 0 gives
///        the nominal ENMPC until a disturbance acts)
/// @param law      the ENMPC law
/// @param Gu       G_u (m x nd, double; cast once to the law's scalar): û0 = G_u d̂
/// @return the composite controller (Reference = the law's reference; the scalar is the
///         law's, which must be the observer's)
/// @throws dobc::invalid_argument naming "Gu" (not finite)
template <class Observer, class Model, class Scalar>
auto make_enmpc_dobc(Observer observer, EnmpcLaw<Model, Scalar> law,
                     const Eigen::Matrix<double, EnmpcLaw<Model, Scalar>::m,
                                         Model::Disturbance::RowsAtCompileTime>& Gu) {
  validate::finite(Gu, "Gu");
  return make_ndobc<typename EnmpcLaw<Model, Scalar>::Reference>(
      std::move(observer),
      EnmpcKappa<Model, Scalar>{std::move(law), Gu.template cast<Scalar>()});
}

}  // namespace dobc
