#!/usr/bin/env bash
# Every benchmark of bench/RESULTS.md beside its comparison, in one run, as one table:
#   bench/run-all.sh BUILD [--quick] [--results bench/RESULTS.md] [--only ingest,boxes,...]
# Builds what it needs first (configuring BUILD with -DIMDIAL_BUILD_BENCH=ON: the bench targets),
# then runs bench/run_all.py (see its docstring for how each row is measured). --quick: smaller
# inputs and fewer rounds, a few minutes; the full run takes about 15 minutes on 2 cores.
# Needs the Debian packages of scripts/install-deps.sh (python3-numpy, -scipy, -open3d, -pil).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:?usage: bench/run-all.sh BUILD [--quick] [--results FILE] [--only LIST]}"
shift
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$here/.." -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIMDIAL_BUILD_BENCH=ON >/dev/null
elif ! grep -q '^IMDIAL_BUILD_BENCH:BOOL=ON' "$build/CMakeCache.txt"; then
  cmake -DIMDIAL_BUILD_BENCH=ON "$build" >/dev/null
fi
cmake --build "$build" --target imdial bench_eval bench_grasp bench_fill bench_runtime imdial_gen_dataset
exec /usr/bin/python3 "$here/run_all.py" --build "$build" "$@"
