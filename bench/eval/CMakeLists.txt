# bench_eval: imdial::eval::evaluate on 1,000,000 predictions with 1,000 bootstrap resamples,
# run beside bench/eval/numpy_eval.py by bench/run-all.sh (and bench/eval/run.sh). It links the
# imdial binary's allocator and its options (tools/CMakeLists.txt), so the evaluation is timed
# with the memory `imdial eval` has: with glibc's malloc, each 100 MB of per-record slots is a
# fresh mmap and half the time is page faults (bench/RESULTS.md, "What the latest runs say").
add_executable(bench_eval bench_eval.cc)
target_link_libraries(bench_eval PRIVATE imdial_eval imdial_formats)
if(IMDIAL_ALLOCATOR STREQUAL "jemalloc" AND NOT IMDIAL_SANITIZE)  # as tools/CMakeLists.txt decides
  target_link_libraries(bench_eval PRIVATE ${IMDIAL_JEMALLOC_LIBRARY})
  target_sources(bench_eval PRIVATE ${PROJECT_SOURCE_DIR}/tools/jemalloc_conf.cc)
  target_compile_definitions(bench_eval PRIVATE IMDIAL_ALLOCATOR_NAME="jemalloc")
else()
  target_compile_definitions(bench_eval PRIVATE IMDIAL_ALLOCATOR_NAME="system")
endif()
