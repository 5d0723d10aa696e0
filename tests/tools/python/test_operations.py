"""imdial.validate, split, training_examples and evaluate give what their commands give."""

import base64
import csv
import io
import json
import pathlib

import pytest

import imdial
from conftest import imdial_cli, read_json_lines


def with_findings(sample, tmp_path):
    """The sample with two records that break rules (an utterance naming its target; a box
    inverted)."""
    records = imdial.read(sample["dataset"])
    records[1].utterance = "Give me the %s." % records[1].regions[records[1].target].category
    records[3].regions[0].box.x1 = records[3].regions[0].box.x2 + 5
    f = pathlib.Path(sample["dataset"]).parent / "with-findings.imdial.jsonl"
    imdial.write(f, records)
    return f, records


def test_validate_lists_the_findings_of_imdial_validate(sample, tmp_path):
    f, records = with_findings(sample, tmp_path)
    code, out, _ = imdial_cli("validate", f, "--format", "json", check=False)
    assert code == 1
    expected = json.loads(out)["findings"]
    assert len(expected) >= 2
    assert imdial.validate(f) == expected
    assert imdial.validate(records, dataset=f) == expected  # in memory: the same rules, lines, files
    assert imdial.validate(records, dataset=f, only=["names-category"]) == [x for x in expected if x["rule"] == "names-category"]
    assert imdial.validate(sample["dataset"]) == []
    assert imdial.validate([str(f), sample["dataset"]]) == imdial.validate((f, sample["dataset"]))  # several files
    with pytest.raises(imdial.Error, match="unknown rule"):
        imdial.validate(f, only=["names-categry"])


def test_split_writes_the_files_of_imdial_split_byte_for_byte(sample, tmp_path):
    report = imdial.split(sample["dataset"], tmp_path / "py", seed=7, val=0.2, unseen_categories=sample["unseen"])
    assert report["written"] and {s["split"] for s in report["splits"]} >= {"train", "val", "test-unseen"}
    names = sorted(p.name for p in sample["splits"].glob("*.imdial.jsonl") if "+" not in p.name)
    assert names == sorted(p.name for p in (tmp_path / "py").glob("*.imdial.jsonl"))
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (sample["splits"] / name).read_bytes(), name
    other = imdial.split(sample["dataset"], tmp_path / "seed8", seed=8, val=0.2, unseen_categories=sample["unseen"])
    assert other["written"]
    with pytest.raises(imdial.Error, match="no such file"):
        imdial.split(tmp_path / "missing.jsonl", tmp_path / "out")


def all_splits(sample):
    """train, val and test-unseen in one file (beside the split files: their paths are relative to it)."""
    f = sample["splits"] / "all.imdial.jsonl"
    f.write_text("".join((sample["splits"] / ("%s.imdial.jsonl" % s)).read_text() for s in ("train", "val", "test-unseen")))
    return f


@pytest.mark.parametrize("compat", ["none", "reference"])
def test_training_examples_are_the_rows_of_imdial_export(sample, tmp_path, compat):
    dataset = all_splits(sample)
    out = tmp_path / "tsv"
    imdial_cli("export", "all", dataset, "-o", out, "--as", "ofa-tsv", "--compat", compat)
    manifest = json.loads((out / "export.json").read_text())
    by_module = {}
    for module in ("vg", "qgen", "aint", "eval"):
        by_module[module] = imdial.training_examples(dataset, module, compat=compat)
        assert by_module[module], module
    compared = 0
    for f in manifest["files"]:
        rows = [r for r in by_module[f["module"]] if r["split"] == f["split"].replace("_", "-")]
        text = (out / f["name"]).read_bytes().decode()
        if compat == "reference":  # the reference's rows: csv quoting, "\r\n"
            csv.field_size_limit(1 << 30)  # the image column
            lines = list(csv.reader(io.StringIO(text, newline=""), delimiter="\t"))
        else:
            lines = [line.split("\t") for line in text.split("\n")[:-1]]
        assert len(lines) == len(rows) == f["rows"], f["name"]
        for fields, row in zip(lines, rows):
            assert tuple(fields[:4]) == row["columns"], f["name"]
            image = base64.b64encode(pathlib.Path(row["image"]).read_bytes()).decode()
            assert fields[-1] == image, f["name"]
            compared += 1
    assert compared == sum(len(v) for v in by_module.values())
    # The JSON Lines layout holds the same rows (image paths there are relative to the output).
    imdial_cli("export", "all", dataset, "-o", tmp_path / "jsonl", "--as", "jsonl", "--compat", compat)
    for f in json.loads((tmp_path / "jsonl" / "export.json").read_text())["files"]:
        rows = [r for r in by_module[f["module"]] if r["split"] == f["split"].replace("_", "-")]
        written = read_json_lines(tmp_path / "jsonl" / f["name"])
        assert [{k: v for k, v in r.items() if k not in ("image", "columns")} for r in rows] == \
               [{k: v for k, v in w.items() if k != "image"} for w in written], f["name"]


def test_training_examples_refuse_a_box_outside_its_image(sample):
    records = imdial.read(sample["dataset"])
    records[2].regions[0].box.x2 = 700
    with pytest.raises(imdial.Error, match="reaches outside the 640x480 image") as e:
        imdial.training_examples(records, "vg", dataset=sample["dataset"])
    assert e.value.field == "regions[0].box" and e.value.line == 3
    assert imdial.training_examples(records, "vg", dataset=sample["dataset"], clip=True)


def test_evaluate_gives_the_dict_of_imdial_eval_json(sample):
    traces = [str(t) for t in sample["traces"]]
    _, out, _ = imdial_cli("eval", *traces, "--dataset", sample["eval_set"], "--by", "split", "--format", "json")
    expected = json.loads(out)
    assert imdial.evaluate(traces, sample["eval_set"], by=["split"]) == expected
    # The same from dicts and records in memory: only the file names differ.
    dicts = [line for t in traces for line in read_json_lines(t)]
    got = imdial.evaluate(dicts, imdial.read(sample["eval_set"]), by=["split"])
    assert {k: v for k, v in got.items() if k not in ("dataset", "files")} == \
           {k: v for k, v in expected.items() if k not in ("dataset", "files")}
    # A generator of traces (each item let go as the iterator advances) is read safely.
    assert imdial.evaluate((d for d in dicts), imdial.read(sample["eval_set"]), by=["split"]) == got
    with pytest.raises(imdial.Error, match="no-such-id"):
        imdial.evaluate([dict(dicts[0], id="no-such-id")], sample["eval_set"])
