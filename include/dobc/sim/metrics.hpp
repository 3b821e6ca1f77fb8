#pragma once
/// @file
/// Performance metrics of sampled responses (t_k, v_k), by the trapezoidal rule where an
/// integral is involved. All take equally long `t` and `v` (checked) with increasing t.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dobc/core/validate.hpp"
#include "dobc/sim/log.hpp"

namespace dobc {
namespace sim {
namespace metrics {

namespace detail {
inline void check(const std::vector<double>& t, const std::vector<double>& v) {
  validate::require(t.size() == v.size(), "v", "must have as many samples as t");
  validate::require(t.size() >= 2, "t", "needs at least two samples");
}
template <class G>
double trapz(const std::vector<double>& t, const std::vector<double>& e, G g) {
  check(t, e);
  double s = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k)
    s += 0.5 * (t[k] - t[k - 1]) * (g(t[k - 1], e[k - 1]) + g(t[k], e[k]));
  return s;
}
}  // namespace detail

/// Integral of the absolute error: @f[ \mathrm{IAE} = \int |e|\,dt @f]
/// @param t the sample times (at least two, increasing)
/// @param e the error samples, as many as t
/// @return IAE
/// @throws dobc::invalid_argument naming "v" (sizes differ) or "t" (fewer than two samples)
inline double iae(const std::vector<double>& t, const std::vector<double>& e) {
  return detail::trapz(t, e, [](double, double x) { return std::abs(x); });
}
/// Integral of the squared error: @f[ \mathrm{ISE} = \int e^2\,dt @f]
/// @param t the sample times (at least two, increasing)
/// @param e the error samples, as many as t
/// @return ISE
/// @throws dobc::invalid_argument naming "v" (sizes differ) or "t" (fewer than two samples)
inline double ise(const std::vector<double>& t, const std::vector<double>& e) {
  return detail::trapz(t, e, [](double, double x) { return x * x; });
}
/// Integral of time times absolute error: @f[ \mathrm{ITAE} = \int (t - t_0)|e|\,dt @f]
/// @param t the sample times (at least two, increasing)
/// @param e the error samples, as many as t
/// @return ITAE
/// @throws dobc::invalid_argument naming "v" (sizes differ) or "t" (fewer than two samples)
inline double itae(const std::vector<double>& t, const std::vector<double>& e) {
  const double t0 = t.empty() ? 0.0 : t.front();
  return detail::trapz(t, e, [t0](double tk, double x) { return (tk - t0) * std::abs(x); });
}

/// Peak overshoot in percent of a response y going from y0 = y(t_0) to the final value
/// `y_final`: @f[ 100\,\max_k \frac{(y_k - y_\infty)\,\mathrm{sgn}(y_\infty - y_0)}
/// {|y_\infty - y_0|} @f] (0 if the response never passes y_final).
/// @param t       the sample times (at least two)
/// @param y       the response, as many samples as t
/// @param y_final the final value, != y(t_0)
/// @return the overshoot in percent (>= 0)
/// @throws dobc::invalid_argument naming "v" (sizes differ), "t" (fewer than two samples) or
///         "y_final" (equal to y(t_0))
inline double overshoot_percent(const std::vector<double>& t, const std::vector<double>& y,
                                double y_final) {
  detail::check(t, y);
  const double span = y_final - y.front();
  validate::require(span != 0.0, "y_final", "must differ from the initial value");
  double peak = 0.0;
  for (double v : y) peak = std::max(peak, (v - y_final) / span);
  return 100.0 * peak;
}

/// Settling time: the first time after which |y - y_final| stays within
/// `band` · |y_final - y_0| (band = 0.02 or 0.05) until the end of the record. Returns the
/// last time of the record if the response never settles, measured from t_0.
/// @param t              the sample times (at least two)
/// @param y              the response, as many samples as t
/// @param y_final        the final value
/// @param band           the relative band, > 0 (0.02 by default)
/// @param reference_span the span the band refers to (0, the default: |y_final - y_0|)
/// @return the settling time, measured from t_0
/// @throws dobc::invalid_argument naming "v" (sizes differ), "t" (fewer than two samples),
///         "band" (not finite and > 0) or "y_final" (zero span)
inline double settling_time(const std::vector<double>& t, const std::vector<double>& y,
                            double y_final, double band = 0.02, double reference_span = 0.0) {
  detail::check(t, y);
  validate::positive(band, "band");
  const double span = reference_span != 0.0 ? std::abs(reference_span)
                                            : std::abs(y_final - y.front());
  validate::require(span > 0.0, "y_final", "must differ from the initial value");
  const double tol = band * span;
  std::size_t k = y.size();
  while (k > 0 && std::abs(y[k - 1] - y_final) <= tol) --k;
  if (k == y.size()) return t.back() - t.front();
  return t[k == 0 ? 0 : k] - t.front();
}

/// Largest |e| over the window t in [t_from, t_to] (the steady-state error over a window).
/// @param t      the sample times (at least two)
/// @param e      the error samples, as many as t
/// @param t_from start of the window
/// @param t_to   end of the window
/// @return max |e| over the window
/// @throws dobc::invalid_argument naming "v" (sizes differ), "t" (fewer than two samples) or
///         "t_from" (no sample in the window)
inline double max_abs_over(const std::vector<double>& t, const std::vector<double>& e,
                           double t_from, double t_to) {
  detail::check(t, e);
  double m = 0.0;
  bool any = false;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t_from && t[k] <= t_to) {
      m = std::max(m, std::abs(e[k]));
      any = true;
    }
  validate::require(any, "t_from", "the window contains no samples");
  return m;
}
/// Mean of e over the window t in [t_from, t_to].
/// @param t      the sample times (at least two)
/// @param e      the error samples, as many as t
/// @param t_from start of the window
/// @param t_to   end of the window
/// @return the mean of e over the window
/// @throws dobc::invalid_argument naming "v" (sizes differ), "t" (fewer than two samples) or
///         "t_from" (no sample in the window)
inline double mean_over(const std::vector<double>& t, const std::vector<double>& e,
                        double t_from, double t_to) {
  detail::check(t, e);
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t_from && t[k] <= t_to) {
      s += e[k];
      ++n;
    }
  validate::require(n > 0, "t_from", "the window contains no samples");
  return s / static_cast<double>(n);
}

