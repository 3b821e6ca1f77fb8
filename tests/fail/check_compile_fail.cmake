# Builds TARGET in BINARY_DIR and passes only if the build FAILS with an error message that
# matches the regex on the "// EXPECT-ERROR: <regex>" line of SOURCE (so that a fail test does
# not pass for an unrelated reason such as a typo).
file(STRINGS ${SOURCE} expect_line REGEX "^// EXPECT-ERROR: ")
if(NOT expect_line)
  message(FATAL_ERROR "${SOURCE} has no '// EXPECT-ERROR: <regex>' line")
endif()
string(REGEX REPLACE "^// EXPECT-ERROR: " "" expect "${expect_line}")
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY_DIR} --target ${TARGET}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} compiled, but it must not")
endif()
if(NOT "${out}${err}" MATCHES "${expect}")
  message(FATAL_ERROR "${TARGET} failed to compile, but not with '${expect}':\n${out}${err}")
endif()
message(STATUS "${TARGET}: rejected at compile time as expected (${expect})")
