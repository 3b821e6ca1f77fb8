#pragma once
/// @file
/// Frequency response of transfer functions and state-space models, and Bode data.
/// @f[ G(j\omega) = \frac{\mathrm{num}(j\omega)}{\mathrm{den}(j\omega)} e^{-j\omega\theta},
///     \qquad G(j\omega) = C (j\omega I - A)^{-1} B + D, @f]
/// for a sampled model @f$ G(e^{j\omega T_s}) = C (e^{j\omega T_s} I - A)^{-1} B + D @f$;
/// @f[ |G|_{\mathrm{dB}} = 20 \log_{10} |G(j\omega)|, \qquad
///     \angle G = \arg G(j\omega) \cdot 180/\pi \ \text{(degrees)} . @f]
/// bode() unwraps the phase along the frequency vector (consecutive differences are brought
/// into (-180, 180]) and adds the delay's phase @f$ -\omega\theta \cdot 180/\pi @f$
/// analytically, so it is exact for a delay at any grid density.
/// E.g. for the book's Q-filter @f$ Q = 1/(\lambda s + 1) @f$:
/// @f$ |Q|_{\mathrm{dB}} = -10\log_{10}(1 + \lambda^2\omega^2) @f$,
/// @f$ \angle Q = -\arctan(\lambda\omega) @f$.
/// tests/test_lti_frequency_response.cpp verifies these closed forms.
#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <complex>

#include "dobc/core/config.hpp"
#include "dobc/core/validate.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/lti/transfer_function.hpp"

namespace dobc {
namespace lti {

/// G(j w) of a transfer function (including the delay).
/// @param tf the transfer function
/// @param w  frequency in rad/s
/// @return G(j w) (Inf/NaN at a pole on the imaginary axis); never throws
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
std::complex<double> freqresp(const TransferFunction& tf, double w) {
  return tf.evaluate(std::complex<double>(0.0, w));
}
#else
DOBC_KERNEL
std::complex<double> freqresp(const TransferFunction& tf, double w);
#endif

namespace detail {
/// C (sI - A)^-1 B + D for nx >= 1, in dynamic size (evaluate()'s kernel; dobc/core/config.hpp).
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Eigen::MatrixXcd evaluate_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
                             std::complex<double> s) {
  Eigen::MatrixXcd g = D.cast<std::complex<double>>();
  Eigen::MatrixXcd m = -A.cast<std::complex<double>>();
  m.diagonal().array() += s;
  const Eigen::MatrixXcd x = m.partialPivLu().solve(B.cast<std::complex<double>>());
  g.noalias() += C.cast<std::complex<double>>() * x;
  return g;
}
#else
DOBC_KERNEL
Eigen::MatrixXcd evaluate_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
                             std::complex<double> s);
#endif
}  // namespace detail

/// C (sI - A)^{-1} B + D at a complex point, all inputs and outputs (ny x nu).
/// @param ss the model (continuous, or sampled with s read as z)
/// @param s  the point
/// @return the ny x nu complex gain matrix (Inf/NaN if s is an eigenvalue of A); never throws
template <int Nx, int Nu, int Ny>
Eigen::MatrixXcd evaluate(const StateSpace<Nx, Nu, Ny>& ss, std::complex<double> s) {
  if (ss.nx() == 0) return ss.D.template cast<std::complex<double>>();
  return detail::evaluate_at(Eigen::MatrixXd(ss.A), Eigen::MatrixXd(ss.B), Eigen::MatrixXd(ss.C),
                             Eigen::MatrixXd(ss.D), s);
}

namespace detail {
template <int Nx, int Nu, int Ny>
void require_siso(const StateSpace<Nx, Nu, Ny>& ss) {
  static_assert((Nu == Eigen::Dynamic || Nu == 1) && (Ny == Eigen::Dynamic || Ny == 1),
                "dobc::lti: this function needs a SISO StateSpace (Nu = Ny = 1)");
  validate::require(ss.nu() == 1 && ss.ny() == 1, "ss",
                    "must be SISO (one input, one output) for this function");
}
}  // namespace detail

/// G(j w) of a SISO state-space model. Throws dobc::invalid_argument naming "ss" if it is not
/// SISO (dynamic sizes; fixed sizes fail at compile time).
/// @param ss a SISO model
/// @param w  frequency in rad/s
/// @return G(j w)
/// @throws dobc::invalid_argument naming "ss" if the model is not SISO
template <int Nx, int Nu, int Ny>
std::complex<double> freqresp(const StateSpace<Nx, Nu, Ny>& ss, double w) {
  detail::require_siso(ss);
  return evaluate(ss, std::complex<double>(0.0, w))(0, 0);
}

/// G(e^{j w Ts}) of a SISO sampled model (from c2d_zoh()/c2d_tustin()), w in rad/s.
/// @param ss a SISO sampled model
/// @param w  frequency in rad/s
/// @param Ts the model's sampling period, finite and > 0
/// @return G(e^{j w Ts})
/// @throws dobc::invalid_argument naming "ss" (not SISO) or "Ts"
template <int Nx, int Nu, int Ny>
std::complex<double> freqresp_discrete(const StateSpace<Nx, Nu, Ny>& ss, double w, double Ts) {
  detail::require_siso(ss);
  validate::positive(Ts, "Ts");
  return evaluate(ss, std::polar(1.0, w * Ts))(0, 0);
}

