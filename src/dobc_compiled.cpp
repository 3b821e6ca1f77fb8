// dobc::compiled: the design-time kernels of dobc (every function introduced by DOBC_KERNEL in
// the headers: eigenvalues, matrix exponentials and discretisations, placement, CARE / LQR,
// Lyapunov, compensation gains, PBH tests, frequency and step responses), compiled once, in
// dynamic-size double. Built with DOBC_BUILDING_COMPILED_LIB (dobc/core/config.hpp): here the
// kernels are plain functions with their definitions; the users of the library (DOBC_COMPILED_LIB)
// see their declarations only. The library is three translation units, so that a parallel build
// compiles them side by side: each includes the umbrella header with DOBC_COMPILED_PART set and
// defines the kernels of its part (a header's #if DOBC_DESIGN_DEFINITIONS_OF(k) blocks; a plain
// #if DOBC_DESIGN_DEFINITIONS is part 1). This file is part 1: every kernel not in part 2
// (src/dobc_compiled_2.cpp) or part 3 (src/dobc_compiled_3.cpp).
#define DOBC_COMPILED_PART 1
#include "dobc/dobc.hpp"
