# Every examples/chNN_<topic>.cpp is one example binary reproducing the figures of a chapter.
file(GLOB DOBC_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ch*.cpp)
foreach(src IN LISTS DOBC_EXAMPLE_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dobc::dobc)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endforeach()
