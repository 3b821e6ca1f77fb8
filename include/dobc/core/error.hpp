#pragma once
/// @file
/// The one exception type of dobc.
#include <stdexcept>
#include <string>

namespace dobc {

/// Thrown at construction or configuration time when a parameter is invalid.
/// The message always starts with "dobc: " followed by the parameter name, e.g.
/// "dobc: dt: must be > 0 (got -0.1)". Run-time `step()` functions never throw.
class invalid_argument : public std::invalid_argument {
 public:
  /// @param what the full message, "dobc: <parameter>: <what is wrong>"
  explicit invalid_argument(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace dobc
