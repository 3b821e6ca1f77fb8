# benchmarks: every benchmarks/bench_*.cpp is one plain executable (a timing harness; not
# registered with ctest, never asserts speed). Build with -DDOBC_BUILD_BENCHMARKS=ON and
# CMAKE_BUILD_TYPE=Release, run the binaries directly (see docs/benchmarks.md).
#  - When dobc::sundials exists, every benchmark links it and sees DOBC_BENCH_HAVE_SUNDIALS=1.
#  - When boost odeint's headers are found (Debian: libboost-dev), every benchmark sees
#    DOBC_BENCH_HAVE_ODEINT=1 (used for side-by-side comparisons; boost is never needed by dobc).
find_path(DOBC_ODEINT_INCLUDE_DIR boost/numeric/odeint.hpp)
if(DOBC_ODEINT_INCLUDE_DIR)
  message(STATUS "dobc: benchmarks: boost odeint found in ${DOBC_ODEINT_INCLUDE_DIR}")
else()
  message(STATUS "dobc: benchmarks: boost odeint not found (comparisons skipped)")
endif()

file(GLOB DOBC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS DOBC_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${DOBC_PROJECT_LINK})
  dobc_use_pch(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  if(DOBC_HAVE_SUNDIALS)
    target_link_libraries(${name} PRIVATE dobc::sundials)
    target_compile_definitions(${name} PRIVATE DOBC_BENCH_HAVE_SUNDIALS=1)
  endif()
  if(DOBC_ODEINT_INCLUDE_DIR)
    target_include_directories(${name} SYSTEM PRIVATE ${DOBC_ODEINT_INCLUDE_DIR})
    target_compile_definitions(${name} PRIVATE DOBC_BENCH_HAVE_ODEINT=1)
  endif()
endforeach()
