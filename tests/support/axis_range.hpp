#pragma once
// Figure fidelity (issue 9): the curves of a reproduced figure stay inside the book's axis
// ranges (the tick labels printed around each caption of the book).
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "dobc/sim/log.hpp"
#include "support/check.hpp"

namespace dobc_test {

/// min and max of the columns `cols` of a log.
struct Range {
  double lo = 1e300, hi = -1e300;
};
inline Range column_range(const dobc::sim::Log& log, const std::vector<std::string>& cols) {
  Range r;
  for (const auto& c : cols)
    for (double v : log.column(c)) {
      r.lo = std::min(r.lo, v);
      r.hi = std::max(r.hi, v);
    }
  return r;
}

/// Records one check: every sample of `cols` lies in the book's axis range [lo, hi] of the
/// panel `panel`.
inline void check_axis_range(const char* file, int line, const std::string& panel,
                             const dobc::sim::Log& log, const std::vector<std::string>& cols,
                             double lo, double hi) {
  const Range r = column_range(log, cols);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: curves span [%.6g, %.6g], book axis [%.6g, %.6g]",
                panel.c_str(), r.lo, r.hi, lo, hi);
  record(r.lo >= lo && r.hi <= hi, file, line, buf);
}

}  // namespace dobc_test

// CHECK_AXIS_RANGE(panel, log, lo, hi, "column", ...)
#define CHECK_AXIS_RANGE(panel, log, lo, hi, ...) \
  ::dobc_test::check_axis_range(__FILE__, __LINE__, panel, log, {__VA_ARGS__}, lo, hi)
