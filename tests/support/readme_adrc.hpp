#pragma once
// The README's ADRC loop (docs/snippets/loop_quickstart.cpp): LinearEso<2> exact ZOH,
// omega_o = 40, b0 = 0.5, omega_c = 10, saturation +-50, Ts = 1 ms; the settings the tests of that
// loop share (the snippet and benchmarks/bench_float_adrc.cpp spell them out: they stand alone).
#include "dobc/controllers/adrc.hpp"

namespace dobc_test {

inline dobc::AdrcSettings readme_adrc_settings() {
  dobc::AdrcSettings s;
  s.b0 = 0.5;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = 1e-3;
  s.u_min = -50.0;
  s.u_max = 50.0;
  return s;
}

}  // namespace dobc_test
