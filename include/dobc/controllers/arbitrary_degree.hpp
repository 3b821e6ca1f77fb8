#pragma once
/// @file
/// Chapter 8: NDOBC for systems with arbitrary disturbance relative degrees, and its two
/// baselines, for the square input-affine system (8.34)
/// @f[ \dot x = f(x) + g(x) u + p(x) d,\qquad y = h(x),\qquad u, y \in R^m,\ d \in R^q . @f]
///
/// **Relative degrees** (Definition 8.2): the input relative degree σ_i of output i is the
/// smallest k + 1 with the row @f$ L_g L_f^k h_i(x_0) \ne 0 @f$ (and the rows below vanish near
/// x0); the disturbance relative degree ν_i the smallest k + 1 with
/// @f$ L_p L_f^k h_i(x_0) \ne 0 @f$. Both are computed here from f, g, p, h by nested AutoDiff
/// (dobc::lie::lie_derivatives, the Taylor mode of core/lie.hpp, with one level of AutoDiff for
/// the Jacobians), never typed in.
///
/// **The law** (8.39)/(8.51), with the decoupling matrix (8.35)
/// @f$ A_{ij}(x) = L_{g_j} L_f^{\sigma_i - 1} h_i @f$ and
/// @f[ u = A^{-1}(x)\left[-b(x) + v + \Gamma(x)\hat d\right],\quad b_i = L_f^{\sigma_i} h_i,\quad
///     v_i = -c_0^i (h_i - r_i) - \sum_{k=1}^{\sigma_i - 1} c_k^i L_f^k h_i , @f]
/// @f[ \gamma_{ij}(x) = -\sum_{k=0}^{\sigma_i - 2} c_{k+1}^i L_{p_j} L_f^k h_i
///     - L_{p_j} L_f^{\sigma_i - 1} h_i \qquad (8.39) @f]
/// where @f$ p_0^i(s) = c_0^i + c_1^i s + \dots + c_{\sigma_i-1}^i s^{\sigma_i-1} + s^{\sigma_i} @f$
/// (8.40) must be Hurwitz. The book regulates to the equilibrium (h_i in v_i); with a constant
/// set-point r the same law with h_i - r_i removes the disturbance from the output in steady
/// state, y_s = r ((8.49)-(8.50): C^i (A^i)^{-1} D^i(x) = 0). For m = 1 this is the SISO law
/// (8.19)-(8.21): u = α(x) + β(x) v + γ(x) d̂ with γ = Γ/A (8.20). With p = g (matched,
/// Remarks 8.3, 8.4, 8.7) Γ(x) = -A(x), so γ = -1 and u = A^{-1}(-b + v) - d̂.
///
/// Family members (all take the design by value):
/// - `make_arbitrary_degree_ndobc(observer, design)`: the NDOBC (8.51), a dobc::Ndobc over any
///   disturbance observer of d (the NDO (8.36) is dobc::NonlinearDo with the design function
///   λ(x), observers/ndo.hpp), u = κ(t, x, r, d̂).
/// - `make_feedback_linearisation(design)`: the baseline (8.65), u = A^{-1}(-b + v), a
///   stateless dobc::Law.
/// - `DecouplingIntegralControl`: integral control (8.66), the baseline plus
///   u_int = -c_i ∫(y - r) dt per channel, placed inside A^{-1}(x) so that each channel's
///   integral acts on its own output whatever the sign of A (controller state η ∈ R^m).
///
/// All are fixed-size and allocation-free at run time; outside the region where A(x) is
/// invertible (A(x) finite but singular) the design's laws return u = 0 (never a NaN, never a
/// throw), and the `StepStatus&` overloads say so (rejected_singular): the controllers built
/// on them reject such a sample instead of sending u = 0 with status ok (the NDOBC through
/// ArbitraryDegreeKappa: status rejected_singular, the command held and the observer's step
/// undone; DecouplingIntegralControl: rejected_singular, η as before; the feedback-
/// linearisation Law: NaN, which the loop rejects).
///
/// Run-time contract (docs/design.md): where the terms themselves are not finite (x = DBL_MAX:
/// L_f^k h overflows) no command exists, and the controllers reject the sample instead of
/// sending u = 0 with status ok: the NDOBC (dobc::Ndobc over ArbitraryDegreeKappa, whose κ is
/// then NaN) and DecouplingIntegralControl (η and the held command as before, status()
/// rejected_nonfinite, Snapshot / save / restore); the feedback-linearisation Law returns NaN,
/// which the loop rejects. The `bool& finite` overloads of ndobc() / baseline() /
/// baseline_plus() report it.
///
/// The callables f, g, p, h must be generic in the scalar type (see core/lie.hpp): f(x) ->
/// Nx column, g(x) -> Nx x m, p(x) -> Nx x q, h(x) -> m column.
///
/// The run-time scalar (docs/precision.md): the last template parameter of
/// ArbitraryDegreeDesign (default double; `make_arbitrary_degree_design<Nx, M, Nd, MaxDegree,
/// float>(...)`), explicit, not deduced from the generic callables. The design runs in double
/// (the relative degrees, the Hurwitz checks of c and A(x0) at x0, on double states and
/// double AutoDiff); the per-sample law (the Taylor-mode Lie derivatives over one level of
/// AutoDiff, A(x), b, v, Γ and the solve) runs in the scalar, with the gains c cast once.
/// State, Input, Output, Disturbance are columns of the scalar; x0, c and the integral gains
/// c_i are given in double. The NDOBC (an Ndobc) takes the scalar of its observer, which must
/// be the design's; DecouplingIntegralControl the design's.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/core/lie.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