/// 20 log10 |g|.
/// @param g a complex gain
/// @return the magnitude in dB (-Inf for g = 0); never throws
inline double magnitude_db(std::complex<double> g) { return 20.0 * std::log10(std::abs(g)); }
/// arg g in degrees, in (-180, 180].
/// @param g a complex gain
/// @return the phase in degrees; never throws
inline double phase_deg(std::complex<double> g) {
  return std::arg(g) * (180.0 / 3.14159265358979323846);
}

/// Bode data along a frequency vector.
struct Bode {
  Eigen::VectorXd omega;         ///< rad/s, as given
  Eigen::VectorXd magnitude_db;  ///< 20 log10 |G(j omega)|
  Eigen::VectorXd phase_deg;     ///< unwrapped phase in degrees (first point in (-180, 180])
};

/// Brings consecutive differences of a phase sequence (degrees) into (-180, 180] (in place).
/// @param p phase in degrees, unwrapped in place (the first entry is kept); never throws
inline void unwrap_deg(Eigen::VectorXd& p) {
  for (Eigen::Index k = 1; k < p.size(); ++k) {
    double d = p(k) - p(k - 1);
    d -= 360.0 * std::ceil((d - 180.0) / 360.0);  // d in (-180, 180]
    p(k) = p(k - 1) + d;
  }
}

/// Bode data of a transfer function; the phase of the rational part is unwrapped along
/// `omegas` (sort them increasingly, dense enough that the rational phase moves by less than
/// 180 degrees between points) and the delay adds exactly -omega*theta (in degrees).
/// Throws dobc::invalid_argument naming "omegas" if a frequency is negative or not finite.
/// @param tf     the transfer function
/// @param omegas frequencies in rad/s, finite and >= 0, increasing
/// @return omega, magnitude (dB) and unwrapped phase (degrees)
/// @throws dobc::invalid_argument naming "omegas"
#if DOBC_DESIGN_DEFINITIONS_OF(3)  // part 3 of dobc_compiled
DOBC_KERNEL
Bode bode(const TransferFunction& tf, const Eigen::VectorXd& omegas) {
  validate::finite(omegas, "omegas");
  validate::require((omegas.array() >= 0.0).all(), "omegas", "must be >= 0 (rad/s)");
  const TransferFunction r = tf.rational_part();
  Bode b;
  b.omega = omegas;
  b.magnitude_db.resize(omegas.size());
  b.phase_deg.resize(omegas.size());
  for (Eigen::Index k = 0; k < omegas.size(); ++k) {
    const std::complex<double> g = freqresp(r, omegas(k));
    b.magnitude_db(k) = magnitude_db(g);
    b.phase_deg(k) = phase_deg(g);
  }
  unwrap_deg(b.phase_deg);
  b.phase_deg.array() -= omegas.array() * (tf.delay * 180.0 / 3.14159265358979323846);
  return b;
}
#else
DOBC_KERNEL
Bode bode(const TransferFunction& tf, const Eigen::VectorXd& omegas);
#endif

/// Bode data of a SISO state-space model (phase unwrapped along `omegas`).
/// @param ss     a SISO model
/// @param omegas frequencies in rad/s, finite and >= 0, increasing
/// @return omega, magnitude (dB) and unwrapped phase (degrees)
/// @throws dobc::invalid_argument naming "ss" (not SISO) or "omegas"
template <int Nx, int Nu, int Ny>
Bode bode(const StateSpace<Nx, Nu, Ny>& ss, const Eigen::VectorXd& omegas) {
  detail::require_siso(ss);
  validate::finite(omegas, "omegas");
  validate::require((omegas.array() >= 0.0).all(), "omegas", "must be >= 0 (rad/s)");
  Bode b;
  b.omega = omegas;
  b.magnitude_db.resize(omegas.size());
  b.phase_deg.resize(omegas.size());
  for (Eigen::Index k = 0; k < omegas.size(); ++k) {
    const std::complex<double> g = freqresp(ss, omegas(k));
    b.magnitude_db(k) = magnitude_db(g);
    b.phase_deg(k) = phase_deg(g);
  }
  unwrap_deg(b.phase_deg);
  return b;
}

/// n logarithmically spaced frequencies from 10^lo to 10^hi (MATLAB logspace), n >= 2.
/// @param lo log10 of the first frequency (finite)
/// @param hi log10 of the last frequency (finite)
/// @param n  number of points, >= 2
/// @return the n frequencies
/// @throws dobc::invalid_argument naming "lo", "hi" or "n"
inline Eigen::VectorXd logspace(double lo, double hi, int n) {
  validate::finite(lo, "lo");
  validate::finite(hi, "hi");
  validate::require(n >= 2, "n", "must be >= 2");
  Eigen::VectorXd w(n);
  for (int k = 0; k < n; ++k)
    w(k) = std::pow(10.0, lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(n - 1));
  return w;
}

}  // namespace lti
}  // namespace dobc
