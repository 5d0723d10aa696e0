# A program built against an installed imdial, the way a user's project would be: only
# find_package(imdial) and the imported targets (tests/package/check_package.sh builds it).
cmake_minimum_required(VERSION 3.22)
project(imdial_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(imdial 0.1 CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE imdial::formats imdial::eval)
target_compile_definitions(consumer PRIVATE IMDIAL_PACKAGE_DATA_DIR="${imdial_DATA_DIR}")
