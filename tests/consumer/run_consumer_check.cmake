# Installs dobc from SOURCE_DIR into a scratch prefix and builds + runs the consumer project.
file(REMOVE_RECURSE ${BINARY_DIR})
set(prefix ${BINARY_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer check failed: ${ARGN}")
  endif()
endfunction()
# the README's install recipe; CMake's standard BUILD_TESTING=OFF must switch dobc's tests off
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR}/dobc -G ${GENERATOR}
    -DCMAKE_INSTALL_PREFIX=${prefix} -DBUILD_TESTING=OFF -DDOBC_BUILD_EXAMPLES=OFF
    -DDOBC_BUILD_BENCHMARKS=OFF)
if(EXISTS ${BINARY_DIR}/dobc/tests OR EXISTS ${BINARY_DIR}/dobc/docs/snippets)
  message(FATAL_ERROR "consumer check failed: -DBUILD_TESTING=OFF still configured dobc's tests")
endif()
# The library that recipe builds (dobc::compiled's parts) is the one the project's own build
# has already compiled with the same options and flags: install that build (MAIN_BINARY_DIR)
# into the prefix instead of compiling the library a second time (the check's longest step).
if(DEFINED MAIN_BINARY_DIR AND EXISTS ${MAIN_BINARY_DIR}/CMakeCache.txt)
  run(${CMAKE_COMMAND} --install ${MAIN_BINARY_DIR} --prefix ${prefix})
else()
  run(${CMAKE_COMMAND} --build ${BINARY_DIR}/dobc --parallel 2)
  run(${CMAKE_COMMAND} --install ${BINARY_DIR}/dobc)
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${BINARY_DIR}/app -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${BINARY_DIR}/app --parallel 2)
run(${BINARY_DIR}/app/dobc_consumer)
# the design-time functions, header-only and from the installed dobc::compiled
run(${BINARY_DIR}/app/dobc_consumer_design)
run(${BINARY_DIR}/app/dobc_consumer_compiled)
