#!/usr/bin/python3
"""The comparison for `imdial labelstudio boxes` in bench/run-all: a plain Python json-module
listing of every rectangle of a Label Studio JSON export, one JSON line per rectangle, with the
fields and values imdial prints (converters/LABELSTUDIO.md, "Coordinates"): task, annotation,
region, from_name, labels, box (the enclosing box in pixels), rotation, rect = [X, Y, w, h]
(the unrotated rectangle in pixels), image = [W, H] (original_width/height) and image_ref.

As imdial does by default: results of one region id are one rectangle (labels merged, the
geometry of its first result that has one); percent -> pixels in double with the result's
original_width/height, float noise snapped to multiples of 1e-6 px; rotation about the top-left
corner in pixel space; negative sizes normalised; cancelled annotations skipped; predictions
not listed; a result without an id is a region of its own ("region": ""); other region types
(polygons, keypoints, ...) are counted on stderr, not listed. What it does not handle (JSON_MIN
exports, rectangles without original_width/height, i.e. imdial's --images/--size) and what imdial
rejects (values outside [0, 100] %, malformed results) raise an exception, and nothing is written.

Single-threaded: json.load of the whole export, a loop, json encoding of each line.

usage: boxes_python.py EXPORT.json [OUT.jsonl]    (no OUT, or "-": standard output)
"""
import json
import math
import sys

RECT_TYPES = ("rectanglelabels", "rectangle", "labels")
OTHER_REGIONS = ("polygon", "keypoint", "ellipse", "brush")  # and *labels: counted, not listed
EPS = 0.01  # percent: imdial's tolerance on [0, 100]


def is_number(v):
    return (type(v) is float and math.isfinite(v)) or type(v) is int


def id_text(v, missing):
    if v is None:
        return missing
    if type(v) is int or type(v) is str:
        return str(v)
    raise ValueError("id %r is neither an integer nor a string" % (v,))


def snap(v):
    n = round(v * 1e6) / 1e6
    return n if abs(v - n) <= 1e-9 else v


def fail(tid, aid, ri, message):
    """An error in result[ri] of annotation aid of task tid (messages are built only here)."""
    raise ValueError("task %s: annotation %s: result[%d]%s" % (tid, aid, ri, message))


