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
  # definitions; every other test links the compiled kernels (DOBC_PROJECT_LINK). Two kernel
  # tests link the compiled kernels too (issue 28: 55 and 112 CPU-s header-only, 21 and 14
  # compiled): every kernel they call is instantiated header-only by another kernel test
  # (care's by test_design_scipy_care, _lqr and _lyapunov; the PBH kernels behind the
  # controllability / stabilisability margins by place and care in test_design_scipy_place and
  # _scipy_care; controllability_condition by test_design_place): docs/design.md, "Compile time"
  set(DOBC_KERNEL_TESTS_COMPILED test_design_care test_design_controllability)
  if((name MATCHES "^test_design_" AND NOT name IN_LIST DOBC_KERNEL_TESTS_COMPILED)
     OR name STREQUAL "test_lti_c2d" OR name STREQUAL "test_lti_state_space")
    target_link_libraries(${name} PRIVATE dobc::dobc)
    # -O1: these TUs exist to compile the kernels themselves, and their run time is small.
    # GCC gives x86-64 the same floating-point results at -O1 as at -O3 (no FMA contraction
    # without -mfma, no reassociation without -ffast-math); test_design_place took 128 CPU-s at
    # -O3 and 75 at -O1 (issue 28, docs/benchmarks.md). The kernels' optimised build is the
    # library's (-O2), which every other test links.
    target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  else()
    target_link_libraries(${name} PRIVATE ${DOBC_PROJECT_LINK})
    dobc_use_pch(${name})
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

