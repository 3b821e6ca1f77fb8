cmake_minimum_required(VERSION 3.25)
project(dobc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Disturbance observers and disturbance-observer-based control (header-only)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(DOBC_IS_TOP_LEVEL ON)
else()
  set(DOBC_IS_TOP_LEVEL OFF)
endif()

# Tests: on by default at the top level, unless CMake's standard BUILD_TESTING is OFF (a parent
# project's -DBUILD_TESTING=OFF, or the command line's); an explicit DOBC_BUILD_TESTS wins.
set(DOBC_BUILD_TESTS_DEFAULT ${DOBC_IS_TOP_LEVEL})
if(DEFINED BUILD_TESTING AND NOT BUILD_TESTING)
  set(DOBC_BUILD_TESTS_DEFAULT OFF)
endif()
option(DOBC_BUILD_TESTS "Build the dobc tests (default: top level and BUILD_TESTING not OFF)"
       ${DOBC_BUILD_TESTS_DEFAULT})
option(DOBC_BUILD_EXAMPLES "Build the dobc example binaries (figures)" ${DOBC_IS_TOP_LEVEL})
option(DOBC_BUILD_BENCHMARKS "Build the dobc benchmarks" ${DOBC_IS_TOP_LEVEL})
option(DOBC_WITH_SUNDIALS "Provide dobc::sundials when SUNDIALS (CVODE) is found" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)  # dobc::sim::sweep runs closed loops on std::thread

# ---- dobc::dobc : the header-only library --------------------------------------------------
add_library(dobc INTERFACE)
add_library(dobc::dobc ALIAS dobc)
target_compile_features(dobc INTERFACE cxx_std_17)
target_include_directories(dobc INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dobc INTERFACE Eigen3::Eigen Threads::Threads)

# ---- dobc::compiled : the optional compiled design-time library ----------------------------
# As fmt and spdlog: header-only by default; linking dobc::compiled instead of dobc::dobc
# defines DOBC_COMPILED_LIB, so that the headers only declare the design-time kernels
# (dynamic-size double: eigenvalues, matrix exponential, placement, CARE/LQR, Lyapunov, ...),
# compiled once here (dobc/core/config.hpp). The per-sample code stays header-only and inlined.
option(DOBC_BUILD_COMPILED_LIB "Build dobc::compiled (the design-time kernels compiled once)" ON)
if(DOBC_BUILD_COMPILED_LIB)
  add_library(dobc_compiled src/dobc_compiled.cpp src/dobc_compiled_2.cpp src/dobc_compiled_3.cpp)
  add_library(dobc::compiled ALIAS dobc_compiled)
  set_target_properties(dobc_compiled PROPERTIES EXPORT_NAME compiled POSITION_INDEPENDENT_CODE ON)
  target_compile_definitions(dobc_compiled PRIVATE DOBC_BUILDING_COMPILED_LIB
                                           INTERFACE DOBC_COMPILED_LIB)
  target_link_libraries(dobc_compiled PUBLIC dobc)
  # design-time code, run once per construction: -O2 compiles it in about two thirds of -O3's
  # time (the one translation unit every test waits for); appended, so it wins over the build
  # type's -O3
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(dobc_compiled PRIVATE $<$<CONFIG:Release>:-O2>)
  endif()
endif()
# What the project's own tests, examples, benchmarks and snippets link (issue 28: the test build
# is most of CI's time, and the design-time kernels are then compiled once, not once per
# translation unit). The kernel unit tests, the README's quickstart snippet, the header checks
# and one consumer build stay header-only, so both modes are built and run by ctest.
if(DOBC_BUILD_COMPILED_LIB)
  set(DOBC_PROJECT_LINK dobc::compiled)
else()
  set(DOBC_PROJECT_LINK dobc::dobc)
endif()

# One precompiled dobc/dobc.hpp (with Eigen and the standard headers it includes) for the
# project's own compiled-mode programs: every test, example, snippet and benchmark that links
# DOBC_PROJECT_LINK calls dobc_use_pch(<target>), which reuses the precompiled header of the
# target dobc_pch (REUSE_FROM: built once, not once per target). The parse of the umbrella is
# 2-3 CPU-s of each of those translation units (docs/benchmarks.md, "Compile time"). Not for the
# header-only programs (another DOBC_COMPILED_LIB, so another header), nor for the header
# self-containment, no-exceptions and compile-fail checks: they must see only what they include.
# GCC only (its -Winvalid-pch, which CMake adds, says when a header could not be used). With
# ccache, PCH users are cached only with CCACHE_SLOPPINESS=pch_defines,time_macros (what
# scripts/build.sh sets); otherwise ccache compiles them uncached, with the same result.
option(DOBC_PRECOMPILED_HEADER "Precompile dobc/dobc.hpp once for the project's own tests, examples, snippets and benchmarks" ON)
if(DOBC_PRECOMPILED_HEADER AND DOBC_BUILD_COMPILED_LIB AND DOBC_IS_TOP_LEVEL
   AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND (DOBC_BUILD_TESTS OR DOBC_BUILD_EXAMPLES OR DOBC_BUILD_BENCHMARKS))
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/dobc_pch.cpp
       CONTENT "// owns the precompiled dobc/dobc.hpp that the project's programs reuse\n")
  add_library(dobc_pch OBJECT ${PROJECT_BINARY_DIR}/dobc_pch.cpp)
  target_link_libraries(dobc_pch PRIVATE ${DOBC_PROJECT_LINK})
  # the strictest warnings of its users: the headers' warnings are reported here, once
  target_compile_options(dobc_pch PRIVATE -Wall -Wextra -Wpedantic)
  target_precompile_headers(dobc_pch PRIVATE <dobc/dobc.hpp>)
  function(dobc_use_pch target)
    target_precompile_headers(${target} REUSE_FROM dobc_pch)
  endfunction()
