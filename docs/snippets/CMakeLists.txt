# Every docs/snippets/*.cpp is a complete program that a docs page (or README.md) shows
# verbatim in a ```cpp block. Each is built and run by ctest as snippet_<name> (a snippet
# checks what it shows and exits non-zero on failure). Snippets that include
# dobc/sundials/... link dobc::sundials and are skipped when SUNDIALS is not found.
# The test docs_snippets_in_sync (check_snippets.cmake) fails when a ```cpp block of
# README.md or docs/**/*.md is not identical to one of these files (unless the line before
# the block is <!-- snippet: none -->), or when a file here is not shown by any page.
file(GLOB DOBC_SNIPPET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS DOBC_SNIPPET_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  file(READ ${src} text)
  set(needs_sundials OFF)
  if(text MATCHES "#include [<\"]dobc/sundials/")
    set(needs_sundials ON)
  endif()
  if(needs_sundials AND NOT DOBC_HAVE_SUNDIALS)
    message(STATUS "dobc: skipping snippet ${name} (no SUNDIALS)")
    continue()
  endif()
  add_executable(snippet_${name} ${src})
  # the README's first program is built as a user builds it (header-only); the others link
  # the compiled design-time kernels
  if(name STREQUAL "loop_quickstart")
    target_link_libraries(snippet_${name} PRIVATE dobc::dobc)
  else()
    target_link_libraries(snippet_${name} PRIVATE ${DOBC_PROJECT_LINK})
    dobc_use_pch(snippet_${name})
  endif()
  if(needs_sundials)
    target_link_libraries(snippet_${name} PRIVATE dobc::sundials)
  endif()
  target_compile_options(snippet_${name} PRIVATE -Wall -Wextra -Wpedantic)
  add_test(NAME snippet_${name} COMMAND snippet_${name})
endforeach()

add_test(NAME docs_snippets_in_sync
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_snippets.cmake)
