#pragma once
/// @file
/// Nonlinear disturbance-observer-based robust control (NDOBRC) of Chapter 7 for systems with
/// mismatched disturbances, and its baselines, nonlinear dynamic inversion (NDIC (7.31)) and
/// NDIC with integral action (NDIC+I (7.52)); the second-order reference prefilter that
/// supplies ω, ω̇, ω̈ (Fig. 7.1).
///
/// System (7.1): ẋ = f(x) + g1(x) u + g2(x) d, y = h(x), written in state-dependent
/// coefficients (7.17): f(x) = f̄(x) x, h(x) = h̄(x) x, and a feedback law u = α(x) = ᾱ(x) x
/// (+ reference terms). Composite law (7.5)/(7.50):
/// @f[ u = \alpha(x) + \beta(x)\,\hat d @f]
/// with d̂ from the NDO (7.2) (dobc::NonlinearDo) and the compensation gain (7.19)
/// @f[ \beta(x) = -\left[\bar h(x)\,M(x)^{-1} g_1(x)\right]^{-1}\bar h(x)\,M(x)^{-1} g_2(x),
///     \qquad M(x) = \bar f(x) + g_1(x)\,\bar\alpha(x) \qquad (7.19) @f]
/// evaluated on line (ndobrc_gain()). In the matched case g2 = g1 it is −I (Remark 7.5).
///
/// NDIC (7.31) for an output of relative degree 2 (the missile, y = α + kq q):
/// @f[ u = \frac{\ddot\omega - k_2(L_f h - \dot\omega) - k_1(h - \omega) - L_f^2 h}
///              {L_{g_1} L_f h} @f]
/// giving ÿ − ω̈ + k2(ẏ − ω̇) + k1(y − ω) = 0 without disturbances. Its SDC form is
/// α = ᾱ(x) x + γ(ω, ω̇, ω̈) with
/// @f[ \bar\alpha(x) = -\frac{k_1\bar h + k_2\ell_1(x) + \ell_2(x)}{L_{g_1}L_f h},\quad
///     \gamma = \frac{k_1\omega + k_2\dot\omega + \ddot\omega}{L_{g_1}L_f h}
///     \qquad (7.45)\text{-}(7.49) @f]
/// where L_f h = ℓ1(x) x and L_f² h = ℓ2(x) x. NDIC+I (7.52) adds −k0 ∫(y − ω) / L_g1 L_f h, the
/// integral being the controller's state (error dynamics (7.53)).
///
/// The model is a class with (for Nx states, one input, Nd disturbances; Model::State an
/// Nx vector): `h(x)`, `lfh(x)`, `lf2h(x)`, `lglfh(x)` (doubles), `hbar(x)`, `lfh_bar(x)`,
/// `lf2h_bar(x)` (1 x Nx), `fbar(x)` (Nx x Nx), `g1(x)` (Nx x 1), `g2(x)` (Nx x Nd) and, optionally,
/// `min_input_gain()` (the smallest |L_g1 L_f h| over its envelope, checked at construction).
/// dobc::plants::MissilePitchModel (plants/missile_pitch.hpp) is one.
///
/// The reference of the inversion laws is the triple r = [ω, ω̇, ω̈] (Eigen::Vector3d); the
/// prefilter SecondOrderPrefilter is a controller of the concept whose "input" is that triple,
/// so `dobc::cascade(prefilter, law)` turns the command ω_cmd into the triple (controller
/// state, integrated with the loop in both forms).
///
/// Real time: all laws are allocation-free and never throw (fixed sizes). Near-singular
/// conditions at run time: |L_g1 L_f h| below the configured floor uses the floor (with the
/// sign) instead of dividing by ~0; a singular M(x) or h̄ M^{-1} g1 gives β = 0 for that
/// sample (the baseline law) and ndobrc_gain() returns false. Construction checks both
/// with named errors.
///
/// The run-time scalar (docs/precision.md): the model's (`Model::Scalar`, the scalar of its
/// State; plants::MissilePitchModelOf<float> is the missile's float model): Ndic, NdicIntegral
/// and NdobrcLaw evaluate the model, the law and β(x) (ndobrc_gain: the scalar of its
/// arguments) in it, with the gains k0, k1, k2 and the floor given in double and cast once,
/// and the reference triple ReferenceTripleOf<Scalar>. SecondOrderPrefilter takes the scalar of
/// its measurement type (or an explicit last parameter). The construction checks (the model's
/// min_input_gain(), the gains) are double; require_regular_at() checks the law in its scalar.
/// t and dt stay double. For double nothing changes (bit for bit).
///
/// Run-time contract (docs/design.md): NdicIntegral and SecondOrderPrefilter accept a sample
/// whole (state advanced, finite output, status() ok) or reject it whole (state and held
/// output exactly as before, the previous output returned, status() says why: a non-finite
/// measurement, reference or dt, or a state or output that would not be finite); both have
/// Snapshot / snapshot() / save() / restore(). The NDOBRC composite is dobc::Ndobc over the
/// NDO with NdobrcLaw as κ, which follows the same contract (controllers/ndobc.hpp).
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// Reference triple [ω, ω̇, ω̈] of the relative-degree-2 inversion laws.
using ReferenceTriple = Eigen::Vector3d;
/// The reference triple in the run-time scalar S.
template <class S>
using ReferenceTripleOf = Eigen::Matrix<S, 3, 1>;

