#!/usr/bin/env python3
"""Regenerates the sample dataset's derived files from the recorded scenes.

  scenes/NAME.pcd       the recorded organised clouds (copied from mOSD, see README.md)
  dialogues.json        the hand-written dialogues (utterances, questions, answers, roles per object)
  -> images/NAME.png    the RGB image taken from the cloud's colour (invalid points keep their colour)
  -> objects.json       per scene, every labelled object's box (pixels) and its category
  -> labelstudio-export.json
                        the Label Studio JSON export (task array) that Label Studio writes for these
                        annotations made with data/labelstudio/imdial.xml: percent coordinates, region
                        ids, annotation metadata. Q1 and R1 boxes are drawn again by the annotators, so
                        they are slightly different boxes around the same object.

Run with Debian's python3 (numpy, Pillow): /usr/bin/python3 data/sample/build_sample.py
Everything is deterministic (seeded), so a rerun reproduces the committed files byte for byte.
"""
import json
import os
import random
import struct
import sys

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
W, H = 640, 480


def lzf_decompress(data, out_len):
    """LZF as used by PCD binary_compressed (liblzf format)."""
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        ctrl = data[i]
        i += 1
        if ctrl < 32:  # literal run of ctrl + 1 bytes
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
        else:  # back reference
            length = ctrl >> 5
            ref = len(out) - ((ctrl & 0x1F) << 8) - 1
            if length == 7:
                length += data[i]
                i += 1
            ref -= data[i]
            i += 1
            for _ in range(length + 2):
                out.append(out[ref])
                ref += 1
    if len(out) != out_len:
        raise ValueError(f"LZF: got {len(out)} bytes, header says {out_len}")
    return bytes(out)


def read_pcd(path):
    """The mOSD clouds: fields label x y z rgba, 640x480, binary_compressed (fields stored one after another)."""
    raw = open(path, "rb").read()
    marker = b"DATA binary_compressed\n"
    end = raw.index(marker) + len(marker)
    header = raw[:end].decode("ascii").splitlines()
    fields = next(l for l in header if l.startswith("FIELDS")).split()[1:]
    if fields != ["label", "x", "y", "z", "rgba"]:
        raise ValueError(f"{path}: unexpected fields {fields}")
    comp, uncomp = struct.unpack("<II", raw[end:end + 8])
    data = lzf_decompress(raw[end + 8:end + 8 + comp], uncomp)
    n = W * H
    label = np.frombuffer(data[0:4 * n], "<u4").reshape(H, W)
    rgba = np.frombuffer(data[16 * n:20 * n], "<u4").reshape(H, W)
    return label, rgba


