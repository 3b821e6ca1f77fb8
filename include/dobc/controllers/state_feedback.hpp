#pragma once
/// @file
/// Static state (or output) feedback as a controller of the concept, in the book's sign
/// convention u = K x (Chapters 6, 12, 15: u = K_x x):
/// @f[ u = K\,(y - r) @f]
/// with y the measured state (or the observer's state estimate inside dobc::Dobc with
/// feedback::estimated) and r a state reference (zero for regulation). The baseline of the
/// MAGLEV DOBC (12.20) and of the LQR comparisons. With an output reference (outputs y = C x
/// following r): u = K x + N r, N = output_reference_gain() (StateFeedbackOutputReference,
/// state_feedback_output_reference()). StateFeedbackIntegral adds integral action. Sizes fixed
/// or Eigen::Dynamic; update() allocates nothing in either case, never throws, and follows the
/// run-time contract (docs/design.md): status(), rejected_size for run-time sizes that do not
/// match, a rejected sample changes nothing, Snapshot / save / restore.
/// Documentation: docs/controllers/state_feedback.md.
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "dobc/controllers/controller.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/validate.hpp"

namespace dobc {

namespace detail {
/// A compile-time size in a message: the number, or "any" for Eigen::Dynamic.
inline std::string size_text(int n) {
  return n == Eigen::Dynamic ? std::string("any") : std::to_string(n);
}
/// Throws naming `param` with the sizes expected and got ("must be a nonempty Nu x Ny =
/// 1 x 3 matrix (got 2 x 3)") unless `ok`.
inline void require_gain_shape(bool ok, Eigen::Index rows, Eigen::Index cols,
                               const std::string& want_rows, const std::string& want_cols,
                               const char* param, const char* dims, const char* why = "") {
  if (ok) return;
  validate::Message os;
  os << "must be a nonempty " << dims << " = " << want_rows << " x " << want_cols << " matrix"
     << why << " (got " << rows << " x " << cols << ")";
  validate::fail(param, os.str());
}
}  // namespace detail

/// u = K (y - r); K is Nu x Ny.
///
/// Run-time contract (docs/design.md): update() rejects a sample whose y or r has not K's
/// number of columns (`rejected_size`, run-time sizes only; fixed sizes are checked at compile
/// time) or whose y, r or command is not finite (`rejected_nonfinite`); it then returns the
/// previous command unchanged, and status() says why.
/// `Scalar_` is the scalar of the run-time path (double by default, or float): K (given in
/// double, the design's, and cast once), y, r and u.
template <int Nu = Eigen::Dynamic, int Ny = Eigen::Dynamic, class Scalar_ = double>
class StateFeedback {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::StateFeedback<Nu, Ny, Scalar>: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (double or float)
  static constexpr int nc = 0;
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Ny, 1>;
  using Reference = Measurement;
  using State = NoState;
  using Gain = Eigen::Matrix<Scalar, Nu, Ny>;

  /// @param K the gain, Nu x Ny (nonempty; a double design, cast to Scalar)
  /// @throws dobc::invalid_argument naming "K" (not finite, empty, or of a size other than
  ///         Nu x Ny: the message gives the sizes expected and got)
  template <class DK>
  explicit StateFeedback(const Eigen::MatrixBase<DK>& K) {
    detail::require_gain_shape((Nu == Eigen::Dynamic || K.rows() == Nu) &&
                                   (Ny == Eigen::Dynamic || K.cols() == Ny) && K.size() > 0,
                               K.rows(), K.cols(), detail::size_text(Nu), detail::size_text(Ny),
                               "K", "Nu x Ny");
    validate::finite(K, "K");
    K_ = K.template cast<Scalar>();
    if constexpr (!std::is_same<Scalar, double>::value)
      validate::finite(K_, "K");  // (a double gain beyond the float range)
    e_ = Measurement::Zero(K_.cols());
    u_ = Input::Zero(K_.rows());
    cand_ = u_;
  }