/// Relative condition number floor below which ndobrc_gain() calls a matrix singular (double).
inline constexpr double kNdobrcRcondFloor = 1e-12;

namespace detail {
/// The floor for the scalar S: the same multiple of its epsilon as kNdobrcRcondFloor is of
/// double's (about 4500 ε: 1e-12 in double, 5.4e-4 in float).
template <class S>
constexpr S ndobrc_rcond_floor() {
  if constexpr (std::is_same_v<S, double>)
    return kNdobrcRcondFloor;
  else
    return static_cast<S>(kNdobrcRcondFloor / std::numeric_limits<double>::epsilon() *
                          static_cast<double>(std::numeric_limits<S>::epsilon()));
}
}  // namespace detail

namespace detail {
/// Eigen 3.4's `PartialPivLU<Matrix<S, N, N>>` for N <= 3, written out: the decomposition,
/// its `rcond()` (Higham's Hager-type estimate of ‖A⁻¹‖₁, Eigen's ConditionEstimator.h) and
/// `solve()`, with Eigen's operations in Eigen's order, so that for double on the host it
/// gives the same bits (tests/test_ndobrc_gain.cpp compares decomposition verdict, rcond and
/// solutions with Eigen's, `memcmp`), without instantiating Eigen's LU, its blocked triangular
/// solver (the kernel behind a matrix right-hand side) and its condition estimator (most of
/// the compile time of a user's NDOBRC: issue 28). The order, as Eigen runs it for fixed-size
/// double with SSE2: the pivot is the first entry of largest |.| (strict >), the column below
/// it is divided by it, the trailing block updated by a − l·u; a one-column right-hand side is
/// solved by the unrolled substitution (b_i − Σ, the sum in index order, then ÷ u_ii), a wider
/// one by the column-oriented kernel (b_i · (1/u_ii), then b_r −= b_i · u_ri for the other
/// rows); sums of three terms are (t0 + t1) + t2. For another scalar the same algorithm (not
/// compared with Eigen's, whose float order differs by platform).
template <class S, int N>
class SmallPartialPivLu {
  static_assert(N >= 1 && N <= 3, "dobc::detail::SmallPartialPivLu: 1 <= N <= 3");

 public:
  /// Decomposes P a = L U (Eigen's unblocked partial-pivoting LU).
  /// @param a the matrix; never throws
  template <class A>
  explicit SmallPartialPivLu(const A& a) noexcept {
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) lu_[i][j] = a(i, j);
    // ‖a‖₁: the largest column sum of |a_ij| (Eigen: colwise().sum().maxCoeff(), the max
    // reduced as max(c0, max(c1, c2)))
    S c[N];
    for (int j = 0; j < N; ++j) {
      S t = abs_(lu_[0][j]);
      for (int i = 1; i < N; ++i) t = t + abs_(lu_[i][j]);
      c[j] = t;
    }
    if constexpr (N == 1) l1_ = c[0];
    else if constexpr (N == 2) l1_ = maxi(c[0], c[1]);
    else l1_ = maxi(c[0], maxi(c[1], c[2]));
    for (int k = 0; k + 1 < N; ++k) {
      int p = k;
      S big = abs_(lu_[k][k]);
      for (int i = k + 1; i < N; ++i)
        if (abs_(lu_[i][k]) > big) {
          big = abs_(lu_[i][k]);
          p = i;
        }
      tr_[k] = p;
      if (big != S(0)) {
        if (p != k)
          for (int j = 0; j < N; ++j) {
            const S t = lu_[k][j];
            lu_[k][j] = lu_[p][j];
            lu_[p][j] = t;
          }
        const S piv = lu_[k][k];
        for (int i = k + 1; i < N; ++i) lu_[i][k] = lu_[i][k] / piv;
      }
      for (int j = k + 1; j < N; ++j)
        for (int i = k + 1; i < N; ++i) lu_[i][j] = lu_[i][j] - lu_[i][k] * lu_[k][j];
    }
    tr_[N - 1] = N - 1;
  }

  /// @return Eigen's PartialPivLU::rcond(): 0 for a zero norm, 1 for N = 1, else
  ///         (1 / est ‖A⁻¹‖₁) / ‖A‖₁ (0 where the estimate is 0); never throws
  S rcond() const noexcept {
    if (l1_ == S(0)) return S(0);
    if constexpr (N == 1) {
      return S(1);
    } else {
      const S inv = inverse_l1_estimate();
      return inv == S(0) ? S(0) : (S(1) / inv) / l1_;
    }
  }

