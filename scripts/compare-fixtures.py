#!/usr/bin/env python3
"""Writes the inputs that the CLI tests build in C++ code, for scripts/compare-outputs.sh.

usage: compare-fixtures.py OUTDIR [--big N]

Each function below names the test whose fixture it reproduces (same records, same bytes where
the test writes bytes; IM-Dial records in the compact layout formats/src/imdial_io.cc writes).
The output depends only on this file and on files of this checkout (tests/data/compare/, two
example images, the default Label Studio mapping), so the old and the new binary get identical
inputs. Python's standard library only.
"""
import hashlib
import json
import os
import shutil
import struct
import sys
import zlib


def put(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def jsonl(records):
    return "".join(json.dumps(r, separators=(",", ":"), ensure_ascii=False) + "\n" for r in records)


def record(rid, split, image, regions, utterance, candidates, rounds, target, sha=None, width=640, height=480):
    """One IM-Dial v1 record, keys in the order the writer uses."""
    img = {"file": image, "width": width, "height": height}
    if sha:
        img["sha256"] = sha
    regs = []
    for box, cat in regions:
        g = {"box": list(box)}
        if cat:
            g["category"] = cat
        regs.append(g)
    return {"imdial": 1, "id": rid, "split": split, "image": img, "regions": regs, "utterance": utterance,
            "candidates": candidates,
            "rounds": [{"ask": a, "question": q, "answer": ans, "candidates": c} for a, q, ans, c in rounds],
            "target": target}


def png_rgb(width, height, rgb):
    """A one-colour 8-bit RGB PNG."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    row = b"\x00" + bytes(rgb) * width
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(row * height, 9)) + chunk(b"IEND", b""))


# tests/validators/fixtures.h good_record(): "I am thirsty", coke (target, asked, yes) and water.
def good_record(rid="val-0001", split="val", image="images/kitchen.png"):
    return record(rid, split, image, [((60, 180, 140, 330), "can of coke"), ((200, 210, 260, 330), "water bottle")],
                  "I am thirsty", [0, 1], [(0, "Do you want the red one?", "Yes, that one.", [0])], 0)


def validators_cli(out):
    """tests/validators/cli_test.cc (ValidateCli.*)."""
    d = os.path.join(out, "validators")
    put(f"{d}/ok.imdial.jsonl", jsonl([good_record()]))
    bad = good_record("val-0002")
    bad["regions"][1]["box"] = [260, 210, 200, 330]
    bad["utterance"] = "I want a coke"
    put(f"{d}/bad.imdial.jsonl", jsonl([good_record(), bad]))
    warn = good_record()
    del warn["regions"][0]["category"]  # category "" is not written
    put(f"{d}/warn.imdial.jsonl", jsonl([warn]))
    put(f"{d}/broken.jsonl", jsonl([good_record()]) + '{"imdial":1,\n')
    recs = []
    for i in range(40):
        r = good_record(f"d{i}", "unassigned", f"images/i{i // 2}.png")
        r["regions"][0]["category"] = "banana" if i % 4 else "stapler"
        recs.append(r)
    put(f"{d}/all.imdial.jsonl", jsonl(recs))
    put(f"{d}/d.imdial.jsonl", jsonl([good_record(), good_record("val-0002")]))
    os.makedirs(f"{d}/empty-data-dir", exist_ok=True)  # DataDirComesFromTheEnvironment: no words/ there


def rule_cases():
    """tests/validators/rules_test.cc rule_cases(): rule -> (trip, pass) mutations of [good_record()]
    (pass None: the good record unchanged)."""
    def rnd(ask, q, a, c):
        return {"ask": ask, "question": q, "answer": a, "candidates": c}

    def region(box, cat):
        return {"box": box, "category": cat}

    def setbox(i, box):
        def f(v):
            v[0]["regions"][i]["box"] = box
        return f

    def seq(*fs):
        def f(v):
            for g in fs:
                g(v)
        return f

    def set0(key, value):
        def f(v):
            v[0][key] = value
        return f

    def set_round(key, value):
        def f(v):
            v[0]["rounds"][0][key] = value
        return f

    def no_category(v):
        del v[0]["regions"][0]["category"]

    def unreachable_pass(v):
        v[0]["regions"].append(region([61, 181, 140, 330], "can of coke"))
        v[0]["candidates"] = [1, 2]
        v[0]["rounds"][0] = rnd(2, "Is it the red can?", "Yes.", [2])

    def ask_trip(v):
        v[0]["regions"].append(region([400, 100, 500, 300], "cup"))
        v[0]["rounds"][0] = rnd(2, "Do you want the cup?", "No, the can.", [0])

    def ask_pass(v):
        v[0]["regions"].append(region([400, 100, 500, 300], "cup"))
        v[0]["candidates"] = [0]
        v[0]["rounds"] = [rnd(0, "The red can?", "Maybe, show me others.", [0, 2]), rnd(2, "Do you want the cup?", "No.", [0])]

    def unseen(category, utterance=None):
        def f(v):
            v[0]["split"] = "train"
            u = good_record("unseen-0001", "test-unseen", "images/other.png")
            u["rounds"] = []
            u["regions"][0]["category"] = category
            if utterance:
                u["utterance"] = utterance
            v.append(u)
        return f

    def x2(value):
        def f(v):
            v[0]["regions"][1]["box"][2] = value
        return f

    return {
        "duplicate-id": (lambda v: v.append(good_record("val-0001", "val")),
                         lambda v: v.append(good_record("val-0002", "val"))),
        "index-range": (set0("candidates", [0, 5]), None),
        "box-order": (setbox(1, [260, 210, 200, 330]), None),
        "box-outside-image": (x2(640.5), x2(640)),
        "box-too-small": (setbox(1, [10, 10, 13.9, 40]), setbox(1, [10, 10, 14, 40])),
        "utterance-empty": (set0("utterance", " \t"), None),
        "question-empty": (set_round("question", ""), None),
        "answer-empty": (set_round("answer", "  "), None),
        "target-not-final": (set_round("candidates", [1]), seq(set0("split", "test-seen"), set0("rounds", []))),
        "target-unreachable": (seq(set0("candidates", [1]), lambda v: v[0]["rounds"].__setitem__(
            0, rnd(1, "Is it the bottle?", "No.", [1]))), unreachable_pass),
        "ask-not-candidate": (ask_trip, ask_pass),
        "answer-polarity": (lambda v: v[0]["rounds"].__setitem__(0, rnd(1, "Do you want the water?", "Yes, that one.", [0])),
                            lambda v: v[0]["rounds"].__setitem__(0, rnd(1, "Do you want the water?", "No, the red can.",
                                                                         [0]))),
        "names-category": (set0("utterance", "I want a COKE"), None),
        "target-category-missing": (no_category, None),
        "duplicate-region": (setbox(1, [61, 181, 140, 331]), setbox(1, [68, 180, 140, 330])),
        "split-image-leak": (lambda v: v.append(good_record("train-0001", "train")),
                             lambda v: v.append(good_record("train-0001", "train", "images/desk.png"))),
        "unseen-category-in-train": (unseen("Can_of_Coke"), unseen("stapler", "I need to bind these pages")),
    }


def validator_rules(out):
    """One file per rule that trips it, and one that passes it where the test has one."""
    d = os.path.join(out, "validators", "rules")
    for rule, (trip, passing) in rule_cases().items():
        for kind, change in (("trip", trip), ("pass", passing)):
            if change is None:
                continue
            v = [good_record()]
            change(v)
            put(f"{d}/{rule}.{kind}.imdial.jsonl", jsonl(v))


def png_recompressed(data):
    """The same PNG picture with other bytes: its pixel stream recompressed at another zlib level."""
    pos, chunks = 8, []
    while pos < len(data):
        n = struct.unpack(">I", data[pos:pos + 4])[0]
        chunks.append((data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]))
        pos += 12 + n
    idat = zlib.compress(zlib.decompress(b"".join(c for k, c in chunks if k == b"IDAT")), 1)
    out, done = data[:8], False

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    for kind, body in chunks:
        if kind == b"IDAT":
            if not done:
                out += chunk(b"IDAT", idat)
                done = True
        else:
            out += chunk(kind, body)
    return out


def validator_image_rules(out, repo):
    """tests/validators/rules_test.cc ImageRules.*: records over copies of the example images. The
    test's look-alike is a JPEG re-encode; here it is the same pixels recompressed (other bytes)."""
    d = os.path.join(out, "validators", "image-rules")
    examples = os.path.join(repo, "data", "examples", "images")
    kitchen_png = open(os.path.join(examples, "kitchen_0001.png"), "rb").read()
    put(f"{d}/images/kitchen.png", kitchen_png)
    put(f"{d}/images/desk.png", open(os.path.join(examples, "desk_0002.png"), "rb").read())
    put(f"{d}/images/kitchen_copy.png", png_recompressed(kitchen_png))
    put(f"{d}/images/kitchen_again.png", kitchen_png)
    put(f"{d}/images/text.png", "not a png")
    sha = hashlib.sha256(kitchen_png).hexdigest()

    def kitchen(rid="val-0001", split="val"):
        r = good_record(rid, split, "images/kitchen.png")
        r["image"]["sha256"] = sha
        return r
    missing, text, wrong_sha, big = kitchen(), kitchen(), kitchen(), kitchen()
    missing["image"]["file"] = "images/nope.png"
    text["image"] = {"file": "images/text.png", "width": 640, "height": 480}
    wrong_sha["image"]["sha256"] = "a" * 64
    big["image"].update(width=1280, height=960)
    cases = {
        "matches": [kitchen()], "missing": [missing], "not-an-image": [text], "sha256": [wrong_sha], "size": [big],
        "near-duplicate": [kitchen(), good_record("train-0001", "train", "images/kitchen_copy.png")],
        "near-duplicate-other": [kitchen(), good_record("train-0001", "train", "images/desk.png")],
        "near-duplicate-same-split": [kitchen(), good_record("val-0002", "val", "images/kitchen_copy.png")],
        "leak-by-hash": [good_record("val-0001", "val", "images/kitchen.png"),
                         good_record("train-0001", "train", "images/kitchen_again.png")],
    }
    for name, records in cases.items():
        put(f"{d}/{name}.imdial.jsonl", jsonl(records))


def eval_cli(out):
    """tests/eval/cli_test.cc (EvalCli.*): 4 val records on target [100,100,200,200], predictions."""
    d = os.path.join(out, "eval")
    recs = [record(f"val-{i}", "val", "images/scene.png", [((100, 100, 200, 200), "cup")], "I am thirsty", [0],
                   [(0, "do you want the cup?", "yes", [0])], 0) for i in range(4)]
    put(f"{d}/val.imdial.jsonl", jsonl(recs))
    put(f"{d}/runs/prograsp.jsonl", '{"id":"val-0","box":[100,100,200,200]}\n{"id":"val-1","box":[100,100,200,150]}\n'
                                    '{"id":"val-2","box":null}\n')
    put(f"{d}/p.jsonl", "".join(f'{{"id":"val-{i}","method":"x","box":[100,100,200,200]}}\n' for i in range(4)))
    put(f"{d}/malformed/bad.jsonl",
        '{"id":"val-0","box":[1,2,3,4]}\n{"id":"val-1","box":[1,2,3]}\n{"id":"nope","box":null}\n')
    put(f"{d}/lenient/bad.jsonl", '{"id":"val-0","box":[100,100,200,200]}\n{"id":"val-1","box":[1,2,3]}\n')
    top = rnd = ""
    for i in range(4):
        ident = f'"id":"val-{i}","method":"prograsp"'
        top += "{" + ident + ',"box":[100,100,200,200]}\n'
        rnd += "{" + ident + ',"box":' + ("[100,100,200,200]" if i < 2 else "[0,0,10,10]") + "}\n"
    put(f"{d}/top.jsonl", top)
    put(f"{d}/random.jsonl", rnd)


def labelstudio_cli(out):
    """tests/converters/labelstudio_tasks_test.cc (LabelStudioCli.MalformedExportExitsTwoWithOneLine)."""
    put(os.path.join(out, "labelstudio", "bad.json"), '[{"id": 1, "data": {"image": "a.png"} "annotations": []}]')


# tests/converters/labelstudio_fixtures.h's helpers: a single-task export around `results`, a box.
GEOM = '"x":10,"y":10,"width":20,"height":20'
UTT = '{"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["hi"]}}'
SIZE = '"original_width":640,"original_height":480,"image_rotation":0'


def task_with(results, extra=""):
    return ('[{"id": 40, "data": {"image": "kitchen_0001.png"' + extra + '}, "annotations": [{"id": 9, "result": [' +
            results + "]}]}]")


def rect(rid, label, geometry, extra=SIZE):
    return ('{"id":"' + rid + '","type":"rectanglelabels","from_name":"box","to_name":"scene",' + extra +
            ',"value":{' + geometry + ',"rotation":0,"rectanglelabels":["' + label + '"]}}')


def labelstudio_bad_cases():
    """labelstudio_reading_test.cc bad_cases(): name -> export text (LabelStudioBadInput.*)."""
    target = rect("t", "R0_target", GEOM)
    one = task_with(target + "," + UTT)
    return {
        "MissingComma": '[{"id": 1, "data": {"image": "a.png"} "annotations": []}]',
        "Unclosed": '[{"id": 1, "data": {"image": "a.png"}, "annotations": []}',
        "GarbageBetweenTasks": '[{"id": 1, "annotations": [], "data": {}} x]',
        "ScalarRoot": "42",
        "Empty": "  ",
        "PercentTimes100": task_with(rect("t", "R0_target", '"x":1000,"y":10,"width":20,"height":20') + "," + UTT),
        "WidthPastTheEdge": task_with(rect("t", "R0_target", '"x":90,"y":10,"width":20,"height":20') + "," + UTT),
        "ImageRotation": task_with(rect("t", "R0_target", GEOM, '"original_width":640,"original_height":480,'
                                                                '"image_rotation":90') + "," + UTT),
        "UnknownLabel": task_with(rect("t", "R2", GEOM) + "," + UTT),
        "UnknownControl": task_with(target + ',{"id":"n","type":"textarea","from_name":"notes","to_name":"scene",'
                                             '"value":{"text":["x"]}}'),
        "PolygonOnTheBoxControl": task_with('{"id":"p","type":"polygonlabels","from_name":"box","to_name":"scene",'
                                            '"value":{"points":[]}}'),
        "WrongImageTag": task_with('{"id":"t","type":"rectanglelabels","from_name":"box","to_name":"img",'
                                   '"value":{"x":1,"y":1,"width":1,"height":1}}'),
        "MissingX": task_with(rect("t", "R0_target", '"y":10,"width":20,"height":20')),
        "StringCoordinate": task_with(rect("t", "R0_target", '"x":"10","y":10,"width":20,"height":20')),
        "ImageNotFound": '[{"id": 41, "data": {"image": "/data/upload/3/0a1b2c3d-missing.png"}, "annotations": '
                         '[{"id": 1, "result": [' + target + "," + UTT + "]}]}]",
        "SizeMismatch": task_with(rect("t", "R0_target", GEOM, '"original_width":800,"original_height":600') + "," +
                                  UTT),
        "TwoTargets": task_with(target + "," + rect("t2", "R0_target", GEOM) + "," + UTT),
        "IouTie": task_with(target + "," + rect("t2", "R0", GEOM) + "," + rect("q", "Q1", GEOM) + "," + UTT),
        "RelationToNothing": task_with(target + ',{"type":"relation","from_id":"t","to_id":"ghost",'
                                                '"direction":"right"},' + UTT),
        "BadSplit": task_with(target + "," + UTT, ', "imdial_split": "holdout"'),
        "NoTaskId": '[{"data": {"image": "a.png"}, "annotations": []}]',
        "CategoryWithoutBox": task_with(target + "," + UTT + ',{"id":"zz","type":"textarea","from_name":"category",'
                                                             '"to_name":"scene","value":{"text":["cup"]}}'),
        "DuplicateIds": "[" + one[1:-1] + "," + one[1:],
    }




def labelstudio_ingest(out, repo):
    """labelstudio_test.cc's LabelStudioIngest / LabelStudioMapping tests, as exports for the CLI."""
    d = os.path.join(out, "labelstudio")
    for name, text in labelstudio_bad_cases().items():
        put(f"{d}/bad/{name}.json", text)
    # BadMappingsGiveOneLineErrors (and the depth camera mapping that reads).
    head = '{"imdial_labelstudio_mapping":1,"boxes":{"labels":{"A":'
    texts = '"texts":{"u":"utterance"}'
    put(f"{d}/mapping/bad-role.json", head + '["chosen"]}},' + texts + "}")
    put(f"{d}/mapping/no-target.json", head + '"candidate:0"}},' + texts + "}")
    put(f"{d}/mapping/depth.json", head + '"target"}},' + texts + ',"cloud":{"data_key":"depth","format":"depth16-png"}}')
    put(f"{d}/mapping/camera.json", head + '"target"}},' + texts + ',"cloud":{"data_key":"depth","format":"depth16-png",'
        '"depth_scale":0.001,"intrinsics":{"fx":615,"fy":615,"cx":320,"cy":240}}}')
    put(f"{d}/mapping/version.json", '{"imdial_labelstudio_mapping":2}')
    # SeveralAnnotationsNeedAnExplicitChoice, PredictionsOnlyWithTheFlag.
    # (The two exports are the test's literals, kept in tests/data/compare/.)
    compare = os.path.join(repo, "tests", "data", "compare")
    two = open(os.path.join(compare, "two-annotations.json"), encoding="utf-8").read().rstrip("\n")
    for name, updated in (("newer", "2023-01-02T10:00:00.000000Z"), ("older", "2022-12-31T10:00:00.000000Z"),
                          ("tie", "2023-01-01T10:00:00.000000Z")):
        put(f"{d}/two-annotations-{name}.json", two.replace("UPDATED", updated))
    put(f"{d}/predictions-only.json",
        open(os.path.join(compare, "predictions-only.json"), encoding="utf-8").read().rstrip("\n"))
    # ByteOffsetPointsIntoTheRightTask.
    good = '{"id": 1, "data": {"image": "a.png"}, "annotations": []}'
    put(f"{d}/byte-offset.json", "[\n" + good + ',\n{"id": 2, "data": {"image": "a.png"}, "annotations": [tru]}\n]')
    # IgnoreUnknownSkipsAndLists.
    put(f"{d}/unknown.json", task_with(rect("t", "R0_target", GEOM) + "," + rect("x", "R2", GEOM) + "," + UTT +
                                       ',{"id":"n","type":"textarea","from_name":"notes","to_name":"scene",'
                                       '"value":{"text":["x"]}}'))
    # RoundingIsOptIn.
    put(f"{d}/rounding.json", task_with(rect("t", "R0_target", '"x":27.08333333333334,"y":10.1,"width":10,"height":10')
                                        + "," + UTT))
    # ExifOrientationIsCheckedAgainstTheExport: a 640x480 JPEG (tests/data/export/images/desk.jpg) with an
    # EXIF orientation 6 segment after its SOI, as the test inserts one into its own JPEG.
    exif = bytes([0xFF, 0xE1, 0x00, 0x22]) + b"Exif\0\0II" + bytes([0x2A, 0, 8, 0, 0, 0, 1, 0, 0x12, 0x01, 3, 0, 1, 0,
                                                                     0, 0, 6, 0, 0, 0, 0, 0, 0, 0])
    jpg = open(os.path.join(repo, "tests/data/export/images/desk.jpg"), "rb").read()
    put(f"{d}/exif/turned.jpg", jpg[:2] + exif + jpg[2:])
    for name, size in (("landscape", '"original_width":640,"original_height":480'),
                       ("portrait", '"original_width":480,"original_height":640')):
        put(f"{d}/exif/{name}.json", task_with(rect("t", "R0_target", GEOM, size) + "," + UTT).replace(
            "kitchen_0001.png", "turned.jpg"))
    # StreamsAcrossChunksWithTrickyStrings: 1500 tasks, more than one 4 MiB chunk.
    note = "n" * 3000
    tasks = []
    for i in range(1500):
        tasks.append('{"id": ' + str(i) + ', "data": {"image": "kitchen_0001.png", "note": "a \\"}] { [ \\\\ ' + note +
                     '"}, "annotations": [{"id": 1, "result": [' + rect("t", "R0_target", GEOM) + "," +
                     '{"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":'
                     '["say \\"]}\\" \\\\"]}}' + "]}]}")
    put(f"{d}/chunks.json", "[" + ",\n".join(tasks) + "]")
    # ThreadCountChangesNothing: 4000 tasks, with and without errors.
    for errors in (False, True):
        tasks = []
        for i in range(4000):
            tid = i - 1 if errors and i % 997 == 500 else i
            geom = '"x":30,"y":10,"width":-20,"height":20' if i % 13 == 0 else GEOM
            results = rect("t", "R0_target", geom) + "," + UTT
            ann = '{"id": 1, "result": [' + results + "]}"
            if i % 211 == 0:
                ann = '{"id": 2, "was_cancelled": true, "result": [' + results + "]}"
            if errors and i % 1499 == 700:
                ann = '{"id": 1, "result": [' + rect("t", "no_such_label", GEOM) + "]}"
            tasks.append('{"id": ' + str(tid) + ', "data": {"image": "kitchen_0001.png", "note": "' + note +
                         '"}, "annotations": [' + ann + "]}")
        put(f"{d}/threads-{'errors' if errors else 'clean'}.json", "[" + ",\n".join(tasks) + "]")
    # ImageChecksAtCommitKeepFileOrder: 3000 tasks over kitchen_0001.png and a broken PNG.
    os.makedirs(f"{d}/commit-images", exist_ok=True)
    shutil.copyfile(os.path.join(repo, "data/examples/images/kitchen_0001.png"), f"{d}/commit-images/kitchen_0001.png")
    put(f"{d}/commit-images/broken.png", b"\x89PNG not really")
    tasks = []
    for i in range(3000):
        image, results = "kitchen_0001.png", rect("t", "R0_target", GEOM) + "," + UTT
        if i == 100:
            results = rect("t", "R0_target", GEOM, '"original_width":641,"original_height":480') + "," + UTT
        if i == 1700:
            image = "broken.png"
        if i == 2100:
            image, results = "broken.png", rect("t", "R0_target", GEOM, '"image_rotation":0') + "," + UTT
        if i == 2500:
            results = rect("t", "no_such_label", GEOM)
        tasks.append('{"id": ' + str(i) + ', "data": {"image": "' + image + '", "note": "' + note +
                     '"}, "annotations": [{"id": 1, "result": [' + results + "]}]}")
    put(f"{d}/commit.json", "[" + ",\n".join(tasks) + "]")


def grasp_cli(out):
    """tests/grasp/replay_test.cc (Cli.ReplayBadPcdIsOneLineAndExit2)."""
    put(os.path.join(out, "grasp", "bad.pcd"), "")


def runtime_cli(out):
    """tests/runtime/cli_test.cc (Cli.TerminalDialogueDrawsTheScene): what the user types."""
    put(os.path.join(out, "runtime", "terminal-answers.txt"), "No, I want the banana.\nyes\n")


def module_requests(out):
    """Module protocol sessions for `imdial module-server` (runtime/PROTOCOL.md): the handshake, then
    one request each: every method, and malformed boxes and lines."""
    d = os.path.join(out, "runtime", "requests")
    hello = '{"hello":"imdial-modules","protocol":1}\n'
    scene = ('"record":"syn-val-0","image":"scene.png","width":640,"height":480,'
             '"regions":[{"box":[338,27,430,181],"category":"banana"},{"box":[28,296,141,423],"category":"cup"}]')
    dialogue = '{"utterance":"I am thirsty","turns":[{"question":"Do you want the banana?","answer":"No."}]}'

    def request(calls, rid=1):
        return '{"id":' + str(rid) + "," + scene + ',"calls":[' + ",".join(calls) + "]}\n"
    boxes = "[[338,27,430,181],[28,296,141,423]]"
    every = [
        '{"method":"propose","dialogue":' + dialogue + "}",
        '{"method":"score","dialogue":' + dialogue + ',"boxes":' + boxes + "}",
        '{"method":"ask","dialogue":' + dialogue + ',"boxes":' + boxes + "}",
        '{"method":"interpret","boxes":' + boxes + ',"question":"Do you want the cup?","answer":"Yes."}',
        '{"method":"interpret","boxes":' + boxes + ',"question_from":{"call":2,"box":1},"answer":"Yes."}',
    ]
    put(f"{d}/every-method.jsonl", hello + request(every) + request(every[:2], 2))
    score = '{"method":"score","dialogue":' + dialogue + ',"boxes":BOXES}'
    for name, bad in (("box-arity", "[[338,27,430]]"), ("box-nonfinite", "[[1e999,27,430,181]]"),
                      ("box-inverted", "[[430,181,338,27]]"), ("box-string", '[["338",27,430,181]]')):
        put(f"{d}/{name}.jsonl", hello + request([score.replace("BOXES", bad)]))
    put(f"{d}/not-json.jsonl", hello + "not json\n")
    put(f"{d}/unknown-method.jsonl", hello + request(['{"method":"dance"}']))
    put(f"{d}/wrong-protocol.jsonl", '{"hello":"imdial-modules","protocol":2}\n')


def box_edges(out):
    """Boxes that are non-finite (1e999 reads as inf) or inverted, for every reader of boxes
    (issue #17 point 3 gives them one rule: these cases show what each reader does)."""
    d = os.path.join(out, "boxes")
    for name, box in (("nonfinite", [1e999, 180, 140, 330]), ("inverted", [140, 330, 60, 180])):
        r = good_record()
        r["regions"][0]["box"] = box
        put(f"{d}/{name}.imdial.jsonl", jsonl([r]).replace("Infinity", "1e999"))
        put(f"{d}/{name}.predictions.jsonl", '{"id":"val-0","box":' + json.dumps(box).replace("Infinity", "1e999") +
            '}\n{"id":"val-1","box":[100,100,200,200]}\n')
        put(f"{d}/{name}.prograsp.json", '[{"instruction": "I am thirsty", "bbox_cands": [' +
            json.dumps(box).replace("Infinity", "1e999") + ', [200, 210, 260, 330]], "gt_bbox": 0, '
            '"question1": "Do you want the can of coke?", "answer1": "Yes, that one.", "image_name": "kitchen_0001.png"}]')


def intrinsics(out, repo):
    """Camera intrinsics with fx = 0 in each reader of them (issue #17 point 7: two readers, one
    without the fx, fy > 0 check): a Label Studio mapping and an IM-Dial record's cloud."""
    d = os.path.join(out, "intrinsics")
    mapping = json.load(open(os.path.join(repo, "data", "labelstudio", "imdial.mapping.json")))
    for name, fx in (("fx0", 0), ("ok", 615)):
        mapping["cloud"] = {"data_key": "cloud", "format": "depth16-png", "depth_scale": 0.001,
                            "intrinsics": {"fx": fx, "fy": 615, "cx": 320, "cy": 240}}
        put(f"{d}/mapping-{name}.json", json.dumps(mapping, indent=2) + "\n")
        r = record("d0", "test-seen", "color.png", [((282, 137, 360, 267), "box")], "I need something to keep my pens in", [0], [], 0)
        r["cloud"] = {"file": "depth.png", "format": "depth16-png",
                      "intrinsics": {"fx": fx, "fy": 615, "cx": 320, "cy": 240}, "depth_scale": 0.001}
        keys = list(r)  # the cloud goes after the image, as the writer puts it
        keys.insert(keys.index("image") + 1, keys.pop(keys.index("cloud")))
        put(f"{d}/record-{name}.imdial.jsonl", jsonl([{k: r[k] for k in keys}]))
    put(f"{d}/episode.jsonl", '{"id":"d0","box":[282,137,360,267]}\n')


def annotator_cli(out):
    """tests/annotator/fixture.h Fixture(1) and server_test.cc's AnnotateCommand tests."""
    d = os.path.join(out, "annotator")
    r = record("d0", "train", "images/s0.png",
               [((10, 10, 110, 110), "cup"), ((200, 200, 300, 320), "bottle"), ((400, 50, 500, 150), "banana")],
               "I am thirsty (dialogue 0)", [0, 1, 2],
               [(0, "Do you want the cup?", "No, something to drink from a bottle.", [1])], 1)
    put(f"{d}/dialogues.imdial.jsonl", jsonl([r]))
    for i in range(3):
        put(f"{d}/images/s{i}.png", b"\x89PNG fake " + str(i).encode())
    os.makedirs(f"{d}/images/sub", exist_ok=True)
    put(f"{d}/images/notes.txt", "not an image")
    put(f"{d}/bad/dialogues.imdial.jsonl", '{"id": 1}\n')


def crash_safety(out, big):
    """tests/tools/crash_safety_test.cc write_dataset(): n records over 16 one-colour 64x48 images."""
    d = os.path.join(out, "crash")
    imgs = []
    for k in range(16):
        name = f"scene{k}.png"
        data = png_rgb(64, 48, (90, 255 - 16 * k, 16 * k))  # cv::Scalar(16k, 255-16k, 90) is BGR
        put(f"{d}/images/{name}", data)
        imgs.append((name, hashlib.sha256(data).hexdigest()))
    imgs.sort()
    cats = ["mug", "bowl", "tea box", "cereal box"]

    def dataset(n):
        recs = []
        for i in range(n):
            name, sha = imgs[i % len(imgs)]
            x, y = (i * 7) % 20, (i * 5) % 10
            a, b = cats[i % 4], cats[(i + 1) % 4]
            recs.append(record(f"k-{i}", "unassigned", f"images/{name}",
                               [((x, y, x + 16, y + 20), a), ((x + 30, y + 10, x + 44, y + 36), b)],
                               f"I would like item number {i}", [0, 1],
                               [(0, f"Do you want the {a}?", "No, the other one.", [1])], 1, sha=sha, width=64,
                               height=48))
        return jsonl(recs)

    put(f"{d}/small.imdial.jsonl", dataset(300))
    put(f"{d}/big.imdial.jsonl", dataset(big))


def main():
    args = sys.argv[1:]
    big = 20000  # crash_safety_test.cc's kBig
    if "--big" in args:
        i = args.index("--big")
        big = int(args[i + 1])
        del args[i:i + 2]
    if len(args) != 1:
        sys.exit(__doc__.strip().splitlines()[2])
    out = args[0]
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the checkout this script is in
    validators_cli(out)
    validator_rules(out)
    validator_image_rules(out, repo)
    eval_cli(out)
    labelstudio_cli(out)
    labelstudio_ingest(out, repo)
    grasp_cli(out)
    runtime_cli(out)
    annotator_cli(out)
    module_requests(out)
    box_edges(out)
    intrinsics(out, repo)
    crash_safety(out, big)


if __name__ == "__main__":
    main()
