#pragma once
/// @file
/// Internal helpers shared by the observers: the run-time size checks of the discretised
/// linear observers, and for the nonlinear observers of Chapters 3-4 (ndo.hpp,
/// high_order.hpp, high_gain.hpp, finite_time.hpp) the sampled-data RK4 step with the input
/// held and the measurement interpolated linearly between samples, in as many sub-steps as a
/// stable step needs (substep_count, up to dobc::max_substeps), the signed fractional
/// power, and the left pseudo-inverse F^+ = (F^T F)^{-1} F^T.
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/core/entries.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/core/power.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {
namespace detail {

/// One RK4 step of z' = rhs(t, z, y(t)) over [t, t+h], with y(t + s) = y0 + (s/h)(y1 - y0)
/// (linear interpolation between the previous sample y0 and the newest sample y1): the
/// stages of dobc::Rk4 at y0, ym = (y0 + y1)/2 and y1. `rhs` is
/// `State rhs(double t, const State& z, const Meas& y)`. Fixed sizes: allocates nothing.
template <class State, class Meas, class Rhs>
void rk4_interpolated(const Rhs& rhs, double t, double h, const Meas& y0, const Meas& y1,
                      State& z) {
  static_assert(fixed_size<State>(), "rk4_interpolated: fixed-size states only");
  using S = typename Meas::Scalar;  // the run-time scalar (double or float)
  const Meas ym = S(0.5) * (y0 + y1);
  const double tp[3] = {t, t + 0.5 * h, t + h};
  const Meas* yp[3] = {&y0, &ym, &y1};
  StepScratch<State> unused;  // fixed sizes: the stages are locals
  Rk4::step_points([&](int point, const State& zz) DOBC_ALWAYS_INLINE {
    return State(rhs(tp[point], zz, *yp[point]));
  }, z, h, unused);
}

/// The right-hand side frozen at one (t, u, y): an observer whose z-independent part of
/// dz/dt (the model callables, the gains) is worth evaluating once per point defines
/// `Point at(double t, const Input& u, const Meas& y) const`,
/// `State derivative_at(const Point&, const State& z) const` and
/// `Disturbance output_at(const Point&, const State& z) const` (d̂ at that point), with
/// derivative(t, z, u, y) == derivative_at(at(t, u, y), z) and
/// disturbance_output(z, y) == output_at(at(t, u, y), z). The sampled step then evaluates
/// the model at the three distinct points of an RK4 step (the stages 2 and 3 share the
/// midpoint), not four times, and the new estimate from the last point.
template <class T, class = void>
struct has_point_model : std::false_type {};
template <class T>
struct has_point_model<T, std::void_t<typename T::Point>> : std::true_type {};

/// An observer with a point model may define `double error_rate_bound_at(const Point&) const
/// noexcept`, a cheaper upper bound on error_rate_at (NaN on bad data): the sampled step takes
/// it first and evaluates error_rate_at only when the bound does not settle one step over dt,
/// so that the sub-step count is the one error_rate_at gives (the NDO's factored form).
template <class T, class = void>
struct has_rate_bound : std::false_type {};
template <class T>
struct has_rate_bound<T, std::void_t<decltype(std::declval<const T&>().error_rate_bound_at(
                             std::declval<const typename T::Point&>()))>> : std::true_type {};

/// dt > 0 and finite, u and y finite: the data a sampled step accepts.
template <class Input, class Meas>
bool sampled_data_ok(double dt, const Input& u, const Meas& y) noexcept {
  return dt > 0.0 && std::isfinite(dt) && validate::all_finite(u) && validate::all_finite(y);
}

}  // namespace detail

/// The largest number of sub-steps a continuous-form observer (the NDO family, HighOrderDo,
/// ExtendedHighGainObserver, FiniteTimeDo) takes in one `step()`: a dt that needs more is
/// rejected with `StepStatus::rejected_sample_time`, nothing touched (docs/design.md, the
/// run-time contract, item 5). It bounds the cost of one step after a long stall.
inline constexpr long max_substeps = 100000;

namespace detail {
/// The sub-step rule of the continuous-form observers: sub-steps h = dt/m with h ρ <= 1, ρ a
/// bound on the rate of the observer's error dynamics (each observer's error_rate). RK4's
/// stability region contains the left half-disk of radius 2.61, so h ρ <= 1 keeps every
/// eigenvalue of the error dynamics inside it with a margin of 2.6 (and RK4's decay factor at
/// h λ = -1 is 0.375 against e^-1 = 0.368: accurate, not only stable); explicit Euler (the FTDO)
/// is stable for h ρ <= 2.
inline constexpr double substep_rate = 1.0;
/// Inside a sub-stepped interval the rate is checked again at every sub-step point (the model
/// of the NDO family changes with the measurement): a point with h ρ above this (still inside
/// RK4's region) makes the step start over with the sub-steps that point needs.
inline constexpr double substep_rate_recheck = 2.5;

/// The number m of sub-steps for dt (finite, > 0) and the rate bound rho >= 0: 1 when
/// dt rho <= substep_rate (the common case: one step over dt), else ceil(dt rho / substep_rate)
/// if that is at most max_substeps; 0 when more would be needed (rejected_sample_time); -1 when
/// rho is not finite (non-finite data: rejected_nonfinite). whole_samples_status() maps the
/// result to a StepStatus.
/// @param dt  the interval, finite and > 0
/// @param rho the rate bound, >= 0
/// @return m in [1, max_substeps], 0 or -1 (see above); never throws
DOBC_ALWAYS_INLINE inline long substep_count(double dt, double rho) noexcept {
  const double q = dt * rho;
  if (q <= substep_rate) return 1;
  if (!std::isfinite(rho)) return -1;
  const double m = std::ceil(q / substep_rate);
  if (!(m <= static_cast<double>(max_substeps))) return 0;
  return static_cast<long>(m);
}

/// The larger of two rates, NaN if either is NaN (so that substep_count sees bad data).
template <class S>
DOBC_ALWAYS_INLINE inline S rate_max(S a, S b) noexcept {
  return (a != a || b != b) ? a + b : (a > b ? a : b);
}

/// ‖M‖∞ (the largest row sum of |M_ij|), a bound on the spectral radius of M; NaN if an entry
/// is NaN; in M's scalar (double or float). Fixed sizes: allocates nothing.
template <class D>
DOBC_ALWAYS_INLINE inline typename D::Scalar inf_norm(const Eigen::MatrixBase<D>& M) noexcept {
  using S = typename D::Scalar;
  S r = 0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    S s = 0;
    for (Eigen::Index j = 0; j < M.cols(); ++j) s += std::abs(M.coeff(i, j));
    r = rate_max(r, s);
  }
  return r;
}

/// The sampled step shared by the nonlinear observers without a point model (high_gain.hpp):
/// RK4 of `obs.derivative(t, z, u, y)` over [t, t+dt] with u held and the measurement
/// interpolated linearly from the previous sample `y_prev` to the newest `y` (held at `y` when
/// there is no previous sample), in m = substep_count(dt, rho) equal sub-steps (one step over
/// dt in the common case, the arithmetic of a single rk4_interpolated). Writes the candidate
/// state into `z`; the caller commits it.
/// @return ok, rejected_nonfinite (dt not finite and > 0, u, y, rho or the result not finite)
///         or rejected_sample_time (more than max_substeps sub-steps needed); never throws
template <class Obs, class State, class Input, class Meas>
StepStatus sampled_rk4_step(const Obs& obs, double t, double dt, double rho, const Input& u,
                            const Meas& y_prev, bool have_prev, const Meas& y,
                            State& z) noexcept {
  if (!sampled_data_ok(dt, u, y)) return StepStatus::rejected_nonfinite;
  const long m = substep_count(dt, rho);
  if (m < 1) return whole_samples_status(m);
  using S = typename Meas::Scalar;  // the run-time scalar (double or float)
  const Meas y0 = have_prev ? y_prev : y;
  auto rhs = [&](double tt, const State& zz, const Meas& yy) { return obs.derivative(tt, zz, u, yy); };
  if (m == 1) {
    rk4_interpolated(rhs, t, dt, y0, y, z);
  } else {
    const double h = dt / static_cast<double>(m);
    Meas ya = y0;
    for (long j = 0; j < m; ++j) {
      const S wb = static_cast<S>(static_cast<double>(j + 1) / static_cast<double>(m));
      const Meas yb = j + 1 == m ? y : Meas(y0 + wb * (y - y0));
      rk4_interpolated(rhs, t + static_cast<double>(j) * h, h, ya, yb, z);
      ya = yb;
    }
  }
  return validate::all_finite(z) ? StepStatus::ok : StepStatus::rejected_nonfinite;
}

/// The sub-stepped interval of sampled_rk4_step_at (m > 1; out of line: the common step does
/// not pay for it): the model at the 2m + 1 points of m RK4 sub-steps, y interpolated
/// linearly over the whole interval, the rate checked at every point (a point with
/// h ρ > substep_rate_recheck starts the interval over with the sub-steps it needs, at most
/// four times).
template <class Obs, class State, class Input, class Meas, class Dist, class Point>
#if defined(__GNUC__)
__attribute__((noinline, cold))
#endif
StepStatus substepped_rk4_at(const Obs& obs, double t, double dt, long m, const Input& u,
                             const Meas& y0, const Meas& y1, const Point& p0, const Point& p1,
                             State& z, Dist& e) noexcept {
  using S = typename Meas::Scalar;  // the run-time scalar (double or float)
  const State z_start = z;
  StepScratch<State> unused;  // fixed sizes: the stages are locals
  for (int attempt = 0; attempt < 4; ++attempt) {
    const double md = static_cast<double>(m), h = dt / md;
    double seen = 0.0;
    bool redo = false;
    z = z_start;
    Point pa = p0;
    for (long j = 0; j < m && !redo; ++j) {
      const double wm = (static_cast<double>(j) + 0.5) / md;
      const double wb = static_cast<double>(j + 1) / md;
      const Point pm = obs.at(t + wm * dt, u, Meas(y0 + static_cast<S>(wm) * (y1 - y0)));
      const Point pb =
          j + 1 == m ? p1 : obs.at(t + wb * dt, u, Meas(y0 + static_cast<S>(wb) * (y1 - y0)));
      const double r = rate_max(obs.error_rate_at(pm), obs.error_rate_at(pb));
      if (!std::isfinite(r)) return StepStatus::rejected_nonfinite;
      if (r > seen) seen = r;
      if (h * r > substep_rate_recheck) {
        redo = true;
      } else {
        Rk4::step_points([&](int point, const State& zz) DOBC_ALWAYS_INLINE {
          return State(obs.derivative_at(point == 0 ? pa : point == 1 ? pm : pb, zz));
        }, z, h, unused);
        pa = pb;
      }
    }
    if (!redo) {
      e = obs.output_at(p1, z);
      return StepStatus::ok;
    }
    const long m2 = substep_count(dt, seen);  // > 2.5 m: h seen > 2.5
    if (m2 < 1) return whole_samples_status(m2);
    m = m2;
  }
  return StepStatus::rejected_sample_time;
}

/// The sampled step for an observer with a point model (has_point_model): RK4 with u held and
/// the measurement interpolated linearly from the previous sample, the model evaluated at the
/// three points t, t + dt/2, t + dt (RK4's stages 2 and 3 share the midpoint; the stages of
/// dobc::Rk4, Rk4::step_points), and `e` set to the estimate at the candidate state and the
/// newest sample (output_at of the last point). The rate bound is the larger of
/// `obs.error_rate_at(p)` at the two ends of the interval (with has_rate_bound, the cheaper
/// `error_rate_bound_at(p)` first, error_rate_at only when the bound exceeds 1/dt): when
/// dt ρ <= substep_rate (the common case) one step over dt, the model at the three points (the arithmetic of one RK4 step);
/// otherwise m = substep_count(dt, ρ) sub-steps (substepped_rk4_at). The caller's commit
/// checks the candidate and e.
/// @return ok, rejected_nonfinite (dt, u, y or the rate not finite) or rejected_sample_time
///         (more than max_substeps sub-steps needed); never throws
template <class Obs, class State, class Input, class Meas, class Dist>
StepStatus sampled_rk4_step_at(const Obs& obs, double t, double dt, const Input& u,
                               const Meas& y_prev, bool have_prev, const Meas& y, State& z,
                               Dist& e) noexcept {
  static_assert(fixed_size<State>(), "sampled_rk4_step_at: fixed-size states only");
  if (!sampled_data_ok(dt, u, y)) return StepStatus::rejected_nonfinite;
  const Meas y0 = have_prev ? y_prev : y;
  const auto p0 = obs.at(t, u, y0);
  const auto p1 = obs.at(t + dt, u, y);
  long m;
  if constexpr (has_rate_bound<Obs>::value) {
    // the cheap bound first: when it settles one step over dt, so does the rate itself
    const double bound = rate_max(obs.error_rate_bound_at(p0), obs.error_rate_bound_at(p1));
    m = dt * bound <= substep_rate
            ? 1
            : substep_count(dt, rate_max(obs.error_rate_at(p0), obs.error_rate_at(p1)));
  } else {
    m = substep_count(dt, rate_max(obs.error_rate_at(p0), obs.error_rate_at(p1)));
  }
  if (m != 1) {
    if (m < 1) return whole_samples_status(m);
    return substepped_rk4_at(obs, t, dt, m, u, y0, y, p0, p1, z, e);
  }
  using S = typename Meas::Scalar;  // the run-time scalar (double or float)
  const auto pm = obs.at(t + 0.5 * dt, u, Meas(S(0.5) * (y0 + y)));
  StepScratch<State> unused;  // fixed sizes: the stages are locals
  Rk4::step_points([&](int point, const State& zz) DOBC_ALWAYS_INLINE {
    return State(obs.derivative_at(point == 0 ? p0 : point == 1 ? pm : p1, zz));
  }, z, dt, unused);
  e = obs.output_at(p1, z);
  return StepStatus::ok;
}

// The sample-time rule of the discretised observers: detail::whole_samples (core/status.hpp),
// detail::sample_count (linear_sampled.hpp).

/// Run-time size check of a step() argument: fixed sizes are checked at compile time (the
/// static_assert names the observer), dynamic ones here.
template <int Want, class D>
constexpr bool size_fits() {
  constexpr int r = D::RowsAtCompileTime, c = D::ColsAtCompileTime;
  return (c == 1 || c == Eigen::Dynamic) &&
         (r == Eigen::Dynamic || Want == Eigen::Dynamic || r == Want);
}
template <class D>
bool has_size(const Eigen::MatrixBase<D>& v, Eigen::Index n) noexcept {
  return v.rows() == n && v.cols() == 1;
}

/// out = M v (Accumulate = false) or out += M v (true), allocation-free. Fixed-size M: Eigen's
/// fixed-size product, written out for small sizes; run-time sizes: a plain loop (Eigen's general matrix-vector kernel has a
/// large constant cost for the small matrices of the observers). `out` must not alias `v`.
/// Always inlined, and for small fixed sizes written out (detail::small_product, the same bits
/// as Eigen's product): a call passes the operands of each product through memory (the
/// fixed-size FrequencyDob<2,2> step, bench_linear_observers: 12.4 -> 9.2 ns; the 3 x 3
/// LinearDo of bench_loop's MAGLEV loop, where GCC called Eigen's product out of line).
template <bool Accumulate, class DO, class DM, class DV>
DOBC_ALWAYS_INLINE inline void matvec(const Eigen::MatrixBase<DO>& out_,
                                      const Eigen::MatrixBase<DM>& M,
                                      const Eigen::MatrixBase<DV>& v) noexcept {
  Eigen::MatrixBase<DO>& out = const_cast<Eigen::MatrixBase<DO>&>(out_);
  if constexpr (DM::RowsAtCompileTime != Eigen::Dynamic && DM::ColsAtCompileTime != Eigen::Dynamic) {
    small_product<Accumulate>(out, M, v);  // (Eigen's product, written out: core/entries.hpp)
  } else {
    const Eigen::Index r = M.rows(), c = M.cols();
    if constexpr (!Accumulate)
      for (Eigen::Index i = 0; i < r; ++i) out.coeffRef(i) = 0;
    for (Eigen::Index j = 0; j < c; ++j) {
      const typename DV::Scalar vj = v.coeff(j);  // (float observers: float arithmetic)
      for (Eigen::Index i = 0; i < r; ++i) out.coeffRef(i) += M.coeff(i, j) * vj;
    }
  }
}

/// The run-time-sized kernel of the sampled linear observers (LinearDo, LinearEso,
/// FrequencyDob with Eigen::Dynamic sizes). Their update is a sum of products
/// M_1 v_1 + M_2 v_2 + ...; with run-time sizes one Eigen expression (or one loop) per product
/// costs more in loop set-up, copies and finiteness scans than in arithmetic at the observers'
/// small sizes. PackedProduct packs the blocks side by side, P = [M_1 M_2 ...] (column-major),
/// and computes M_1 v_1 + M_2 v_2 + ... (each v_k its own contiguous vector) in one pass over the
/// columns: each product summed on its own, then added in term order (the rounding of Eigen's
/// `out += M * v` statements; independent products for the CPU to overlap). The result is
/// written only if every entry is finite (the observer's commit rule), rows [0, split) to `out`
/// and rows [split, rows()) to `out2`, so that the observer's own state is the destination.
/// Up to 8 rows the accumulators are fixed-size Eigen vectors (registers and SIMD; one dispatch
/// per call); more rows take a plain loop into a scratch vector. pack() allocates
/// (configuration); apply() does not.
class PackedProduct {
 public:
  /// No second stage (apply's default).
  struct NoPost {
    template <class V>
    void operator()(V&) const noexcept {}
  };
  static constexpr int max_terms = 6;  ///< blocks per pack()
  /// P = [blocks...] side by side (all with the same number of rows).
  template <class... M>
  void pack(const M&... blocks) {
    static_assert(sizeof...(M) >= 1 && sizeof...(M) <= max_terms, "PackedProduct: 1 to 6 blocks");
    const Eigen::Index r = first_rows(blocks...);
    const Eigen::Index c = (Eigen::Index(0) + ... + blocks.cols());
    Eigen::MatrixXd P(r, c);
    Eigen::Index col = 0;
    int t = 0;
    Eigen::Index end[max_terms] = {};
    ((P.middleCols(col, blocks.cols()) = blocks, col += blocks.cols(), end[t++] = col), ...);
    scratch_ = Eigen::VectorXd::Zero(r > 8 ? r : 0);
    P_ = std::move(P);
    for (int k = 0; k < max_terms; ++k) end_[k] = end[k];
    terms_ = t;
  }
  /// y = M_1 v[0] + M_2 v[1] + ...; `v` holds one pointer per packed block, to that block's
  /// cols() entries. If every entry of y is finite, writes y[0, split) to out and
  /// y[split, rows()) to out2 (split >= rows(): all to out) and returns true; otherwise writes
  /// nothing and returns false. out and out2 may be inputs (every input is read before the
  /// first store).
  /// `post(y)`, if given, changes y (an Eigen vector of rows() entries) before the finite check:
  /// a second stage that reads the first (the ESO's output injection).
  template <class Post = NoPost>
  bool apply(const double* const* v, double* out, Eigen::Index split, double* out2 = nullptr,
             Post post = Post()) const noexcept {
    switch (P_.rows()) {
      case 1: return apply_rows<1>(v, out, split, out2, post);
      case 2: return apply_rows<2>(v, out, split, out2, post);
      case 3: return apply_rows<3>(v, out, split, out2, post);
      case 4: return apply_rows<4>(v, out, split, out2, post);
      case 5: return apply_rows<5>(v, out, split, out2, post);
      case 6: return apply_rows<6>(v, out, split, out2, post);
      case 7: return apply_rows<7>(v, out, split, out2, post);
      case 8: return apply_rows<8>(v, out, split, out2, post);
      default: {
        const Eigen::Index r = P_.rows();
        double* y = scratch_.data();
        for (Eigen::Index i = 0; i < r; ++i) {
          const double* p = P_.data() + i;
          double acc = 0.0;
          Eigen::Index j = 0;
          for (int t = 0; t < terms_; ++t) {
            const double* vt = v[t] - j;
            double part = 0.0;
            for (; j < end_[t]; ++j) part += p[j * r] * vt[j];
            acc += part;
          }
          y[i] = acc;
        }
        Eigen::Map<Eigen::VectorXd> ym(y, r);
        post(ym);
        if (!((ym - ym).sum() == 0.0)) return false;  // NaN if an entry is NaN or +-Inf
        store(y, r, out, split, out2);
        return true;
      }
    }
  }
 private:
  template <int R, class Post>
  bool apply_rows(const double* const* v, double* out, Eigen::Index split, double* out2,
                  Post& post) const noexcept {
    using Vec = Eigen::Matrix<double, R, 1>;  // fixed-size: registers, SIMD where it fits
    Vec acc = Vec::Zero();
    const double* p = P_.data();
    Eigen::Index j = 0;
    for (int t = 0; t < terms_; ++t) {
      const double* vt = v[t] - j;
      Vec part = Vec::Zero();
      for (; j < end_[t]; ++j, p += R) part += Eigen::Map<const Vec>(p) * vt[j];
      acc += part;
    }
    post(acc);
    if (!((acc - acc).sum() == 0.0)) return false;  // NaN if an entry is NaN or +-Inf
    if (split >= R) {
      Eigen::Map<Vec> dst(out);
      dst = acc;
    } else {
      for (int i = 0; i < R; ++i) (i < split ? out[i] : out2[i - split]) = acc(i);
    }
    return true;
  }
  static void store(const double* y, Eigen::Index r, double* out, Eigen::Index split, double* out2) noexcept {
    const Eigen::Index k = split < r ? split : r;
    for (Eigen::Index i = 0; i < k; ++i) out[i] = y[i];
    for (Eigen::Index i = k; i < r; ++i) out2[i - k] = y[i];
  }
  template <class M, class... R>
  static Eigen::Index first_rows(const M& m, const R&...) { return m.rows(); }
  Eigen::MatrixXd P_;
  mutable Eigen::VectorXd scratch_;  // more than 8 rows: the result before the finite check
  Eigen::Index end_[max_terms] = {};  // one past the last column of each block
  int terms_ = 0;
};

/// A pointer to the entries of v (contiguous): v's own storage when it has one with unit
/// stride, otherwise a copy of v in `buf` (which must have v's size; allocation-free).
template <class D, class Buf>
const double* contiguous(const Eigen::MatrixBase<D>& v, Buf& buf) noexcept {
  if constexpr ((int(D::Flags) & Eigen::DirectAccessBit) != 0 && int(D::InnerStrideAtCompileTime) == 1 &&
                std::is_same<typename D::Scalar, double>::value) {
    return v.derived().data();
  } else {
    for (Eigen::Index j = 0; j < v.size(); ++j) buf.coeffRef(j) = v.coeff(j);
    return buf.data();
  }
}

/// dst[0..n) = src[0..n) (a plain loop: no resize check, no call for a few entries).
inline void copy_n(const double* src, Eigen::Index n, double* dst) noexcept {
  for (Eigen::Index j = 0; j < n; ++j) dst[j] = src[j];
}

/// Signed power |e|^a sign(e), with sign(0) = 0: dobc::signed_power (core/power.hpp), the one
/// implementation (double, or float for the float observers).
inline double signed_pow(double e, double a) noexcept { return ::dobc::signed_power(e, a); }
inline float signed_pow(float e, float a) noexcept { return ::dobc::signed_power(e, a); }

/// Left pseudo-inverse (F^T F)^{-1} F^T of a full-column-rank F; throws naming `param` if F
/// is not finite or not of full column rank.
template <int Nx, int Nd>
Eigen::Matrix<double, Nd, Nx> left_pseudo_inverse(const Eigen::Matrix<double, Nx, Nd>& F,
                                                  const char* param) {
  validate::finite(F, param);
  const Eigen::Matrix<double, Nd, Nd> FtF = F.transpose() * F;
  Eigen::FullPivLU<Eigen::Matrix<double, Nd, Nd>> lu(FtF);
  validate::require(lu.rank() == Nd && F.norm() > 0.0, param,
                    "must have full column rank (rank(F) = number of disturbances)");
  return lu.solve(F.transpose());
}

}  // namespace detail
}  // namespace dobc