/// The design of Chapter 8 for ẋ = f + g u + p d, y = h (file comment): relative degrees,
/// decoupling matrix, compensation gain and the laws (8.39)/(8.51), (8.65).
/// @tparam Nx        states
/// @tparam M         inputs = outputs (square system)
/// @tparam Nd        disturbances (columns of p)
/// @tparam MaxDegree the largest relative degree searched (the cap: each order is one level of
///                   nested AutoDiff evaluated at every sample, so keep it at the largest σ_i)
/// @tparam Scalar    the run-time scalar of the laws (file comment; the design is double)
template <int Nx, int M, int Nd, int MaxDegree, class F, class G, class P, class H,
          class Scalar_ = double>
class ArbitraryDegreeDesign {
  static_assert(Nx > 0 && M > 0 && Nd > 0, "dobc::ArbitraryDegreeDesign: fixed positive sizes");
  static_assert(MaxDegree >= 1 && MaxDegree <= Nx,
                "dobc::ArbitraryDegreeDesign: 1 <= MaxDegree <= Nx");

 public:
  static constexpr int nx = Nx, m = M, nd = Nd, max_degree = MaxDegree;
  using Scalar = Scalar_;  ///< the run-time scalar (file comment)
  using State = Eigen::Matrix<Scalar, Nx, 1>;
  using Input = Eigen::Matrix<Scalar, M, 1>;
  using Output = Eigen::Matrix<Scalar, M, 1>;
  using Disturbance = Eigen::Matrix<Scalar, Nd, 1>;
  using Square = Eigen::Matrix<Scalar, M, M>;
  using Compensation = Eigen::Matrix<Scalar, M, Nd>;
  using Gains = std::vector<std::vector<double>>;
  /// The design point's type (double whatever the scalar).
  using DesignState = Eigen::Matrix<double, Nx, 1>;

  /// Everything the laws need at one state (8.35), (8.39), (8.45).
  template <class T>
  struct TermsOf {
    Eigen::Matrix<T, M, M> A;       ///< decoupling matrix (8.35), A_ij = L_{g_j} L_f^{σ_i-1} h_i
    Eigen::Matrix<T, M, 1> b;       ///< b_i = L_f^{σ_i} h_i
    Eigen::Matrix<T, M, 1> v;       ///< v_i = -c_0^i (h_i - r_i) - Σ_{k>=1} c_k^i L_f^k h_i
    Eigen::Matrix<T, M, Nd> Gamma;  ///< compensation gain Γ(x) (8.39)
    Eigen::Matrix<T, M, Nd> D;      ///< D(x), D_ij = L_{p_j} L_f^{σ_i-1} h_i (8.45)
    Eigen::Matrix<T, M, 1> y;       ///< h(x)
  };
  /// The terms in the run-time scalar.
  using Terms = TermsOf<Scalar>;