  /// Sampled form: nothing to initialise (no state); the status is ok again. Never throws.
  void start(double, const Input&) noexcept { status_ = StepStatus::ok; }
  /// One sample: u = K (y - r) (see the class comment for rejected samples).
  /// @param y         measured (or estimated) state
  /// @param r         state reference
  /// @return the command (the previous one for a rejected sample), valid until the next
  ///         update(); never throws (noexcept), allocates nothing
  const Input& update(double, double, const Measurement& y, const Reference& r,
                      const Input&) noexcept {
    if constexpr (Ny == Eigen::Dynamic) {
      if (y.size() != K_.cols() || r.size() != K_.cols()) {
        status_ = StepStatus::rejected_size;
        return u_;
      }
    }
    if (!validate::all_finite(y) || !validate::all_finite(r)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    e_ = y - r;
    cand_.noalias() = K_ * e_;
    if (!validate::all_finite(cand_)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    u_ = cand_;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first and after start());
  ///         never throws
  StepStatus status() const noexcept { return status_; }
  /// update() in two halves, for a composite that commits its parts only when its whole
  /// command is good (dobc::Dobc): propose() is u = K (y - r) (the same operations as
  /// update()) and changes nothing; commit(u) holds u, as update() does with a finite command.
  /// Offered for fixed sizes (the command is returned by value).
  static constexpr bool conditional_update = Nu != Eigen::Dynamic && Ny != Eigen::Dynamic;
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @return K (y - r), not checked: a non-finite y or r makes every entry non-finite, which
  ///         the caller's check of its command rejects; never throws
  Input propose(double, const Measurement& y, const Reference& r) const noexcept {
    static_assert(conditional_update, "dobc::StateFeedback::propose: fixed sizes only");
    const Measurement e = y - r;
    Input u;
    u.noalias() = K_ * e;
    return u;
  }
  /// @param u a finite command of propose(): held as update() holds it; never throws
  void commit(const Input& u) noexcept {
    u_ = u;
    status_ = StepStatus::ok;
  }

  /// The run-time state of the contract's one-level rollback: the held command and status.
  struct Snapshot {
    Input u;
    StepStatus status = StepStatus::ok;
  };
  /// @return a snapshot sized for this controller (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{u_, status_}; }
  /// @param s receives the run-time state (from snapshot(): no allocation); never throws
  void save(Snapshot& s) const noexcept {
    s.u = u_;
    s.status = status_;
  }
  /// @param s the state to return to (from save()); never throws
  void restore(const Snapshot& s) noexcept {
    u_ = s.u;
    status_ = s.status;
  }

  /// @return the empty state; never throws
  State state() const { return State(); }
  /// Continuous form: nothing to write back (no state); never throws.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous form: u = K (y - r).
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @return the command; never throws (beyond std::bad_alloc for dynamic sizes)
  Input output(double, const State&, const Measurement& y, const Reference& r) const {
    return Input(K_ * (y - r));
  }
  /// Continuous form in place: u = K (y - r) into u, through the controller's own error
  /// buffer (sized at construction; the same operations as output(t, c, y, r)): what the
  /// runner uses with run-time sizes, no allocation. Sizes are not checked.
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @param u receives the command (Nu entries); never throws
  void output(double, const State&, const Measurement& y, const Reference& r, Input& u) const {
    e_ = y - r;
    u.noalias() = K_ * e_;
  }
  /// Continuous form: no state, dc is left unchanged; never throws.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}
  /// @return K; never throws
  const Gain& gain() const { return K_; }

 private:
  Gain K_;
  mutable Measurement e_;  // scratch of update() and of the in-place output()
  Input u_, cand_;
  StepStatus status_ = StepStatus::ok;
};

/// u = K (y - r), sizes taken from K's compile-time sizes; `state_feedback<float>(K)` for a
/// float controller from a double design.
/// @param K the gain, Nu x Ny (nonempty)
/// @return the controller
/// @throws dobc::invalid_argument naming "K" (not finite or empty)
template <class Scalar = double, class DK>
StateFeedback<DK::RowsAtCompileTime, DK::ColsAtCompileTime, Scalar> state_feedback(
    const Eigen::MatrixBase<DK>& K) {
  return StateFeedback<DK::RowsAtCompileTime, DK::ColsAtCompileTime, Scalar>(K);
}

/// Whether a plant model (A, B, C) is a differential equation x' = A x + B u or a difference
/// equation x_{k+1} = A x_k + B u_k (output_reference_gain()).
enum class PlantTime { continuous, discrete };

/// The reference feedforward gain N of u = K x + N r for the plant (A, B, C) under state
/// feedback u = K x (book sign: closed loop A + B K), such that the DC gain from r to y = C x
/// is the identity (the steady state of a constant r has y = r):
/// @f[ \text{continuous: } N = \big(C\,(-(A + B K))^{-1} B\big)^{-1}, \qquad
///     \text{discrete: } N = \big(C\,(I - (A + B K))^{-1} B\big)^{-1} . @f]
/// Design-time (dynamic-size double, allocates).
/// @param A    the state matrix, n x n
/// @param B    the input matrix, n x m
/// @param C    the output matrix of the referenced outputs, m x n (as many outputs as inputs)
/// @param K    the state-feedback gain, m x n (u = K x)
/// @param time whether (A, B) is continuous (default) or discrete
/// @return N, m x m
/// @throws dobc::invalid_argument naming "A" (not square, not finite), "B", "C" or "K" (sizes,
///         expected and got; not finite), "K" (A + B K has an eigenvalue at 0, continuous, or
///         at 1, discrete: the closed loop has no finite DC gain) or "C" (the DC gain
///         C (-(A + B K))^-1 B is singular: a zero of the plant at s = 0 (z = 1), or outputs
///         that the inputs cannot move independently)
template <int = 0>  // compiled only where called (docs/design.md, "Compile time")
Eigen::MatrixXd output_reference_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& K,
                                             PlantTime time = PlantTime::continuous) {
  validate::square(A, "A");
  validate::require(A.rows() >= 1, "A", "must have at least one state (got 0 x 0)");
  const Eigen::Index n = A.rows(), m = B.cols();
  detail::require_gain_shape(B.rows() == n && m >= 1, B.rows(), B.cols(), std::to_string(n),
                             "any", "B", "n x m");
  detail::require_gain_shape(C.rows() == m && C.cols() == n, C.rows(), C.cols(),
                             std::to_string(m), std::to_string(n), "C", "m x n",
                             " (as many referenced outputs as inputs)");
  detail::require_gain_shape(K.rows() == m && K.cols() == n, K.rows(), K.cols(),
                             std::to_string(m), std::to_string(n), "K", "m x n");
  validate::finite(A, "A");
  validate::finite(B, "B");
  validate::finite(C, "C");
  validate::finite(K, "K");
  const Eigen::MatrixXd Acl = A + B * K;
  const bool discrete = time == PlantTime::discrete;
  const Eigen::MatrixXd M =
      discrete ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - Acl) : Eigen::MatrixXd(-Acl);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  const double rc = lu.rcond();
  if (!(rc > 1e-12)) {
    validate::Message os;
    os << "the closed loop A + B K has an eigenvalue at " << (discrete ? "1" : "0")
       << " (reciprocal condition number of " << (discrete ? "I - (A + B K)" : "-(A + B K)")
       << " = " << rc << "): its DC gain is not finite, no feedforward gain exists";
    validate::fail("K", os.str());
  }
  const Eigen::MatrixXd G = C * lu.solve(B);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lug(G);
  const double rcg = lug.rcond();
  if (!(rcg > 1e-12) || !validate::all_finite(G)) {
    validate::Message os;
    os << "the DC gain C (" << (discrete ? "I - (A + B K)" : "-(A + B K)")
       << ")^-1 B from the reference to y is singular (reciprocal condition number " << rcg
       << "): the plant has a zero at " << (discrete ? "z = 1" : "s = 0")
       << ", or the inputs cannot move these outputs independently";
    validate::fail("C", os.str());
  }
  return lug.solve(Eigen::MatrixXd::Identity(m, m));
}

/// State feedback with an output reference: u = K x + N r, with r the reference of the
/// outputs y = C x (Nr of them, as many as inputs) and N the feedforward gain that makes the
/// DC gain from r to y the identity (output_reference_gain(); built by
/// state_feedback_output_reference()). x is the measured state (or the observer's estimate
/// inside dobc::Dobc with feedback::estimated).
///
/// Run-time contract (docs/design.md): update() rejects a sample whose x or r has the wrong
/// number of entries (`rejected_size`, run-time sizes) or whose x, r or command is not finite
/// (`rejected_nonfinite`); it then returns the previous command unchanged, and status() says
/// why.
template <int Nu = Eigen::Dynamic, int Ny = Eigen::Dynamic, int Nr = Nu, class Scalar_ = double>
class StateFeedbackOutputReference {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::StateFeedbackOutputReference: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (gains given in double, cast once)
  static constexpr int nc = 0;
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Ny, 1>;
  using Reference = Eigen::Matrix<Scalar, Nr, 1>;
  using State = NoState;
  using Gain = Eigen::Matrix<Scalar, Nu, Ny>;
  using FeedforwardGain = Eigen::Matrix<Scalar, Nu, Nr>;

