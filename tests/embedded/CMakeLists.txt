# The Cortex-M4F build of the embedded check (issue 29, docs/embedded.md): a project of its own,
# configured by run_qemu_check.cmake with the toolchain file arm-none-eabi.cmake, from the
# parent's ctest test embedded_qemu_*. Not part of the host build.
cmake_minimum_required(VERSION 3.25)
project(dobc_embedded_check LANGUAGES CXX)

set(DOBC_INCLUDE_DIR "" CACHE PATH "dobc's include/ directory")
set(DOBC_EIGEN_INCLUDE_DIR "" CACHE PATH "Eigen's include directory (headers only)")
set(DOBC_TESTS_DIR "" CACHE PATH "dobc's tests/ directory")
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# one firmware image per scalar (double: soft double on the M4F; float: the FPU), each built
# by name (run_qemu_check.cmake)
add_executable(embedded_loops_double.elf EXCLUDE_FROM_ALL target_main.cpp startup.cpp)
add_executable(embedded_loops_float.elf EXCLUDE_FROM_ALL target_main.cpp startup.cpp)
target_compile_definitions(embedded_loops_float.elf PRIVATE DOBC_EMBEDDED_FLOAT=1)
# the float image counts the soft-double calls of the updates (target_main.cpp)
target_link_options(embedded_loops_float.elf PRIVATE
  -Wl,--wrap=__aeabi_dadd,--wrap=__aeabi_dsub,--wrap=__aeabi_drsub,--wrap=__aeabi_dmul
  -Wl,--wrap=__aeabi_ddiv,--wrap=__aeabi_dcmpeq,--wrap=__aeabi_dcmplt,--wrap=__aeabi_dcmple
  -Wl,--wrap=__aeabi_dcmpge,--wrap=__aeabi_dcmpgt,--wrap=__aeabi_dcmpun,--wrap=__aeabi_i2d
  -Wl,--wrap=__aeabi_ui2d,--wrap=__aeabi_f2d,--wrap=__aeabi_d2f,--wrap=__aeabi_d2iz)
foreach(t IN ITEMS embedded_loops_double.elf embedded_loops_float.elf)
  target_include_directories(${t} PRIVATE ${DOBC_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${t} SYSTEM PRIVATE ${DOBC_EIGEN_INCLUDE_DIR})
  target_compile_definitions(${t} PRIVATE NDEBUG)
  target_compile_options(${t} PRIVATE -Os -ffunction-sections -fdata-sections -fstack-usage
                                      -Wall -Wextra -Wpedantic -Wno-psabi)
  target_link_options(${t} PRIVATE --specs=rdimon.specs -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld
                      -Wl,--gc-sections -Wl,--wrap=malloc -Wl,-Map=${t}.map)
  set_target_properties(${t} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
endforeach()

# The compile-only check for the target: every run-time header (core, observers, controllers,
# loop, the delay line) alone, with the flags above (ctest embedded_arm_headers; the host's is
# dobc_headers_no_exceptions in tests/CMakeLists.txt). Built by name only.
file(GLOB_RECURSE dobc_rt_headers CONFIGURE_DEPENDS RELATIVE ${DOBC_INCLUDE_DIR}
     ${DOBC_INCLUDE_DIR}/dobc/*.hpp)
set(dobc_rt_sources "")
foreach(h IN LISTS dobc_rt_headers)
  if(NOT h MATCHES "^dobc/(core|observers|controllers|loop)/" AND NOT h STREQUAL "dobc/lti/delay_line.hpp")
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${h}>\n")
  list(APPEND dobc_rt_sources ${tu})
endforeach()
add_library(embedded_headers OBJECT EXCLUDE_FROM_ALL ${dobc_rt_sources})
target_include_directories(embedded_headers PRIVATE ${DOBC_INCLUDE_DIR})
target_include_directories(embedded_headers SYSTEM PRIVATE ${DOBC_EIGEN_INCLUDE_DIR})
target_compile_definitions(embedded_headers PRIVATE NDEBUG)
target_compile_options(embedded_headers PRIVATE -O0 -Wall -Wextra -Wpedantic -Wno-psabi)
