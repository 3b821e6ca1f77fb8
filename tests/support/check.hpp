#pragma once
// Minimal checks for dobc's plain test executables (no framework): each failed check prints
// file:line and the values; `return dobc_test::report("name");` prints "N passed, N failed"
// and gives the exit code.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dobc/core/error.hpp"

namespace dobc_test {
inline int& passed() { static int n = 0; return n; }
inline int& failed() { static int n = 0; return n; }

// The message is a plain `const char*` (CHECK passes the expression's text): a check allocates
// nothing of its own, so `CHECK(guard.count() == 0)` in an allocation test counts only what the
// code under test allocates (a std::string of the text could be built before the count is read).
inline void record(bool ok, const char* file, int line, const char* msg) {
  if (ok) {
    ++passed();
  } else {
    ++failed();
    std::printf("FAIL %s:%d: %s\n", file, line, msg);
  }
}
inline void record(bool ok, const char* file, int line, const std::string& msg) {
  record(ok, file, line, msg.c_str());
}

inline bool near(double a, double b, double abs_tol, double rel_tol = 0.0) {
  if (!std::isfinite(a) || !std::isfinite(b)) return false;
  return std::abs(a - b) <= abs_tol + rel_tol * std::abs(b);
}

// |a - b| <= tol
inline void check_near(const char* file, int line, const char* text, double a, double b,
                       double tol) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "CHECK_NEAR(%s): got %.12g, expected %.12g (abs tol %.3g)", text,
                a, b, tol);
  record(near(a, b, tol), file, line, buf);
}
// |a - b| <= rel |b|
inline void check_rel(const char* file, int line, const char* text, double a, double b,
                      double rel) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "CHECK_REL(%s): got %.12g, expected %.12g (rel tol %.3g)", text,
                a, b, rel);
  record(near(a, b, 0.0, rel), file, line, buf);
}

inline int report(const char* name) {
  std::printf("%s: %d passed, %d failed\n", name, passed(), failed());
  return failed() == 0 ? 0 : 1;
}

// Runs `f`, expects dobc::invalid_argument whose message starts with "dobc: " and contains
// `needle` (the parameter name).
inline bool throws_naming(const std::function<void()>& f, const std::string& needle,
                          std::string* got = nullptr) {
  try {
    f();
  } catch (const dobc::invalid_argument& e) {
    const std::string m = e.what();
    if (got) *got = m;
    return m.rfind("dobc: ", 0) == 0 && m.find(needle) != std::string::npos;
  } catch (...) {
    return false;
  }
  return false;
}
// max |a - b| / max |b| over two recorded signals (infinite if their lengths differ or b is 0)
inline double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0, m = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    e = std::max(e, std::abs(a[i] - b[i]));
    m = std::max(m, std::abs(b[i]));
  }
  return (a.size() == b.size() && m > 0.0) ? e / m : std::numeric_limits<double>::infinity();
}
}  // namespace dobc_test

#define CHECK(...) ::dobc_test::record((__VA_ARGS__), __FILE__, __LINE__, #__VA_ARGS__)
#define CHECK_NEAR(...) ::dobc_test::check_near(__FILE__, __LINE__, #__VA_ARGS__, __VA_ARGS__)
#define CHECK_REL(...) ::dobc_test::check_rel(__FILE__, __LINE__, #__VA_ARGS__, __VA_ARGS__)
#define CHECK_THROWS_NAMING(stmt, needle)                                                 \
  do {                                                                                    \
    std::string dobc_got_;                                                                \
    const bool dobc_ok_ = ::dobc_test::throws_naming([&] { stmt; }, (needle), &dobc_got_); \
    ::dobc_test::record(dobc_ok_, __FILE__, __LINE__,                                     \
                        std::string(#stmt " should throw dobc::invalid_argument naming '") + \
                            (needle) + "', got: '" + dobc_got_ + "'");                    \
  } while (0)
// CHECK_LT(a, b): a < b, printing both values (a fixed buffer: allocates nothing).
#define CHECK_LT(a, b)                                                                         \
  do {                                                                                         \
    char buf_[256];                                                                            \
    std::snprintf(buf_, sizeof buf_, "%s < %s: got %.4g, bound %.4g", #a, #b, double(a),       \
                  double(b));                                                                  \
    ::dobc_test::record(double(a) < double(b), __FILE__, __LINE__, buf_);                        \
  } while (0)
