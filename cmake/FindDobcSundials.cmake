# Locates SUNDIALS' CVODE (Debian: libsundials-dev) and sets DOBC_SUNDIALS_FOUND,
# DOBC_SUNDIALS_INCLUDE_DIRS and DOBC_SUNDIALS_LIBRARIES. Prefers SUNDIALS' own CMake
# package; falls back to a plain header/library search (Debian ships no config for some versions).
set(DOBC_SUNDIALS_FOUND FALSE)
find_package(SUNDIALS QUIET CONFIG COMPONENTS cvode nvecserial)
if(SUNDIALS_FOUND AND TARGET SUNDIALS::cvode)
  set(DOBC_SUNDIALS_FOUND TRUE)
  set(DOBC_SUNDIALS_INCLUDE_DIRS "")
  set(DOBC_SUNDIALS_LIBRARIES SUNDIALS::cvode SUNDIALS::nvecserial)
else()
  find_path(DOBC_SUNDIALS_INCLUDE_DIR cvode/cvode.h)
  find_library(DOBC_CVODE_LIB sundials_cvode)
  find_library(DOBC_NVECSERIAL_LIB sundials_nvecserial)
  if(DOBC_SUNDIALS_INCLUDE_DIR AND DOBC_CVODE_LIB AND DOBC_NVECSERIAL_LIB)
    set(DOBC_SUNDIALS_FOUND TRUE)
    set(DOBC_SUNDIALS_INCLUDE_DIRS ${DOBC_SUNDIALS_INCLUDE_DIR})
    set(DOBC_SUNDIALS_LIBRARIES ${DOBC_CVODE_LIB} ${DOBC_NVECSERIAL_LIB})
  endif()
endif()
