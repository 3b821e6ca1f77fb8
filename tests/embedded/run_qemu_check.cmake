# ctest driver of the embedded check (issue 29, docs/embedded.md), run as
#   cmake -DSOURCE_DIR=<tests/embedded> -DBINARY_DIR=<scratch> -DINCLUDE_DIR=<dobc include/>
#         -DEIGEN_DIR=<Eigen headers> -DQEMU=<qemu-system-arm> -DHOST_CHECK=<host_check binary>
#         -DVARIANT=<double|float|headers> -DTOL=<absolute tolerance> -P run_qemu_check.cmake
# (VARIANT headers only compiles every run-time header alone for the target: step 1)
# 1. configures and builds the Cortex-M4F image with the toolchain file,
# 2. runs it under qemu-system-arm -M mps2-an386 with semihosting, bounded by a timeout,
# 3. compares the printed trajectories with the same loops run on the host in double
#    (host_check compare), number by number, to TOL.
foreach(v SOURCE_DIR BINARY_DIR INCLUDE_DIR EIGEN_DIR QEMU HOST_CHECK VARIANT TOL)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_qemu_check: ${v} not set")
  endif()
endforeach()
# configured every time (about a second): a new header or target is then always known
block()
  execute_process(
    COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR}
            -DCMAKE_TOOLCHAIN_FILE=${SOURCE_DIR}/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=
            -DDOBC_INCLUDE_DIR=${INCLUDE_DIR} -DDOBC_EIGEN_INCLUDE_DIR=${EIGEN_DIR}
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run_qemu_check: configuring the cross build failed (${rc})")
  endif()
endblock()
# VARIANT headers: the compile-only check (every run-time header alone, for the target)
if(VARIANT STREQUAL "headers")
  set(target embedded_headers)
else()
  set(target embedded_loops_${VARIANT}.elf)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY_DIR} --target ${target} -j1
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_qemu_check: building ${target} failed (${rc})")
endif()
if(VARIANT STREQUAL "headers")
  return()
endif()
set(out ${BINARY_DIR}/${VARIANT}.out)
# the emulated M4F runs the soft-double build in about a second: 120 s means a hang
execute_process(
  COMMAND ${QEMU} -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
          -semihosting-config enable=on,target=native -kernel ${BINARY_DIR}/${target}
  OUTPUT_FILE ${out} ERROR_VARIABLE qemu_err RESULT_VARIABLE rc TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_qemu_check: qemu-system-arm ended with '${rc}' ${qemu_err}")
endif()
execute_process(COMMAND ${HOST_CHECK} compare ${out} ${VARIANT} ${TOL} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_qemu_check: the target's trajectory differs from the host's (${out})")
endif()
