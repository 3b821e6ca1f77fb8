#pragma once
/// @file
/// A dense, strictly convex quadratic program solved by a dual active-set method (Goldfarb and
/// Idnani, "A numerically stable dual method for solving strictly convex quadratic programs",
/// Math. Programming 27, 1983), the solver behind dobc's model predictive controllers
/// (Chapters 10, 11):
/// @f[ \min_x \tfrac12 x^T H x + g^T x \quad \text{s.t.} \quad C x \le d , @f]
/// H (n x n) symmetric positive definite, C (m x n). Bounds lb <= x <= ub, rate limits and the
/// output constraints of DMC are rows of C (`box_rows` builds the rows of a bound).
///
/// The method starts from the unconstrained minimum x = -H^-1 g (dual feasible, primal
/// infeasible) and adds the most violated constraint p at each iteration. For an active set W
/// (linearly independent rows, multipliers λ_W >= 0) the iterate is the minimiser subject to
/// C_W x = d_W. Raising λ_p by t moves
/// @f[ x(t) = x + t\,\delta x,\quad \delta x = -H^{-1}(c_p + C_W^T \delta\lambda),\quad
///     \delta\lambda = -S^{-1} C_W H^{-1} c_p,\quad S = C_W H^{-1} C_W^T , @f]
/// and λ_W(t) = λ_W + t δλ. The full step t₂ = v_p / (−c_p^T δx) makes constraint p active
/// (v_p = c_p^T x − d_p, its violation); the partial step t₁ = min λ_j / (−δλ_j) over δλ_j < 0
/// drops the blocking constraint j first. If neither exists (c_p^T δx = 0 and no multiplier
/// decreases) the problem is infeasible (Goldfarb-Idnani's infeasibility test). The
/// constant products H^-1 C^T and C H^-1 C^T are formed once at construction, so an iteration
/// costs one Cholesky factorisation of S (|W| <= n rows) and O(n m) work.
///
/// Certificate: an answer is reported `optimal` only after a check of the KKT conditions of the
/// final (x, λ) (the scaled residuals below; `optimality_tolerance` τ_o, `feasibility_tolerance`
/// τ_f):
///  - stationarity, H^-1-scaled (independent of H's condition number):
///    ‖x + H^-1 (g + Cᵀλ)‖∞ <= τ_o (‖x‖∞ + ‖H^-1 g‖∞ + Σ_i λ_i ‖H^-1 c_i‖∞);
///  - primal feasibility: c_iᵀx − d_i <= τ_f (1 + |d_i|) for every row;
///  - complementarity: every active row (λ_i > 0 allowed only there) holds with equality,
///    |c_iᵀx − d_i| <= τ_f (1 + |d_i|);
///  - dual feasibility: λ_i >= −τ_o max_j λ_j on the active rows (λ = 0 on the others).
/// When the check fails (the iterate lost its accuracy to cancellation: |H^-1 g| far beyond the
/// bounds) one step of iterative refinement on the active set corrects (x, λ) and the iteration
/// continues from the corrected point, at most twice per solve; an answer that still fails is
/// reported `inaccurate`, never `optimal`.
///
/// Warm start: solve() starts from the active set of the previous optimal solve (its multipliers
/// recomputed for the new g, d; negative ones dropped), which is what consecutive MPC problems
/// share. Real time: after construction solve() allocates nothing (fixed or Eigen::Dynamic
/// sizes; the work arrays are sized by the constructor), never throws, and stops after
/// max_iterations active-set changes with QpStatus::max_iterations. Non-finite or wrongly sized
/// data are rejected (QpStatus::rejected_nonfinite / rejected_size) and leave the previous
/// solution and active set untouched. (tests/test_qp.cpp: closed forms, brute-force
/// enumeration of active sets, Octave's `qp` on random problems.)
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {

/// How a QP solve ended.
///  - `optimal`: the KKT conditions were checked and hold to the tolerances (file comment:
///    stationarity, primal feasibility, complementarity, λ >= 0).
///  - `infeasible`: no x satisfies C x <= d (the dual is unbounded); solution() is the last
///    iterate, not feasible.
///  - `max_iterations`: the cap was reached; solution() is the last (dual feasible, primal
///    infeasible) iterate.
///  - `numerical_failure`: the active set's matrix S lost positive definiteness, or −H^-1 g
///    overflowed.
///  - `inaccurate`: the iteration ended, but its answer fails the KKT check even after
///    iterative refinement (rounding swamped it: |H^-1 g| far beyond the bounds); solution()
///    is that answer, not optimal and possibly not feasible.
///  - `rejected_nonfinite`, `rejected_size`: bad g or d; nothing was changed.
enum class QpStatus {
  optimal,
  infeasible,
  max_iterations,
  numerical_failure,
  rejected_nonfinite,
  rejected_size,
  inaccurate
};

/// @return a short name of the status ("optimal", "infeasible", ...); never throws
inline const char* to_string(QpStatus s) noexcept {
  switch (s) {
    case QpStatus::optimal: return "optimal";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::max_iterations: return "max_iterations";
    case QpStatus::numerical_failure: return "numerical_failure";
    case QpStatus::rejected_nonfinite: return "rejected_nonfinite";
    case QpStatus::rejected_size: return "rejected_size";
    case QpStatus::inaccurate: return "inaccurate";
  }
  return "unknown";
}

namespace detail {
/// A round-off threshold of the double solver for the scalar S: scaled by ε_S / ε_double when S
/// is coarser than double (float: 5.4e8 times), v itself for double (bit for bit) and finer.
/// @param v the threshold in double
/// @return the threshold in S
template <class S>
constexpr S qp_eps_scaled(double v) noexcept {
  constexpr double es = static_cast<double>(std::numeric_limits<S>::epsilon()),
                   ed = std::numeric_limits<double>::epsilon();
  return static_cast<S>(es > ed ? v * (es / ed) : v);
}
}  // namespace detail

/// Dense strictly convex QP min ½ xᵀHx + gᵀx s.t. Cx <= d (file comment). `N` variables and
/// `M` constraints, fixed or Eigen::Dynamic. H and C are fixed at construction; g and d are
/// given to each solve(). `Scalar` (default double) is the scalar of the iterations (x, λ, g,
/// d, the stored products H^-1, H^-1 C^T, C H^-1 C^T, the Cholesky factor of S): the design
/// (the checks of H and C, the factorisation of H, the products) is computed in double and
/// cast once; a float QP's default tolerances are 100 ε_f and 1000 ε_f, its round-off
/// thresholds the double ones times ε_f / ε_d (docs/mpc/qp.md, "The scalar").
template <int N = Eigen::Dynamic, int M = Eigen::Dynamic, class Scalar_ = double>
class DenseQp {
 public:
  static_assert(N == Eigen::Dynamic || N >= 1, "dobc::DenseQp<N, M>: N must be >= 1");
  static_assert(M == Eigen::Dynamic || M >= 1,
                "dobc::DenseQp<N, M>: M must be >= 1 (an unconstrained QP: M = Eigen::Dynamic "
                "with a 0 x n C)");
  static_assert(std::is_floating_point<Scalar_>::value,
                "dobc::DenseQp<N, M, Scalar>: Scalar must be a floating-point type");
  using Scalar = Scalar_;                                ///< the run-time scalar
  using Vector = Eigen::Matrix<Scalar, N, 1>;            ///< x, g
  using ConstraintVector = Eigen::Matrix<Scalar, M, 1>;  ///< d, the multipliers λ
  using Hessian = Eigen::Matrix<Scalar, N, N>;
  using ConstraintMatrix = Eigen::Matrix<Scalar, M, N>;
  /// whether Scalar is coarser than double (float): then the default tolerances below apply
  static constexpr bool coarse =
      std::numeric_limits<Scalar>::epsilon() > std::numeric_limits<double>::epsilon();
  /// the default τ_f: 1e-10 for double, 100 ε for a coarser scalar (float: 1.19e-5)
  static constexpr double default_feasibility_tolerance =
      coarse ? 100.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) : 1e-10;
  /// the default τ_o: 1e-9 for double, 1000 ε for a coarser scalar (float: 1.19e-4)
  static constexpr double default_optimality_tolerance =
      coarse ? 1000.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) : 1e-9;

  /// @param H symmetric positive definite Hessian, n x n (the design: taken in double)
  /// @param C constraint matrix, m x n (m = 0 allowed: an unconstrained QP)
  /// @param max_iterations cap on active-set changes per solve (>= 1; 0 picks 5 (n + m) + 10)
  /// @param feasibility_tolerance τ_f: a constraint counts as violated when
  ///        c_iᵀx − d_i > τ_f (1 + |d_i|), and an active one must hold with equality to the
  ///        same tolerance (> 0, finite; default_feasibility_tolerance: 1e-10 for double;
  ///        a coarser Scalar: >= 4 ε)
  /// @param optimality_tolerance τ_o: the relative tolerance of the stationarity and
  ///        dual-feasibility checks of an `optimal` answer (file comment; in (0, 1),
  ///        default_optimality_tolerance: 1e-9 for double; a coarser Scalar: >= 4 ε)
  /// @throws dobc::invalid_argument naming "H" (not square, not finite, not symmetric to
  ///         1e-10 relative, or not positive definite; a coarser Scalar: H^-1 overflows it),
  ///         "C" (wrong column count or not finite; a coarser Scalar: H^-1 C^T or C H^-1 C^T
  ///         overflows it), "max_iterations" (negative), "feasibility_tolerance" or
  ///         "optimality_tolerance"
  template <class DH, class DC>
  DenseQp(const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DC>& C, int max_iterations = 0,
          double feasibility_tolerance = default_feasibility_tolerance,
          double optimality_tolerance = default_optimality_tolerance) {
    validate::square(H, "H");
    validate::finite(H, "H");
    n_ = H.rows();
    validate::require(n_ >= 1, "H", "must have at least one row");
    validate::require(N == Eigen::Dynamic || n_ == N, "H", "must be N x N");
    validate::require(C.cols() == n_ || (C.rows() == 0), "C",
                      "must have as many columns as H (" + std::to_string(n_) + ")");
    validate::require(M == Eigen::Dynamic || C.rows() == M, "C", "must have M rows");
    validate::finite(C, "C");
    // the design in double (nothing is converted for a double QP)
    using DHessian = Eigen::Matrix<double, N, N>;
    using DConstraintMatrix = Eigen::Matrix<double, M, N>;
    const DHessian Hd = H.template cast<double>();
    const double hn = Hd.cwiseAbs().maxCoeff();
    validate::require((Hd - Hd.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * hn, "H",
                      "must be symmetric");
    validate::require(max_iterations >= 0, "max_iterations", "must be >= 0");
    validate::require(std::isfinite(feasibility_tolerance) && feasibility_tolerance > 0.0,
                      "feasibility_tolerance", "must be finite and > 0");
    validate::require(optimality_tolerance > 0.0 && optimality_tolerance < 1.0,
                      "optimality_tolerance", "must be in (0, 1)");
    constexpr double eps_s = static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    if constexpr (coarse) {
      validate::require(feasibility_tolerance >= 4.0 * eps_s, "feasibility_tolerance",
                        "must be >= 4 epsilon of the QP's scalar (the float arithmetic cannot "
                        "certify less)");
      validate::require(optimality_tolerance >= 4.0 * eps_s, "optimality_tolerance",
                        "must be >= 4 epsilon of the QP's scalar (the float arithmetic cannot "
                        "certify less)");
    }
    m_ = C.rows();
    DConstraintMatrix Cd;
    Cd.setZero(m_, n_);
    if (m_ > 0) Cd = C.template cast<double>();
    const Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(Hd)};
    validate::require(llt.info() == Eigen::Success, "H", "must be positive definite");
    // positive definite well beyond round-off: the smallest pivot of L against the largest
    const Eigen::VectorXd piv = Eigen::MatrixXd(llt.matrixL()).diagonal();
    validate::require(piv.minCoeff() > 1e-7 * piv.maxCoeff(), "H",
                      "must be positive definite (condition number above 1e14)");
    DHessian Hinvd = DHessian(llt.solve(Eigen::MatrixXd::Identity(n_, n_)));
    Hinvd = 0.5 * (Hinvd + Hinvd.transpose()).eval();
    Eigen::Matrix<double, N, M> HinvCtd;
    Eigen::Matrix<double, M, M> Gd;
    Eigen::Matrix<double, M, 1> normd;
    HinvCtd.setZero(n_, m_);
    Gd.setZero(m_, m_);
    normd.setZero(m_);
    if (m_ > 0) {
      HinvCtd.noalias() = Hinvd * Cd.transpose();
      Gd.noalias() = Cd * HinvCtd;
      for (Eigen::Index i = 0; i < m_; ++i) normd(i) = HinvCtd.col(i).cwiseAbs().maxCoeff();
    }
    // cast once (a copy for double)
    H_ = Hd.template cast<Scalar>();
    C_ = Cd.template cast<Scalar>();
    Hinv_ = Hinvd.template cast<Scalar>();
    HinvCt_ = HinvCtd.template cast<Scalar>();
    G_ = Gd.template cast<Scalar>();
    hinvct_norm_ = normd.template cast<Scalar>();
    if constexpr (coarse) {
      validate::require(validate::all_finite(H_) && validate::all_finite(Hinv_), "H",
                        "H or its inverse overflows the QP's scalar");
      validate::require(validate::all_finite(C_) && validate::all_finite(HinvCt_) &&
                            validate::all_finite(G_),
                        "C", "C, H^-1 C^T or C H^-1 C^T overflows the QP's scalar");
    }
    max_iter_ = max_iterations > 0 ? max_iterations : static_cast<int>(5 * (n_ + m_) + 10);
    tol_ = feasibility_tolerance;
    opt_tol_ = optimality_tolerance;
    tol_s_ = static_cast<Scalar>(tol_);
    opt_tol_s_ = static_cast<Scalar>(opt_tol_);
    x_ = Vector::Zero(n_);
    lambda_ = ConstraintVector::Zero(m_);
    active_ = Eigen::Matrix<int, N, 1>::Constant(n_, -1);
    in_set_ = Eigen::Matrix<int, M, 1>::Zero(m_);
    S_ = Hessian::Zero(n_, n_);
    rhs_ = Vector::Zero(n_);
    dlam_ = Vector::Zero(n_);
    lam_w_ = Vector::Zero(n_);
    dx_ = Vector::Zero(n_);
    hg_ = Vector::Zero(n_);
    res_s_ = Vector::Zero(n_);
    res_a_ = Vector::Zero(n_);
  }

  /// The run-time state of the solver (docs/design.md, "The run-time contract", item 3): the
  /// newest solution, multipliers, active set (the warm start), status and iteration count.
  struct Snapshot {
    Vector x, lam_w;
    ConstraintVector lambda;
    Eigen::Matrix<int, N, 1> active;
    Eigen::Index q = 0;
    int iterations = 0;
    QpStatus last = QpStatus::optimal;
  };
  /// @return a snapshot of the current run-time state (sized for this solver; may allocate)
  Snapshot snapshot() const {
    Snapshot s;
    save(s);
    return s;
  }
  /// @param s overwritten with the current run-time state (no allocation into a snapshot of
  ///          this solver); never throws
  void save(Snapshot& s) const noexcept {
    s.x = x_;
    s.lam_w = lam_w_;
    s.lambda = lambda_;
    s.active = active_;
    s.q = q_;
    s.iterations = iterations_;
    s.last = last_;
  }
  /// @param s a snapshot of this solver (from snapshot() / save()); the solution, multipliers,
  ///          active set, status and iteration count become those saved; never throws
  void restore(const Snapshot& s) noexcept {
    x_ = s.x;
    lam_w_ = s.lam_w;
    lambda_ = s.lambda;
    active_ = s.active;
    q_ = s.q;
    iterations_ = s.iterations;
    last_ = s.last;
  }

  /// Solves for the linear term g and the bounds d, warm-started from the previous optimal
  /// active set (file comment).
  /// @param g linear cost, n entries
  /// @param d constraint bounds, m entries
  /// @return how it ended; never throws, allocates nothing. On rejected_* nothing changes.
  template <class DG, class DD>
  QpStatus solve(const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DD>& d) noexcept {
    if (g.size() != n_ || d.size() != m_) return QpStatus::rejected_size;
    if (!validate::all_finite(g) || !validate::all_finite(d)) return QpStatus::rejected_nonfinite;
    iterations_ = 0;
    if (!(warm_ && last_ == QpStatus::optimal)) q_ = 0;
    // warm start: multipliers of the kept set for the new data, λ_W = -S^-1 (C_W H^-1 g + d_W);
    // drop the most negative one until all are >= 0
    for (;;) {
      if (q_ == 0) break;
      for (Eigen::Index a = 0; a < q_; ++a) {
        const int j = active_(a);
        rhs_(a) = -(HinvCt_.col(j).dot(g) + d(j));
      }
      if (!factor_and_solve(rhs_, lam_w_)) {
        q_ = 0;
        break;
      }
      Eigen::Index worst = -1;
      Scalar most = 0;
      for (Eigen::Index a = 0; a < q_; ++a)
        if (lam_w_(a) < most) most = lam_w_(a), worst = a;
      if (worst < 0) break;
      remove_at(worst, lam_w_);
    }
    in_set_.setZero();
    lambda_.setZero();
    for (Eigen::Index a = 0; a < q_; ++a) {
      in_set_(active_(a)) = 1;
      lambda_(active_(a)) = lam_w_(a);
    }
    // x = -H^-1 (g + C_W^T λ_W)
    x_.noalias() = -Hinv_ * g;
    for (Eigen::Index a = 0; a < q_; ++a) x_ -= lam_w_(a) * HinvCt_.col(active_(a));
    if (!validate::all_finite(x_)) return finish(QpStatus::numerical_failure);  // overflow

    int refinements = 0;
    for (;;) {
      // the most violated constraint (relative to 1 + |d_i|)
      Eigen::Index p = -1;
      Scalar worst = 0, vp = 0;
      for (Eigen::Index i = 0; i < m_; ++i) {
        if (in_set_(i)) continue;
        const Scalar v = C_.row(i).dot(x_) - d(i);
        const Scalar scaled = v / (Scalar(1) + std::abs(d(i)));
        if (scaled > tol_s_ && scaled > worst) worst = scaled, p = i, vp = v;
      }
      if (p < 0) {  // no violated row: certify the KKT point (file comment), else refine it
        if (certified(g, d)) return finish(QpStatus::optimal);
        if (refinements >= 2 || !refine()) return finish(QpStatus::inaccurate);
        ++refinements;
        continue;  // the corrected x may violate an inactive row: the iteration resumes
      }
      Scalar lam_p = 0;
      for (;;) {  // raise λ_p until p is active (full step) or a multiplier hits 0 (drop)
        if (iterations_ >= max_iter_) return finish(QpStatus::max_iterations);
        ++iterations_;
        for (Eigen::Index a = 0; a < q_; ++a) rhs_(a) = G_(active_(a), p);
        if (!factor_and_solve(rhs_, dlam_)) return finish(QpStatus::numerical_failure);
        for (Eigen::Index a = 0; a < q_; ++a) dlam_(a) = -dlam_(a);
        dx_ = -HinvCt_.col(p);
        Scalar slope = -G_(p, p);
        for (Eigen::Index a = 0; a < q_; ++a) {
          dx_ -= dlam_(a) * HinvCt_.col(active_(a));
          slope -= G_(p, active_(a)) * dlam_(a);
        }
        const Scalar inf = std::numeric_limits<Scalar>::infinity();
        // c_p in the span of the active rows: slope ~ 0 (round-off of G(p, p)); with n active
        // rows it always is (a slope left by round-off must not add an (n+1)-th row)
        const Scalar t2 = q_ < n_ && slope < -slope_tol_ * G_(p, p) ? vp / -slope : inf;
        Scalar t1 = inf;
        Eigen::Index block = -1;
        for (Eigen::Index a = 0; a < q_; ++a)
          if (dlam_(a) < 0.0) {
            const Scalar ta = lam_w_(a) / -dlam_(a);
            if (ta < t1) t1 = ta, block = a;
          }
        if (t1 == inf && t2 == inf) return finish(QpStatus::infeasible);
        const Scalar t = t2 <= t1 ? t2 : t1;
        if (t2 < inf) {
          x_ += t * dx_;
          vp += t * slope;
        }
        for (Eigen::Index a = 0; a < q_; ++a) lam_w_(a) += t * dlam_(a);
        lam_p += t;
        if (t2 <= t1) {  // full step: p joins the active set
          active_(q_) = static_cast<int>(p);
          lam_w_(q_) = lam_p;
          ++q_;
          in_set_(p) = 1;
          break;
        }
        // partial step: the blocking constraint leaves (its multiplier is 0)
        in_set_(active_(block)) = 0;
        remove_at(block, lam_w_);
      }
    }
  }

  /// Forgets the active set: the next solve() starts from the unconstrained minimum.
  void reset_active_set() noexcept { q_ = 0; }
  /// Warm start on (default) or off.
  /// @param on start each solve from the previous optimal active set
  void set_warm_start(bool on) noexcept { warm_ = on; }

  /// @return x of the newest solve (the last iterate if it was not optimal); never throws
  const Vector& solution() const noexcept { return x_; }
  /// @return the multipliers λ (m entries, zero for inactive constraints); never throws
  const ConstraintVector& multipliers() const noexcept { return lambda_; }
  /// @return the number of active constraints; never throws
  Eigen::Index active_count() const noexcept { return q_; }
  /// @param a index in [0, active_count())
  /// @return the constraint index of the a-th active constraint; never throws
  int active(Eigen::Index a) const noexcept { return active_(a); }
  /// @return active-set changes of the newest solve; never throws
  int iterations() const noexcept { return iterations_; }
  /// @return the status of the newest solve (optimal before the first); never throws
  QpStatus status() const noexcept { return last_; }
  /// @return τ_f, the feasibility tolerance; never throws
  double feasibility_tolerance() const noexcept { return tol_; }
  /// @return τ_o, the optimality tolerance; never throws
  double optimality_tolerance() const noexcept { return opt_tol_; }
  /// @return n, the number of variables; never throws
  Eigen::Index variables() const noexcept { return n_; }
  /// @return m, the number of constraints; never throws
  Eigen::Index constraints() const noexcept { return m_; }
  /// @return H; never throws
  const Hessian& hessian() const noexcept { return H_; }
  /// @return C; never throws
  const ConstraintMatrix& constraint_matrix() const noexcept { return C_; }

 private:
  QpStatus finish(QpStatus s) noexcept {
    lambda_.setZero();
    for (Eigen::Index a = 0; a < q_; ++a) lambda_(active_(a)) = lam_w_(a);
    if (s != QpStatus::optimal) q_ = 0;  // do not warm-start from a failed solve
    last_ = s;
    return s;
  }
  // The KKT check of the iterate (file comment). Leaves res_s_ = x + H^-1 (g + C_W^T λ_W) and
  // res_a_ = C_W x - d_W for refine(). Inactive rows were checked by the caller's scan of the
  // same x. O(n^2 + n q).
  template <class DG, class DD>
  bool certified(const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DD>& d) noexcept {
    hg_.noalias() = Hinv_ * g;
    Scalar scale = x_.cwiseAbs().maxCoeff() + hg_.cwiseAbs().maxCoeff(), lam_max = 0;
    res_s_ = x_ + hg_;
    for (Eigen::Index a = 0; a < q_; ++a) {
      const int j = active_(a);
      res_s_ += lam_w_(a) * HinvCt_.col(j);
      scale += std::abs(lam_w_(a)) * hinvct_norm_(j);
      lam_max = std::max(lam_max, lam_w_(a));
    }
    bool ok = validate::all_finite(res_s_) && res_s_.cwiseAbs().maxCoeff() <= opt_tol_s_ * scale;
    for (Eigen::Index a = 0; a < q_; ++a) {
      const int j = active_(a);
      res_a_(a) = C_.row(j).dot(x_) - d(j);
      ok = ok && std::abs(res_a_(a)) <= tol_s_ * (Scalar(1) + std::abs(d(j))) &&
           lam_w_(a) >= -opt_tol_s_ * lam_max;
    }
    return ok;
  }
  // One step of iterative refinement of the KKT system on the active set W, from the residuals
  // of certified(): δλ = S^-1 (r_W - C_W s), δx = -s - H^-1 C_W^T δλ (s = res_s_, r_W =
  // res_a_). False if S is not positive definite, the result is not finite or a multiplier
  // becomes negative beyond the tolerance (tiny negative ones are set to 0).
  bool refine() noexcept {
    for (Eigen::Index a = 0; a < q_; ++a)
      rhs_(a) = res_a_(a) - C_.row(active_(a)).dot(res_s_);
    if (!factor_and_solve(rhs_, dlam_)) return false;
    x_ -= res_s_;
    Scalar lam_max = 0;
    for (Eigen::Index a = 0; a < q_; ++a) {
      x_ -= dlam_(a) * HinvCt_.col(active_(a));
      lam_w_(a) += dlam_(a);
      lam_max = std::max(lam_max, lam_w_(a));
    }
    if (!validate::all_finite(x_) || !validate::all_finite(lam_w_.head(q_))) return false;
    for (Eigen::Index a = 0; a < q_; ++a) {
      if (lam_w_(a) < -opt_tol_s_ * lam_max) return false;
      if (lam_w_(a) < Scalar(0)) lam_w_(a) = Scalar(0);
    }
    return true;
  }
  // removes the a-th active constraint (and its entry of lam)
  void remove_at(Eigen::Index a, Vector& lam) noexcept {
    for (Eigen::Index b = a; b + 1 < q_; ++b) {
      active_(b) = active_(b + 1);
      lam(b) = lam(b + 1);
    }
    --q_;
  }
  // S = G[W, W] (q x q), Cholesky in place (lower), out = S^-1 rhs; false if not positive
  // definite beyond round-off
  bool factor_and_solve(const Vector& rhs, Vector& out) noexcept {
    const Eigen::Index q = q_;
    if (q == 0) return true;
    for (Eigen::Index i = 0; i < q; ++i)
      for (Eigen::Index j = 0; j <= i; ++j) S_(i, j) = G_(active_(i), active_(j));
    Scalar dmax = 0;
    for (Eigen::Index i = 0; i < q; ++i) dmax = std::max(dmax, S_(i, i));
    for (Eigen::Index j = 0; j < q; ++j) {
      Scalar s = S_(j, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= S_(j, k) * S_(j, k);
      if (!(s > chol_tol_ * dmax)) return false;
      const Scalar l = std::sqrt(s);
      S_(j, j) = l;
      for (Eigen::Index i = j + 1; i < q; ++i) {
        Scalar v = S_(i, j);
        for (Eigen::Index k = 0; k < j; ++k) v -= S_(i, k) * S_(j, k);
        S_(i, j) = v / l;
      }
    }
    for (Eigen::Index i = 0; i < q; ++i) {  // L y = rhs
      Scalar v = rhs(i);
      for (Eigen::Index k = 0; k < i; ++k) v -= S_(i, k) * out(k);
      out(i) = v / S_(i, i);
    }
    for (Eigen::Index i = q - 1; i >= 0; --i) {  // L^T out = y
      Scalar v = out(i);
      for (Eigen::Index k = i + 1; k < q; ++k) v -= S_(k, i) * out(k);
      out(i) = v / S_(i, i);
    }
    return true;
  }

  Eigen::Index n_ = 0, m_ = 0, q_ = 0;
  Hessian H_, Hinv_, S_;
  ConstraintMatrix C_;
  Eigen::Matrix<Scalar, N, M> HinvCt_;
  Eigen::Matrix<Scalar, M, M> G_;
  Vector x_, rhs_, dlam_, lam_w_, dx_, hg_, res_s_, res_a_;
  ConstraintVector lambda_, hinvct_norm_;
  Eigen::Matrix<int, N, 1> active_;
  Eigen::Matrix<int, M, 1> in_set_;
  int max_iter_ = 0, iterations_ = 0;
  double tol_ = 1e-10, opt_tol_ = 1e-9;
  Scalar tol_s_ = Scalar(1e-10), opt_tol_s_ = Scalar(1e-9);  // (in the scalar: the comparisons)
  // round-off thresholds: c_p in the span of the active rows, S not positive definite
  static constexpr Scalar slope_tol_ = detail::qp_eps_scaled<Scalar>(1e-12),
                          chol_tol_ = detail::qp_eps_scaled<Scalar>(1e-14);
  bool warm_ = true;
  QpStatus last_ = QpStatus::optimal;
};

/// The rows of a bound lb <= x <= ub as C x <= d: C = [I; -I], d = [ub; -lb].
/// @param n the number of variables (>= 1)
/// @return C (2n x n)
/// @throws dobc::invalid_argument naming "n" (n < 1 or 2n not representable); std::bad_alloc
template <int = 0>
Eigen::MatrixXd box_rows(Eigen::Index n) {
  validate::require(n >= 1 && n <= std::numeric_limits<Eigen::Index>::max() / 4, "n",
                    "the number of variables must be >= 1, got " + std::to_string(n));
  Eigen::MatrixXd C(2 * n, n);
  C << Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
  return C;
}

}  // namespace dobc