  /// Computes the relative degrees at x0 and checks the design.
  /// @param f   drift f(x) (generic callable)
  /// @param g   input matrix g(x), Nx x M
  /// @param p   disturbance matrix p(x), Nx x Nd
  /// @param h   output map h(x), M column
  /// @param x0  the equilibrium / design point at which the relative degrees are defined
  /// @param c   per output i, the σ_i coefficients c_0^i .. c_{σ_i-1}^i of p_0^i(s) (8.40)
  /// @param tol a Lie derivative row with max |entry| <= tol counts as zero
  /// @throws dobc::invalid_argument naming "x0" or "tol" (not finite / not > 0), "h" (an output
  ///         has no input relative degree <= MaxDegree, or it is not defined at x0: the row
  ///         L_g L_f^k h_i vanishes at x0 but not near it), "A(x0)" (decoupling matrix (8.35)
  ///         singular at x0) or "c" (wrong count, not finite, p_0^i(s) not Hurwitz)
  ArbitraryDegreeDesign(F f, G g, P p, H h, const DesignState& x0, const Gains& c,
                        double tol = 1e-9)
      : f_(std::move(f)), g_(std::move(g)), p_(std::move(p)), h_(std::move(h)) {
    validate::finite(x0, "x0");
    validate::positive(tol, "tol");
    // relative degrees at x0, with the lower rows checked to vanish near x0 as well
    const DerivativesOf<double> d0 = derivatives(x0);
    std::array<DerivativesOf<double>, 3> probes;
    for (int j = 0; j < 3; ++j) {
      DesignState xp = x0;
      for (int i = 0; i < Nx; ++i) xp(i) += 0.1 * std::sin(1.3 * (i + 1) * (j + 1) + 0.4 * j);
      probes[j] = derivatives(xp);
    }
    const Eigen::Matrix<double, Nx, M> g0 = g_(x0);
    const Eigen::Matrix<double, Nx, Nd> p0 = p_(x0);
    for (int i = 0; i < M; ++i) {
      sigma_[i] = 0;
      nu_[i] = 0;
      for (int k = 0; k < MaxDegree && sigma_[i] == 0; ++k)
        if ((d0.J[k].row(i) * g0).cwiseAbs().maxCoeff() > tol) sigma_[i] = k + 1;
      for (int k = 0; k < MaxDegree && nu_[i] == 0; ++k)
        if ((d0.J[k].row(i) * p0).cwiseAbs().maxCoeff() > tol) nu_[i] = k + 1;
      if (sigma_[i] == 0)
        validate::fail("h", "output " + std::to_string(i + 1) +
                                " has no input relative degree <= MaxDegree = " +
                                std::to_string(MaxDegree) + " (L_g L_f^k h_" +
                                std::to_string(i + 1) + " = 0 at x0 for every k < " +
                                std::to_string(MaxDegree) + ")");
      for (int j = 0; j < 3; ++j) {
        const Eigen::Matrix<double, Nx, M> gj = g_(probes[j].x);
        for (int k = 0; k + 1 < sigma_[i]; ++k)
          if ((probes[j].J[k].row(i) * gj).cwiseAbs().maxCoeff() > tol)
            validate::fail("h", "output " + std::to_string(i + 1) +
                                    ": the input relative degree is not defined at x0 (L_g L_f^" +
                                    std::to_string(k) + " h vanishes at x0 but not near it)");
      }
    }
    // gains (8.40)
    validate::require(static_cast<int>(c.size()) == M, "c",
                      "needs one coefficient list per output (" + std::to_string(M) + "), got " +
                          std::to_string(c.size()));
    c_.setZero();
    for (int i = 0; i < M; ++i) {
      validate::require(static_cast<int>(c[i].size()) == sigma_[i], "c",
                        "output " + std::to_string(i + 1) + " has relative degree sigma = " +
                            std::to_string(sigma_[i]) + ": needs " + std::to_string(sigma_[i]) +
                            " coefficients c_0..c_{sigma-1}, got " + std::to_string(c[i].size()));
      Eigen::VectorXd poly(sigma_[i] + 1);  // highest power first: s^σ + c_{σ-1} s^{σ-1} + ...
      poly(0) = 1.0;
      for (int k = 0; k < sigma_[i]; ++k) {
        validate::finite(c[i][k], "c");
        c_(i, k) = c[i][k];
        poly(sigma_[i] - k) = c[i][k];
      }
      validate::require(is_hurwitz_polynomial(poly), "c",
                        "p_0(s) (8.40) of output " + std::to_string(i + 1) + " is not Hurwitz");
    }
    if constexpr (std::is_same_v<Scalar, double>) {
      cs_ = c_;
    } else {
      cs_ = c_.template cast<Scalar>();
      validate::finite(cs_, "c");  // a gain beyond the scalar's range
    }
    // decoupling matrix (8.35) at x0
    const Eigen::Matrix<double, M, 1> r0 = Eigen::Matrix<double, M, 1>::Zero();
    const Eigen::Matrix<double, M, M> A0 = assemble(d0, x0, r0, c_).A;
    Eigen::FullPivLU<Eigen::Matrix<double, M, M>> lu(A0);
    lu.setThreshold(1e-10);
    validate::require(lu.isInvertible(), "A(x0)",
                      "the decoupling matrix (8.35) is singular at x0 (rank " +
                          std::to_string(lu.rank()) + " of " + std::to_string(M) + ")");
  }

