#!/usr/bin/python3
"""The fair Python baseline for bench/export: the same files as `imdial export all DATASET -o DIR
--compat reference`, written the way a competent user would write the reference preprocessing in
plain, single-threaded Python.

Why this is the fair comparison: reference_preprocess.py does what the paper's preprocess.py does,
opening every image with PIL and re-saving it on every row it appears in. imdial does not do that: it
reads each image file once and puts the base64 of the file's own bytes in the image column, reusing it
for every row of that image (an LRU cache of base64 strings, 256 MiB by default). Timing imdial against
the per-row decode + re-encode measures mostly PIL, not the export. This script does what imdial does
(read each file's bytes once, base64 them, cache the text per image path in a byte-budgeted LRU, as
imdial's Base64ImageCache does) and writes the rows with Python's csv writer in the reference layout
(tab delimiter, QUOTE_MINIMAL, "\\r\\n"), so its output is byte-identical to imdial's, image column
included. It uses the standard library only: no PIL (images are never decoded) and no numpy (VG round
0's np.array upcast and argsort are reproduced in plain Python, see vg_round0_text).

usage: fair_preprocess.py --data DIR --images DIR --out DIR [--train SPLIT...] [--eval SPLIT...]
                          [--image-cache-mb 256]
  Same command line as reference_preprocess.py: DIR/prograsp_{split}.json in;
  OUT/{split}_{vg,questioner,answerer}.tsv for --train splits, OUT/{split}_common.tsv for --eval
  splits (val: target box + dialogue; test: candidates + instruction). imdial also writes
  export.json (its manifest); this script writes only the TSV files.
  e.g. fair_preprocess.py --data D --images D/images --out OUT --train train val --eval val
"""
import base64
import csv
import io
import os
from collections import OrderedDict

from prograsp_rows import box_text, eval_rows, load_split, parse_args


class ImageBase64Cache:
    """base64 of image files' original bytes by path; least recently used out past a byte budget
    (the newest entry is kept even when it alone exceeds the budget), as imdial's cache."""

    def __init__(self, budget_bytes):
        self.budget = budget_bytes
        self.size = 0
        self.entries = OrderedDict()

    def get(self, path):
        key = os.path.normpath(path)
        text = self.entries.get(key)
        if text is not None:
            self.entries.move_to_end(key)
            return text
        with open(key, "rb") as f:
            text = base64.b64encode(f.read()).decode("ascii")
        self.entries[key] = text
        self.size += len(text)
        while self.size > self.budget and len(self.entries) > 1:
            _, old = self.entries.popitem(last=False)
            self.size -= len(old)
        return text


def vg_round0_text(cands):
    """The reference's ",".join(str(v) for b in np.array(cands)[argsort(x1)] for v in b): np.array
    makes every number a float when any is one, and argsort of a few items is stable (insertion sort
    up to 16 items; imdial sorts stably always)."""
    if any(isinstance(v, float) for b in cands for v in b):
        cands = [[float(v) for v in b] for b in cands]
    return ",".join(str(v) for b in sorted(cands, key=lambda b: b[0]) for v in b)


def write(path, rows):
    """The rows as csv.writer writes them (tab, minimal quoting, CRLF), the image column (the last,
    base64: nothing in it ever needs quoting) appended as it is. csv.writer scanning each row's
    megabyte of base64 for quote characters was 90 % of the run; a user tuning this script would
    skip it, as imdial does, so the fair baseline does too. The bytes are the same."""
    text = io.StringIO()
    cells = csv.writer(text, delimiter="\t")
    with open(path, "w", newline="") as f:
        for row in rows:
            text.seek(0)
            text.truncate()
            cells.writerow(row[:-1])
            f.write(text.getvalue()[:-2])  # without csv's CRLF
            f.write("\t")
            f.write(row[-1])
            f.write("\r\n")


def train_files(data, images, out, split, cache):
    def image(s):
        return cache.get(os.path.join(images, s["image_name"]))

    def questioner():
        for idx, s in enumerate(data):
            yield [idx, s["instruction"], box_text(s["bbox_cands"][0]), s["question1"], image(s)]

    def answerer():
        for idx, s in enumerate(data):
            yield [idx, s["question1"], box_text(s["bbox_cands"][s["gt_bbox"]]), s["answer1"], image(s)]

    def vg():
        for idx, s in enumerate(data):
            img = image(s)
            yield [idx, idx, vg_round0_text(s["bbox_cands"]), s["instruction"], img]
            history = "/".join([s["instruction"], s["question1"], s["answer1"]])
            yield [idx, idx, box_text(s["bbox_cands"][s["gt_bbox"]]), history, img]

    write(os.path.join(out, split + "_questioner.tsv"), questioner())
    write(os.path.join(out, split + "_answerer.tsv"), answerer())
    write(os.path.join(out, split + "_vg.tsv"), vg())


def eval_file(data, images, out, split, cache):
    rows = eval_rows(data, split, lambda s: cache.get(os.path.join(images, s["image_name"])))
    write(os.path.join(out, split + "_common.tsv"), rows)


def main():
    a = parse_args(lambda ap: ap.add_argument("--image-cache-mb", type=int, default=256))
    cache = ImageBase64Cache(a.image_cache_mb << 20)
    for split in a.train:
        train_files(load_split(a.data, split), a.images, a.out, split, cache)
    for split in a.eval:
        eval_file(load_split(a.data, split), a.images, a.out, split, cache)


if __name__ == "__main__":
    main()