/// Total variation of the input (chattering measure): @f[ TV = \sum_k |u_{k+1} - u_k| @f]
/// @param u the input samples (any number)
/// @return TV (0 for fewer than two samples); never throws
inline double total_variation(const std::vector<double>& u) {
  double s = 0.0;
  for (std::size_t k = 1; k < u.size(); ++k) s += std::abs(u[k] - u[k - 1]);
  return s;
}

// ---- the same metrics on a Log column and a reference --------------------------------------
/// The error series e_k = r - v_k of column `col` of a log against the constant reference r.
/// @param log the log
/// @param col the column name
/// @param r   the reference
/// @return r - v_k for every row
/// @throws dobc::invalid_argument naming "name" if the log has no column `col`
inline std::vector<double> error(const Log& log, const std::string& col, double r) {
  const std::vector<double>& v = log.column(col);
  std::vector<double> e(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) e[k] = r - v[k];
  return e;
}
/// IAE of r - column over the whole log: `metrics::iae(log, "y", 2.0)`.
/// @param log the log
/// @param col the column name
/// @param r   the reference
/// @return IAE of r - column
/// @throws dobc::invalid_argument naming "name" (no column `col`) or "t" (fewer than two rows)
inline double iae(const Log& log, const std::string& col, double r) {
  return iae(log.time(), error(log, col, r));
}
/// ISE of r - column over the whole log.
/// @param log the log
/// @param col the column name
/// @param r   the reference
/// @return ISE of r - column
/// @throws dobc::invalid_argument naming "name" (no column `col`) or "t" (fewer than two rows)
inline double ise(const Log& log, const std::string& col, double r) {
  return ise(log.time(), error(log, col, r));
}
/// ITAE of r - column over the whole log.
/// @param log the log
/// @param col the column name
/// @param r   the reference
/// @return ITAE of r - column
/// @throws dobc::invalid_argument naming "name" (no column `col`) or "t" (fewer than two rows)
inline double itae(const Log& log, const std::string& col, double r) {
  return itae(log.time(), error(log, col, r));
}
/// Overshoot of a column towards the reference r over [t_from, t_to] (default: all of it).
/// @param log    the log
/// @param col    the column name
/// @param r      the reference (the final value)
/// @param t_from start of the window (default: the beginning)
/// @param t_to   end of the window (default: the end)
/// @return the overshoot in percent
/// @throws dobc::invalid_argument naming "name" (no column `col`), "t" (fewer than two samples
///         in the window) or "y_final" (r equal to the first value in the window)
inline double overshoot_percent(const Log& log, const std::string& col, double r,
                                double t_from = -1e300, double t_to = 1e300) {
  std::vector<double> t, v;
  const auto& tt = log.time();
  const auto& vv = log.column(col);
  for (std::size_t k = 0; k < tt.size(); ++k)
    if (tt[k] >= t_from && tt[k] <= t_to) {
      t.push_back(tt[k]);
      v.push_back(vv[k]);
    }
  return overshoot_percent(t, v, r);
}
/// Settling time of a column towards the reference r over the whole log.
/// @param log  the log
/// @param col  the column name
/// @param r    the reference (the final value)
/// @param band the relative band, > 0 (0.02 by default)
/// @return the settling time, measured from the first row
/// @throws dobc::invalid_argument naming "name" (no column `col`), "t" (fewer than two rows),
///         "band" or "y_final" (see settling_time())
inline double settling_time(const Log& log, const std::string& col, double r, double band = 0.02) {
  return settling_time(log.time(), log.column(col), r, band);
}
/// Largest |r - column| over [t_from, t_to].
/// @param log    the log
/// @param col    the column name
/// @param r      the reference
/// @param t_from start of the window
/// @param t_to   end of the window
/// @return max |r - column| over the window
/// @throws dobc::invalid_argument naming "name" (no column `col`), "t" (fewer than two rows)
///         or "t_from" (no sample in the window)
inline double max_abs_error_over(const Log& log, const std::string& col, double r, double t_from,
                                 double t_to) {
  return max_abs_over(log.time(), error(log, col, r), t_from, t_to);
}
/// Total variation of a column.
/// @param log the log
/// @param col the column name
/// @return TV of the column
/// @throws dobc::invalid_argument naming "name" if the log has no column `col`
inline double total_variation(const Log& log, const std::string& col) {
  return total_variation(log.column(col));
}

}  // namespace metrics
}  // namespace sim
}  // namespace dobc
