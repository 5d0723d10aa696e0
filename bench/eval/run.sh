#!/bin/sh
# bench/eval/run.sh BUILD_DIR [OUT_DIR]: imdial::eval::evaluate (C++) and the same computation in
# numpy, on the same 1,000,000 predictions with 1,000 bootstrap resamples, in one run; then
# `imdial eval` end to end on the same data as files (parsing included).
# OUT_DIR defaults to a new folder under $TMPDIR.
set -eu
build=${1:-build}
out=${2:-$(mktemp -d -t imdial-bench-eval.XXXXXX)}
mkdir -p "$out"
echo "== in memory (evaluate), best of 3 =="
"$build/bench/eval/bench_eval" "$out" --files
echo "== numpy (/usr/bin/python3 $(/usr/bin/python3 -c 'import numpy; print("numpy", numpy.__version__)')) =="
/usr/bin/python3 "$(dirname "$0")/numpy_eval.py" "$out"
echo "== end to end: imdial eval on files ($(wc -l < "$out/bench.predictions.jsonl") prediction lines, $(wc -l < "$out/bench.imdial.jsonl") records) =="
/usr/bin/time -f "%e s wall, %M KiB max RSS" "$build/tools/imdial" eval "$out/bench.predictions.jsonl" \
  --dataset "$out/bench.imdial.jsonl" --by split --bootstrap 1000 --format json -o "$out/report.json"
