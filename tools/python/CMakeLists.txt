# The Python module `import imdial` (README "Python"): the package imdial/ and its native part
# _imdial (pybind11, Debian's pybind11-dev). Built when Python's development files and pybind11 are
# present; installed into the prefix's site-packages (IMDIAL_PYTHON_INSTALL_DIR), and mirrored in
# the build tree at the same place, so the module finds share/imdial four folders up in both
# (formats/install_layout.h).
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(STATUS "imdial: no Python module (needs python3-dev and pybind11-dev: scripts/install-deps.sh)")
  return()
endif()
set(IMDIAL_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where the imdial package goes under the prefix (and under the build folder)")
set(_package_dir "${CMAKE_BINARY_DIR}/${IMDIAL_PYTHON_INSTALL_DIR}/imdial")

pybind11_add_module(_imdial module.cc records.cc operations.cc modules.cc)
target_link_libraries(_imdial PRIVATE imdial_formats imdial_converters imdial_validators imdial_eval imdial_runtime
                                      opencv_imgproc)
set_target_properties(_imdial PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${_package_dir}")
install(TARGETS _imdial LIBRARY DESTINATION "${IMDIAL_PYTHON_INSTALL_DIR}/imdial")

set(_python_sources __init__.py modules.py torch.py)
foreach(f IN LISTS _python_sources)
  file(MAKE_DIRECTORY "${_package_dir}")
  file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/imdial/${f}" "${_package_dir}/${f}" SYMBOLIC)
  install(FILES "imdial/${f}" DESTINATION "${IMDIAL_PYTHON_INSTALL_DIR}/imdial")
endforeach()