  /// @return the input relative degrees σ_i (Definition 8.2); never throws
  const std::array<int, M>& input_relative_degrees() const { return sigma_; }
  /// @return the disturbance relative degrees ν_i (0: d does not reach output i within
  ///         MaxDegree derivatives); never throws
  const std::array<int, M>& disturbance_relative_degrees() const { return nu_; }
  /// @return c_k^i in row i, column k (zero beyond σ_i); never throws
  const Eigen::Matrix<double, M, MaxDegree>& gains() const { return c_; }

  /// A(x), b(x), v(x, r), Γ(x), D(x), h(x) at one state.
  /// @param x the state
  /// @param r the set-point (constant; 0 gives the book's regulation form)
  /// @return the terms; never throws, allocates nothing
  Terms terms(const State& x, const Output& r) const noexcept {
    return assemble(derivatives(x), x, r, cs_);
  }
  /// @param x the state
  /// @return the decoupling matrix A(x) (8.35); never throws
  Square decoupling_matrix(const State& x) const noexcept { return terms(x, Output::Zero()).A; }
  /// @param x the state
  /// @return the compensation gain Γ(x) (8.39); never throws
  Compensation compensation_gain(const State& x) const noexcept {
    return terms(x, Output::Zero()).Gamma;
  }
  /// The gain of d̂ in u: A^{-1}(x) Γ(x); for m = 1 this is γ(x) of (8.20) (-1 when p = g).
  /// @param x the state
  /// @return A^{-1} Γ; never throws
  Compensation input_compensation_gain(const State& x) const noexcept {
    const Terms t = terms(x, Output::Zero());
    return solve(t.A, t.Gamma);
  }
  /// @param x the state
  /// @return h(x); never throws beyond what h throws
  Output output(const State& x) const { return Output(h_(x)); }