else()
  function(dobc_use_pch target)
  endfunction()
endif()

# ---- dobc::sundials : the CVODE adapter ---------------------------------------------------
set(DOBC_HAVE_SUNDIALS OFF)
if(DOBC_WITH_SUNDIALS)
  include(cmake/FindDobcSundials.cmake)
  if(DOBC_SUNDIALS_FOUND)
    set(DOBC_HAVE_SUNDIALS ON)
    add_library(dobc_sundials INTERFACE)
    add_library(dobc::sundials ALIAS dobc_sundials)
    set_target_properties(dobc_sundials PROPERTIES EXPORT_NAME sundials)
    target_link_libraries(dobc_sundials INTERFACE dobc ${DOBC_SUNDIALS_LIBRARIES})
    target_include_directories(dobc_sundials INTERFACE ${DOBC_SUNDIALS_INCLUDE_DIRS})
  endif()
endif()
message(STATUS "dobc: SUNDIALS/CVODE adapter: ${DOBC_HAVE_SUNDIALS}")

# ---- install + package config -------------------------------------------------------------
install(DIRECTORY include/dobc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(DOBC_INSTALL_TARGETS dobc)
if(DOBC_BUILD_COMPILED_LIB)
  list(APPEND DOBC_INSTALL_TARGETS dobc_compiled)
endif()
if(DOBC_HAVE_SUNDIALS)
  list(APPEND DOBC_INSTALL_TARGETS dobc_sundials)
endif()
install(TARGETS ${DOBC_INSTALL_TARGETS} EXPORT dobcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(DOBC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dobc)
install(EXPORT dobcTargets NAMESPACE dobc:: DESTINATION ${DOBC_CMAKE_DIR})
configure_package_config_file(cmake/dobcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/dobcConfig.cmake INSTALL_DESTINATION ${DOBC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dobcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/dobcConfig.cmake ${PROJECT_BINARY_DIR}/dobcConfigVersion.cmake
        cmake/FindDobcSundials.cmake DESTINATION ${DOBC_CMAKE_DIR})

# ---- API reference: `docs` target (only when Doxygen is found; never required) ------------
# Runs the top-level Doxyfile from the source tree with the output moved into this build tree.
if(DOBC_IS_TOP_LEVEL)
  find_package(Doxygen QUIET)
  if(DOXYGEN_FOUND)
    set(DOBC_DOXYFILE ${PROJECT_BINARY_DIR}/Doxyfile.dobc)
    file(CONFIGURE OUTPUT ${DOBC_DOXYFILE} CONTENT
"@INCLUDE = ${PROJECT_SOURCE_DIR}/Doxyfile
OUTPUT_DIRECTORY = ${PROJECT_BINARY_DIR}/docs/api
WARN_LOGFILE = ${PROJECT_BINARY_DIR}/docs/api/warnings.txt
PROJECT_NUMBER = ${PROJECT_VERSION}
")
    add_custom_target(docs
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/docs/api
      COMMAND Doxygen::doxygen ${DOBC_DOXYFILE}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      COMMENT "dobc: API reference -> ${PROJECT_BINARY_DIR}/docs/api/html/index.html"
      VERBATIM)
    message(STATUS "dobc: Doxygen found: target `docs` builds the API reference")
  else()
    message(STATUS "dobc: Doxygen not found: no `docs` target")
  endif()
endif()

# ---- tests, examples, benchmarks -----------------------------------------------------------
if(DOBC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(docs/snippets)   # the docs' code examples, built and run by ctest
endif()
if(DOBC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DOBC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# ---- a subset of targets built as one (parallel) build ---------------------------------------
# `cmake --build` with several --target values builds them one after another with the Makefile
# generator (its top level is .NOTPARALLEL), so each single-source test compiles alone. With
# -DDOBC_SELECTED_TARGETS="a;b;c" the target `dobc_selected` depends on them: building it
# compiles them side by side (scripts/run-sanitizers.sh uses it).
set(DOBC_SELECTED_TARGETS "" CACHE STRING "Targets that the aggregate target dobc_selected builds")
if(DOBC_SELECTED_TARGETS)
  add_custom_target(dobc_selected)
  foreach(t IN LISTS DOBC_SELECTED_TARGETS)
    if(NOT TARGET ${t})
      message(FATAL_ERROR "dobc: DOBC_SELECTED_TARGETS: no target named '${t}'")
    endif()
    add_dependencies(dobc_selected ${t})
  endforeach()
endif()
