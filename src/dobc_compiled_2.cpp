// dobc::compiled, part 2: the kernels of design/care.hpp, lqr.hpp, controllability.hpp and
// lyapunov.hpp (Schur, SVD and QR based). src/dobc_compiled.cpp says how the parts are built.
#define DOBC_COMPILED_PART 2
#include "dobc/dobc.hpp"
