# Locates SUNDIALS' CVODE (Debian: libsundials-dev) and sets DOBC_SUNDIALS_FOUND,
# DOBC_SUNDIALS_INCLUDE_DIRS and DOBC_SUNDIALS_LIBRARIES. Prefers SUNDIALS' own CMake
# package; falls back to a plain header/library search (Debian ships no config for some versions).
# The adapter (include/dobc/sundials/cvode.hpp) needs the SUNDIALS >= 6 API (SUNContext).
#
# SUNDIALS 6.4's config (Debian 6.4.1) defines the imported targets SUNDIALS::cvode_shared /
# SUNDIALS::cvode_static and the aliases SUNDIALS::cvode -> SUNDIALS::cvode_shared (likewise
# nvecserial). libsundials_cvode itself contains the serial N_Vector, the dense SUNMatrix, the
# dense SUNLinearSolver and the Newton / fixed-point SUNNonlinearSolvers the adapter uses.
set(DOBC_SUNDIALS_FOUND FALSE)
find_package(SUNDIALS QUIET CONFIG COMPONENTS cvode nvecserial)
if(SUNDIALS_FOUND AND TARGET SUNDIALS::cvode AND TARGET SUNDIALS::nvecserial)
  if(DEFINED SUNDIALS_VERSION AND SUNDIALS_VERSION VERSION_LESS 6.0)
    message(STATUS "dobc: SUNDIALS ${SUNDIALS_VERSION} is too old for the CVODE adapter (needs >= 6)")
  else()
    set(DOBC_SUNDIALS_FOUND TRUE)
    set(DOBC_SUNDIALS_INCLUDE_DIRS "")
    set(DOBC_SUNDIALS_LIBRARIES SUNDIALS::cvode SUNDIALS::nvecserial)
  endif()
else()
  find_path(DOBC_SUNDIALS_INCLUDE_DIR cvode/cvode.h)
  find_path(DOBC_SUNDIALS_CONTEXT_DIR sundials/sundials_context.h)  # SUNDIALS >= 6
  find_library(DOBC_CVODE_LIB sundials_cvode)
  find_library(DOBC_NVECSERIAL_LIB sundials_nvecserial)
  if(DOBC_SUNDIALS_INCLUDE_DIR AND DOBC_SUNDIALS_CONTEXT_DIR AND DOBC_CVODE_LIB
     AND DOBC_NVECSERIAL_LIB)
    set(DOBC_SUNDIALS_FOUND TRUE)
    set(DOBC_SUNDIALS_INCLUDE_DIRS ${DOBC_SUNDIALS_INCLUDE_DIR})
    set(DOBC_SUNDIALS_LIBRARIES ${DOBC_CVODE_LIB} ${DOBC_NVECSERIAL_LIB})
  endif()
endif()
