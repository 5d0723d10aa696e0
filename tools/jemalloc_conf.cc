// jemalloc's options for the imdial binary (compiled only when it links jemalloc; see
// tools/CMakeLists.txt). Transparent huge pages for jemalloc's memory: the ingester's and the
// evaluator's buffers are otherwise faulted in 4 KiB at a time, and page faults are costly in the
// VMs this runs on (ingest: 22,800 faults -> 6,600, wall -9 %, bench/RESULTS.md). The kernel
// still decides (THP "madvise" mode is enough); MALLOC_CONF in the environment overrides this.
extern "C" {
extern const char* malloc_conf;
const char* malloc_conf = "thp:always,metadata_thp:auto";
}
