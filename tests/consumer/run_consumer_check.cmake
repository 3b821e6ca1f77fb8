# Installs dobc from SOURCE_DIR into a scratch prefix and builds + runs the consumer project.
file(REMOVE_RECURSE ${BINARY_DIR})
set(prefix ${BINARY_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer check failed: ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR}/dobc -G ${GENERATOR}
    -DCMAKE_INSTALL_PREFIX=${prefix} -DDOBC_BUILD_TESTS=OFF -DDOBC_BUILD_EXAMPLES=OFF
    -DDOBC_BUILD_BENCHMARKS=OFF)
run(${CMAKE_COMMAND} --install ${BINARY_DIR}/dobc)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${BINARY_DIR}/app -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${BINARY_DIR}/app)
run(${BINARY_DIR}/app/dobc_consumer)
