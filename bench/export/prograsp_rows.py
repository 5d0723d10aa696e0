"""What the two Python exports of bench/export share (standard library only, so importing it costs
the fair baseline nothing): the reference's box text, its eval file's rows, and the command line.
reference_preprocess.py (PIL re-encoding per row, as preprocess.py) and fair_preprocess.py (each
image's bytes read once, as imdial) differ only in how a row's image column is made and written."""
import argparse
import json
import os


def box_text(box):
    return "{},{},{},{}".format(box[0], box[1], box[2], box[3])


def eval_rows(data, split, image):
    """{split}_common.tsv: val has the target box and the dialogue, test the candidates and the
    instruction; image(sample) gives the last column."""
    for idx, s in enumerate(data):
        img = image(s)
        if split == "val":
            history = "/".join([s["instruction"], s["question1"], s["answer1"]])
            yield [idx, idx, box_text(s["bbox_cands"][s["gt_bbox"]]), history, img]
        else:
            flat = ",".join(str(v) for b in s["bbox_cands"] for v in b)
            yield [idx, idx, flat, s["instruction"], img]


def parse_args(extra=None):
    """--data DIR (prograsp_{split}.json) --images DIR --out DIR --train SPLIT... --eval SPLIT...;
    extra(parser) adds a script's own options."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--images", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--train", nargs="*", default=["train", "val"])
    ap.add_argument("--eval", nargs="*", default=["val"])
    if extra:
        extra(ap)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    return a


def load_split(data_dir, split):
    with open(os.path.join(data_dir, "prograsp_{}.json".format(split))) as f:
        return json.load(f)
