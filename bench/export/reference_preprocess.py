#!/usr/bin/python3
"""What the PROGrasp reference preprocessing (preprocess.py, REFERENCE.md "Training files") does,
for the benchmark and for cross-checking `imdial export --compat reference`: for every row, open the
image with PIL and re-save it in its own format, base64 it, and write the row with Python's csv
writer (tab delimiter, QUOTE_MINIMAL, "\\r\\n"). VG round 0 sorts np.array(bbox_cands) by x1.

usage: reference_preprocess.py --data DIR --images DIR --out DIR [--train SPLIT...] [--eval SPLIT...]
  DIR/prograsp_{split}.json in; OUT/{split}_{vg,questioner,answerer}.tsv for --train splits,
  OUT/{split}_common.tsv for --eval splits (val: target box + dialogue; test: candidates + instruction).
"""
import base64
import csv
import os
from io import BytesIO

import numpy as np
from PIL import Image

from prograsp_rows import box_text, eval_rows, load_split, parse_args


def image_base64(path):
    img = Image.open(path)
    buf = BytesIO()
    img.save(buf, format=img.format)
    return base64.b64encode(buf.getvalue()).decode("utf-8")


def write(path, rows):
    with open(path, "w", newline="") as f:
        out = csv.writer(f, delimiter="\t")
        for row in rows:
            out.writerow(row)


def train_files(data, images, out, split):
    def questioner():
        for idx, s in enumerate(data):
            yield [idx, s["instruction"], box_text(s["bbox_cands"][0]), s["question1"],
                   image_base64(os.path.join(images, s["image_name"]))]

    def answerer():
        for idx, s in enumerate(data):
            yield [idx, s["question1"], box_text(s["bbox_cands"][s["gt_bbox"]]), s["answer1"],
                   image_base64(os.path.join(images, s["image_name"]))]

    def vg():
        for idx, s in enumerate(data):
            cands = np.array(s["bbox_cands"])
            order = np.argsort(np.array([b[0] for b in cands]))
            flat = ",".join(str(v) for b in cands[order] for v in b)
            yield [idx, idx, flat, s["instruction"], image_base64(os.path.join(images, s["image_name"]))]
            history = "/".join([s["instruction"], s["question1"], s["answer1"]])
            yield [idx, idx, box_text(s["bbox_cands"][s["gt_bbox"]]), history,
                   image_base64(os.path.join(images, s["image_name"]))]

    write(os.path.join(out, split + "_questioner.tsv"), questioner())
    write(os.path.join(out, split + "_answerer.tsv"), answerer())
    write(os.path.join(out, split + "_vg.tsv"), vg())


def eval_file(data, images, out, split):
    rows = eval_rows(data, split, lambda s: image_base64(os.path.join(images, s["image_name"])))
    write(os.path.join(out, split + "_common.tsv"), rows)


def main():
    a = parse_args()
    for split in a.train:
        train_files(load_split(a.data, split), a.images, a.out, split)
    for split in a.eval:
        eval_file(load_split(a.data, split), a.images, a.out, split)


if __name__ == "__main__":
    main()
