#!/usr/bin/env bash
# bench/export: `imdial export all` beside a Python script doing what the reference preprocessing
# does (PIL open + re-save, base64, csv), on the same generated dataset, in the same run.
#
#   bench/export/run.sh [WORKDIR]      (default: a new folder under $TMPDIR; needs a built imdial)
#   IMDIAL=build/tools/imdial DIALOGUES=2000 IMAGES=1000 bench/export/run.sh
#
# Prints wall time and peak RSS (/usr/bin/time -v) of both, the speed-up, and checks that the two
# outputs agree column for column (the image column only where PIL's re-save is the file itself).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="${1:-$(mktemp -d -t imdial-bench-export.XXXXXX)}"
imdial="${IMDIAL:-$root/build/tools/imdial}"
py=/usr/bin/python3
mkdir -p "$work"

if [ ! -f "$work/data/prograsp_val.json" ]; then
  "$py" "$here/gen_dataset.py" "$work/data" --dialogues "${DIALOGUES:-2000}" --images "${IMAGES:-1000}"
fi
for s in train val; do
  "$imdial" convert --from prograsp "$work/data/prograsp_$s.json" --split "$s" \
    --images "$work/data/images" -o "$work/data/$s.imdial.jsonl" >/dev/null
done
cat "$work/data/train.imdial.jsonl" "$work/data/val.imdial.jsonl" > "$work/data/all.imdial.jsonl"
echo "dataset: $(wc -l < "$work/data/all.imdial.jsonl") dialogues, $(ls "$work/data/images" | wc -l) images," \
     "$(du -sh "$work/data/images" | cut -f1)"

measure() {  # name, command...
  local name=$1; shift
  rm -rf "$work/out-$name"; mkdir -p "$work/out-$name"
  sync
  /usr/bin/time -v "$@" > "$work/$name.stdout" 2> "$work/$name.time"
  local wall rss
  wall=$(grep 'Elapsed (wall clock)' "$work/$name.time" | awk '{print $NF}')
  rss=$(grep 'Maximum resident set size' "$work/$name.time" | awk '{print $NF}')
  echo "$name: wall $wall, peak RSS $((rss / 1024)) MiB, output $(du -sh "$work/out-$name" | cut -f1)"
  echo "$wall" > "$work/$name.wall"
}

measure imdial "$imdial" export all "$work/data/all.imdial.jsonl" -o "$work/out-imdial" --compat reference
measure python "$py" "$here/reference_preprocess.py" --data "$work/data" --images "$work/data/images" \
  --out "$work/out-python" --train train val --eval val

"$py" - "$work" <<'PY'
import sys, os
work = sys.argv[1]
def secs(t):
    parts = [float(p) for p in t.split(":")]
    return sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
a, b = (secs(open(os.path.join(work, n + ".wall")).read().strip()) for n in ("imdial", "python"))
print("speed-up: {:.1f}x (imdial {:.2f} s, python {:.2f} s)".format(b / a, a, b))
rows = same_img = 0
for name in sorted(os.listdir(os.path.join(work, "out-python"))):
    x = open(os.path.join(work, "out-imdial", name), "rb").read().split(b"\r\n")
    y = open(os.path.join(work, "out-python", name), "rb").read().split(b"\r\n")
    assert len(x) == len(y), name
    for p, q in zip(x[:-1], y[:-1]):
        assert p.rsplit(b"\t", 1)[0] == q.rsplit(b"\t", 1)[0], (name, p[:200], q[:200])
        same_img += p == q
    rows += len(x) - 1
print("outputs agree in every non-image column: {} rows; image column byte-identical in {} rows "
      "(PNG files PIL re-saves to the same bytes; JPEG is re-compressed by the reference)".format(rows, same_img))
PY
