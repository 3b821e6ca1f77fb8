#pragma once
/// @file
/// Recording: `Log` holds named columns (the first is `t`), `write_csv` is the one CSV writer
/// of dobc, `Summary` writes `summary.txt` as `key = value` lines. I/O lives here only, never in
/// a `step()`.
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace sim {

/// A table of named series sampled at common times. Column 0 is always `t`.
class Log {
 public:
  /// A log with the time column `t` only. Never throws (beyond std::bad_alloc).
  Log() : names_{"t"}, cols_(1) {}
  /// A log with `t` and the given columns.
  /// @param names the column names after `t`
  /// @throws dobc::invalid_argument naming "name" (an empty name, a comma in a name, or a
  ///         duplicate, `t` included)
  explicit Log(std::initializer_list<std::string> names) : Log() {
    for (const auto& n : names) add_column(n);
  }
  /// A log with `t` and the given columns.
  /// @param names the column names after `t`
  /// @throws dobc::invalid_argument naming "name" (an empty name, a comma in a name, or a
  ///         duplicate, `t` included)
  explicit Log(const std::vector<std::string>& names) : Log() {
    for (const auto& n : names) add_column(n);
  }

  /// Adds a column (before any row is recorded); returns its index.
  /// @param name the column name, non-empty, without a comma, not yet used
  /// @return the index of the new column
  /// @throws dobc::invalid_argument naming "name" (rows already recorded, empty, contains a
  ///         comma, or a duplicate)
  std::size_t add_column(const std::string& name) {
    validate::require(rows() == 0, "name", "columns must be added before the first row");
    validate::require(!name.empty() && name.find(',') == std::string::npos, "name",
                      "must be non-empty and contain no comma");
    for (const auto& n : names_) validate::require(n != name, "name", "duplicate column " + name);
    names_.push_back(name);
    cols_.emplace_back();
    return names_.size() - 1;
  }

  /// Appends one row: time and one value per non-time column, in column order.
  /// @param t      the time
  /// @param values one value per non-time column
  /// @throws dobc::invalid_argument naming "values" (not one value per column)
  void record(double t, std::initializer_list<double> values) {
    if (values.size() + 1 != names_.size())  // the message is built only on failure
      validate::fail("values", "must have one value per column (" +
                                   std::to_string(names_.size() - 1) + ")");
    cols_[0].push_back(t);
    std::size_t i = 1;
    for (double v : values) cols_[i++].push_back(v);
  }
  /// Appends one row (vector form).
  /// @param t      the time
  /// @param values one value per non-time column
  /// @throws dobc::invalid_argument naming "values" (not one value per column)
  void record(double t, const std::vector<double>& values) {
    if (values.size() + 1 != names_.size())
      validate::fail("values", "must have one value per column (" +
                                   std::to_string(names_.size() - 1) + ")");
    cols_[0].push_back(t);
    for (std::size_t i = 0; i < values.size(); ++i) cols_[i + 1].push_back(values[i]);
  }

  /// @return the number of rows recorded; never throws
  std::size_t rows() const { return cols_[0].size(); }
  /// Reserves room for n rows in every column (no reallocation while recording them).
  /// @param n the number of rows; throws std::length_error or std::bad_alloc as
  ///          std::vector::reserve
  void reserve(std::size_t n) {
    for (auto& c : cols_) c.reserve(n);
  }
  /// @return the column names, `t` first; never throws
  const std::vector<std::string>& names() const { return names_; }
  /// @return the time column; never throws
  const std::vector<double>& time() const { return cols_[0]; }
  /// The series named `name` (throws naming it if absent).
  /// @param name the column name
  /// @return the series
  /// @throws dobc::invalid_argument naming "name" if there is no such column
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return cols_[i];
    validate::fail("name", "no column named " + name);
  }
  /// The series at column index i (0 is `t`).
  /// @param i the column index
  /// @return the series
  /// @throws std::out_of_range if i >= names().size()
  const std::vector<double>& column(std::size_t i) const { return cols_.at(i); }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
};

/// Writes a Log as CSV: a header row of column names (`t` first, or `x_name`), then one row per
/// sample, full double precision. Throws dobc::invalid_argument naming `path` if it cannot be
/// written.
/// @param path   the file to write
/// @param log    the log
/// @param x_name the name of the first column in the header (`omega` for a frequency response
///               whose "time" column holds ω; default the log's own `t`)
/// @throws dobc::invalid_argument naming "path" (cannot be opened, or the write failed)
inline void write_csv(const std::string& path, const Log& log, const std::string& x_name = "") {
  std::ofstream f(path);
  validate::require(static_cast<bool>(f), "path", "cannot open " + path + " for writing");
  const auto& names = log.names();
  for (std::size_t i = 0; i < names.size(); ++i)
    f << (i ? "," : "") << (i == 0 && !x_name.empty() ? x_name : names[i]);
  f << '\n' << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (std::size_t r = 0; r < log.rows(); ++r) {
    for (std::size_t i = 0; i < names.size(); ++i) f << (i ? "," : "") << log.column(i)[r];
    f << '\n';
  }
  validate::require(static_cast<bool>(f), "path", "write failed for " + path);
}

/// Writes the `.meta` file beside a figure's CSV (read by scripts/plot_figures.py): a line
/// `title = <title>`, then `lines` verbatim (further `key = value` lines: `ylabel.<panel>`,
/// `ylim.<panel> = lo, hi`, `xlabel`), each ending in a newline.
/// @param path  the file to write
/// @param title the figure title
/// @param lines further `key = value` lines (may be empty)
/// @throws dobc::invalid_argument naming "path" (cannot be opened, or the write failed)
inline void write_meta(const std::string& path, const std::string& title,
                       const std::string& lines = "") {
  std::ofstream f(path);
  validate::require(static_cast<bool>(f), "path", "cannot open " + path + " for writing");
  f << "title = " << title << '\n' << lines;
  validate::require(static_cast<bool>(f), "path", "write failed for " + path);
}

/// `key = value` lines for summary.txt, in insertion order.
class Summary {
 public:
  /// Adds `key = value` with 10 significant digits.
  /// @param key   the key
  /// @param value the value; never throws (beyond std::bad_alloc)
  void add(const std::string& key, double value) {
    std::ostringstream os;
    os << std::setprecision(10) << value;
    lines_.emplace_back(key, os.str());
  }
  /// Adds `key = value` verbatim.
  /// @param key   the key
  /// @param value the value; never throws (beyond std::bad_alloc)
  void add(const std::string& key, const std::string& value) { lines_.emplace_back(key, value); }
  /// Writes the lines to a file (replacing it).
  /// @param path the file to write
  /// @throws dobc::invalid_argument naming "path" if it cannot be opened
  void write(const std::string& path) const {
    std::ofstream f(path);
    validate::require(static_cast<bool>(f), "path", "cannot open " + path + " for writing");
    for (const auto& kv : lines_) f << kv.first << " = " << kv.second << '\n';
  }
  /// @return the (key, value) lines in insertion order; never throws
  const std::vector<std::pair<std::string, std::string>>& lines() const { return lines_; }

 private:
  std::vector<std::pair<std::string, std::string>> lines_;
};

}  // namespace sim
}  // namespace dobc
