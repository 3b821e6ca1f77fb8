# Header-only mode: including a header compiles none of the design-time kernels (issue 28).
# A kernel (DOBC_KERNEL) or an entry point that calls one (DOBC_LAZY) is a function template
# `template <int = 0>`, compiled only where it is called; a function or a class member that is
# not a template, and calls one, makes every translation unit that includes its header compile
# the kernels behind it (core/config.hpp). GCC reports no instantiations, so this check compiles
# `#include <HEADER>` (nothing else) with clang and its -ftime-trace at granularity 0, which
# records every function instantiation, and fails when one is a dobc function template
# instantiated with the single argument <0> (a kernel or an entry point).
#   cmake -DCLANG=<clang++> -DSOURCE_DIR=<dobc> -DEIGEN_DIR=<eigen include> -DWORK_DIR=<dir>
#         -DHEADER=dobc/dobc.hpp -P check_lazy_kernels.cmake
file(MAKE_DIRECTORY ${WORK_DIR})
string(MAKE_C_IDENTIFIER ${HEADER} id)
set(src ${WORK_DIR}/${id}.cpp)
file(WRITE ${src} "#include <${HEADER}>\n")
execute_process(
  COMMAND ${CLANG} -std=c++17 -O0 -I${SOURCE_DIR}/include -isystem ${EIGEN_DIR}
          -ftime-trace -ftime-trace-granularity=0 -c ${src} -o ${WORK_DIR}/${id}.o
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_lazy_kernels: ${HEADER} does not compile with ${CLANG}:\n${err}")
endif()
set(trace ${WORK_DIR}/${id}.json)
if(NOT EXISTS ${trace})
  message(FATAL_ERROR "check_lazy_kernels: ${CLANG} wrote no time trace (${trace})")
endif()
file(READ ${trace} text)
# every function instantiation of the trace (the check of the check: there are thousands)
string(REGEX MATCHALL "\"InstantiateFunction\",\"args\":{\"detail\":\"[^\"]*\"" all "${text}")
list(LENGTH all n_all)
if(n_all LESS 100)
  message(FATAL_ERROR "check_lazy_kernels: only ${n_all} function instantiations in the trace "
                      "of ${HEADER}: not the trace format this check reads")
endif()
string(REGEX MATCHALL "\"InstantiateFunction\",\"args\":{\"detail\":\"dobc::[^\"<]*<0>\"" bad "${text}")
list(REMOVE_DUPLICATES bad)
list(LENGTH bad n_bad)
if(n_bad GREATER 0)
  string(REPLACE ";" "\n  " list "${bad}")
  message(FATAL_ERROR "check_lazy_kernels: including ${HEADER} alone instantiates ${n_bad} "
                      "design-time kernels or entry points (a caller that is not a template; "
                      "make it DOBC_LAZY, core/config.hpp):\n  ${list}")
endif()
message(STATUS "check_lazy_kernels: ${HEADER}: ${n_all} function instantiations, no kernel")
