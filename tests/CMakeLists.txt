# One GoogleTest binary per library folder; end-to-end tests run the real imdial binary.
set(IMDIAL_TESTS_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
function(imdial_test name)
  add_executable(${name} ${ARGN})
  # support/*.h: running the binary, temporary folders.
  target_include_directories(${name} PRIVATE "${IMDIAL_TESTS_DIR}")
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    IMDIAL_TEST_DATA="${IMDIAL_TESTS_DIR}/data"
    IMDIAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IMDIAL_BINARY="$<$<TARGET_EXISTS:imdial>:$<TARGET_FILE:imdial>>"
    IMDIAL_TEST_WITH_ANNOTATOR=$<TARGET_EXISTS:imdial_annotator>)  # 0 with -DIMDIAL_ANNOTATOR=OFF
  # End-to-end tests run the binary: build it first (when this build has it).
  if(TARGET imdial)
    add_dependencies(${name} imdial)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

set(_test_folders ${IMDIAL_LIBRARY_FOLDERS})
if(IMDIAL_BUILD_TOOLS)
  list(APPEND _test_folders tools)
endif()
foreach(dir IN LISTS _test_folders)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

# The README's table of library dependencies, the folders' includes and their CMake links agree,
# with no cycle (scripts/check-layering.py; README "Layout and dependencies").
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering COMMAND Python3::Interpreter "${PROJECT_SOURCE_DIR}/scripts/check-layering.py"
                               "${PROJECT_SOURCE_DIR}")

# Installing: `cmake --install` into a prefix that is then moved, and the installed binary used
# from there (tests/install/check_install.sh; README "Install").
if(IMDIAL_BUILD_TOOLS)
  add_test(NAME install.RunsFromAMovedPrefix
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh" "${CMAKE_BINARY_DIR}" "${PROJECT_SOURCE_DIR}"
                   "${CMAKE_INSTALL_BINDIR}" "${CMAKE_INSTALL_LIBDIR}" "${CMAKE_INSTALL_DATADIR}" "$<TARGET_EXISTS:imdial_annotator>"
                   "$<$<TARGET_EXISTS:_imdial>:${IMDIAL_PYTHON_INSTALL_DIR}>" "${Python3_EXECUTABLE}")
  set_tests_properties(install.RunsFromAMovedPrefix PROPERTIES TIMEOUT 600)
endif()

# The CMake package: a program configured against the installed prefix with find_package(imdial)
# (tests/package/check_package.sh; README "Install").
if(IMDIAL_BUILD_TOOLS)
  add_test(NAME package.FindPackageFromThePrefix
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.sh" "${CMAKE_BINARY_DIR}" "${PROJECT_SOURCE_DIR}"
                   "${CMAKE_INSTALL_BINDIR}")
  set_tests_properties(package.FindPackageFromThePrefix PROPERTIES TIMEOUT 900)
endif()
if(IMDIAL_BUILD_TOOLS)
  add_test(NAME package.DebianPackage COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_deb.sh" "${CMAKE_BINARY_DIR}"
                   "$<TARGET_EXISTS:imdial_annotator>")
  set_tests_properties(package.DebianPackage PROPERTIES TIMEOUT 900)
endif()
add_test(NAME build.AnnotatorOffNeedsNoNpm
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_annotator_off.sh" "${PROJECT_SOURCE_DIR}")
set_tests_properties(build.AnnotatorOffNeedsNoNpm PROPERTIES TIMEOUT 300)

# The Python module (tools/python): its pytest files under tests/tools/python, one ctest each, run
# with Debian's python3-pytest against the build tree's package (which mirrors the installed one).
if(TARGET _imdial)
  foreach(part records operations torch modules)
    add_test(NAME python.${part}
             COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider "test_${part}.py"
             WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/tools/python")
    set_tests_properties(python.${part} PROPERTIES TIMEOUT 900 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/${IMDIAL_PYTHON_INSTALL_DIR};IMDIAL_BINARY=$<TARGET_FILE:imdial>;IMDIAL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