  /// The NDOBC law (8.51): u = A^{-1}(x)[-b(x) + v + Γ(x) d̂] (d̂ = d: (8.39)).
  /// @param x     the state
  /// @param r     the set-point
  /// @param d_hat the disturbance estimate
  /// @return u (0 where A(x) is singular); never throws, allocates nothing
  Input ndobc(const State& x, const Output& r, const Disturbance& d_hat) const noexcept {
    bool finite = true;
    return ndobc(x, r, d_hat, finite);
  }
  /// The NDOBC law (8.51), and whether it exists.
  /// @param x      the state
  /// @param r      the set-point
  /// @param d_hat  the disturbance estimate
  /// @param finite receives false when A(x) or the right-hand side is not finite (or the
  ///               solution overflows): u = 0 is then no command; true otherwise (also for a
  ///               finite singular A(x), u = 0)
  /// @return u (0 where A(x) is singular or the terms are not finite); never throws
  Input ndobc(const State& x, const Output& r, const Disturbance& d_hat,
              bool& finite) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v + t.Gamma * d_hat), finite);
  }
  /// The feedback-linearisation baseline (8.65): u = A^{-1}(x)[-b(x) + v].
  /// @param x the state
  /// @param r the set-point
  /// @return u (0 where A(x) is singular); never throws, allocates nothing
  Input baseline(const State& x, const Output& r) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v));
  }
  /// The baseline with an extra term w inside: u = A^{-1}(x)[-b(x) + v + w].
  /// @param x the state
  /// @param r the set-point
  /// @param w the extra term (integral action of (8.66))
  /// @return u (0 where A(x) is singular); never throws
  Input baseline_plus(const State& x, const Output& r, const Output& w) const noexcept {
    bool finite = true;
    return baseline_plus(x, r, w, finite);
  }
  /// The baseline (8.65) and whether it exists (`finite`: as ndobc()).
  /// @param x      the state
  /// @param r      the set-point
  /// @param finite receives false when the terms are not finite
  /// @return u (0 where A(x) is singular or the terms are not finite); never throws
  Input baseline(const State& x, const Output& r, bool& finite) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v), finite);
  }
  /// The baseline with the extra term w inside, and whether it exists (`finite`: as ndobc()).
  /// @param x      the state
  /// @param r      the set-point
  /// @param w      the extra term
  /// @param finite receives false when the terms are not finite
  /// @return u (0 where A(x) is singular or the terms are not finite); never throws
  Input baseline_plus(const State& x, const Output& r, const Output& w,
                      bool& finite) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v + w), finite);
  }
  /// The NDOBC law (8.51) with its status: ok, rejected_nonfinite (the terms or the solution
  /// not finite) or rejected_singular (A(x) finite but singular); u = 0 unless ok.
  /// @param x      the state
  /// @param r      the set-point
  /// @param d_hat  the disturbance estimate
  /// @param status receives the status
  /// @return u; never throws, allocates nothing
  Input ndobc(const State& x, const Output& r, const Disturbance& d_hat,
              StepStatus& status) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v + t.Gamma * d_hat), status);
  }
  /// The baseline (8.65) with its status (as the ndobc() overload above).
  /// @param x      the state
  /// @param r      the set-point
  /// @param status receives the status
  /// @return u; never throws, allocates nothing
  Input baseline(const State& x, const Output& r, StepStatus& status) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v), status);
  }
  /// The baseline with the extra term w inside, with its status (as the ndobc() overload).
  /// @param x      the state
  /// @param r      the set-point
  /// @param w      the extra term
  /// @param status receives the status
  /// @return u; never throws, allocates nothing
  Input baseline_plus(const State& x, const Output& r, const Output& w,
                      StepStatus& status) const noexcept {
    const Terms t = terms(x, r);
    return solve(t.A, Output(-t.b + t.v + w), status);
  }

 private:
  template <class T>
  struct DerivativesOf {
    Eigen::Matrix<T, Nx, 1> x;
    std::array<Eigen::Matrix<T, M, Nx>, MaxDegree> J;  // ∂(L_f^k h)/∂x, k < MaxDegree
    std::array<Eigen::Matrix<T, M, 1>, MaxDegree + 1> L;  // L_f^k h, k <= MaxDegree
  };
  // L_f^k h and ∂(L_f^k h)/∂x for k < MaxDegree in one Taylor-mode evaluation (core/lie.hpp:
  // jets of degree MaxDegree - 1 over one level of AutoDiff; the cost grows like MaxDegree²
  // per operation, not Nx^MaxDegree as nested AutoDiff would), and L_f^MaxDegree h = J f.
  // (in double at the design point, in the scalar at run time)
  template <class T>
  DerivativesOf<T> derivatives(const Eigen::Matrix<T, Nx, 1>& x) const {
    using Der = Eigen::Matrix<T, Nx, 1>;
    using A = Eigen::AutoDiffScalar<Der>;
    DerivativesOf<T> d;
    d.x = x;
    Eigen::Matrix<A, Nx, 1> xa;
    for (int i = 0; i < Nx; ++i) {
      xa(i).value() = x(i);
      xa(i).derivatives() = Der::Unit(i);
    }
    const auto L = lie::lie_derivatives<MaxDegree - 1>(f_, h_, xa);
    for (int k = 0; k < MaxDegree; ++k)
      for (int i = 0; i < M; ++i) {
        d.L[k](i) = L[k](i).value();
        if (L[k](i).derivatives().size() == Nx) d.J[k].row(i) = L[k](i).derivatives().transpose();
        else d.J[k].row(i).setZero();
      }
    const Eigen::Matrix<T, Nx, 1> fx = f_(x);
    d.L[MaxDegree] = d.J[MaxDegree - 1] * fx;
    return d;
  }
  template <class T>
  TermsOf<T> assemble(const DerivativesOf<T>& d, const Eigen::Matrix<T, Nx, 1>& x,
                      const Eigen::Matrix<T, M, 1>& r,
                      const Eigen::Matrix<T, M, MaxDegree>& c) const {
    const Eigen::Matrix<T, Nx, M> gx = g_(x);
    const Eigen::Matrix<T, Nx, Nd> px = p_(x);
    TermsOf<T> t;
    t.y = d.L[0];
    for (int i = 0; i < M; ++i) {
      const int s = sigma_[i];
      t.A.row(i) = d.J[s - 1].row(i) * gx;
      t.b(i) = d.L[s](i);
      T v = -c(i, 0) * (d.L[0](i) - r(i));
      for (int k = 1; k < s; ++k) v -= c(i, k) * d.L[k](i);
      t.v(i) = v;
      t.D.row(i) = d.J[s - 1].row(i) * px;
      t.Gamma.row(i) = -t.D.row(i);
      for (int k = 0; k + 2 <= s; ++k) t.Gamma.row(i) -= c(i, k + 1) * (d.J[k].row(i) * px);
    }
    return t;
  }
  template <class Rhs>
  static Rhs solve(const Square& A, const Rhs& rhs) noexcept {
    bool finite = true;
    return solve(A, rhs, finite);
  }
  template <class Rhs>
  static Rhs solve(const Square& A, const Rhs& rhs, bool& finite) noexcept {
    StepStatus status = StepStatus::ok;
    Rhs u = solve(A, rhs, status);
    finite = status != StepStatus::rejected_nonfinite;
    return u;
  }
  // u = A^-1 rhs; status rejected_nonfinite (A, rhs or u not finite), rejected_singular (A
  // finite and exactly singular: u = 0) or ok
  template <class Rhs>
  static Rhs solve(const Square& A, const Rhs& rhs, StepStatus& status) noexcept {
    Rhs u;
    bool singular = false;
    if constexpr (M <= 4) {
      Square Ai = Square::Zero();  // (written by the inverse where ok; initialised for GCC's flow analysis)
      bool ok = false;
      Scalar det = 0;
      A.computeInverseAndDetWithCheck(Ai, det, ok, Scalar(0));
      if (ok && std::isfinite(det) && det != Scalar(0)) {
        u = Ai * rhs;
      } else {
        u.setZero();
        singular = true;
      }
    } else {
      const Eigen::PartialPivLU<Square> lu(A);
      singular = (lu.matrixLU().diagonal().array() == Scalar(0)).any();
      if (singular) u.setZero();
      else u = lu.solve(rhs);
    }
    const bool finite = A.allFinite() && rhs.allFinite() && u.allFinite();
    if (!u.allFinite()) u.setZero();
    status = !finite ? StepStatus::rejected_nonfinite
                     : (singular ? StepStatus::rejected_singular : StepStatus::ok);
    return u;
  }

  F f_;
  G g_;
  P p_;
  H h_;
  std::array<int, M> sigma_{};
  std::array<int, M> nu_{};
  Eigen::Matrix<double, M, MaxDegree> c_;   // the design's gains
  Eigen::Matrix<Scalar, M, MaxDegree> cs_;  // the same, cast once to the run-time scalar
};

