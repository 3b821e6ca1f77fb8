// dobc::compiled: the design-time kernels of dobc (every function introduced by DOBC_KERNEL in
// the headers: eigenvalues, matrix exponentials and discretisations, placement, CARE / LQR,
// Lyapunov, compensation gains, PBH tests, frequency and step responses), compiled once, in
// dynamic-size double. Built with DOBC_BUILDING_COMPILED_LIB (dobc/core/config.hpp): here the
// kernels are plain functions with their definitions; the users of the library (DOBC_COMPILED_LIB)
// see their declarations only. Including the umbrella header defines every kernel of the library.
#include "dobc/dobc.hpp"
