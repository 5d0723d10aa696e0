#!/usr/bin/env bash
# The main job on the bundled sample (data/sample: real recorded scenes, a Label Studio export):
# ingest -> validate -> split -> export training files -> train the baseline modules -> run
# PROGrasp and SilentGrasp with the simulated user -> evaluation table -> grasp replay of the
# chosen objects (full pipeline, then the paper's rule) -> replay-bench on the scenes' labelled
# point clouds. Each stage names its output. Stages join as their issues land.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
imdial="${IMDIAL:-$here/build/tools/imdial}"
out="${1:-$here/out/demo}"
sample="$here/data/sample"
rm -rf "$out"
mkdir -p "$out"
stage() { printf '\n== %s\n' "$*"; }

stage "1. ingest the Label Studio export -> $out/sample.imdial.jsonl"
"$imdial" ingest labelstudio "$sample/labelstudio-export.json" --images "$sample/images" \
  --clouds "$sample/scenes" -o "$out/sample.imdial.jsonl" --report "$out/ingest-report.json"

stage "2. validate -> $out/validation.json"
"$imdial" validate "$out/sample.imdial.jsonl" --images
"$imdial" validate "$out/sample.imdial.jsonl" --images --format json > "$out/validation.json"

stage "3. split by image, 'tea box' held out for test-unseen -> $out/splits/"
echo "tea box" > "$out/unseen-categories.txt"
"$imdial" split "$out/sample.imdial.jsonl" -o "$out/splits" --seed 7 --val 0.2 \
  --unseen-categories "$out/unseen-categories.txt"

stage "4. training files for VG, Q-gen, A-int (OFA TSV) -> $out/train-files/"
"$imdial" export all "$out/splits/train.imdial.jsonl" -o "$out/train-files" --as ofa-tsv

stage "5. train the baseline modules on train, report val -> $out/baseline.json"
"$imdial" train-baseline "$out/splits/train.imdial.jsonl" --val "$out/splits/val.imdial.jsonl" \
  -o "$out/baseline.json"

stage "6. run PROGrasp and SilentGrasp with the oracle user (T=3, lambda=0.9, seed 7) -> $out/traces-*.jsonl"
# Beside the split files: their image and cloud paths are relative to that folder.
eval_set="$out/splits/val+test-unseen.imdial.jsonl"
"$imdial" merge "$out/splits/val.imdial.jsonl" "$out/splits/test-unseen.imdial.jsonl" -o "$eval_set"
for method in prograsp silent; do
  "$imdial" run "$eval_set" --modules "baseline:$out/baseline.json" --user oracle \
    --method "$method" -o "$out/traces-$method.jsonl"
done

stage "7. evaluation table (Acc@0.5/0.9 with 95% intervals, upper bound, interactions) -> $out/eval.md"
"$imdial" eval "$out/traces-prograsp.jsonl" "$out/traces-silent.jsonl" --dataset "$eval_set" \
  --by split --format md -o "$out/eval.md"
cat "$out/eval.md"

stage "8. grasp the objects PROGrasp chose: OG on each record's point cloud -> $out/grasps.jsonl"
"$imdial" replay "$out/traces-prograsp.jsonl" --dataset "$eval_set" -o "$out/grasps.jsonl"

stage "8b. the same with the paper's rule (box points, RANSAC plane, mean: --og paper) -> $out/grasps-paper.jsonl"
"$imdial" replay "$out/traces-prograsp.jsonl" --dataset "$eval_set" --og paper -o "$out/grasps-paper.jsonl"

stage "9. grasp replay on the scenes' labelled clouds: paper's rule vs full pipeline -> $out/replay-bench.md"
"$imdial" replay-bench "$sample/scenes" > "$out/replay-bench.md"
tail -n 1 "$out/replay-bench.md"

printf '\nall outputs are in %s\n' "$out"