def pixels(x, y, w, h, rot, W, H, tid, aid, ri):
    """box [x1, y1, x2, y2] and rect [X, Y, w, h] in pixels of a rectangle in percent."""
    if not (-EPS <= x <= 100 + EPS and -EPS <= y <= 100 + EPS and abs(w) <= 100 + EPS and abs(h) <= 100 + EPS):
        fail(tid, aid, ri, ".value: x, y, width or height outside [0, 100] percent")
    if rot == 0:
        if not (-EPS <= x + w <= 100 + EPS and -EPS <= y + h <= 100 + EPS):
            fail(tid, aid, ri, ".value: x + width or y + height outside [0, 100] percent")
        x1, x2 = snap(x * W / 100), snap((x + w) * W / 100)
        y1, y2 = snap(y * H / 100), snap((y + h) * H / 100)
        if x2 < x1:
            x1, x2 = x2, x1
        if y2 < y1:
            y1, y2 = y2, y1
        return [x1, y1, x2, y2], [x1, y1, x2 - x1, y2 - y1]
    X, Y, pw, ph = snap(x * W / 100), snap(y * H / 100), snap(w * W / 100), snap(h * H / 100)
    t = rot * math.pi / 180.0
    c, s = math.cos(t), math.sin(t)
    xs = (X, X + pw * c, X + pw * c - ph * s, X - ph * s)
    ys = (Y, Y + pw * s, Y + pw * s + ph * c, Y + ph * c)
    box = [snap(min(xs)), snap(min(ys)), snap(max(xs)), snap(max(ys))]
    if pw < 0:
        X, Y, pw = X + pw * c, Y + pw * s, -pw
    if ph < 0:
        X, Y, ph = X - ph * s, Y + ph * c, -ph
    return box, [X, Y, pw, ph]


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.rsplit("usage: ", 1)[1])
    export = sys.argv[1]
    out_path = sys.argv[2] if len(sys.argv) == 3 else "-"
    with open(export, encoding="utf-8") as f:
        tasks = json.load(f)
    if type(tasks) is dict:  # one task per file (cloud target storage)
        tasks = [tasks]
    if type(tasks) is not list:
        raise ValueError("the export is neither a task list nor a task")
    encode = json.JSONEncoder(ensure_ascii=False, separators=(",", ":")).encode
    lines = []
    other = {}
    for ti, task in enumerate(tasks):
        if type(task) is not dict:
            raise ValueError("task %d: expected a task object" % ti)
        tid = id_text(task.get("id"), "#%d" % ti)
        anns = task.get("annotations", task.get("completions"))
        if anns is None:
            if "data" not in task:
                raise NotImplementedError("task %s: a JSON_MIN record (not handled)" % tid)
            anns = []  # an import file: predictions only, not listed
        if type(anns) is not list:
            raise ValueError("task %s: annotations is not a list" % tid)
        data = task.get("data")
        if type(data) is not dict:
            data = {}
        for ai, ann in enumerate(anns):
            if type(ann) is not dict:
                raise ValueError("task %s: annotations[%d] is not an object" % (tid, ai))
            aid = id_text(ann.get("id"), "#%d" % ai)
            result = ann.get("result")
            if type(result) is not list:
                raise ValueError("task %s: annotation %s: result missing or not a list" % (tid, aid))
            if ann.get("was_cancelled") is True:
                continue
            regions = {}  # region id (result index when it has none) -> its record, in order of first appearance
            for ri, r in enumerate(result):
                if type(r) is not dict:
                    fail(tid, aid, ri, ": not an object")
                rtype = r.get("type")
                if rtype not in RECT_TYPES:
                    if type(rtype) is str and (rtype.endswith("labels") or rtype in OTHER_REGIONS):
                        other[rtype] = other.get(rtype, 0) + 1
                    continue
                v = r.get("value")
                if type(v) is not dict:
                    fail(tid, aid, ri, ".value: missing or not an object")
                rid = r.get("id")
                if type(rid) is not str:
                    rid = ""
                rec = regions.get(rid or ri)
                if rec is None:
                    to_name = r.get("to_name")
                    ref = data.get(to_name) if type(to_name) is str and to_name else None
                    if type(ref) is not str:
                        ref = data.get("image")
                        if type(ref) is not str:
                            ref = ""
                    from_name = r.get("from_name")
                    # The keys in imdial's order; box, rotation, rect and image come with the geometry.
                    rec = regions[rid or ri] = {
                        "task": tid, "annotation": aid, "region": rid,
                        "from_name": from_name if type(from_name) is str else "", "labels": [],
                        "box": None, "rotation": None, "rect": None, "image": None, "image_ref": ref}
                labels = rec["labels"]
                for key in ("rectanglelabels", "labels"):
                    if key in v:
                        new = v[key]
                        for label in ([new] if type(new) is str else new):
                            if type(label) is not str:
                                fail(tid, aid, ri, ".value.%s: expected a list of strings" % key)
                            if label not in labels:
                                labels.append(label)
                if rec["box"] is not None or (rtype == "labels" and "x" not in v):
                    continue
                x, y, w, h = v.get("x"), v.get("y"), v.get("width"), v.get("height")
                rot = v.get("rotation", 0)
                if not (is_number(x) and is_number(y) and is_number(w) and is_number(h) and is_number(rot)):
                    fail(tid, aid, ri, ".value: x, y, width, height and rotation must be numbers")
                W, H = r.get("original_width"), r.get("original_height")
                if W is None and H is None:
                    fail(tid, aid, ri, ": no original_width/height (not handled: imdial needs --images or --size)")
                if not (type(W) is int and type(H) is int and 0 < W <= 2147483647 and 0 < H <= 2147483647):
                    fail(tid, aid, ri, ": original_width/height must be positive integers")
                rec["box"], rec["rect"] = pixels(x, y, w, h, rot, W, H, tid, aid, ri)
                rec["rotation"] = rot
                rec["image"] = [W, H]
            for rec in regions.values():
                if rec["box"] is not None:  # a `labels` item alone has no rectangle: not listed, as in imdial
                    lines.append(encode(rec))
    text = "\n".join(lines) + "\n" if lines else ""
    if out_path == "-":
        sys.stdout.write(text)
    else:
        with open(out_path, "w", encoding="utf-8") as f:
            f.write(text)
    print("boxes_python: %d tasks, %d rectangles%s" % (
        len(tasks), len(lines), "".join(", %d %s not listed" % (n, k) for k, n in sorted(other.items()))),
        file=sys.stderr)


if __name__ == "__main__":
    main()
