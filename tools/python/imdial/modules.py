"""PROGrasp's modules written in Python.

An object with four methods is a set of modules (runtime/PROTOCOL.md has what each returns; every
score is a natural-log, length-normalised sequence score, <= 0; None means minus infinity):

    propose(scene, dialogue) -> (boxes, scores)             VG generates
    score(scene, dialogue, boxes) -> scores                  VG scores
    ask(scene, dialogue, boxes) -> questions                 Q-gen, one question per box
    interpret(scene, boxes, question, answer) -> scores      A-int

`scene` has id, image (a path), width, height and regions; `dialogue` has utterance and turns
(each with question and answer); boxes are imdial.Box (list-like [x1, y1, x2, y2]) and may be
returned as Box or as 4 numbers. Optional attributes: `name` (for messages and traces) and
`propose_scores_are_vg_scores` (the protocol feature of that name).

serve(obj) speaks the process protocol on stdin/stdout, so `imdial run --modules
"process:python3 my_modules.py"` and `imdial module-check` use the object; imdial.run(records,
modules=obj) runs the same dialogues in process, with the same traces.
"""

from imdial._imdial import serve  # noqa: F401

__all__ = ["serve"]
