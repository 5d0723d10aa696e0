#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan) and runs each for SECONDS (default 300).
#   scripts/fuzz.sh [SECONDS] [HARNESS...]
# Seeds come from tests/data; new inputs go to build-fuzz/corpus/<harness>/; crashes to
# build-fuzz/crashes/, each run's whole output to build-fuzz/logs/<harness>.log. Exit non-zero on
# the first harness that finds a crash, leak or hang.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${IMDIAL_FUZZ_BUILD_DIR:-$here/build-fuzz}"
seconds="${1:-300}"; shift || true
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(fuzz_imdial_reader fuzz_prograsp_reader fuzz_labelstudio_reader fuzz_pcd_reader fuzz_module_protocol
             fuzz_annotator_save)
fi
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIMDIAL_FUZZ=ON -DIMDIAL_BUILD_BENCH=OFF -DIMDIAL_BUILD_TESTS=OFF -DIMDIAL_BUILD_TOOLS=OFF \
  -DIMDIAL_LIBRARY_FOLDERS="${IMDIAL_FUZZ_FOLDERS:-formats;converters;validators;eval;runtime;grasp;annotator}" >/dev/null
cmake --build "$build" --target "${harnesses[@]}"
# Seed folders of a harness, one a line; tests/data/fuzz-seeds/<harness>/ holds seeds written for it.
seeds_for() {
  case "$1" in
    fuzz_imdial_reader) echo "$here/tests/data/bad" ;;
    fuzz_prograsp_reader) echo "$here/data/examples" ;;
    fuzz_labelstudio_reader) printf '%s\n' "$here/tests/data/labelstudio" "$here/tests/data/fuzz-seeds/$1" ;;
    fuzz_pcd_reader | fuzz_module_protocol | fuzz_annotator_save) echo "$here/tests/data/fuzz-seeds/$1" ;;
    *) echo "$here/tests/data" ;;
  esac
}
# Extra libFuzzer flags of a harness. The PCD reader must never allocate more than a file of
# -max_len bytes can hold (a few MB even for binary_compressed), so a large malloc is a finding.
flags_for() {
  case "$1" in
    fuzz_pcd_reader) echo "-malloc_limit_mb=256" ;;
  esac
}
mkdir -p "$build/crashes" "$build/logs"
for h in "${harnesses[@]}"; do
  corpus="$build/corpus/$h"
  log="$build/logs/$h.log"
  mkdir -p "$corpus"
  echo "== $h for ${seconds}s"
  mapfile -t seeds < <(seeds_for "$h")
  read -ra flags <<< "$(flags_for "$h")"
  status=0
  "$build/tests/fuzz/$h" "$corpus" "${seeds[@]}" "${flags[@]}" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$build/crashes/$h-" -print_final_stats=1 >"$log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    tail -n 40 "$log"
    echo "== $h FAILED (exit $status); full log: $log"
    exit "$status"
  fi
  grep -aE '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1 || true  # final coverage and corpus (files/bytes)
  grep -a '^stat::' "$log" || true
done
