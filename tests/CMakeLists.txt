# Every tests/test_*.cpp is one plain executable registered with ctest (no framework).
# Files named test_sundials_*.cpp need the CVODE adapter and are built only when it exists.
file(GLOB DOBC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS DOBC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_sundials_" AND NOT DOBC_HAVE_SUNDIALS)
    message(STATUS "dobc: skipping ${name} (no SUNDIALS)")
    continue()
  endif()
  add_executable(${name} ${src})
  # the design-time kernel tests (design/, lti c2d and state-space) check the header-only
  # definitions; every other test links the compiled kernels (DOBC_PROJECT_LINK)
  if(name MATCHES "^test_design_" OR name STREQUAL "test_lti_c2d" OR name STREQUAL "test_lti_state_space")
    target_link_libraries(${name} PRIVATE dobc::dobc)
  else()
    target_link_libraries(${name} PRIVATE ${DOBC_PROJECT_LINK})
  endif()
  if(name MATCHES "^test_sundials_")
    target_link_libraries(${name} PRIVATE dobc::sundials)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # tests/data (recorded reference data, e.g. SciPy's own test cases) for support/scipy_cases.hpp
  target_compile_definitions(${name} PRIVATE DOBC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  add_test(NAME ${name} COMMAND ${name})
endforeach()

# DOBC_BUILD_HEADER_CHECKS=OFF (the "sanitize" preset) skips the header, compile-fail and
# install checks below: they only compile, so a sanitizer build has nothing to add there.
option(DOBC_BUILD_HEADER_CHECKS "Header self-containment, compile-fail and install checks" ON)
if(NOT DOBC_BUILD_HEADER_CHECKS)
  return()
endif()

# Every public header compiles on its own (one translation unit per header).
file(GLOB_RECURSE DOBC_PUBLIC_HEADERS CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/dobc/*.hpp)
set(DOBC_SELF_SOURCES "")
foreach(h IN LISTS DOBC_PUBLIC_HEADERS)
  if(h MATCHES "^dobc/sundials/" AND NOT DOBC_HAVE_SUNDIALS)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/self_contained/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${h}>\n#include <${h}>\n")
  list(APPEND DOBC_SELF_SOURCES ${tu})
endforeach()
add_library(dobc_headers_self_contained OBJECT ${DOBC_SELF_SOURCES})
target_link_libraries(dobc_headers_self_contained PRIVATE dobc::dobc)
if(DOBC_HAVE_SUNDIALS)
  target_link_libraries(dobc_headers_self_contained PRIVATE dobc::sundials)
endif()
# only the compilation matters here: no optimisation keeps this check cheap
target_compile_options(dobc_headers_self_contained PRIVATE -O0 -Wall -Wextra -Wpedantic)

# "Fail tests": every tests/fail/*.cpp must NOT compile (misuse caught at compile time), and
# the compiler's message must match its "// EXPECT-ERROR: <regex>" line.
file(GLOB DOBC_FAIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fail/*.cpp)
foreach(src IN LISTS DOBC_FAIL_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(fail_${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(fail_${name} PRIVATE dobc::dobc)
  add_test(NAME compile_fail_${name}
           COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${CMAKE_BINARY_DIR} -DTARGET=fail_${name}
                   -DSOURCE=${src} -P ${CMAKE_CURRENT_SOURCE_DIR}/fail/check_compile_fail.cmake)
  # builds inside the test tree: never beside another build step
  set_tests_properties(compile_fail_${name} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endforeach()

# The installed package works for a downstream project: install into a scratch prefix, then
# configure, build and run tests/consumer against it with find_package(dobc CONFIG REQUIRED).
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_check.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)
