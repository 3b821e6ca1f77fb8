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
  Log() : names_{"t"}, cols_(1) {}
  explicit Log(std::initializer_list<std::string> names) : Log() {
    for (const auto& n : names) add_column(n);
  }
  explicit Log(const std::vector<std::string>& names) : Log() {
    for (const auto& n : names) add_column(n);
  }

  /// Adds a column (before any row is recorded); returns its index.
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
  void record(double t, std::initializer_list<double> values) {
    if (values.size() + 1 != names_.size())  // the message is built only on failure
      validate::fail("values", "must have one value per column (" +
                                   std::to_string(names_.size() - 1) + ")");
    cols_[0].push_back(t);
    std::size_t i = 1;
    for (double v : values) cols_[i++].push_back(v);
  }
  void record(double t, const std::vector<double>& values) {
    if (values.size() + 1 != names_.size())
      validate::fail("values", "must have one value per column (" +
                                   std::to_string(names_.size() - 1) + ")");
    cols_[0].push_back(t);
    for (std::size_t i = 0; i < values.size(); ++i) cols_[i + 1].push_back(values[i]);
  }

  std::size_t rows() const { return cols_[0].size(); }
  /// Reserves room for n rows in every column (no reallocation while recording them).
  void reserve(std::size_t n) {
    for (auto& c : cols_) c.reserve(n);
  }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& time() const { return cols_[0]; }
  /// The series named `name` (throws naming it if absent).
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return cols_[i];
    validate::fail("name", "no column named " + name);
  }
  const std::vector<double>& column(std::size_t i) const { return cols_.at(i); }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
};

/// Writes a Log as CSV: a header row of column names (`t` first), then one row per sample,
/// full double precision. Throws dobc::invalid_argument naming `path` if it cannot be written.
inline void write_csv(const std::string& path, const Log& log) {
  std::ofstream f(path);
  validate::require(static_cast<bool>(f), "path", "cannot open " + path + " for writing");
  const auto& names = log.names();
  for (std::size_t i = 0; i < names.size(); ++i) f << (i ? "," : "") << names[i];
  f << '\n' << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (std::size_t r = 0; r < log.rows(); ++r) {
    for (std::size_t i = 0; i < names.size(); ++i) f << (i ? "," : "") << log.column(i)[r];
    f << '\n';
  }
  validate::require(static_cast<bool>(f), "path", "write failed for " + path);
}

/// `key = value` lines for summary.txt, in insertion order.
class Summary {
 public:
  void add(const std::string& key, double value) {
    std::ostringstream os;
    os << std::setprecision(10) << value;
    lines_.emplace_back(key, os.str());
  }
  void add(const std::string& key, const std::string& value) { lines_.emplace_back(key, value); }
  void write(const std::string& path) const {
    std::ofstream f(path);
    validate::require(static_cast<bool>(f), "path", "cannot open " + path + " for writing");
    for (const auto& kv : lines_) f << kv.first << " = " << kv.second << '\n';
  }
  const std::vector<std::pair<std::string, std::string>>& lines() const { return lines_; }

 private:
  std::vector<std::pair<std::string, std::string>> lines_;
};

}  // namespace sim
}  // namespace dobc