def main():
    spec = json.load(open(os.path.join(HERE, "dialogues.json")))
    os.makedirs(os.path.join(HERE, "images"), exist_ok=True)
    objects = {}
    for scene in spec["scenes"]:
        name = scene["name"]
        label, rgba = read_pcd(os.path.join(HERE, "scenes", name + ".pcd"))
        rgb = np.stack([(rgba >> 16) & 255, (rgba >> 8) & 255, rgba & 255], -1).astype(np.uint8)
        Image.fromarray(rgb).save(os.path.join(HERE, "images", name + ".png"), optimize=True)
        found = sorted(set((label[label >= 20] // 10).tolist()))
        cats = scene["categories"]
        if [int(k) for k in sorted(cats, key=int)] != found:
            sys.exit(f"{name}: objects in the cloud are {found}, dialogues.json names {sorted(cats, key=int)}")
        objs = {}
        for o in found:
            ys, xs = np.nonzero(label // 10 == o)
            # Box in pixel-edge coordinates: a pixel column c spans [c, c + 1).
            objs[str(o)] = {"category": cats[str(o)],
                            "box": [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1],
                            "points": int(len(xs))}
        objects[name] = objs
    with open(os.path.join(HERE, "objects.json"), "w") as f:
        json.dump(objects, f, indent=1, sort_keys=True)
        f.write("\n")
    if "--objects-only" in sys.argv:
        return
    write_export(spec, objects)


def pct(v, extent):
    return v / extent * 100.0


def region_id(rng):
    alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-"
    return "".join(rng.choice(alphabet) for _ in range(10))


def redraw(box, rng):
    """A second hand-drawn box around the same object: each edge moves by up to 3 px."""
    x1, y1, x2, y2 = box
    j = lambda: rng.randint(-3, 3)
    return [max(0, x1 + j()), max(0, y1 + j()), min(W, x2 + j()), min(H, y2 + j())]


def region_item(rid, box, kind, name, value):
    """A result on a region of the image: its geometry in percent, then `value`'s own keys."""
    x1, y1, x2, y2 = box
    return {"id": rid, "type": kind, "from_name": name, "to_name": "scene",
            "original_width": W, "original_height": H, "image_rotation": 0, "origin": "manual",
            "value": {"x": pct(x1, W), "y": pct(y1, H), "width": pct(x2 - x1, W), "height": pct(y2 - y1, H),
                      "rotation": 0, **value}}


def rect(rid, box, label):
    return region_item(rid, box, "rectanglelabels", "box", {"rectanglelabels": [label]})


def category_item(rid, box, text):
    return region_item(rid, box, "textarea", "category", {"text": [text]})


def text_item(rng, name, text):
    return {"id": region_id(rng), "type": "textarea", "from_name": name, "to_name": "scene",
            "origin": "manual", "value": {"text": [text]}}


def stamp(base, seconds):
    t = base + seconds
    day, rest = divmod(t, 86400)
    h, rest = divmod(rest, 3600)
    m, s = divmod(rest, 60)
    return f"2024-03-{day + 4:02d}T{h:02d}:{m:02d}:{s:02d}.{(t * 7919) % 1000000:06d}Z"


def write_export(spec, objects):
    rng = random.Random(2024)
    # The tasks were imported as one JSON file naming the images and clouds in local-files storage
    # (LOCAL_FILES_DOCUMENT_ROOT holding imdial-sample/), so data carries both references.
    upload = "%08x-imdial-sample-tasks.json" % rng.getrandbits(32)
    local = "/data/local-files/?d=imdial-sample"
    tasks = []
    project = 3
    for i, d in enumerate(spec["dialogues"]):
        scene, objs = d["scene"], objects[d["scene"]]
        results = []
        r0_ids = {}
        for o in d["R0"]:
            rid = region_id(rng)
            r0_ids[o] = rid
            box = objs[str(o)]["box"]
            results.append(rect(rid, box, "R0_target" if o == d["target"] else "R0"))
            results.append(category_item(rid, box, objs[str(o)]["category"]))
        results.append(text_item(rng, "utterance", d["utterance"]))
        q_box = redraw(objs[str(d["ask"])]["box"], rng)
        results.append(rect(region_id(rng), q_box, "Q1"))
        results.append(text_item(rng, "question1", d["question"]))
        results.append(text_item(rng, "answer1", d["answer"]))
        for o in d["R1"]:
            results.append(rect(region_id(rng), redraw(objs[str(o)]["box"], rng), "R1"))
        answerer, questioner = d.get("annotators", [2, 5])
        base = 86400 * (i // 12) + 9 * 3600 + 300 * i
        lead = round(60 + rng.random() * 240, 3)
        created = stamp(base, 0)
        updated = stamp(base, int(lead) + 30)
        annotation = {
            "id": 100 + i, "completed_by": answerer, "result": results, "was_cancelled": False,
            "ground_truth": False, "created_at": created, "updated_at": updated, "draft_created_at": None,
            "lead_time": lead, "prediction": {}, "result_count": 0,
            "unique_id": "%08x-%04x-4%03x-a%03x-%012x" % (rng.getrandbits(32), rng.getrandbits(16),
                                                          rng.getrandbits(12), rng.getrandbits(12),
                                                          rng.getrandbits(48)),
            "import_id": None, "last_action": None, "task": 40 + i, "project": project,
            "updated_by": questioner, "parent_prediction": None, "parent_annotation": None,
            "last_created_by": None}
        tasks.append({
            "id": 40 + i, "annotations": [annotation], "file_upload": upload, "drafts": [], "predictions": [],
            "data": {"image": f"{local}/images/{scene}.png", "cloud": f"{local}/scenes/{scene}.pcd"}, "meta": {}, "created_at": stamp(0, 8 * 3600 + i),
            "updated_at": updated, "inner_id": i + 1, "total_annotations": 1, "cancelled_annotations": 0,
            "total_predictions": 0, "comment_count": 0, "unresolved_comment_count": 0,
            "last_comment_updated_at": None, "project": project, "updated_by": questioner, "comment_authors": []})
    with open(os.path.join(HERE, "labelstudio-export.json"), "w") as f:
        json.dump(tasks, f, indent=2, ensure_ascii=False)
        f.write("\n")
    print(f"wrote {len(tasks)} tasks over {len(spec['scenes'])} scenes")


if __name__ == "__main__":
    main()