  /// x = A⁻¹ b (as Eigen's PartialPivLU::solve for b's shape).
  /// @param b the right-hand side, N x C (an Eigen matrix)
  /// @return x; never throws
  template <class B>
  Eigen::Matrix<S, N, B::ColsAtCompileTime> solve(const B& b) const noexcept {
    constexpr int C = B::ColsAtCompileTime;
    static_assert(B::RowsAtCompileTime == N && C >= 1, "SmallPartialPivLu::solve: N x C");
    S x[N][C];
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < C; ++j) x[i][j] = b(i, j);
    permute(x);
    if constexpr (C == 1) {
      S v[N];
      for (int i = 0; i < N; ++i) v[i] = x[i][0];
      lower_unit_vec(v);
      upper_vec(v);
      for (int i = 0; i < N; ++i) x[i][0] = v[i];
    } else {
      // Eigen's column-oriented triangular kernel (a matrix right-hand side)
      for (int k = 0; k < N; ++k)  // unit lower: b_r −= b_k l_rk, r > k
        for (int j = 0; j < C; ++j) {
          x[k][j] *= S(1);
          const S bk = x[k][j];
          for (int r = k + 1; r < N; ++r) x[r][j] -= bk * lu_[r][k];
        }
      for (int k = 0; k < N; ++k) {  // upper, from the bottom: b_i ·= 1/u_ii, b_r −= b_i u_ri
        const int i = N - 1 - k;
        const S a = S(1) / lu_[i][i];
        for (int j = 0; j < C; ++j) {
          x[i][j] *= a;
          const S bi = x[i][j];
          for (int r = 0; r < i; ++r) x[r][j] -= bi * lu_[r][i];
        }
      }
    }
    Eigen::Matrix<S, N, C> out;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < C; ++j) out(i, j) = x[i][j];
    return out;
  }

 private:
  static S abs_(S v) noexcept {
    using std::abs;
    return abs(v);
  }
  static S maxi(S a, S b) noexcept { return (a < b) ? b : a; }  // std::max, as Eigen's
  // Σ_{j<L} p_j in index order (the unrolled solver's segment sums, L <= 2 here)
  static S sum(const S* p, int L) noexcept {
    S t = p[0];
    for (int j = 1; j < L; ++j) t = t + p[j];
    return t;
  }
  static S l1(const S* v) noexcept {
    S t = abs_(v[0]);
    for (int i = 1; i < N; ++i) t = t + abs_(v[i]);
    return t;
  }
  template <int C>
  void permute(S (&x)[N][C]) const noexcept {  // P b: the row swaps in order
    for (int k = 0; k < N; ++k)
      if (tr_[k] != k)
        for (int j = 0; j < C; ++j) {
          const S t = x[k][j];
          x[k][j] = x[tr_[k]][j];
          x[tr_[k]][j] = t;
        }
  }
  // the unrolled substitutions of a vector right-hand side (Eigen's triangular_solver_unroller)
  void lower_unit_vec(S* v) const noexcept {  // L y = b
    for (int i = 1; i < N; ++i) {
      S p[N];
      for (int j = 0; j < i; ++j) p[j] = lu_[i][j] * v[j];
      v[i] -= sum(p, i);
    }
  }
  void upper_vec(S* v) const noexcept {  // U x = y
    for (int l = 0; l < N; ++l) {
      const int d = N - 1 - l;
      if (l > 0) {
        S p[N];
        for (int j = 0; j < l; ++j) p[j] = lu_[d][d + 1 + j] * v[d + 1 + j];
        v[d] -= sum(p, l);
      }
      v[d] /= lu_[d][d];
    }
  }
  // Aᵀ x = b: Uᵀ z = b (lower, ÷ u_ii), Lᵀ y = z (upper, unit), x = Pᵀ y
  void solve_transposed_vec(S* v) const noexcept {
    for (int i = 0; i < N; ++i) {
      if (i > 0) {
        S p[N];
        for (int j = 0; j < i; ++j) p[j] = lu_[j][i] * v[j];
        v[i] -= sum(p, i);
      }
      v[i] /= lu_[i][i];
    }
    for (int l = 1; l < N; ++l) {
      const int d = N - 1 - l;
      S p[N];
      for (int j = 0; j < l; ++j) p[j] = lu_[d + 1 + j][d] * v[d + 1 + j];
      v[d] -= sum(p, l);
    }
    for (int k = N - 1; k >= 0; --k)
      if (tr_[k] != k) {
        const S t = v[k];
        v[k] = v[tr_[k]];
        v[tr_[k]] = t;
      }
  }
  void solve_vec(S* v) const noexcept {
    for (int k = 0; k < N; ++k)
      if (tr_[k] != k) {
        const S t = v[k];
        v[k] = v[tr_[k]];
        v[tr_[k]] = t;
      }
    lower_unit_vec(v);
    upper_vec(v);
  }
  // Eigen's rcond_invmatrix_L1_norm_estimate (Higham, Algorithms 4.1 and 5.1), N >= 2
  S inverse_l1_estimate() const noexcept {
    S v[N];
    for (int i = 0; i < N; ++i) v[i] = S(1) / S(N);
    solve_vec(v);
    S lower = l1(v);
    S old_lower = lower;
    S sign[N], old_sign[N] = {};
    int idx = -1, old_idx = -1;
    for (int k = 0; k < 4; ++k) {
      bool same = true;
      for (int i = 0; i < N; ++i) {
        sign[i] = v[i] < S(0) ? S(-1) : S(1);
        same = same && sign[i] == old_sign[i];
      }
      if (k > 0 && same) break;
      for (int i = 0; i < N; ++i) v[i] = sign[i];
      solve_transposed_vec(v);
      S big = abs_(v[0]);
      idx = 0;
      for (int i = 1; i < N; ++i)
        if (abs_(v[i]) > big) {
          big = abs_(v[i]);
          idx = i;
        }
      if (idx == old_idx) break;
      for (int i = 0; i < N; ++i) v[i] = i == idx ? S(1) : S(0);
      solve_vec(v);
      lower = l1(v);
      if (lower <= old_lower) break;
      for (int i = 0; i < N; ++i) old_sign[i] = sign[i];
      old_idx = idx;
      old_lower = lower;
    }
    S alt = S(1);
    for (int i = 0; i < N; ++i) {
      v[i] = alt * (S(1) + (S(i) / S(N - 1)));
      alt = -alt;
    }
    solve_vec(v);
    const S alternate = (S(2) * l1(v)) / (S(3) * S(N));
    return maxi(lower, alternate);
  }

  S lu_[N][N];
  int tr_[N];
  S l1_;
};
/// The decomposition ndobrc_gain uses: the written-out one for N <= 3, Eigen's above.
template <class S, int N>
using NdobrcLu =
    std::conditional_t<(N <= 3), SmallPartialPivLu<S, N>, Eigen::PartialPivLU<Eigen::Matrix<S, N, N>>>;
}  // namespace detail