  /// @param K  the state gain, Nu x Ny (nonempty)
  /// @param Nf the feedforward gain, Nu x Nr (as many rows as K)
  /// @throws dobc::invalid_argument naming "K" or "N" (not finite, or a size other than
  ///         expected: the message gives the sizes expected and got)
  template <class DK, class DN>
  StateFeedbackOutputReference(const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DN>& Nf) {
    detail::require_gain_shape((Nu == Eigen::Dynamic || K.rows() == Nu) &&
                                   (Ny == Eigen::Dynamic || K.cols() == Ny) && K.size() > 0,
                               K.rows(), K.cols(), detail::size_text(Nu), detail::size_text(Ny),
                               "K", "Nu x Ny");
    detail::require_gain_shape(Nf.rows() == K.rows() && (Nr == Eigen::Dynamic || Nf.cols() == Nr) &&
                                   Nf.cols() > 0,
                               Nf.rows(), Nf.cols(), std::to_string(K.rows()),
                               detail::size_text(Nr), "N", "Nu x Nr", " (as many rows as K)");
    validate::finite(K, "K");
    validate::finite(Nf, "N");
    K_ = K.template cast<Scalar>();
    N_ = Nf.template cast<Scalar>();
    u_ = Input::Zero(K_.rows());
    cand_ = u_;
  }