/// Builds the design (class comment); the sizes come from the template arguments
/// (Nx, M, Nd, MaxDegree: see ArbitraryDegreeDesign), then the run-time scalar (default
/// double: `make_arbitrary_degree_design<4, 2, 2, 2, float>(...)`).
/// @param f   drift f(x)
/// @param g   input matrix g(x)
/// @param p   disturbance matrix p(x)
/// @param h   output map h(x)
/// @param x0  the design point
/// @param c   the gains, one list of σ_i coefficients per output
/// @param tol zero threshold of the Lie derivative rows
/// @return the design; throws what the constructor throws
template <int Nx, int M, int Nd, int MaxDegree, class Scalar = double, class F, class G, class P,
          class H>
ArbitraryDegreeDesign<Nx, M, Nd, MaxDegree, F, G, P, H, Scalar> make_arbitrary_degree_design(
    F f, G g, P p, H h, const Eigen::Matrix<double, Nx, 1>& x0,
    const std::vector<std::vector<double>>& c, double tol = 1e-9) {
  return ArbitraryDegreeDesign<Nx, M, Nd, MaxDegree, F, G, P, H, Scalar>(
      std::move(f), std::move(g), std::move(p), std::move(h), x0, c, tol);
}

/// The NDOBC law (8.51) as dobc::Ndobc's κ(t, x, r, d̂).
template <class Design>
struct ArbitraryDegreeKappa {
  Design design;  ///< the design
  /// The time (unnamed) is not used.
  /// @param x     the measured state
  /// @param r     the set-point
  /// @param d_hat the disturbance estimate
  /// @return u = A^{-1}(x)[-b + v + Γ d̂]; NaN where the terms are not finite (so that
  ///         dobc::Ndobc rejects the sample); never throws
  template <class D>
  typename Design::Input operator()(double, const typename Design::State& x,
                                    const typename Design::Output& r, const D& d_hat) const noexcept {
    bool finite = true;
    typename Design::Input u = design.ndobc(x, r, typename Design::Disturbance(d_hat), finite);
    if (!finite) u.setConstant(std::numeric_limits<typename Design::Scalar>::quiet_NaN());
    return u;
  }
  /// The law with its status (what dobc::Ndobc calls): ok, rejected_nonfinite or
  /// rejected_singular (A(x) singular), the latter two rejecting the sample.
  /// @param x      the measured state
  /// @param r      the set-point
  /// @param d_hat  the disturbance estimate
  /// @param status receives the status
  /// @return u (0 unless ok); never throws
  template <class D>
  typename Design::Input operator()(double, const typename Design::State& x,
                                    const typename Design::Output& r, const D& d_hat,
                                    StepStatus& status) const noexcept {
    return design.ndobc(x, r, typename Design::Disturbance(d_hat), status);
  }
};

