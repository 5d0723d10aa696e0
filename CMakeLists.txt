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
option(IMDIAL_ANNOTATOR "Build the web annotator (imdial annotate): needs npm, which fetches its front end once per machine" ON)

add_compile_options(-Wall -Wextra)
# The static libraries also go into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Debian's interpreter: the Python module and its tests use Debian's python3-dev, pybind11-dev,
# python3-pytest and python3-torch, which a pyenv or virtualenv python3 earlier on PATH lacks.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter (the module is built for it)")
endif()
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

# What the binary reads at run time lives under DATADIR/imdial and LIBDIR/imdial, installed by
# `cmake --install` and mirrored in the build tree (symbolic links to the sources), so the program
# finds them relative to itself in both (formats/install_layout.h). imdial_share(DEST SRC) puts
# the file or folder SRC at share/imdial/DEST in both places.
include(GNUInstallDirs)
set(IMDIAL_SHARE_BUILD_DIR "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imdial")
function(imdial_share dest src)
  get_filename_component(_parent "${IMDIAL_SHARE_BUILD_DIR}/${dest}" DIRECTORY)
  file(MAKE_DIRECTORY "${_parent}")
  file(CREATE_LINK "${src}" "${IMDIAL_SHARE_BUILD_DIR}/${dest}" SYMBOLIC)
  get_filename_component(_dest_dir "${CMAKE_INSTALL_DATADIR}/imdial/${dest}" DIRECTORY)
  get_filename_component(_name "${dest}" NAME)
  if(IS_DIRECTORY "${src}")
    install(DIRECTORY "${src}/" DESTINATION "${CMAKE_INSTALL_DATADIR}/imdial/${dest}")
  else()
    install(FILES "${src}" DESTINATION "${_dest_dir}" RENAME "${_name}")
  endif()
endfunction()
# The data the commands read (word lists, prompts, Label Studio configs, the category list); the
# sample dataset and the examples stay in the source tree.
imdial_share(data/labelstudio "${CMAKE_CURRENT_SOURCE_DIR}/data/labelstudio")
imdial_share(data/prompts "${CMAKE_CURRENT_SOURCE_DIR}/data/prompts")
imdial_share(data/words "${CMAKE_CURRENT_SOURCE_DIR}/data/words")
imdial_share(data/categories.txt "${CMAKE_CURRENT_SOURCE_DIR}/data/categories.txt")

# imdial_library(NAME SOURCES...): the library of the folder NAME: imdial_NAME, with its public
# headers in NAME/include, exported by the CMake package as imdial::NAME.
function(imdial_library name)
  add_library(imdial_${name} ${ARGN})
  target_include_directories(imdial_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(imdial_${name} PROPERTIES EXPORT_NAME ${name})
endfunction()

# Libraries, bottom layer first; a folder joins the build when it has a CMakeLists.txt.
set(IMDIAL_LIBRARY_FOLDERS formats converters validators eval runtime grasp annotator CACHE STRING
    "Library folders to build, bottom layer first (a subset builds only those, e.g. for fuzzing)")
if(NOT IMDIAL_ANNOTATOR)  # everything else builds and tests with no npm and no network
  set(IMDIAL_LIBRARY_FOLDERS ${IMDIAL_LIBRARY_FOLDERS})
  list(REMOVE_ITEM IMDIAL_LIBRARY_FOLDERS annotator)
endif()
foreach(dir IN LISTS IMDIAL_LIBRARY_FOLDERS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
# The libraries (static archives) and their public headers, for programs built against imdial:
# the CMake package `find_package(imdial CONFIG)` gives them as imdial::formats, imdial::eval, ...,
# and finds their Debian dependencies itself (README "Install").
set(_imdial_exported)
foreach(dir IN LISTS IMDIAL_LIBRARY_FOLDERS)
  if(TARGET imdial_${dir})
    list(APPEND _imdial_exported imdial_${dir})
    install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/include/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
endforeach()
install(TARGETS ${_imdial_exported} EXPORT imdialTargets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
set(_imdial_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/imdial")
install(EXPORT imdialTargets NAMESPACE imdial:: DESTINATION "${_imdial_cmake_dir}")
include(CMakePackageConfigHelpers)
# What the exported targets link, found again in the consumer's project: each a Debian package
# (scripts/install-deps.sh). PCL and CHOLMOD are linked by their library files (grasp/CMakeLists.txt).
# (file(WRITE): the @...@ are for configure_package_config_file below.)
file(WRITE "${CMAKE_BINARY_DIR}/imdialConfig.cmake.in" [=[
@PACKAGE_INIT@
# Where the installed imdial keeps its run-time files (formats/install_layout.h): a program of
# yours can pass imdial_DATA_DIR where an options struct asks for the data folder. Set first:
# the dependencies' own package files redefine PACKAGE_PREFIX_DIR.
set_and_check(imdial_DATA_DIR "@PACKAGE_IMDIAL_INSTALL_SHARE@/data")
include(CMakeFindDependencyMacro)
find_dependency(Threads)
find_dependency(simdjson)
find_dependency(OpenSSL)
find_dependency(OpenCV COMPONENTS core imgproc img_hash)
find_dependency(Eigen3 NO_MODULE)
find_dependency(assimp)
find_dependency(liblzf)
find_dependency(PkgConfig)
pkg_check_modules(IMDIAL_RE2 REQUIRED IMPORTED_TARGET re2)  # imdial::validators' --where
if(@IMDIAL_WITH_ANNOTATOR@)  # imdial::annotator serves over cpp-httplib
  pkg_check_modules(IMDIAL_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
endif()
include("${CMAKE_CURRENT_LIST_DIR}/imdialTargets.cmake")
check_required_components(imdial)
]=])
set(IMDIAL_INSTALL_SHARE "${CMAKE_INSTALL_DATADIR}/imdial")
if(TARGET imdial_annotator)
  set(IMDIAL_WITH_ANNOTATOR ON)
else()
  set(IMDIAL_WITH_ANNOTATOR OFF)
endif()
configure_package_config_file("${CMAKE_BINARY_DIR}/imdialConfig.cmake.in" "${CMAKE_BINARY_DIR}/imdialConfig.cmake"
  INSTALL_DESTINATION "${_imdial_cmake_dir}" PATH_VARS IMDIAL_INSTALL_SHARE)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/imdialConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/imdialConfig.cmake" "${CMAKE_BINARY_DIR}/imdialConfigVersion.cmake"
  DESTINATION "${_imdial_cmake_dir}")
# `cpack -G DEB` in the build folder: one Debian package of the install above. dpkg-shlibdeps
# lists the shared libraries the binary and the module need; the -dev packages are what the CMake
# package's imported targets link and include (its find_dependency calls).
set(CPACK_PACKAGE_NAME imdial)
set(CPACK_PACKAGE_VENDOR "imdial")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "IM-Dial dataset and PROGrasp toolkit: ingest, validate, export, run, evaluate, grasp replay")
set(CPACK_PACKAGE_CONTACT "imdial developers <imdial@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libsimdjson-dev, libssl-dev, libopencv-dev, libeigen3-dev, libassimp-dev, liblzf-dev, libpcl-dev, libsuitesparse-dev, libcpp-httplib-dev, libre2-dev, pkg-config")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
include(CPack)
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