  /// Sampled form: nothing to initialise (no state); the status is ok again. Never throws.
  void start(double, const Input&) noexcept { status_ = StepStatus::ok; }
  /// One sample: u = K x + N r (see the class comment for rejected samples).
  /// @param x measured (or estimated) state
  /// @param r output reference
  /// @return the command (the previous one for a rejected sample), valid until the next
  ///         update(); never throws (noexcept), allocates nothing
  const Input& update(double, double, const Measurement& x, const Reference& r,
                      const Input&) noexcept {
    if constexpr (Ny == Eigen::Dynamic || Nr == Eigen::Dynamic) {
      if (x.size() != K_.cols() || r.size() != N_.cols()) {
        status_ = StepStatus::rejected_size;
        return u_;
      }
    }
    if (!validate::all_finite(x) || !validate::all_finite(r)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    cand_.noalias() = K_ * x;
    cand_.noalias() += N_ * r;
    if (!validate::all_finite(cand_)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    u_ = cand_;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first); never throws
  StepStatus status() const noexcept { return status_; }

  /// The run-time state of the contract's one-level rollback: the held command and status.
  struct Snapshot {
    Input u;
    StepStatus status = StepStatus::ok;
  };
  /// @return a snapshot sized for this controller (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{u_, status_}; }
  /// @param s receives the run-time state (from snapshot(): no allocation); never throws
  void save(Snapshot& s) const noexcept {
    s.u = u_;
    s.status = status_;
  }
  /// @param s the state to return to (from save()); never throws
  void restore(const Snapshot& s) noexcept {
    u_ = s.u;
    status_ = s.status;
  }

  /// @return the empty state; never throws
  State state() const { return State(); }
  /// Continuous form: nothing to write back (no state); never throws.
  void set_state(double, const State&, const Measurement&) {}
  /// Continuous form: u = K x + N r.
  /// @param x measured (or estimated) state
  /// @param r output reference
  /// @return the command; never throws (beyond std::bad_alloc for dynamic sizes)
  Input output(double, const State&, const Measurement& x, const Reference& r) const {
    return Input(K_ * x + N_ * r);
  }
  /// Continuous form: no state, dc is left unchanged; never throws.
  template <class DC>
  void derivative(double, const State&, const Measurement&, const Reference&, const Input&,
                  DC&) const {}
  /// @return K; never throws
  const Gain& gain() const { return K_; }
  /// @return N; never throws
  const FeedforwardGain& feedforward_gain() const { return N_; }

 private:
  Gain K_;
  FeedforwardGain N_;
  Input u_, cand_;
  StepStatus status_ = StepStatus::ok;
};

/// u = K x + N r with N = output_reference_gain(A, B, C, K, time): state feedback whose
/// outputs y = C x follow a constant reference r with zero steady-state offset (for the
/// nominal plant; a disturbance or a model error leaves an offset: add integral action or a
/// disturbance observer). Sizes from K's compile-time sizes (Nr = Nu).
/// @param A    the state matrix, n x n
/// @param B    the input matrix, n x m
/// @param C    the output matrix of the referenced outputs, m x n
/// @param K    the state-feedback gain, m x n (u = K x)
/// @param time whether (A, B) is continuous (default) or discrete
/// @return the controller
/// @throws dobc::invalid_argument as output_reference_gain()
template <class Scalar = double, class DA, class DB, class DC, class DK>
StateFeedbackOutputReference<DK::RowsAtCompileTime, DK::ColsAtCompileTime, DK::RowsAtCompileTime, Scalar>
state_feedback_output_reference(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DK>& K,
                                PlantTime time = PlantTime::continuous) {
  const Eigen::MatrixXd Nf = output_reference_gain(A, B, C, K, time);  // (the design: double)
  return StateFeedbackOutputReference<DK::RowsAtCompileTime, DK::ColsAtCompileTime,
                                      DK::RowsAtCompileTime, Scalar>(K, Nf);
}

/// State feedback with integral action on selected outputs (the LQR+I baseline of Chapter
/// 12, designed by design::lqr_integral()), in the book's sign convention:
/// @f[ u = K_x (y - r) + K_i\,\eta , \qquad \dot\eta = C_i (y - r) , @f]
/// with y the measured state, r a state reference (zero for regulation) and η (n_i) the
/// integral of the selected outputs C_i(y − r) — controller state (the runner integrates it in
/// continuous mode; the sampled form uses the trapezoidal rule between samples). For the
/// augmented LQR gain K_a = [K_x K_i] of lqr_integral (book sign, u = K_a [x; ∫Cx]), C_i is
/// the C of the design. update() allocates nothing and never throws.
template <int Nu = Eigen::Dynamic, int Ny = Eigen::Dynamic, int Ni = Eigen::Dynamic,
          class Scalar_ = double>
class StateFeedbackIntegral {
 public:
  static_assert(std::is_same<Scalar_, double>::value || std::is_same<Scalar_, float>::value,
                "dobc::StateFeedbackIntegral: Scalar must be double or float");
  using Scalar = Scalar_;  ///< the run-time scalar (gains given in double, cast once)
  static constexpr int nc = Ni;
  using Input = Eigen::Matrix<Scalar, Nu, 1>;
  using Measurement = Eigen::Matrix<Scalar, Ny, 1>;
  using Reference = Measurement;
  using State = Eigen::Matrix<Scalar, Ni, 1>;
  using GainX = Eigen::Matrix<Scalar, Nu, Ny>;
  using GainI = Eigen::Matrix<Scalar, Nu, Ni>;
  using Selector = Eigen::Matrix<Scalar, Ni, Ny>;

  /// @param Kx n_u x n_y state gain, @param Ki n_u x n_i integral gain,
  /// @param Ci n_i x n_y selection of the integrated outputs.
  /// @throws dobc::invalid_argument naming "Kx", "Ki" or "Ci" (not finite or wrong size: the
  ///         message gives the sizes expected and got).
  template <class DX, class DI, class DC>
  StateFeedbackIntegral(const Eigen::MatrixBase<DX>& Kx, const Eigen::MatrixBase<DI>& Ki,
                        const Eigen::MatrixBase<DC>& Ci) {
    detail::require_gain_shape((Nu == Eigen::Dynamic || Kx.rows() == Nu) &&
                                   (Ny == Eigen::Dynamic || Kx.cols() == Ny) && Kx.size() > 0,
                               Kx.rows(), Kx.cols(), detail::size_text(Nu),
                               detail::size_text(Ny), "Kx", "Nu x Ny");
    detail::require_gain_shape(Ki.rows() == Kx.rows() &&
                                   (Ni == Eigen::Dynamic || Ki.cols() == Ni) && Ki.cols() > 0,
                               Ki.rows(), Ki.cols(), std::to_string(Kx.rows()),
                               detail::size_text(Ni), "Ki", "Nu x Ni", " (as many rows as Kx)");
    detail::require_gain_shape(Ci.rows() == Ki.cols() && Ci.cols() == Kx.cols(), Ci.rows(),
                               Ci.cols(), std::to_string(Ki.cols()), std::to_string(Kx.cols()),
                               "Ci", "Ni x Ny",
                               " (as many rows as Ki has columns, as many columns as Kx)");
    validate::finite(Kx, "Kx");
    validate::finite(Ki, "Ki");
    validate::finite(Ci, "Ci");
    Kx_ = Kx.template cast<Scalar>();
    Ki_ = Ki.template cast<Scalar>();
    Ci_ = Ci.template cast<Scalar>();
    eta_ = State::Zero(Ki_.cols());
    eta_c_ = eta_;
    ie_ = eta_;
    ie_prev_ = eta_;
    e_ = Measurement::Zero(Kx_.cols());
    u_ = Input::Zero(Kx_.rows());
    cand_ = u_;
    kc_ = u_;
  }

  // sampled form: trapezoidal integral of C_i (y - r) between samples
  /// Sampled form: the trapezoidal rule restarts (the first update() adds nothing to η, which
  /// is kept); the status is ok again. The arguments (unnamed) are not used; never throws.
  void start(double, const Input&) noexcept {
    first_ = true;
    status_ = StepStatus::ok;
  }
  /// One sample: η += dt (C_i e_prev + C_i e)/2 with e = y - r (when dt > 0, not on the first
  /// sample after start()), then u = K_x e + K_i η. The time and the applied input (unnamed)
  /// are not used. All or nothing (docs/design.md, "The run-time contract"): a sample whose y
  /// or r has not K_x's number of columns (`rejected_size`, run-time sizes), whose dt is not
  /// finite and >= 0, whose y or r is not finite, or whose new η or command would not be
  /// finite (`rejected_nonfinite`) changes nothing: η, the previous sample and the command
  /// stay as they were, update() returns the previous command and status() says why.
  /// @param dt time since the previous sample (0 on the first sample after start())
  /// @param y  measured (or estimated) state
  /// @param r  state reference
  /// @return the command (the previous one for a rejected sample), valid until the next
  ///         update(); never throws (noexcept), allocates nothing
  const Input& update(double, double dt, const Measurement& y, const Reference& r,
                      const Input&) noexcept {
    if constexpr (Ny == Eigen::Dynamic) {
      if (y.size() != Kx_.cols() || r.size() != Kx_.cols()) {
        status_ = StepStatus::rejected_size;
        return u_;
      }
    }
    if (!(std::isfinite(dt) && dt >= 0.0) || !validate::all_finite(y) ||
        !validate::all_finite(r)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    e_ = y - r;
    ie_.noalias() = Ci_ * e_;
    eta_c_ = eta_;
    if (!first_ && dt > 0.0) eta_c_ += static_cast<Scalar>(0.5 * dt) * (ie_prev_ + ie_);
    cand_.noalias() = Kx_ * e_;
    cand_.noalias() += Ki_ * eta_c_;
    if (!validate::all_finite(ie_) || !validate::all_finite(eta_c_) ||
        !validate::all_finite(cand_)) {
      status_ = StepStatus::rejected_nonfinite;
      return u_;
    }
    eta_ = eta_c_;
    ie_prev_ = ie_;
    first_ = false;
    u_ = cand_;
    status_ = StepStatus::ok;
    return u_;
  }
  /// @return the status of the newest update() (ok before the first and after start());
  ///         never throws
  StepStatus status() const noexcept { return status_; }

  /// The run-time state of the contract's one-level rollback (docs/design.md, item 3): η, the
  /// previous sample's C_i e, the held command, the first-sample flag and the status (not the
  /// gains).
  struct Snapshot {
    State eta, ie_prev;
    Input u;
    bool first = true;
    StepStatus status = StepStatus::ok;
  };
  /// @return a snapshot sized for this controller (may allocate: construction time)
  Snapshot snapshot() const { return Snapshot{eta_, ie_prev_, u_, first_, status_}; }
  /// @param s receives the run-time state (from snapshot(): no allocation); never throws
  void save(Snapshot& s) const noexcept {
    s.eta = eta_;
    s.ie_prev = ie_prev_;
    s.u = u_;
    s.first = first_;
    s.status = status_;
  }
  /// @param s the state to return to (from save() of this controller); never throws
  void restore(const Snapshot& s) noexcept {
    eta_ = s.eta;
    ie_prev_ = s.ie_prev;
    u_ = s.u;
    first_ = s.first;
    status_ = s.status;
  }
  // continuous form
  /// @return η; never throws (beyond std::bad_alloc for dynamic sizes)
  State state() const { return eta_; }
  /// Writes the integral back; y is taken as the previous sample with r = 0.
  /// The time (unnamed) is not used; sizes and finiteness are not checked.
  /// @param c the integral η
  /// @param y measured (or estimated) state; never throws (beyond std::bad_alloc for dynamic
  ///          sizes)
  void set_state(double, const State& c, const Measurement& y) {
    eta_ = c;
    ie_prev_.noalias() = Ci_ * y;
  }
  /// Continuous form: u = K_x (y - r) + K_i c. The time (unnamed) is not used.
  /// @param c the integral η
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @return the command; never throws (beyond std::bad_alloc for dynamic sizes)
  Input output(double, const State& c, const Measurement& y, const Reference& r) const {
    return Input(Kx_ * (y - r) + Ki_ * c);
  }
  /// Continuous form in place: u = K_x (y - r) + K_i η into u (with run-time sizes through
  /// buffers sized at construction, the same operations as output(t, c, y, r): no allocation;
  /// fixed sizes: output(t, c, y, r)). Sizes are not checked.
  /// @param c the integral η
  /// @param y measured (or estimated) state
  /// @param r state reference
  /// @param u receives the command (Nu entries); never throws
  void output(double t, const State& c, const Measurement& y, const Reference& r,
              Input& u) const {
    if constexpr (detail::any_runtime_sized<Input, Measurement, State>()) {
      e_ = y - r;
      u.noalias() = Kx_ * e_;
      kc_.noalias() = Ki_ * c;
      u += kc_;
    } else {
      u = output(t, c, y, r);
    }
  }
  /// Continuous form: dη/dt = C_i (y - r). The time, the state and the applied input (unnamed)
  /// are not used.
  /// @param y  measured (or estimated) state
  /// @param r  state reference
  /// @param dc receives dη/dt; never throws (run-time sizes: through the error buffer sized at
  ///           construction, no allocation)
  template <class DCo>
  void derivative(double, const State&, const Measurement& y, const Reference& r, const Input&,
                  DCo& dc) const {
    if constexpr (detail::any_runtime_sized<Measurement, State>()) {
      e_ = y - r;
      dc.noalias() = Ci_ * e_;
    } else {
      dc = Ci_ * (y - r);
    }
  }

  /// Sets the integral η (e.g. to start at a steady state).
  /// @param eta the integral, n_i entries
  /// @throws dobc::invalid_argument naming "eta" (not finite, or not n_i entries)
  void set_integral(const State& eta) {
    validate::finite(eta, "eta");
    validate::require(eta.size() == eta_.size(), "eta", "must have Ni entries");
    eta_ = eta;
  }
  /// @return η; never throws
  const State& integral() const { return eta_; }
  /// @return K_x; never throws
  const GainX& state_gain() const { return Kx_; }
  /// @return K_i; never throws
  const GainI& integral_gain() const { return Ki_; }
  /// @return C_i; never throws
  const Selector& selector() const { return Ci_; }

 private:
  GainX Kx_;
  GainI Ki_;
  Selector Ci_;
  State eta_, eta_c_, ie_, ie_prev_;
  mutable Measurement e_;  // scratch of update() and of the continuous form
  Input u_, cand_;
  mutable Input kc_;  // scratch of the in-place output (K_i η)
  bool first_ = true;
  StepStatus status_ = StepStatus::ok;
};

/// u = K_x (y - r) + K_i η, sizes taken from the gains' compile-time sizes.
/// @param Kx the state gain, n_u x n_y
/// @param Ki the integral gain, n_u x n_i
/// @param Ci the selection of the integrated outputs, n_i x n_y
/// @return the controller
/// @throws dobc::invalid_argument naming "Kx", "Ki" or "Ci" (not finite or wrong size)
template <class Scalar = double, class DX, class DI, class DC>
StateFeedbackIntegral<DX::RowsAtCompileTime, DX::ColsAtCompileTime, DI::ColsAtCompileTime, Scalar>
state_feedback_integral(const Eigen::MatrixBase<DX>& Kx, const Eigen::MatrixBase<DI>& Ki,
                        const Eigen::MatrixBase<DC>& Ci) {
  return StateFeedbackIntegral<DX::RowsAtCompileTime, DX::ColsAtCompileTime,
                               DI::ColsAtCompileTime, Scalar>(Kx, Ki, Ci);
}

}  // namespace dobc
