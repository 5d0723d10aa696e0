"""imdial.read / write / loads / dumps, the record objects, Box, iou, is_hit, quantize,
read_image: the same results as the imdial command and its libraries."""

import json
import os

import numpy
import pytest

import imdial
from conftest import SOURCE, imdial_cli


def test_read_then_write_gives_the_file_back_byte_for_byte(sample, tmp_path):
    records = imdial.read(sample["dataset"])
    assert len(records) == len(sample["dataset"].read_text().splitlines())
    imdial.write(tmp_path / "copy.imdial.jsonl", records)
    assert (tmp_path / "copy.imdial.jsonl").read_bytes() == sample["dataset"].read_bytes()
    first = sample["dataset"].read_text().splitlines()[0]
    assert imdial.dumps(imdial.loads(first)) == first
    assert records[0].to_dict() == json.loads(first)
    assert imdial.Record.from_dict(records[0].to_dict()) == records[0]


def test_write_refuses_records_the_reader_would_refuse(sample, tmp_path):
    records = imdial.read(sample["dataset"])
    records[1].target = 9
    records[2].id = records[0].id
    with pytest.raises(imdial.Error) as e:
        imdial.write(tmp_path / "bad.imdial.jsonl", records)
    assert e.value.field == "records[1].target"
    assert len(e.value.errors) == 2 and "records[2].id: duplicate record id" in e.value.errors[1]
    assert not (tmp_path / "bad.imdial.jsonl").exists()


def test_record_fields_are_typed_and_their_lists_are_live(sample):
    r = imdial.read(sample["dataset"])[0]
    assert isinstance(r.regions[0].box, imdial.Box)
    assert r.split == "unassigned" and r.image.width == 640 and r.image.height == 480
    r.regions[0].box.x1 = 1.5
    r.candidates.append(0)
    r.rounds.clear()
    d = r.to_dict()
    assert d["regions"][0]["box"][0] == 1.5 and d["candidates"][-1] == 0 and d["rounds"] == []
    with pytest.raises(TypeError):
        r.source["tool"] = "x"  # a read-only view: assign a dict instead
    r.source = {"tool": "mine", "pass": 2}
    assert r.to_dict()["source"] == {"tool": "mine", "pass": 2}
    with pytest.raises(imdial.Error) as e:
        r.split = "training"
    assert e.value.field == "split"


def test_bad_lines_raise_one_error_naming_file_line_and_field(tmp_path):
    good = json.dumps({"imdial": 1, "id": "a", "split": "val", "image": {"file": "a.png", "width": 640, "height": 480},
                       "regions": [{"box": [1, 2, 30, 40]}], "utterance": "I am thirsty", "candidates": [0],
                       "rounds": [], "target": 0})
    bad = good.replace('"target": 0', '"target": 5').replace('"id": "a"', '"id": "b"')
    f = tmp_path / "d.imdial.jsonl"
    f.write_text(good + "\n" + bad + "\n" + "{not json\n")
    with pytest.raises(imdial.Error) as e:
        imdial.read(f)
    assert (e.value.file, e.value.line, e.value.field) == (str(f), 2, "target")
    assert len(e.value.errors) == 2 and e.value.errors[1].startswith(str(f) + ":3:")
    assert isinstance(e.value, ValueError)
    (tmp_path / "empty.imdial.jsonl").write_text("\n\n")
    with pytest.raises(imdial.Error, match="no records"):
        imdial.read(tmp_path / "empty.imdial.jsonl")
    with pytest.raises(imdial.Error, match="is a folder, not an IM-Dial file"):
        imdial.read(tmp_path)
    with pytest.raises(imdial.Error, match="no such file"):
        imdial.read(tmp_path / "missing.jsonl")


def test_iou_and_is_hit_are_evals_rule():
    # The tie of eval/score.h: float32 arithmetic (the reference's) makes it exactly 0.5.
    assert imdial.iou([0, 0, 10, 10], [0, 0, 10, 20]) == 0.5
    assert imdial.iou([0, 0, 10, 10], [0, 0, 10, 20], arithmetic="double") < 0.5
    assert imdial.is_hit([0, 0, 10, 10], imdial.Box(0, 0, 10, 20))
    assert not imdial.is_hit([0, 0, 10, 10], [0, 0, 10, 20], rule="paper")
    assert not imdial.is_hit([0, 0, 10, 10], [0, 0, 10, 20], arithmetic="double")
    assert not imdial.is_hit([0, 0, 10, 10], [10, 0, 20, 10], tau=1e-9)  # touching: no overlap
    with pytest.raises(imdial.Error, match="a box is a Box or 4 numbers"):
        imdial.iou([0, 0, 1], [0, 0, 1, 1])


def test_quantize_and_dequantize_agree_with_the_command():
    for mode in ("round", "floor"):
        _, out, _ = imdial_cli("quantize", "--size", "640x480", "--mode", mode, "10.5,20,300.25,479")
        tokens = imdial.quantize([10.5, 20, 300.25, 479], (640, 480), mode=mode, tokens=True)
        assert tokens == out.strip()
        bins = imdial.quantize([10.5, 20, 300.25, 479], (640, 480), mode=mode)
        assert " ".join("<bin_%d>" % k for k in bins) == tokens
        _, out, _ = imdial_cli("dequantize", "--size", "640x480", tokens)
        assert imdial.dequantize(tokens, (640, 480)) == imdial.Box(*map(float, out.strip().split(",")))
        assert imdial.dequantize(bins, (640, 480)) == imdial.dequantize(tokens, (640, 480))
    with pytest.raises(imdial.Error, match="reaches outside the 640x480 image"):
        imdial.quantize([0, 0, 700, 10], (640, 480))
    with pytest.raises(imdial.Error, match="inverted"):
        imdial.quantize([30, 0, 20, 10], (640, 480))


def test_read_image_gives_the_original_rgb_pixels(sample):
    from PIL import Image
    r = imdial.read(sample["dataset"])[0]
    path = os.path.join(os.path.dirname(sample["dataset"]), r.image.file)
    pixels = imdial.read_image(path)
    assert pixels.dtype == numpy.uint8 and pixels.shape == (r.image.height, r.image.width, 3)
    with Image.open(path) as im:
        assert numpy.array_equal(pixels, numpy.asarray(im.convert("RGB")))
    with pytest.raises(imdial.Error, match="no such file"):
        imdial.read_image(str(SOURCE / "no-such-image.png"))
    with pytest.raises(imdial.Error, match="cannot decode image"):
        imdial.read_image(SOURCE / "README.md")
