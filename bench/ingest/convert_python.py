#!/usr/bin/python3
"""The comparison: a plain Python json-module conversion of a Label Studio export (imdial.xml
schema) to IM-Dial JSON Lines, the same records `imdial ingest labelstudio` writes for the
synthetic export of make_export.py (one annotation per task, stage boxes matched to R0 by IoU,
per-region categories, each image opened once for its size and sha256).

usage: convert_python.py EXPORT.json OUT.imdial.jsonl IMAGES_DIR
"""
import hashlib
import json
import os
import re
import sys

from PIL import Image, ImageOps

ROLES = {"R0": ("c0",), "R0_target": ("c0", "t"), "Q1": ("a1",), "R1": ("c1",)}
TEXTS = {"utterance": "u", "question1": "q", "answer1": "a"}


def iou(a, b):
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    inter = max(w, 0) * max(h, 0)
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter + 1e-6)


def snap(v):
    """Float noise snapped to the micro-pixel, as imdial does (83.95833333333334 % of 480 is 403)."""
    n = round(v * 1e6) / 1e6
    return n if abs(v - n) <= 1e-9 else v


def num(v):
    return int(v) if v == int(v) else v


def main():
    export, out_path, images = sys.argv[1:4]
    out_dir = os.path.dirname(os.path.abspath(out_path))
    with open(export) as f:
        tasks = json.load(f)
    cache = {}
    lines = []
    for t in tasks:
        ann = t["annotations"][0]
        ref = t["data"]["image"]
        name = re.sub(r"^[0-9a-f]{8}-", "", ref.rsplit("/", 1)[1])
        path = os.path.join(images, name)
        if path not in cache:
            with open(path, "rb") as f:
                data = f.read()
            with Image.open(path) as im:
                size = ImageOps.exif_transpose(im).size
            cache[path] = (size, hashlib.sha256(data).hexdigest())
        (W, H), sha = cache[path]
        boxes, cats, texts = [], {}, {}
        for r in ann["result"]:
            v = r["value"]
            if r["from_name"] == "box":
                x1, y1 = snap(v["x"] * W / 100), snap(v["y"] * H / 100)
                x2, y2 = snap((v["x"] + v["width"]) * W / 100), snap((v["y"] + v["height"]) * H / 100)
                boxes.append([r["id"], ROLES[v["rectanglelabels"][0]], [x1, y1, x2, y2]])
            elif r["from_name"] == "category":
                cats[r["id"]] = " ".join(s.strip() for s in v["text"])
            elif r["from_name"] in TEXTS:
                texts[TEXTS[r["from_name"]]] = " ".join(s.strip() for s in v["text"] if s.strip())
        primary = [b for b in boxes if "c0" in b[1] or "t" in b[1]]
        regions = []  # [box, category, roles]
        of = {}
        for b in boxes:
            if b in primary:
                of[b[0]] = len(regions)
                regions.append([b[2], cats.get(b[0], ""), set(b[1])])
        for b in boxes:
            if b in primary:
                continue
            best = max(range(len(primary)), key=lambda j: iou(b[2], primary[j][2]))
            regions[of[primary[best][0]]][2].update(b[1])
        cand0 = [i for i, g in enumerate(regions) if "c0" in g[2]]
        cand1 = [i for i, g in enumerate(regions) if "c1" in g[2]]
        ask = [i for i, g in enumerate(regions) if "a1" in g[2]][0]
        target = [i for i, g in enumerate(regions) if "t" in g[2]][0]
        rec = {"imdial": 1, "id": "ls-%s" % t["id"], "split": "unassigned",
               "image": {"file": os.path.relpath(os.path.abspath(path), out_dir), "width": W, "height": H,
                         "sha256": sha},
               "regions": [dict({"box": [num(c) for c in g[0]]}, **({"category": g[1]} if g[1] else {}))
                           for g in regions],
               "utterance": texts["u"], "candidates": cand0,
               "rounds": [{"ask": ask, "question": texts["q"], "answer": texts["a"], "candidates": cand1}],
               "target": target,
               "source": {"tool": "labelstudio", "task": t["id"], "annotation": str(ann["id"]),
                          "annotator": ann["completed_by"]}}
        lines.append(json.dumps(rec, ensure_ascii=False, separators=(",", ":")))
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main()
