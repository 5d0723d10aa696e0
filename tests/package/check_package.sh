#!/usr/bin/env bash
# ctest `package.FindPackageFromThePrefix`: install imdial into a temporary prefix, then configure
# and build tests/package/consumer against it with find_package(imdial) (nothing else on
# CMAKE_PREFIX_PATH), and run it on the sample dataset.
#   tests/package/check_package.sh BUILD_DIR SOURCE_DIR [BINDIR]
set -euo pipefail
build="$(cd "$1" && pwd)"
src="$(cd "$2" && pwd)"
bindir="${3:-bin}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/imdial-package-test.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || fail "cmake --install: $(tail -3 "$tmp/install.log")"
"$tmp/prefix/$bindir/imdial" ingest labelstudio "$src/data/sample/labelstudio-export.json" \
  --images "$src/data/sample/images" -o "$tmp/sample.imdial.jsonl" 2> /dev/null || fail "ingest with the installed imdial"
cmake -S "$src/tests/package/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" 2>&1 || fail "configure: $(tail -20 "$tmp/configure.log")"
cmake --build "$tmp/consumer" > "$tmp/build.log" 2>&1 || fail "build: $(tail -30 "$tmp/build.log")"
out="$("$tmp/consumer/consumer" "$tmp/sample.imdial.jsonl")" || fail "the consumer failed: $out"
echo "$out"
n="$(wc -l < "$tmp/sample.imdial.jsonl")"
expected="records $n; iou(first, itself) 1.000; shifted by a fifth hits at 0.5: $n; Acc@0.5 $n/$n; data folder found"
[ "$out" = "$expected" ] || fail "expected: $expected"