/// The NDOBC (8.51): dobc::Ndobc over `observer` (an observer of d from the full state, e.g.
/// the NDO (8.36) = dobc::NonlinearDo) with the law of `design`.
/// @param observer the disturbance observer (configured and initialised)
/// @param design   the design
/// @return the composite controller (Reference = Design::Output); throws what copying throws
template <class Observer, class Design>
auto make_arbitrary_degree_ndobc(Observer observer, Design design) {
  return make_ndobc<typename Design::Output>(std::move(observer),
                                             ArbitraryDegreeKappa<Design>{std::move(design)});
}

/// The feedback-linearisation baseline (8.65) as a stateless controller (measurement = x).
/// @param design the design
/// @return the Law u = A^{-1}(x)[-b + v] (NaN where the terms are not finite: the loop rejects
///         the sample); throws what copying throws
template <class Design>
auto make_feedback_linearisation(Design design) {
  using X = typename Design::State;
  using Y = typename Design::Output;
  return law<typename Design::Input, X, Y>(
      [design = std::move(design)](double, const X& x, const Y& r) noexcept {
        StepStatus status = StepStatus::ok;
        typename Design::Input u = design.baseline(x, r, status);
        if (status != StepStatus::ok)
          u.setConstant(std::numeric_limits<typename Design::Scalar>::quiet_NaN());
        return u;
      });
}

/// Integral control (8.66): u = A^{-1}(x)[-b + v - c_i ∘ η], η̇ = h(x) - r (per channel, c_i > 0).
/// Sampled form: trapezoidal η over each interval. Continuous form: η is the controller state.
template <class Design>
class DecouplingIntegralControl {
 public:
  static constexpr int nc = Design::m;
  using Scalar = typename Design::Scalar;  ///< the design's run-time scalar
  using Input = typename Design::Input;
  using Measurement = typename Design::State;
  using Reference = typename Design::Output;
  using State = Eigen::Matrix<Scalar, Design::m, 1>;
  /// The integral gains' type (double: design numbers).
  using IntegralGains = Eigen::Matrix<double, Design::m, 1>;

  /// @param design the design (the baseline (8.65))
  /// @param ci     the integral gains c_i, one per output, > 0 (double; cast once)
  /// @throws dobc::invalid_argument naming "ci" (not finite or not > 0, or the nominal
  ///         channel s^{σ+1} + c_{σ-1} s^σ + ... + c_0 s + c_i not Hurwitz)
  DecouplingIntegralControl(Design design, const IntegralGains& ci)
      : design_(std::move(design)), ci_(ci.template cast<Scalar>()) {
    for (int i = 0; i < nc; ++i) {
      validate::positive(ci(i), "ci");
      const int s = design_.input_relative_degrees()[i];
      Eigen::VectorXd poly(s + 2);  // s^{σ+1} + c_{σ-1} s^σ + ... + c_0 s + c_i
      poly(0) = 1.0;
      for (int k = 0; k < s; ++k) poly(s - k) = design_.gains()(i, k);
      poly(s + 1) = ci(i);
      validate::require(is_hurwitz_polynomial(poly), "ci",
                        "the nominal integral loop of output " + std::to_string(i + 1) +
                            " is not Hurwitz (c_i too large for the gains c)");
    }
    eta_.setZero();
    u_.setZero();
  }

