# The imdial binary: parses options and calls the libraries. No logic of its own.
# Each library folder adds its cmd_*.cc here and links its library.

# What every command shares (cli.h), a library of its own so that tests/tools tests it directly.
add_library(imdial_cli STATIC cli.cc)
target_include_directories(imdial_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(imdial_cli PUBLIC imdial_formats CLI11::CLI11)

add_executable(imdial
  main.cc
  commands.cc
  runtime_options.cc
  scoring_options.cc
  selection_options.cc
  cmd_convert.cc
  cmd_ingest.cc
  cmd_labelstudio.cc
  cmd_quantize.cc
  cmd_validate.cc
  cmd_relocate.cc
  cmd_merge.cc
  cmd_split.cc
  cmd_stats.cc
  cmd_export.cc
  cmd_eval.cc
  cmd_run.cc
  cmd_train_baseline.cc
  cmd_module_server.cc
  cmd_module_check.cc
  cmd_sweep.cc
  cmd_replay.cc
  cmd_synth.cc
)
target_compile_definitions(imdial PRIVATE IMDIAL_VERSION="${PROJECT_VERSION}")
install(TARGETS imdial RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
target_link_libraries(imdial PRIVATE imdial_cli imdial_converters imdial_formats CLI11::CLI11)
target_link_libraries(imdial PRIVATE imdial_eval)
target_link_libraries(imdial PRIVATE imdial_runtime)
target_link_libraries(imdial PRIVATE imdial_validators)
target_link_libraries(imdial PRIVATE imdial_grasp)
if(TARGET imdial_annotator)  # -DIMDIAL_ANNOTATOR=OFF: `imdial annotate` says it was left out
  target_sources(imdial PRIVATE cmd_annotate.cc)
  target_link_libraries(imdial PRIVATE imdial_annotator)
  target_compile_definitions(imdial PRIVATE IMDIAL_WITH_ANNOTATOR=1)
endif()

# The allocator. Ingest and eval make many small, short-lived strings and vectors on worker
# threads, and glibc's malloc cost a fifth of the ingest's time; jemalloc (Debian libjemalloc-dev)
# took 15-20 % off its wall time (bench/RESULTS.md). Only the binary links it; the libraries and
# tests use whatever malloc their program has. The sanitizers bring their own, so they get the
# system's.
set(IMDIAL_ALLOCATOR "jemalloc" CACHE STRING "malloc of the imdial binary: jemalloc or system")
set_property(CACHE IMDIAL_ALLOCATOR PROPERTY STRINGS jemalloc system)
if(IMDIAL_SANITIZE)
  set(_imdial_allocator system)
else()
  set(_imdial_allocator ${IMDIAL_ALLOCATOR})
endif()
if(_imdial_allocator STREQUAL "jemalloc")
  find_library(IMDIAL_JEMALLOC_LIBRARY jemalloc REQUIRED)
  target_link_libraries(imdial PRIVATE ${IMDIAL_JEMALLOC_LIBRARY})
  target_sources(imdial PRIVATE jemalloc_conf.cc)
elseif(NOT _imdial_allocator STREQUAL "system")
  message(FATAL_ERROR "IMDIAL_ALLOCATOR must be jemalloc or system, not '${IMDIAL_ALLOCATOR}'")
endif()
target_compile_definitions(imdial PRIVATE IMDIAL_ALLOCATOR_NAME="${_imdial_allocator}")
set(IMDIAL_BINARY_ALLOCATOR ${_imdial_allocator} PARENT_SCOPE)

# The Python module (tools/python). Not in sanitizer builds: an extension module under ASan needs
# the sanitizer runtime preloaded into the interpreter, which is no longer the program under test.
option(IMDIAL_PYTHON "Build the Python module (needs python3-dev and pybind11-dev)" ON)
if(IMDIAL_PYTHON AND NOT IMDIAL_SANITIZE)
  add_subdirectory(python)
endif()
