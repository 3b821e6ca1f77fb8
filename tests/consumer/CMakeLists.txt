# A downstream project that uses the installed dobc package.
cmake_minimum_required(VERSION 3.25)
project(dobc_consumer LANGUAGES CXX)
find_package(dobc 0.1 CONFIG REQUIRED)
add_executable(dobc_consumer main.cpp)
target_link_libraries(dobc_consumer PRIVATE dobc::dobc)
