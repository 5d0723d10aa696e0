# libFuzzer harnesses (-DIMDIAL_FUZZ=ON with clang). Run them with scripts/fuzz.sh; seed corpora
# come from tests/data. Each harness feeds arbitrary bytes to one reader and checks that it
# returns a value or an error, never crashes, leaks or hangs.
# A harness is built when the libraries it needs are part of this build (IMDIAL_LIBRARY_FOLDERS).
function(imdial_fuzzer name source)
  foreach(lib IN LISTS ARGN)
    if(NOT TARGET ${lib})
      return()
    endif()
  endforeach()
  add_executable(${name} ${source})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

imdial_fuzzer(fuzz_imdial_reader fuzz_imdial_reader.cc imdial_formats)
imdial_fuzzer(fuzz_prograsp_reader fuzz_prograsp_reader.cc imdial_converters)
imdial_fuzzer(fuzz_labelstudio_reader fuzz_labelstudio_reader.cc imdial_converters)
imdial_fuzzer(fuzz_pcd_reader fuzz_pcd_reader.cc imdial_grasp)
imdial_fuzzer(fuzz_annotator_save fuzz_annotator_save.cc imdial_annotator)
if(TARGET fuzz_annotator_save)
  # The Store behind the HTTP handlers is internal to the annotator (annotator/src/store.h).
  target_include_directories(fuzz_annotator_save PRIVATE ${PROJECT_SOURCE_DIR}/annotator/src)
  target_compile_definitions(fuzz_annotator_save PRIVATE IMDIAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
imdial_fuzzer(fuzz_module_protocol fuzz_module_protocol.cc imdial_runtime)
if(TARGET fuzz_module_protocol)
  # The protocol's JSON readers and writers are internal to the runtime (runtime/src/wire.h).
  target_include_directories(fuzz_module_protocol PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
endif()
