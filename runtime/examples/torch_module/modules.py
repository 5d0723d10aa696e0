"""PROGrasp's three modules (VG, Q-gen, A-int) served by the example torch model.

    python3 modules.py WEIGHTS.pt      # a module server for imdial run --modules "process:..."

or in process: TorchModules(WEIGHTS) passed to imdial.run. The scene's regions serve as box
proposals (a detector's output); their categories are never read: every box is seen through
the pixels of its crop."""
import collections
import math
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import model  # noqa: E402

SAME_BOX_IOU = 0.5  # a box stands in for the proposals it overlaps this much when normalising VG


class TorchModules:
    name = "torch-example"
    # Each propose score is the box's score-call value (both are _vg_logp): the protocol feature
    # propose_vg_scores, so SilentGrasp's pick needs no rescoring trip.
    propose_scores_are_vg_scores = True

    def __init__(self, weights_path, cached_images=4):
        torch.set_num_threads(1)
        self.net, self.vocab, self.categories, self.meta = model.load(weights_path)
        self.cached_images = cached_images
        self._images = collections.OrderedDict()  # (scene id, path) -> pixels, least recent first
        self._embeddings = {}                     # (scene id, path, box) -> embedding

    # ---- pixels -----------------------------------------------------------------------------
    def _image(self, scene):
        key = (scene.id, str(scene.image))
        if key in self._images:
            self._images.move_to_end(key)
        else:
            self._images[key] = model.read_image(scene.image)
            if len(self._images) > self.cached_images:
                old, _ = self._images.popitem(last=False)
                self._embeddings = {k: v for k, v in self._embeddings.items() if k[:2] != old}
        return self._images[key]

    def _embed(self, scene, box):
        """One box at a time, so a box's numbers do not depend on what else is in the call."""
        box = tuple(float(v) for v in box)
        key = (scene.id, str(scene.image), box)
        if key not in self._embeddings:
            f = torch.from_numpy(model.box_features(self._image(scene), box)).unsqueeze(0)
            with torch.no_grad():
                self._embeddings[key] = self.net.embed(f)  # [1, D]
        return self._embeddings[key]

    # ---- VG -----------------------------------------------------------------------------------
    def _encode(self, text):
        with torch.no_grad():
            return self.net.encode(self.vocab.bow(text))

    def _dialogue_tensors(self, dialogue):
        turns = list(dialogue.turns)
        size = self.net.text.out_features
        q = torch.stack([self._encode(t.question) for t in turns]) if turns else torch.zeros(0, size)
        a = torch.stack([self._encode(t.answer) for t in turns]) if turns else torch.zeros(0, size)
        u = self._encode(dialogue.utterance).unsqueeze(0)
        return u, q.unsqueeze(0), a.unsqueeze(0), torch.ones(1, len(turns))

    def _logit(self, scene, tensors, box):
        u, q, a, tm = tensors
        with torch.no_grad():
            return float(self.net.vg_logits(self._embed(scene, box).unsqueeze(0), u, q, a, tm)[0, 0])

    def _vg_logp(self, scene, tensors, box):
        """log P_V(box | image, dialogue): softmax of the box against the scene's proposals, the
        box taking the place of those it overlaps; so a box's score is the same in every call."""
        box = [float(v) for v in box]
        others = [self._logit(scene, tensors, r.box) for r in scene.regions
                  if model.iou([float(v) for v in r.box], box) < SAME_BOX_IOU]
        return model.log_normalise(self._logit(scene, tensors, box), others)

    def score(self, scene, dialogue, boxes):
        t = self._dialogue_tensors(dialogue)
        return [self._vg_logp(scene, t, b) for b in boxes]

    def propose(self, scene, dialogue):
        """The proposals VG finds most likely, until meta's mass is covered (at least one)."""
        t = self._dialogue_tensors(dialogue)
        boxes = [[float(v) for v in r.box] for r in scene.regions]
        if not boxes:  # no proposals to choose from: the whole image
            boxes = [[0.0, 0.0, float(scene.width), float(scene.height)]]
        scored = sorted(((self._vg_logp(scene, t, b), i) for i, b in enumerate(boxes)),
                        key=lambda s: (-s[0], s[1]))
        out, mass = [], 0.0
        for s, i in scored[:self.meta["propose_max"]]:
            out.append((boxes[i], s))
            mass += math.exp(s)
            if mass >= self.meta["propose_mass"]:
                break
        return [b for b, _ in out], [s for _, s in out]

    # ---- Q-gen --------------------------------------------------------------------------------
    def ask(self, scene, dialogue, boxes):
        """Name each box by the category its colour looks like, in the learned template."""
        out = []
        for b in boxes:
            with torch.no_grad():
                c = int(self.net.category(self._embed(scene, b)).argmax(-1)[0])
            out.append(self.meta["template"].replace("{category}", self.categories[c]))
        return out

    # ---- A-int --------------------------------------------------------------------------------
    def interpret(self, scene, boxes, question, answer):
        q, a = self._encode(question).unsqueeze(0), self._encode(answer).unsqueeze(0)
        out = []
        for b in boxes:
            with torch.no_grad():
                out.append(min(0.0, float(self.net.aint_logp(self._embed(scene, b).unsqueeze(0), q, a)[0, 0])))
        return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python3 modules.py WEIGHTS.pt")
    try:
        import imdial.modules
    except ImportError as e:
        sys.exit("modules.py: serving needs the imdial Python module (imdial.modules.serve): %s" % e)
    imdial.modules.serve(TorchModules(sys.argv[1]))


if __name__ == "__main__":
    main()
