#!/usr/bin/python3
"""The Python module's two performance figures (issue 21), each side beside its comparison in one
process, alternating round by round in both orders; prints one JSON object of medians.

  python_compare.py read DATASET ROUNDS     imdial.read vs json.loads of every line into dicts
  python_compare.py vg DATASET ROUNDS       iterating imdial.torch.VGDataset vs decoding its images alone

`read`: both sides end with every record in memory (typed records / dicts); the file is in the page
cache for both (each round reads it again). `vg`: the Dataset's items in order, one process, no
workers, against imdial.read_image of the same rows' images in the same order: the Dataset is
limited by image decoding when the two are close. PIL's decode of the same files is shown beside.
"""
import gc
import json
import os
import statistics
import sys
import time


def timed(fn):
    gc.collect()
    w, c = time.perf_counter(), time.process_time()
    n = fn()
    return {"wall": time.perf_counter() - w, "cpu": time.process_time() - c, "n": n}


def alternate(sides, rounds):
    got = {name: [] for name, _ in sides}
    for r in range(rounds):
        for name, fn in (sides if r % 2 == 0 else sides[::-1]):
            got[name].append(timed(fn))
    return {name: {k: statistics.median(x[k] for x in runs) for k in ("wall", "cpu", "n")} for name, runs in got.items()}


def read_sides(path):
    import imdial

    def with_imdial():
        return len(imdial.read(path))

    def with_json():
        with open(path, "rb") as f:
            return len([json.loads(line) for line in f if line.strip()])

    return [("imdial", with_imdial), ("json", with_json)]


def vg_sides(path):
    import imdial
    import imdial.torch
    from PIL import Image
    import numpy
    dataset = imdial.torch.VGDataset(path)
    images = [row["image"] for row in dataset.rows]

    def iterate():
        return sum(1 for _ in (dataset[i] for i in range(len(dataset))))

    def decode():
        return sum(1 for p in images if imdial.read_image(p) is not None)

    def decode_pil():
        def one(p):
            with Image.open(p) as im:
                return numpy.asarray(im.convert("RGB"))
        return sum(1 for p in images if one(p) is not None)

    return [("dataset", iterate), ("decode", decode), ("pil", decode_pil)]


def main():
    what, path, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
    sides = {"read": read_sides, "vg": vg_sides}[what](path)
    print(json.dumps({"threads": os.cpu_count(), "sides": alternate(sides, rounds)}))


if __name__ == "__main__":
    main()
