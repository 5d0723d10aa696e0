#!/usr/bin/env bash
# Builds imdial with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/ and runs the
# test suite against it (all but the kill tests; see below) (the tests that run the binary run the sanitized binary). Any
# sanitizer report fails the test that triggered it: UBSan does not recover, ASan aborts, and
# LeakSanitizer reports leaks at exit. .ci/run runs this after the main test command.
#   scripts/sanitize.sh [CTEST ARGS...]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${IMDIAL_ASAN_BUILD_DIR:-$here/build-asan}"
# -O1 -g1 builds much faster than -O2 -g and still gives reports with file and line.
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIMDIAL_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DIMDIAL_BUILD_BENCH=OFF -DIMDIAL_BUILD_TOOLS=ON -DIMDIAL_BUILD_TESTS=ON \
  -DIMDIAL_LIBRARY_FOLDERS="formats;converters;validators;eval;runtime;grasp;annotator" >/dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# The kill tests (CrashSafety.*) check a process-level property, not memory; they run in the
# normal suite, and under ASan they would take 5 minutes. The browser test drives the annotator's
# page in Chromium (JavaScript); its server side is covered by the other annotator tests. Both run
# in the normal suite; IMDIAL_SANITIZE_ALL=1 runs them here too.
exclude=(-E '^(CrashSafety\.|annotator_browser$)')
[ "${IMDIAL_SANITIZE_ALL:-0}" = 1 ] && exclude=()
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "${exclude[@]}" "$@"
