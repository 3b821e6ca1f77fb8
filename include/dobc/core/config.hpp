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

/// The compiled library is built from several translation units (src/dobc_compiled*.cpp, one
/// per part, so that they compile in parallel); each defines DOBC_COMPILED_PART (1, 2, ...)
/// before it includes dobc, and defines the kernels of that part only. 0 outside the library.
#if defined(DOBC_BUILDING_COMPILED_LIB) && !defined(DOBC_COMPILED_PART)
#define DOBC_COMPILED_PART 1
#endif
#ifndef DOBC_COMPILED_PART
#define DOBC_COMPILED_PART 0
#endif

#if defined(DOBC_COMPILED_LIB) && !defined(DOBC_BUILDING_COMPILED_LIB)
/// 1 when this translation unit compiles the design-time kernels of part k of the compiled
/// library (header-only mode: every part; the library itself: the part it builds), 0 when it
/// only declares them (a user of dobc::compiled). A header's kernels belong to one part.
#define DOBC_DESIGN_DEFINITIONS_OF(k) 0
#elif defined(DOBC_BUILDING_COMPILED_LIB)
#define DOBC_DESIGN_DEFINITIONS_OF(k) (DOBC_COMPILED_PART == (k))
#else
#define DOBC_DESIGN_DEFINITIONS_OF(k) 1
#endif
/// 1 where the kernels of some part are defined (header-only mode, or any part of the library):
/// for templates that only kernels use.
#if defined(DOBC_COMPILED_LIB) && !defined(DOBC_BUILDING_COMPILED_LIB)
#define DOBC_DESIGN_DEFINITIONS_ANY 0
#else
#define DOBC_DESIGN_DEFINITIONS_ANY 1
#endif
/// The kernels of part 1 (the default part): 1 where they are defined (header-only mode, or
/// src/dobc_compiled.cpp), 0 where they are only declared.
#define DOBC_DESIGN_DEFINITIONS DOBC_DESIGN_DEFINITIONS_OF(1)

#if defined(DOBC_COMPILED_LIB)
/// Introduces a design-time kernel: `template <int = 0>` header-only (compiled where it is
/// called), nothing with the compiled library (a plain function, defined once in it).
#define DOBC_KERNEL
#else
#define DOBC_KERNEL template <int = 0>
#endif

/// Introduces a header function that is not itself a kernel but calls one (a thin entry point,
/// a helper of a kernel): `template <int = 0>` in both modes. A function or a class member that
/// is not a template compiles every template its body calls wherever its header is included,
/// used or not: in header-only mode, one such entry point makes every translation unit that
/// includes its header compile the kernels behind it (the umbrella header took 34 CPU-s with
/// GCC 12 for that reason, 2 s in compiled mode). A class whose members call kernels is a class
/// template for the same reason (analysis::SisoLoop).
#define DOBC_LAZY template <int = 0>

/// 1 when the translation unit is compiled with C++ exceptions (the default), 0 under
/// `-fno-exceptions`. Code that catches an exception (to add context to a message) guards the
/// `try` / `catch` with it; without exceptions a construction-time error goes to the error
/// handler of core/error.hpp instead of being thrown. A user may define it (0 or 1) beforehand.
#ifndef DOBC_HAS_EXCEPTIONS
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define DOBC_HAS_EXCEPTIONS 1
#else
#define DOBC_HAS_EXCEPTIONS 0
#endif
#endif
