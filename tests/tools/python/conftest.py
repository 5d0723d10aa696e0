"""Fixtures of the Python module's tests: the imdial binary the module is compared with, and the
bundled sample (data/sample) ingested, split and run as the demo does, once per test session.
ctest sets IMDIAL_BINARY and IMDIAL_SOURCE_DIR (tests/CMakeLists.txt) and puts the build tree's
package on PYTHONPATH."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("IMDIAL_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[3]))
BINARY = os.environ.get("IMDIAL_BINARY", "")


def imdial_cli(*args, check=True, cwd=None):
    """Runs the imdial binary; returns (exit code, stdout, stderr)."""
    assert BINARY, "IMDIAL_BINARY is not set (ctest sets it)"
    p = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError("imdial %s: exit %d\n%s" % (" ".join(map(str, args)), p.returncode, p.stderr))
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="session")
def sample(tmp_path_factory):
    """The sample as IM-Dial, its splits, and an eval set (val + test-unseen) with two runs' traces."""
    out = tmp_path_factory.mktemp("sample")
    data = SOURCE / "data" / "sample"
    dataset = out / "sample.imdial.jsonl"
    imdial_cli("ingest", "labelstudio", data / "labelstudio-export.json", "--images", data / "images",
               "--clouds", data / "scenes", "-o", dataset)
    (out / "unseen.txt").write_text("tea box\n")
    imdial_cli("split", dataset, "-o", out / "splits", "--seed", 7, "--val", 0.2,
               "--unseen-categories", out / "unseen.txt")
    splits = out / "splits"
    eval_set = splits / "val+test-unseen.imdial.jsonl"
    eval_set.write_text((splits / "val.imdial.jsonl").read_text() + (splits / "test-unseen.imdial.jsonl").read_text())
    imdial_cli("train-baseline", splits / "train.imdial.jsonl", "-o", out / "baseline.json")
    traces = []
    for method in ("prograsp", "silent"):
        t = out / ("traces-%s.jsonl" % method)
        imdial_cli("run", eval_set, "--modules", "baseline:%s" % (out / "baseline.json"), "--user", "oracle",
                   "--method", method, "-o", t)
        traces.append(t)
    return {"dir": out, "dataset": dataset, "splits": splits, "eval_set": eval_set, "traces": traces,
            "unseen": out / "unseen.txt"}


def read_json_lines(path):
    return [json.loads(line) for line in pathlib.Path(path).read_text().splitlines() if line.strip()]
