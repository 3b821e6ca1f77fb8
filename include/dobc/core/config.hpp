#pragma once
/// @file
/// Header-only (default) or compiled design-time code.
///
/// dobc's design-time numerics (eigenvalues and Hurwitz checks, matrix exponentials and
/// discretisations, pole placement, CARE / LQR, Lyapunov and Sylvester equations, compensation
/// gains, controllability tests, frequency and step responses) run once per construction, in
/// dynamic-size double, behind thin fixed-size entry points: one compiled function serves every
/// size. Each of those dynamic-size functions (the "kernels") is introduced by DOBC_KERNEL and
/// its definition is guarded by DOBC_DESIGN_DEFINITIONS:
///
/// - Header-only (the default, nothing defined): DOBC_KERNEL is `template <int = 0>`, so a
///   kernel is compiled by the translation units that call it, and only by those.
/// - Compiled (`DOBC_COMPILED_LIB` defined, which linking the CMake target `dobc::compiled`
///   does): DOBC_KERNEL is empty and the headers only declare the kernels, plain functions
///   defined once in the library `dobc_compiled` (src/dobc_compiled.cpp, built with
///   `DOBC_BUILDING_COMPILED_LIB`). A user translation unit then compiles only the per-sample
///   code (header-only and inlined as always) and the thin entry points.
///
/// Every translation unit of a program must agree: either all link `dobc::compiled` (which
/// defines the macro for its users) or none defines it.
#if defined(DOBC_BUILDING_COMPILED_LIB) && !defined(DOBC_COMPILED_LIB)
#define DOBC_COMPILED_LIB 1
#endif

#if defined(DOBC_COMPILED_LIB) && !defined(DOBC_BUILDING_COMPILED_LIB)
/// 1 when this translation unit compiles the design-time kernels (header-only mode, or the
/// compiled library itself), 0 when it only declares them (a user of dobc::compiled).
#define DOBC_DESIGN_DEFINITIONS 0
#else
#define DOBC_DESIGN_DEFINITIONS 1
#endif

#if defined(DOBC_COMPILED_LIB)
/// Introduces a design-time kernel: `template <int = 0>` header-only (compiled where it is
/// called), nothing with the compiled library (a plain function, defined once in it).
#define DOBC_KERNEL
#else
#define DOBC_KERNEL template <int = 0>
#endif