/// The compensation gain β of (7.19), β = −(h̄ M⁻¹ g1)⁻¹ h̄ M⁻¹ g2, M = f̄ + g1 ᾱ (fixed sizes,
/// allocation-free).
/// @param fbar  f̄(x), Nx x Nx
/// @param g1    g1(x), Nx x Nu
/// @param g2    g2(x), Nx x Nd
/// @param hbar  h̄(x), Ny x Nx (Ny = Nu)
/// @param abar  ᾱ(x), Nu x Nx
/// @param beta  receives β, Nu x Nd (set to zero when the result is false)
/// @return false if M or h̄ M⁻¹ g1 is singular (reciprocal condition below kNdobrcRcondFloor,
///         for a scalar other than double detail::ndobrc_rcond_floor) or the result is not
///         finite; never throws. Computes in the arguments' scalar.
template <class FB, class G1, class G2, class HB, class AB, class B>
bool ndobrc_gain(const FB& fbar, const G1& g1, const G2& g2, const HB& hbar,
                       const AB& abar, B& beta) noexcept {
  constexpr int Nx = FB::RowsAtCompileTime, Nu = G1::ColsAtCompileTime,
                Nd = G2::ColsAtCompileTime, Ny = HB::RowsAtCompileTime;
  static_assert(Nx > 0 && Nu > 0 && Nd > 0 && Ny > 0,
                "dobc::ndobrc_gain: fixed sizes only (Nx, Nu, Nd, Ny > 0)");
  static_assert(Ny == Nu, "dobc::ndobrc_gain: (7.19) needs as many outputs as inputs");
  using S = typename FB::Scalar;
  constexpr S floor = detail::ndobrc_rcond_floor<S>();
  using Mx = Eigen::Matrix<S, Nx, Nx>;
  using Su = Eigen::Matrix<S, Nu, Nu>;
  const Mx M = fbar + g1 * abar;
  const detail::NdobrcLu<S, Nx> lu(M);
  if (!(lu.rcond() > floor)) {
    beta.setZero();
    return false;
  }
  const Eigen::Matrix<S, Nx, Nu> mg1 = lu.solve(g1);
  const Eigen::Matrix<S, Nx, Nd> mg2 = lu.solve(g2);
  const Su Sm = hbar * mg1;
  if constexpr (Nu == 1) {
    // One input (the missile): S = h̄ M⁻¹ g1 is a scalar s, and Eigen's PartialPivLU<1x1> is
    // not instantiated (most of this function's compile time). Its operations, written out:
    // rcond() is 0 for s = ±0 and 1 otherwise (a NaN passes, the finiteness test below
    // catches it); the triangular solve divides a one-column right-hand side by s and
    // multiplies a wider one by 1/s. Bit for bit the same β (test_ndobrc_gain checks it
    // against the PartialPivLU form).
    const S s = Sm(0, 0);
    if (s == S(0)) {
      beta.setZero();
      return false;
    }
    const Eigen::Matrix<S, Ny, Nd> r = hbar * mg2;
    if constexpr (Nd == 1) {
      beta(0, 0) = -(r(0, 0) / s);
    } else {
      const S inv = S(1) / s;
      beta = -(r * inv);
    }
  } else {
    const detail::NdobrcLu<S, Nu> ls(Sm);
    if (!(ls.rcond() > floor)) {
      beta.setZero();
      return false;
    }
    beta = -ls.solve(Eigen::Matrix<S, Ny, Nd>(hbar * mg2));
  }
  if (!beta.allFinite()) {
    beta.setZero();
    return false;
  }
  return true;
}