# Header-only mode: including the umbrella header compiles no design-time kernel (issue 28;
# core/config.hpp, DOBC_LAZY). The check reads clang's -ftime-trace (GCC lists no
# instantiations); scripts/install-deps.sh installs clang for the test suite.
find_program(DOBC_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
if(DOBC_CLANGXX)
  add_test(NAME header_only_lazy_kernels
    COMMAND ${CMAKE_COMMAND} -DCLANG=${DOBC_CLANGXX} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DEIGEN_DIR=${EIGEN3_INCLUDE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/lazy_kernels
            -DHEADER=dobc/dobc.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/lazy/check_lazy_kernels.cmake)
else()
  message(STATUS "dobc: clang++ not found: the test header_only_lazy_kernels is not registered")
endif()

# The installed package works for a downstream project: install into a scratch prefix, then
# configure, build and run tests/consumer against it with find_package(dobc CONFIG REQUIRED).
# With the compiled library in this build (which every test links), the check installs this
# build instead of compiling the library once more.
set(DOBC_CONSUMER_MAIN "")
if(DOBC_BUILD_COMPILED_LIB)
  set(DOBC_CONSUMER_MAIN -DMAIN_BINARY_DIR=${PROJECT_BINARY_DIR})
endif()
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
    ${DOBC_CONSUMER_MAIN}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_check.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)

# ---- Embedded (issue 29, docs/embedded.md, tests/embedded/) --------------------------------
# 1. The run-time headers (core, observers, controllers, loop, the delay line) compile alone
#    with -fno-exceptions -fno-rtti, as a firmware build compiles them; DOBC_HOST_ONLY_HEADERS
#    are the ones that do not (design-time or host-only: docs/embedded.md says why).
set(DOBC_HOST_ONLY_HEADERS "")
set(DOBC_NOEXC_SOURCES "")
foreach(h IN LISTS DOBC_PUBLIC_HEADERS)
  if(NOT h MATCHES "^dobc/(core|observers|controllers|loop)/" AND NOT h STREQUAL "dobc/lti/delay_line.hpp")
    continue()
  endif()
  if(h IN_LIST DOBC_HOST_ONLY_HEADERS)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/no_exceptions/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${h}>\n")
  list(APPEND DOBC_NOEXC_SOURCES ${tu})
endforeach()
add_library(dobc_headers_no_exceptions OBJECT ${DOBC_NOEXC_SOURCES})
target_link_libraries(dobc_headers_no_exceptions PRIVATE dobc::dobc)
target_compile_options(dobc_headers_no_exceptions PRIVATE -O0 -fno-exceptions -fno-rtti
                       -Wall -Wextra -Wpedantic)

# 2. The host side: tests/embedded/host_check.cpp, -fno-exceptions -fno-rtti with Eigen's malloc
#    check (assertions on) and every allocation counted; header-only (dobc::compiled is built
#    with exceptions, and every translation unit of a program must agree).
add_executable(embedded_host_check embedded/host_check.cpp)
target_link_libraries(embedded_host_check PRIVATE dobc::dobc)
target_include_directories(embedded_host_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(embedded_host_check PRIVATE -fno-exceptions -fno-rtti -UNDEBUG
                       -Wall -Wextra -Wpedantic)
add_test(NAME embedded_host_run COMMAND embedded_host_check run)
add_test(NAME embedded_host_bad_parameter COMMAND embedded_host_check bad-parameter)
set_tests_properties(embedded_host_bad_parameter PROPERTIES PASS_REGULAR_EXPRESSION
  "handler: dobc: omega_o: must be finite and > 0 \\(got -1\\)")
add_test(NAME embedded_host_handler_returns COMMAND embedded_host_check handler-returns)
set_tests_properties(embedded_host_handler_returns PROPERTIES PASS_REGULAR_EXPRESSION
  "handler returned: dobc: omega_o: must be finite and > 0[^\n]*\nSIGABRT: std::abort")
add_test(NAME embedded_host_default_handler COMMAND embedded_host_check default-handler)
set_tests_properties(embedded_host_default_handler PROPERTIES PASS_REGULAR_EXPRESSION
  "dobc: omega_o: must be finite and > 0 \\(got -1\\)[^\n]*\n.*SIGABRT: std::abort")

# 3. The Cortex-M4F cross build under QEMU, when the toolchain and QEMU are installed
#    (scripts/install-deps.sh installs them; CI runs it): builds tests/embedded/ with its
#    toolchain file, runs the image on mps2-an386 and compares the printed trajectories with
#    the host's double run (tolerance: docs/embedded.md).
find_program(DOBC_ARM_GXX arm-none-eabi-g++)
find_program(DOBC_QEMU_ARM qemu-system-arm)
if(DOBC_ARM_GXX AND DOBC_QEMU_ARM)
  get_target_property(DOBC_EIGEN_DIRS Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  list(GET DOBC_EIGEN_DIRS 0 DOBC_EIGEN_DIR)
  foreach(variant_tol IN ITEMS "double;1e-9" "float;1e-3" "headers;0")
    list(GET variant_tol 0 variant)
    list(GET variant_tol 1 tol)
    # "headers": every run-time header alone for the target (compile only, no QEMU run)
    set(name embedded_qemu_${variant})
    if(variant STREQUAL "headers")
      set(name embedded_arm_headers)
    endif()
    add_test(NAME ${name}
      COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/embedded
        -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/embedded_arm
        -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DEIGEN_DIR=${DOBC_EIGEN_DIR}
        -DQEMU=${DOBC_QEMU_ARM} -DHOST_CHECK=$<TARGET_FILE:embedded_host_check>
        -DVARIANT=${variant} -DTOL=${tol} -P ${CMAKE_CURRENT_SOURCE_DIR}/embedded/run_qemu_check.cmake)
    # both variants build in one scratch tree: one after the other
    set_tests_properties(${name} PROPERTIES TIMEOUT 600 RESOURCE_LOCK dobc_embedded_arm)
  endforeach()
  message(STATUS "dobc: Cortex-M4F check under QEMU: ${DOBC_ARM_GXX}, ${DOBC_QEMU_ARM}")
else()
  message(STATUS "dobc: no arm-none-eabi-g++ or qemu-system-arm: embedded_qemu_* not registered")
endif()
