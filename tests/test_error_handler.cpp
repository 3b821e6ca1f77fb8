// The construction-time error path with C++ exceptions (issue 29, docs/embedded.md): the
// message has the form "dobc: <parameter>: <what is wrong>" and is thrown as
// dobc::invalid_argument; an installed error handler (the path without exceptions) is not
// called; set_error_handler returns the previous handler. The path without exceptions runs
// in tests/embedded/host_check.cpp (ctest embedded_host_*).
#include <string>

#include "dobc/core/validate.hpp"
#include "support/check.hpp"

namespace {
int calls = 0;
void counting_handler(const char*) noexcept { ++calls; }
void other_handler(const char*) noexcept {}
}  // namespace

int main() {
  static_assert(DOBC_HAS_EXCEPTIONS == 1, "this test is the build with exceptions");
  CHECK(dobc::get_error_handler() == nullptr);
  CHECK(dobc::set_error_handler(counting_handler) == nullptr);
  CHECK(dobc::get_error_handler() == counting_handler);
  CHECK(dobc::set_error_handler(other_handler) == counting_handler);
  CHECK(dobc::set_error_handler(counting_handler) == other_handler);

  // with exceptions, fail() throws the message, and the handler is not called
  std::string got;
  try {
    dobc::validate::positive(-0.1, "dt");
  } catch (const dobc::invalid_argument& e) {
    got = e.what();
  }
  CHECK(got == "dobc: dt: must be finite and > 0 (got -0.1)");
  CHECK_THROWS_NAMING(dobc::validate::require(false, "Ts", "must be > 0"), "Ts: must be > 0");
  CHECK_THROWS_NAMING(dobc::validate::shape(Eigen::Matrix2d::Zero(), 3, 2, "A"),
                      "dobc: A: must be 3x2 (got 2x2)");
  CHECK(calls == 0);
  // nullptr restores the default
  CHECK(dobc::set_error_handler(nullptr) == counting_handler);
  CHECK(dobc::get_error_handler() == nullptr);
  return dobc_test::report("test_error_handler");
}
