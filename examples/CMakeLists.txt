# Every examples/chNN_<topic>.cpp is one example binary reproducing the figures of a chapter.
file(GLOB DOBC_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ch*.cpp)
foreach(src IN LISTS DOBC_EXAMPLE_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${DOBC_PROJECT_LINK})
  dobc_use_pch(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endforeach()

# `dobc_examples`: all example binaries, and nothing else (what scripts/reproduce-figures.sh
# builds). The source list is globbed above, so new chapters join it automatically.
add_custom_target(dobc_examples)
foreach(src IN LISTS DOBC_EXAMPLE_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_dependencies(dobc_examples ${name})
endforeach()
