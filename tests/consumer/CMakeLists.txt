# A downstream project that uses the installed dobc package, in both modes: header-only
# (dobc::dobc) and with the compiled design-time library (dobc::compiled).
cmake_minimum_required(VERSION 3.25)
project(dobc_consumer LANGUAGES CXX)
find_package(dobc 0.1 CONFIG REQUIRED)
add_executable(dobc_consumer main.cpp)
target_link_libraries(dobc_consumer PRIVATE dobc::dobc)
add_executable(dobc_consumer_design design.cpp)
target_link_libraries(dobc_consumer_design PRIVATE dobc::dobc)
add_executable(dobc_consumer_compiled design.cpp)
target_link_libraries(dobc_consumer_compiled PRIVATE dobc::compiled)
target_compile_definitions(dobc_consumer_compiled PRIVATE DOBC_CONSUMER_EXPECT_COMPILED)
