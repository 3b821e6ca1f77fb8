// dobc::compiled, part 3: the kernels of design/place.hpp, ackermann.hpp, compensation_gain.hpp
// and lti/frequency_response.hpp, step_response.hpp. src/dobc_compiled.cpp says how the parts
// are built.
#define DOBC_COMPILED_PART 3
#include "dobc/dobc.hpp"