namespace detail {
template <class M, class = void>
struct has_min_input_gain : std::false_type {};
template <class M>
struct has_min_input_gain<M, std::void_t<decltype(std::declval<const M&>().min_input_gain())>>
    : std::true_type {};
/// The scalar of an Eigen type, or double.
template <class T, bool = is_eigen_v<T>>
struct ScalarOrDouble {
  using type = double;
};
template <class T>
struct ScalarOrDouble<T, true> {
  using type = typename T::Scalar;
};
/// dt of a sample: 0 (the first after start()) or finite and > 0.
inline bool sample_dt_ok(double dt) noexcept {
  return dt >= 0.0 && dt <= std::numeric_limits<double>::max();
}
}  // namespace detail

/// NDIC (7.31): relative-degree-2 dynamic inversion u = [ω̈ − k2(L_f h − ω̇) − k1(h − ω) −
/// L_f²h] / L_g1 L_f h, a pure law f(t, x, r) (wrap it with ndic_control() or dobc::law()).
template <class Model>
class Ndic {
 public:
  using State = typename Model::State;
  using Scalar = typename State::Scalar;  ///< the model's run-time scalar (file comment)
  using Triple = ReferenceTripleOf<Scalar>;
  static constexpr int nx = Model::nx;
  using Row = Eigen::Matrix<Scalar, 1, nx>;

  /// @param model      the nominal design model (file comment)
  /// @param k1         error-dynamics gain k1 > 0 (s² + k2 s + k1 Hurwitz)
  /// @param k2         error-dynamics gain k2 > 0
  /// @param gain_floor |L_g1 L_f h| below this is replaced by the floor at run time, > 0; the
  ///                   model's min_input_gain() (if it has one) must exceed it
  /// @throws dobc::invalid_argument naming "k1", "k2" (not finite or <= 0), "gain_floor"
  ///         (not finite or <= 0) or "model" (the input gain L_g1 L_f h of the inversion
  ///         falls below gain_floor in the model's envelope: the inversion is singular)
  Ndic(Model model, double k1, double k2, double gain_floor = 1e-3)
      : model_(std::move(model)),
        k1_(static_cast<Scalar>(k1)),
        k2_(static_cast<Scalar>(k2)),
        floor_(static_cast<Scalar>(gain_floor)) {
    validate::positive(k1, "k1");
    validate::positive(k2, "k2");
    validate::positive(gain_floor, "gain_floor");
    validate::positive(k1_, "k1");  // (in the scalar: finite and > 0 after the cast)
    validate::positive(k2_, "k2");
    validate::positive(floor_, "gain_floor");
    if constexpr (detail::has_min_input_gain<Model>::value)
      validate::require(model_.min_input_gain() > gain_floor, "model",
                        "the input gain L_g1 L_f h of the inversion (7.31) is (near) zero in "
                        "the model's envelope (below gain_floor): the inversion is singular");
  }
  /// The input gain L_g1 L_f h at x, limited away from zero by the floor (sign kept).
  /// @param x the state
  /// @return the gain used by the law; never throws
  Scalar input_gain(const State& x) const noexcept {
    using std::abs;
    const Scalar g = model_.lglfh(x);
    if (abs(g) >= floor_) return g;
    return g < Scalar(0) ? -floor_ : floor_;
  }
  /// The law (7.31).
  /// @param x the state
  /// @param r the reference triple [ω, ω̇, ω̈]
  /// @return u; never throws
  Scalar operator()(double, const State& x, const Triple& r) const noexcept {
    return (r(2) - k2_ * (model_.lfh(x) - r(1)) - k1_ * (model_.h(x) - r(0)) - model_.lf2h(x)) /
           input_gain(x);
  }
  /// ᾱ(x) of (7.45)-(7.48): α = ᾱ(x) x + γ.
  /// @param x the state
  /// @return ᾱ(x); never throws
  Row alpha_bar(const State& x) const noexcept {
    return Row(-(k1_ * model_.hbar(x) + k2_ * model_.lfh_bar(x) + model_.lf2h_bar(x)) /
               input_gain(x));
  }
  /// γ(ω, ω̇, ω̈) of (7.49).
  /// @param x the state (the input gain depends on it)
  /// @param r the reference triple
  /// @return γ; never throws
  Scalar gamma(const State& x, const Triple& r) const noexcept {
    return (k1_ * r(0) + k2_ * r(1) + r(2)) / input_gain(x);
  }
  /// @return the model; never throws
  const Model& model() const { return model_; }
  /// @return k1 (in the scalar); never throws
  Scalar k1() const { return k1_; }
  /// @return k2 (in the scalar); never throws
  Scalar k2() const { return k2_; }

 private:
  Model model_;
  Scalar k1_, k2_, floor_;
};

/// NDIC (7.31) as a controller of the concept (stateless; measurement x, reference the triple).
/// @param model the nominal design model
/// @param k1    gain k1 > 0
/// @param k2    gain k2 > 0
/// @return dobc::law over Ndic
/// @throws dobc::invalid_argument as Ndic's constructor
template <class Model>
auto ndic_control(Model model, double k1, double k2) {
  using S = typename Ndic<Model>::Scalar;
  return law<Eigen::Matrix<S, 1, 1>, typename Model::State, ReferenceTripleOf<S>>(
      Ndic<Model>(std::move(model), k1, k2));
}

