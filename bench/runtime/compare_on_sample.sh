#!/bin/sh
# runtime/BASELINE.md, "Strategies on the sample dataset": random, top and infogain on data/sample
# with the oracle user, with and without hints, at T = 1, 2, 3. The sample is small (50
# dialogues), so the split is repeated with 5 seeds ('tea box' held out for test-unseen, as in
# the demo): each seed trains the baseline on its train split and runs on its val + test-unseen
# dialogues, and the table sums the hits over the 5 held-out sets.
# usage: bench/runtime/compare_on_sample.sh [BUILD_DIR] [OUT_DIR] [RUN OPTIONS...]
# RUN OPTIONS go to every `imdial run`, e.g. `--merge-iou 0.9` for the table with merging.
set -eu
here="$(cd "$(dirname "$0")/../.." && pwd)"
B=${1:-$here/build}/tools/imdial
OUT=${2:-$here/out/runtime-sample}
shift 2 2>/dev/null || shift $#
RUN_OPTIONS="$*"
rm -rf "$OUT"
mkdir -p "$OUT"
S="$here/data/sample"
"$B" ingest labelstudio "$S/labelstudio-export.json" --images "$S/images" --clouds "$S/scenes" \
  -o "$OUT/sample.imdial.jsonl" >/dev/null 2>&1
echo "tea box" > "$OUT/unseen.txt"
: > "$OUT/rows.csv"
# compare DIR TAG T RUN-OPTIONS...: the three strategies with these options, their trips and their
# Acc@0.5 and interactions (one eval) as rows of rows.csv under TAG.
compare() {
  local D=$1 tag=$2 T=$3 s
  shift 3
  for s in random top infogain; do
    # shellcheck disable=SC2086 # RUN_OPTIONS are words
    "$B" run "$D/eval.imdial.jsonl" --modules "baseline:$D/model.json" --user oracle --rounds $T $RUN_OPTIONS "$@" \
      --strategy $s --seed 7 -o "$D/$tag-T$T-$s.jsonl" >/dev/null 2>&1
    trips=$(grep -o '"trips":[0-9]*' "$D/$tag-T$T-$s.jsonl" | awk -F: '{t += $2} END {print t}')
    echo "$tag,$T,$s,trips,$trips" >> "$OUT/rows.csv"
  done
  "$B" eval "$D/$tag-T$T-random.jsonl" "$D/$tag-T$T-top.jsonl" "$D/$tag-T$T-infogain.jsonl" \
    --labels random,top,infogain --dataset "$D/eval.imdial.jsonl" --format csv 2>/dev/null |
    awk -F, -v h=$tag -v T=$T '$1 == "group" && $4 == "all" && $7 == "acc" && $8 == "0.5" {print h "," T "," $2 ",hits," $10 "," $11}
      $1 == "group" && $4 == "all" && $7 == "interactions" {print h "," T "," $2 ",inter," $12 * $11 "," $11}' >> "$OUT/rows.csv"
}
for seed in 1 2 3 4 5; do
  D="$OUT/seed$seed"
  "$B" split "$OUT/sample.imdial.jsonl" -o "$D" --seed $seed --val 0.2 --unseen-categories "$OUT/unseen.txt" >/dev/null
  "$B" train-baseline "$D/train.imdial.jsonl" -o "$D/model.json" >/dev/null
  cat "$D/val.imdial.jsonl" "$D/test-unseen.imdial.jsonl" > "$D/eval.imdial.jsonl"
  for T in 1 2 3; do
    compare "$D" plain $T
    compare "$D" hint $T --oracle-hint
  done
  # T = 3 without hints again, ending the dialogue once the top posterior reaches 0.9.
  compare "$D" stop-at-0.9 3 --stop-at 0.9
done
# Sum over the seeds: Acc@0.5 = hits / n, interactions = mean, trips per dialogue.
awk -F, '
  $4 == "hits" {k[$1 "," $2 "," $3] += $5; n[$1 "," $2 "," $3] += $6}
  $4 == "inter" {ik[$1 "," $2 "," $3] += $5; in_[$1 "," $2 "," $3] += $6}
  $4 == "trips" {tr[$1 "," $2 "," $3] += $5}
  END {
    print "| oracle | T | strategy | Acc@0.5 (hits / dialogues) | interactions | trips / dialogue |"
    print "|---|---|---|---|---|---|"
    split("plain hint stop-at-0.9", H, " "); split("random top infogain", ST, " ")
    for (h = 1; h <= 3; h++) for (T = 1; T <= 3; T++) for (s = 1; s <= 3; s++) {
      key = H[h] "," T "," ST[s]
      if (!(key in n)) continue
      printf "| %s | %d | %s | %d/%d (%.1f %%) | %.2f | %.1f |\n", H[h], T, ST[s], k[key], n[key], 100 * k[key] / n[key],
        (in_[key] > 0 ? ik[key] / in_[key] : 0), tr[key] / n[key]
    }
  }' "$OUT/rows.csv" | tee "$OUT/table.md"