  /// Begins a run (η kept); the start time (unnamed) is not used.
  /// @param u_prev the input applied before the start (held until the first update). Never
  ///        throws.
  void start(double, const Input& u_prev) {
    first_ = true;
    u_ = u_prev;
    status_ = StepStatus::ok;
  }
  /// One sample: η += dt (e_prev + e)/2 (skipped on the first sample and when dt = 0), u from
  /// (8.66). Rejected (η, e_prev and the command as before, the previous command returned,
  /// status() rejected_nonfinite): x, r or dt not finite (or dt < 0), or η or the law's terms
  /// not finite; status() rejected_singular: A(x) singular (no command exists). The time and
  /// the applied input (unnamed) are not used (no anti-windup).
  /// @param dt time since the previous sample
  /// @param x  the measured state
  /// @param r  the set-point
  /// @return the command; never throws, allocates nothing
  const Input& update(double, double dt, const Measurement& x, const Reference& r,
                      const Input&) noexcept {
    if (!(dt >= 0.0 && dt <= std::numeric_limits<double>::max()) || !x.allFinite() ||
        !r.allFinite())
      return reject();
    const Reference e = design_.output(x) - r;
    State eta = eta_;
    if (!first_ && dt > 0.0) eta += static_cast<Scalar>(0.5 * dt) * (e_prev_ + e);
    StepStatus st = StepStatus::ok;
    const Input u = design_.baseline_plus(x, r, Reference(-ci_.cwiseProduct(eta)), st);
    if (!e.allFinite() || !eta.allFinite()) return reject();
    if (st != StepStatus::ok) return reject(st);
    eta_ = eta;
    first_ = false;
    e_prev_ = e;
    u_ = u;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }
  /// The run-time state: η, the previous error of the trapezoidal rule, the held command.
  struct Snapshot {
    State eta;          ///< η
    Reference e_prev;   ///< the previous sample's error h(x) - r
    bool first;         ///< no previous sample yet
    Input u;            ///< the held command
    StepStatus status;  ///< status()
  };
  /// @return the current run-time state; never throws
  Snapshot snapshot() const { return Snapshot{eta_, e_prev_, first_, u_, status_}; }
  /// @param s receives the run-time state; never throws
  void save(Snapshot& s) const noexcept { s = Snapshot{eta_, e_prev_, first_, u_, status_}; }
  /// @param s the run-time state to restore; never throws
  void restore(const Snapshot& s) noexcept {
    eta_ = s.eta;
    e_prev_ = s.e_prev;
    first_ = s.first;
    u_ = s.u;
    status_ = s.status;
  }
  /// @return η; never throws
  State state() const { return eta_; }
  /// Writes back η (continuous form); the time (unnamed) is not used.
  /// @param c the state η
  /// @param x the measured state. Never throws.
  void set_state(double, const State& c, const Measurement& x) {
    eta_ = c;
    e_prev_ = design_.output(x);
  }
  /// Continuous-form output u = A^{-1}(x)[-b + v - c_i ∘ η]; the time (unnamed) is not used.
  /// @param c the state η
  /// @param x the measured state
  /// @param r the set-point
  /// @return the command; never throws
  Input output(double, const State& c, const Measurement& x, const Reference& r) const {
    return law(c, x, r);
  }
  /// Continuous form: η̇ = h(x) - r (time, η and the applied input unnamed: not used).
  /// @param x  the measured state
  /// @param r  the set-point
  /// @param dc receives η̇; never throws
  template <class DC>
  void derivative(double, const State&, const Measurement& x, const Reference& r, const Input&,
                  DC& dc) const {
    dc = design_.output(x) - r;
  }
  /// @return the design; never throws
  const Design& design() const { return design_; }
  /// @return the integral gains; never throws
  const State& integral_gains() const { return ci_; }

 private:
  Input law(const State& eta, const Measurement& x, const Reference& r) const noexcept {
    return design_.baseline_plus(x, r, Reference(-ci_.cwiseProduct(eta)));
  }
  const Input& reject(StepStatus why = StepStatus::rejected_nonfinite) noexcept {
    status_ = why;
    return u_;
  }
  Design design_;
  State ci_;
  State eta_;
  Reference e_prev_ = Reference::Zero();
  Input u_;
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

/// Integral control (8.66) (class comment).
/// @param design the design
/// @param ci     integral gains, one per output
/// @return the controller; throws what its constructor throws
template <class Design>
DecouplingIntegralControl<Design> make_decoupling_integral_control(
    Design design, const typename DecouplingIntegralControl<Design>::IntegralGains& ci) {
  return DecouplingIntegralControl<Design>(std::move(design), ci);
}

}  // namespace dobc