/// NDIC+I (7.52): u = u_ndic − k0 η / L_g1 L_f h with η = ∫(y − ω) the controller's state
/// (nc = 1); error dynamics (7.53) e''' + k2 e'' + k1 e' + k0 e = 0 without disturbances.
template <class Model>
class NdicIntegral {
 public:
  static constexpr int nc = 1;
  using Scalar = typename Ndic<Model>::Scalar;  ///< the model's run-time scalar
  using Input = Eigen::Matrix<Scalar, 1, 1>;
  using Measurement = typename Model::State;
  using Reference = ReferenceTripleOf<Scalar>;
  using State = Eigen::Matrix<Scalar, 1, 1>;

  /// @param model the nominal design model
  /// @param k0    integral gain > 0 (the book's k0 = 20, l.2168)
  /// @param k1    gain k1 > 0
  /// @param k2    gain k2 > 0 (s³ + k2 s² + k1 s + k0 Hurwitz: k1 k2 > k0)
  /// @throws dobc::invalid_argument naming "k0" (not finite, <= 0, or k1 k2 <= k0: (7.53) not
  ///         Hurwitz), or what Ndic's constructor throws
  NdicIntegral(Model model, double k0, double k1, double k2)
      : ndic_(std::move(model), k1, k2), k0_(static_cast<Scalar>(k0)) {
    validate::positive(k0, "k0");
    validate::positive(k0_, "k0");
    validate::require(k1 * k2 > k0, "k0",
                      "k1 k2 must exceed k0 (s^3 + k2 s^2 + k1 s + k0 of (7.53) Hurwitz)");
  }
  // sampled form: trapezoidal integral of y − ω between samples
  /// Begins a run; the next update() does not integrate (η is kept). Never throws.
  void start(double, const Input&) {
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One sample: η += dt (e_prev + e)/2 (skipped on the first sample and when dt = 0), then
  /// the law. Rejected (η, e_prev and the command as before, the previous command returned,
  /// status() rejected_nonfinite): x, r or dt not finite (or dt < 0), η or u not finite.
  /// @param t  sample time
  /// @param dt time since the previous sample
  /// @param x  measured state
  /// @param r  reference triple
  /// @return the command; never throws, allocates nothing
  const Input& update(double t, double dt, const Measurement& x, const Reference& r,
                      const Input&) noexcept {
    if (!detail::sample_dt_ok(dt) || !validate::all_finite(x) || !validate::all_finite(r))
      return reject();
    const Scalar e = ndic_.model().h(x) - r(0);
    Scalar eta = eta_(0);
    if (!first_ && dt > 0.0) eta += static_cast<Scalar>(0.5 * dt) * (e_prev_ + e);
    const Scalar u = law(t, eta, x, r);
    if (!std::isfinite(e) || !std::isfinite(eta) || !std::isfinite(u)) return reject();
    eta_(0) = eta;
    first_ = false;
    e_prev_ = e;
    u_(0) = u;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: η, the previous error of the trapezoidal rule, the held command.
  struct Snapshot {
    Scalar eta, e_prev;  ///< η and the previous sample's error h(x) - ω
    bool first;          ///< no previous sample yet
    Input u;             ///< the held command
    StepStatus status;   ///< status()
  };
  /// @return the current run-time state; never throws
  Snapshot snapshot() const { return Snapshot{eta_(0), e_prev_, first_, u_, status_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{eta_(0), e_prev_, first_, u_, status_}; }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    eta_(0) = s.eta;
    e_prev_ = s.e_prev;
    first_ = s.first;
    u_ = s.u;
    status_ = s.status;
  }
  // continuous form
  /// @return η; never throws
  State state() const { return eta_; }
  /// Writes back η (continuous form). Never throws.
  /// @param c the state η
  void set_state(double, const State& c, const Measurement&) { eta_ = c; }
  /// @param t time
  /// @param c the state η
  /// @param x measured state
  /// @param r reference triple
  /// @return u = u_ndic − k0 η / L_g1 L_f h; never throws
  Input output(double t, const State& c, const Measurement& x, const Reference& r) const {
    return Input(law(t, c(0), x, r));
  }
  /// dη = h(x) − ω.
  /// @param x  measured state
  /// @param r  reference triple
  /// @param dc receives dη/dt; never throws
  template <class DC>
  void derivative(double, const State&, const Measurement& x, const Reference& r, const Input&,
                  DC& dc) const {
    dc(0) = ndic_.model().h(x) - r(0);
  }
  /// @return η; never throws
  Scalar integral() const { return eta_(0); }
  /// @return the inner NDIC law; never throws
  const Ndic<Model>& ndic() const { return ndic_; }
  /// @return k0 (in the scalar); never throws
  Scalar k0() const { return k0_; }

 private:
  Scalar law(double t, Scalar eta, const Measurement& x, const Reference& r) const noexcept {
    return ndic_(t, x, r) - k0_ * eta / ndic_.input_gain(x);
  }
  const Input& reject() noexcept {
    status_ = StepStatus::rejected_nonfinite;
    return u_;
  }
  Ndic<Model> ndic_;
  Scalar k0_;
  State eta_ = State::Zero();
  Input u_ = Input::Zero();
  Scalar e_prev_ = Scalar(0);
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

/// The NDOBRC law (7.50) as the κ of dobc::Ndobc (controllers/ndobc.hpp):
/// κ(t, x, r, d̂) = u_ndic(x, r) + β(x) d̂, β(x) of (7.19) from the model's f̄, h̄, g1, g2 and
/// the NDIC's ᾱ(x), on line.
template <class Model>
class NdobrcLaw {
 public:
  using State = typename Model::State;
  using Scalar = typename Ndic<Model>::Scalar;  ///< the model's run-time scalar
  using Triple = ReferenceTripleOf<Scalar>;
  static constexpr int nx = Model::nx, nd = Model::nd;
  using Beta = Eigen::Matrix<Scalar, 1, nd>;

  /// @param ndic the baseline NDIC (7.31)
  /// @param x_check states at which M(x) and h̄ M⁻¹ g1 must be regular (e.g. the initial state
  ///        and the trim of the envelope), Eigen columns of any scalar (cast to the model's);
  ///        may be empty
  /// @throws dobc::invalid_argument naming "x_check" (not finite), "alpha_bar" (M(x) = f̄ +
  ///         g1 ᾱ singular at a checked state) or "hbar" (h̄ M⁻¹ g1 singular there)
  template <class... X>
  explicit NdobrcLaw(Ndic<Model> ndic, const X&... x_check) : ndic_(std::move(ndic)) {
    (require_regular_at(State(x_check.template cast<Scalar>())), ...);
  }
  /// Throws unless (7.19) is well defined at x.
  /// @param x the state
  /// @throws dobc::invalid_argument naming "x_check", "alpha_bar" or "hbar" (constructor)
  void require_regular_at(const State& x) const {
    validate::finite(x, "x_check");
    const auto& m = ndic_.model();
    using Mx = Eigen::Matrix<Scalar, nx, nx>;
    const Mx M = m.fbar(x) + m.g1(x) * ndic_.alpha_bar(x);
    validate::require(detail::NdobrcLu<Scalar, nx>(M).rcond() > detail::ndobrc_rcond_floor<Scalar>(),
                      "alpha_bar",
                      "M(x) = fbar(x) + g1(x) alpha_bar(x) is singular: (7.19) undefined");
    Beta b;
    validate::require(ndobrc_gain(m.fbar(x), m.g1(x), m.g2(x), m.hbar(x),
                                        ndic_.alpha_bar(x), b),
                      "hbar", "hbar(x) M(x)^-1 g1(x) is singular: (7.19) undefined");
  }
  /// β(x) of (7.19).
  /// @param x  the state
  /// @param ok receives false if (7.19) is singular at x (β = 0 then)
  /// @return β(x); never throws
  Beta beta(const State& x, bool& ok) const noexcept {
    const auto& m = ndic_.model();
    Beta b;
    ok = ndobrc_gain(m.fbar(x), m.g1(x), m.g2(x), m.hbar(x), ndic_.alpha_bar(x), b);
    return b;
  }
  /// β(x) of (7.19) (zero where singular).
  /// @param x the state
  /// @return β(x); never throws
  Beta beta(const State& x) const noexcept {
    bool ok = true;
    return beta(x, ok);
  }
  /// κ(t, x, r, d̂) = u_ndic + β(x) d̂ (7.50).
  /// @param t     time
  /// @param x     the state
  /// @param r     reference triple
  /// @param d_hat the NDO's estimate
  /// @return u; never throws
  template <class D>
  Scalar operator()(double t, const State& x, const Triple& r, const D& d_hat) const noexcept {
    return ndic_(t, x, r) + (beta(x) * d_hat)(0);
  }
  /// @return the baseline NDIC; never throws
  const Ndic<Model>& ndic() const { return ndic_; }

 private:
  Ndic<Model> ndic_;
};

/// Second-order reference prefilter ω/ω_cmd = ωn² / (s² + 2ζωn s + ωn²) (Fig. 7.1), a
/// controller of the concept whose output ("Input") is the triple [ω, ω̇, ω̈] and whose
/// reference is ω_cmd: the outer controller of `dobc::cascade(prefilter, law)`. State [ω, ω̇].
/// Sampled form: one RK4 step over the sample interval with ω_cmd of the previous sample held
/// (ZOH), then the triple at the new sample; a non-finite ω_cmd or dt, or a state that would
/// not be finite, rejects the sample (state and triple as before, status()). Continuous form:
/// integrated with the loop.
/// @tparam Measurement_ the measurement type of the loop (the prefilter ignores it)
/// @tparam Scalar_      the run-time scalar (default: the measurement's; double for a
///                      measurement that is not an Eigen type)
template <class Measurement_, class Scalar_ = typename detail::ScalarOrDouble<Measurement_>::type>
class SecondOrderPrefilter {
 public:
  static constexpr int nc = 2;
  using Scalar = Scalar_;
  using Input = ReferenceTripleOf<Scalar>;
  using Measurement = Measurement_;
  using Reference = Scalar;
  using State = Eigen::Matrix<Scalar, 2, 1>;

  /// @param wn   natural frequency ωn [rad/s], > 0
  /// @param zeta damping ratio ζ, > 0
  /// @throws dobc::invalid_argument naming "wn" or "zeta" (not finite or <= 0)
  SecondOrderPrefilter(double wn, double zeta)
      : wn_(wn),
        zeta_(zeta),
        w2_(static_cast<Scalar>(wn * wn)),
        tzw_(static_cast<Scalar>(2.0 * zeta * wn)) {
    validate::positive(wn, "wn");
    validate::positive(zeta, "zeta");
    validate::finite(w2_, "wn");
    validate::finite(tzw_, "zeta");
  }
  /// Sets [ω, ω̇].
  /// @param w  ω
  /// @param wd ω̇
  /// @throws dobc::invalid_argument naming "w" or "wd" (not finite)
  void reset(double w = 0.0, double wd = 0.0) {
    validate::finite(w, "w");
    validate::finite(wd, "wd");
    validate::finite(static_cast<Scalar>(w), "w");
    validate::finite(static_cast<Scalar>(wd), "wd");
    c_ = State(static_cast<Scalar>(w), static_cast<Scalar>(wd));
  }
  /// Begins a run (the state is kept; the next update holds its ω_cmd for the first
  /// interval). Never throws.
  void start(double, const Input&) {
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One sample (class comment). Rejected (state, held ω_cmd and triple as before, the
  /// previous triple returned, status() rejected_nonfinite): ω_cmd or dt not finite (or
  /// dt < 0), or a state or triple that would not be finite.
  /// @param dt   time since the previous sample
  /// @param wcmd the command ω_cmd
  /// @return the triple [ω, ω̇, ω̈]; never throws, allocates nothing
  const Input& update(double, double dt, const Measurement&, const Reference& wcmd,
                      const Input&) noexcept {
    using std::isfinite;
    if (!isfinite(wcmd) || !detail::sample_dt_ok(dt)) return reject();
    const Scalar r_prev = first_ ? wcmd : r_prev_;
    State c = c_;
    if (!first_ && dt > 0.0) {
      // (the step sizes cast once; for double the expressions of the RK4 step as before)
      const Scalar h = static_cast<Scalar>(dt), h2 = static_cast<Scalar>(0.5 * dt),
                   h6 = static_cast<Scalar>(dt / 6.0), two = Scalar(2);
      const State k1 = f(c, r_prev), k2 = f(c + h2 * k1, r_prev), k3 = f(c + h2 * k2, r_prev),
                  k4 = f(c + h * k3, r_prev);
      c += h6 * (k1 + two * k2 + two * k3 + k4);
    }
    const Input out = triple(c, wcmd);
    if (!c.allFinite() || !out.allFinite()) return reject();
    c_ = c;
    first_ = false;
    r_prev_ = wcmd;
    out_ = out;
    status_ = StepStatus::ok;
    return out_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: [ω, ω̇], the held ω_cmd and triple.
  struct Snapshot {
    State c;            ///< [ω, ω̇]
    Scalar r_prev;      ///< ω_cmd of the previous sample
    bool first;         ///< no previous sample yet
    Input out;          ///< the held triple
    StepStatus status;  ///< status()
  };
  /// @return the current run-time state; never throws
  Snapshot snapshot() const { return Snapshot{c_, r_prev_, first_, out_, status_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{c_, r_prev_, first_, out_, status_}; }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    c_ = s.c;
    r_prev_ = s.r_prev;
    first_ = s.first;
    out_ = s.out;
    status_ = s.status;
  }
  /// @return [ω, ω̇]; never throws
  State state() const { return c_; }
  /// Writes back [ω, ω̇]. Never throws.
  /// @param c the state
  void set_state(double, const State& c, const Measurement&) { c_ = c; }
  /// @param c    the state
  /// @param wcmd the command
  /// @return the triple; never throws
  Input output(double, const State& c, const Measurement&, const Reference& wcmd) const {
    return triple(c, wcmd);
  }
  /// @param c    the state
  /// @param wcmd the command
  /// @param dc   receives [ω̇, ω̈]; never throws
  template <class DC>
  void derivative(double, const State& c, const Measurement&, const Reference& wcmd,
                  const Input&, DC& dc) const {
    dc = f(c, wcmd);
  }
  /// @return ωn; never throws
  double wn() const { return wn_; }
  /// @return ζ; never throws
  double zeta() const { return zeta_; }

 private:
  // ω̈ = ωn² (r − ω) − 2ζωn ω̇, with ωn² and 2ζωn computed in double (the same products
  // as before for double)
  State f(const State& c, Scalar r) const noexcept {
    return State(c(1), w2_ * (r - c(0)) - tzw_ * c(1));
  }
  Input triple(const State& c, Scalar r) const noexcept {
    const State d = f(c, r);
    return Input(c(0), c(1), d(1));
  }
  const Input& reject() noexcept {
    status_ = StepStatus::rejected_nonfinite;
    return out_;
  }
  double wn_, zeta_;
  Scalar w2_, tzw_;  // ωn², 2ζωn in the scalar
  State c_ = State::Zero();
  Scalar r_prev_ = Scalar(0);
  Input out_ = Input::Zero();
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

}  // namespace dobc
