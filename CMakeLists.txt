cmake_minimum_required(VERSION 3.22)
project(imdial VERSION 0.1.0 LANGUAGES CXX)

# One library per top-level folder; dependencies point one way, from formats at the bottom to
# tools at the top (README "Layout and dependencies" has the table; the ctest `layering` checks
# that it, the includes and the target_link_libraries below agree).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IMDIAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IMDIAL_WERROR "Treat warnings as errors" OFF)
option(IMDIAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IMDIAL_BUILD_BENCH "Build the Google Benchmark programs (bench/; the bench scripts turn it on)" OFF)
option(IMDIAL_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang; implies ASan+UBSan)" OFF)

add_compile_options(-Wall -Wextra)
if(IMDIAL_WERROR)
  add_compile_options(-Werror)
endif()
if(IMDIAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IMDIAL_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DIMDIAL_FUZZ=ON")
  endif()
  set(IMDIAL_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(IMDIAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(simdjson REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# Data shipped with the source (word lists, prompts, configs); the binary finds it here unless
# IMDIAL_DATA_DIR is set at run time.
set(IMDIAL_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# Libraries, bottom layer first; a folder joins the build when it has a CMakeLists.txt.
set(IMDIAL_LIBRARY_FOLDERS formats converters validators eval runtime grasp annotator CACHE STRING
    "Library folders to build, bottom layer first (a subset builds only those, e.g. for fuzzing)")
foreach(dir IN LISTS IMDIAL_LIBRARY_FOLDERS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
option(IMDIAL_BUILD_TOOLS "Build the imdial binary (needs every library folder)" ON)
if(IMDIAL_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(IMDIAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(IMDIAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(IMDIAL_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
