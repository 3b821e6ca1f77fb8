#pragma once
/// @file
/// Command line of the example binaries: `chNN_<topic> [--out DIR]`.
#include <cstring>
#include <filesystem>
#include <string>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace sim {

/// Returns the output directory (`--out DIR`, default `default_dir`), created if needed.
/// @param argc        main()'s argc
/// @param argv        main()'s argv
/// @param default_dir the directory without `--out`
/// @return the output directory (it exists on return)
/// @throws dobc::invalid_argument naming "--out" (no directory after it) or naming the
///         unknown argument itself; std::filesystem::filesystem_error if the directory cannot
///         be created
inline std::string output_dir(int argc, char** argv, const std::string& default_dir) {
  std::string dir = default_dir;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0) {
      validate::require(i + 1 < argc, "--out", "needs a directory");
      dir = argv[++i];
    } else {
      validate::fail(argv[i], "unknown argument (usage: [--out DIR])");
    }
  }
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace sim
}  // namespace dobc
