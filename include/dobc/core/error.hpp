#pragma once
/// @file
/// The one exception type of dobc, and the error handler that takes its place when C++
/// exceptions are off (`-fno-exceptions`, DOBC_HAS_EXCEPTIONS == 0: docs/embedded.md).
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "dobc/core/config.hpp"

namespace dobc {

/// Thrown at construction or configuration time when a parameter is invalid.
/// The message always starts with "dobc: " followed by the parameter name, e.g.
/// "dobc: dt: must be > 0 (got -0.1)". Run-time `step()` functions never throw.
class invalid_argument : public std::invalid_argument {
 public:
  /// @param what the full message, "dobc: <parameter>: <what is wrong>"
  explicit invalid_argument(const std::string& what) : std::invalid_argument(what) {}
};

/// A construction-time error handler for builds without exceptions: called with the message
/// that would have been thrown ("dobc: <parameter>: <what is wrong>", a NUL-terminated string
/// valid during the call). Contract: it does not return (it resets the MCU, halts in a safe
/// state, or ends the program: std::abort, std::_Exit, a watchdog reset, a longjmp to a
/// recovery point outside the constructing code). If it returns anyway, dobc calls
/// std::abort(): the half-built object is never used.
using error_handler = void (*)(const char* message) noexcept;

namespace detail {
/// The default handler: writes the message and a newline to stderr with std::fputs (unless
/// DOBC_NO_STDIO is defined, for firmware without a C stdio), then calls std::abort().
/// @param message the error message
[[noreturn]] inline void default_error_handler(const char* message) noexcept {
#ifndef DOBC_NO_STDIO
  std::fputs(message, stderr);
  std::fputs("\n", stderr);
#else
  (void)message;
#endif
  std::abort();
}
/// The installed handler (nullptr: the default). One per program (an inline variable).
inline std::atomic<error_handler> installed_error_handler{nullptr};
}  // namespace detail

/// Installs the handler that receives construction-time errors when exceptions are off
/// (DOBC_HAS_EXCEPTIONS == 0); with exceptions they are thrown as dobc::invalid_argument and
/// the handler is not called. Install it once at start-up, before the first dobc component is
/// constructed.
/// @param h the new handler; nullptr restores the default (message to stderr, std::abort)
/// @return the previous handler (nullptr: it was the default)
inline error_handler set_error_handler(error_handler h) noexcept {
  return detail::installed_error_handler.exchange(h);
}

/// The handler installed by set_error_handler() (nullptr: the default).
/// @return the installed handler, or nullptr
inline error_handler get_error_handler() noexcept {
  return detail::installed_error_handler.load();
}

namespace detail {
/// Reports a construction-time error: throws dobc::invalid_argument(message) with exceptions,
/// otherwise calls the installed handler (or the default) and, should it return, std::abort().
/// @param message the full message, "dobc: <parameter>: <what is wrong>"
[[noreturn]] inline void raise_error(const std::string& message) {
#if DOBC_HAS_EXCEPTIONS
  throw ::dobc::invalid_argument(message);
#else
  const error_handler h = installed_error_handler.load();
  if (h) h(message.c_str());
  else default_error_handler(message.c_str());
  std::abort();  // the handler returned: its contract says it must not
#endif
}
}  // namespace detail

}  // namespace dobc
