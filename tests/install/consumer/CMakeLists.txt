# A separate project built against an installed DEMEA (tests/install/install_test.sh): the -dev
# package's CMake config must be all it needs.
cmake_minimum_required(VERSION 3.25)
project(demea_consumer LANGUAGES CXX)
find_package(demea 0.1 REQUIRED)
add_executable(demea_consumer main.cpp)
target_link_libraries(demea_consumer PRIVATE demea::engine)
