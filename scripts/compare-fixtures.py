#!/usr/bin/env python3
"""Writes the inputs that the CLI tests build in C++ code, for scripts/compare-outputs.sh.

usage: compare-fixtures.py OUTDIR [--big N]

Each function below names the test whose fixture it reproduces (same records, same bytes where
the test writes bytes; IM-Dial records in the compact layout formats/src/imdial_io.cc writes).
The output depends on nothing but this file, so the old and the new binary get identical inputs.
Python's standard library only.
"""
import hashlib
import json
import os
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
    """tests/converters/labelstudio_test.cc (LabelStudioCli.MalformedExportExitsTwoWithOneLine)."""
    put(os.path.join(out, "labelstudio", "bad.json"), '[{"id": 1, "data": {"image": "a.png"} "annotations": []}]')


def grasp_cli(out):
    """tests/grasp/replay_test.cc (Cli.ReplayBadPcdIsOneLineAndExit2)."""
    put(os.path.join(out, "grasp", "bad.pcd"), "")


def runtime_cli(out):
    """tests/runtime/cli_test.cc (Cli.TerminalDialogueDrawsTheScene): what the user types."""
    put(os.path.join(out, "runtime", "terminal-answers.txt"), "No, I want the banana.\nyes\n")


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
    validators_cli(out)
    eval_cli(out)
    labelstudio_cli(out)
    grasp_cli(out)
    runtime_cli(out)
    annotator_cli(out)
    crash_safety(out, big)


if __name__ == "__main__":
    main()
