"""Modules written in Python: imdial.modules.serve speaks the process protocol, imdial.run runs
Algorithm 1 in process, and the example PyTorch module gives the same traces both ways."""

import json
import shlex
import sys
import textwrap

import pytest

import imdial
from conftest import SOURCE, imdial_cli, read_json_lines

EXAMPLE = SOURCE / "runtime" / "examples" / "torch_module"


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """Synthetic data and the example model trained on it."""
    d = tmp_path_factory.mktemp("synthetic")
    imdial_cli("train-baseline", "--write-synthetic", d)
    import subprocess
    subprocess.run([sys.executable, EXAMPLE / "train.py", d, "-o", d / "weights.pt"], check=True, timeout=600,
                   capture_output=True)
    return d


def process_spec(*args):
    return "process:" + " ".join(shlex.quote(str(a)) for a in (sys.executable, *args))


def strip_modules(trace):
    settings = dict(trace["settings"])
    settings.pop("modules")
    return dict(trace, settings=settings)


def test_the_example_module_gives_the_same_traces_served_and_in_process(example, tmp_path):
    sys.path.insert(0, str(EXAMPLE))
    from modules import TorchModules
    val = example / "val.imdial.jsonl"
    spec = process_spec(EXAMPLE / "modules.py", example / "weights.pt")
    _, out, _ = imdial_cli("module-check", "--modules", spec)
    assert "9 checks ok" in out
    for method in ("prograsp", "silent"):
        served = tmp_path / ("served-%s.jsonl" % method)
        imdial_cli("run", val, "--modules", spec, "--user", "oracle", "--method", method, "-o", served)
        in_process = imdial.run(val, modules=TorchModules(str(example / "weights.pt")), method=method)
        assert [strip_modules(t) for t in read_json_lines(served)] == [strip_modules(t) for t in in_process]
        assert in_process[0]["settings"]["modules"] == "python:torch-example"
    # It learned: PROGrasp finds the target in most dialogues (the baseline's figure is 82 %).
    report = imdial.evaluate(in_process_prograsp := imdial.run(val, modules=TorchModules(str(example / "weights.pt"))), val)
    acc = report["groups"][0]["acc"][0]
    assert acc["k"] / acc["n"] >= 0.9, acc
    assert len(in_process_prograsp) == 100


MODULE_SCRIPT = textwrap.dedent('''
    import sys
    import imdial.modules

    class Modules:
        name = "tiny"
        def propose(self, scene, dialogue):
            print("a print goes to stderr, not into the protocol")
            return [list(r.box) for r in scene.regions], [-1.0] * len(scene.regions)
        def score(self, scene, dialogue, boxes):
            return [-0.5 if b[0] < 300 else -2.0 for b in boxes]
        def ask(self, scene, dialogue, boxes):
            return ["Do you want this one?"] * len(boxes)
        def interpret(self, scene, boxes, question, answer):
            if "{broken}" in sys.argv:
                raise RuntimeError("the model fell over")
            return [-0.1] * len(boxes)

    imdial.modules.serve(Modules())
''')


def test_serve_speaks_the_protocol_and_answers_a_python_error_as_an_error(tmp_path, sample):
    script = tmp_path / "tiny.py"
    script.write_text(MODULE_SCRIPT)
    code, out, _ = imdial_cli("module-check", "--modules", process_spec(script), check=False)
    assert code == 0, out
    assert "handshake: protocol 1, modules vg qgen aint, score mean-logprob, name 'tiny', features: question_from" in out
    code, out, err = imdial_cli("run", sample["eval_set"], "--modules", process_spec(script, "{broken}"), "--user",
                                "oracle", "-o", tmp_path / "t.jsonl", check=False)
    assert code == 2 and "RuntimeError: the model fell over" in err, err
    assert not (tmp_path / "t.jsonl").exists()


def test_run_reports_what_is_wrong_with_the_modules_object(sample):
    class Missing:
        def propose(self, scene, dialogue):
            return [], []
    with pytest.raises(imdial.Error, match="no score"):
        imdial.run(sample["eval_set"], modules=Missing())

    class Raises:
        def propose(self, scene, dialogue):
            raise KeyError("mine")
        score = ask = interpret = None
    with pytest.raises(KeyError, match="mine"):  # in process, the module's own exception
        imdial.run(sample["eval_set"], modules=Raises())

    class Positive:
        def propose(self, scene, dialogue):
            return [list(scene.regions[0].box)], [0.5]
        score = ask = interpret = None
    with pytest.raises(imdial.Error, match="a score must be a log-probability"):
        imdial.run(sample["eval_set"], modules=Positive(), method="silent")
    with pytest.raises(imdial.Error, match="unknown user"):
        imdial.run(sample["eval_set"], modules=Positive(), user="nobody")
