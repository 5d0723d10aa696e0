#!/usr/bin/env bash
# ctest `build.AnnotatorOffNeedsNoNpm`: configuring with -DIMDIAL_ANNOTATOR=OFF neither looks for
# npm nor plans a fetch, and `imdial annotate` is then a clear error (a full build and test run
# of that configuration: README "Build options").
#   tests/package/check_annotator_off.sh SOURCE_DIR
set -euo pipefail
src="$(cd "$1" && pwd)"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/imdial-annotator-off.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cmake -S "$src" -B "$tmp/b" -G Ninja -DIMDIAL_ANNOTATOR=OFF -DIMDIAL_BUILD_TESTS=OFF > "$tmp/configure.log" 2>&1 \
  || fail "configure: $(tail -20 "$tmp/configure.log")"
if grep -q '^IMDIAL_NPM' "$tmp/b/CMakeCache.txt"; then fail "npm was looked for"; fi
if grep -qE 'fetch_bundle|npm' "$tmp/b/build.ninja"; then fail "the build plans an npm step"; fi
if grep -q 'imdial_annotator' "$tmp/b/build.ninja"; then fail "the annotator library is still built"; fi
grep -q 'cmd_annotate' "$tmp/b/build.ninja" && fail "cmd_annotate.cc is still compiled"
echo "configured without the annotator: no npm, no fetch"
