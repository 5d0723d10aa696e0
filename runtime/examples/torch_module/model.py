"""The example's model: pixel features of a box, bag-of-words text features, and one small torch
network holding VG, the colour->category classifier (for Q-gen) and A-int.

Nothing here reads a region's category at serving time: a box is seen only through the pixels of
its crop. Categories are training labels (the classifier's classes and the mention labels)."""
import math
import re

import numpy as np
import torch
from torch import nn

FEATURES = 9      # median, mean and std RGB of the crop
DIM = 32          # the colour embedding
LOG_EPS = 1e-6    # floor of A-int's probability: a log-score stays finite

try:
    import imdial as _imdial
except ImportError:
    _imdial = None


def read_image(path):
    """HxWx3 uint8 RGB. imdial's decoder when its Python module is there (the pixels the runtime
    sees), else PIL."""
    if _imdial is not None and hasattr(_imdial, "read_image"):
        return np.asarray(_imdial.read_image(str(path)), dtype=np.uint8)
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.uint8)


def box_features(image, box):
    """Colour statistics of the box's interior (10 % inset, so edges and a neighbour's border stay
    out). The median is the fill colour even where a label is drawn over it."""
    h, w = image.shape[:2]
    x1, y1, x2, y2 = (float(v) for v in box)
    dx, dy = 0.1 * (x2 - x1), 0.1 * (y2 - y1)
    c1 = min(max(int(math.floor(x1 + dx)), 0), w - 1)
    r1 = min(max(int(math.floor(y1 + dy)), 0), h - 1)
    c2 = min(max(int(math.ceil(x2 - dx)), c1 + 1), w)
    r2 = min(max(int(math.ceil(y2 - dy)), r1 + 1), h)
    crop = image[r1:r2, c1:c2].reshape(-1, 3).astype(np.float64) / 255.0
    f = np.concatenate([np.median(crop, axis=0), crop.mean(axis=0), crop.std(axis=0)])
    return f.astype(np.float32)


def tokens(text):
    return re.findall(r"[a-z0-9']+", text.lower())


class Vocab:
    def __init__(self, words):
        self.words = sorted(set(words))
        self.index = {w: i for i, w in enumerate(self.words)}

    def bow(self, text):
        """Binary bag of words; words outside the training vocabulary are dropped."""
        v = torch.zeros(len(self.words))
        for t in tokens(text):
            if t in self.index:
                v[self.index[t]] = 1.0
        return v


class Net(nn.Module):
    """A text is read once into [mention (D) | polarity | names | intent (one per category)]: the
    object the text names, the logit that an answer means yes, the logit that an answer names an
    object, and how well each category fits an utterance."""

    def __init__(self, vocab_size, n_categories):
        super().__init__()
        self.colour = nn.Sequential(nn.Linear(FEATURES, 64), nn.ReLU(), nn.Linear(64, DIM))
        self.category = nn.Linear(DIM, n_categories)  # Q-gen names the box by this
        self.text = nn.Linear(vocab_size, DIM + 2 + n_categories)
        self.log_alpha = nn.Parameter(torch.zeros(()))  # weight of a turn's evidence in VG

    def embed(self, feats):
        return self.colour(feats)

    def encode(self, bow):
        return self.text(bow)

    @staticmethod
    def match(text_vec, h):
        """Logit that the text names the box: text_vec [..., D], h [..., R, D] -> [..., R]."""
        return (text_vec.unsqueeze(-2) * h).sum(-1)

    def aint_parts(self, h, q, a):
        """The logits A-int is built from (h [..., R, D]; q, a encoded texts [..., E])."""
        return (self.match(q[..., :DIM], h), self.match(a[..., :DIM], h),
                a[..., DIM:DIM + 1], a[..., DIM + 1:DIM + 2])

    def aint_logp(self, h, q, a):
        """log P_A(a | box, q): the answer's polarity agrees with whether q is about the box, and
        an answer that names an object names this box."""
        qm, am, pol, names = (x.sigmoid() for x in self.aint_parts(h, q, a))
        p = (pol * qm + (1 - pol) * (1 - qm)) * ((1 - names) + names * am)
        return p.clamp(LOG_EPS, 1.0).log()

    def vg_logits(self, h, u, q, a, turn_mask):
        """VG's logit per box: h [N, R, D], u [N, E], q/a [N, T, E], turn_mask [N, T] -> [N, R].
        The fit of the category the box looks like to the utterance, plus each recorded turn's
        A-int evidence, weighted."""
        logit = self.match(u[..., DIM + 2:], self.category(h).softmax(-1))
        if q.shape[1]:
            ev = self.aint_logp(h.unsqueeze(1), q, a)  # [N, T, R]
            logit = logit + self.log_alpha.exp() * (ev * turn_mask.unsqueeze(-1)).sum(1)
        return logit


def iou(a, b):
    """The reference IoU (formats/IMDIAL.md): no +1 pixel, 1e-6 in the denominator."""
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    inter = max(iw, 0.0) * max(ih, 0.0)
    area = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1])
    return inter / (area - inter + 1e-6)


def log_normalise(logit, others):
    """log softmax of logit against the other boxes' logits, in doubles: <= 0 by construction."""
    m = max([logit] + others)
    z = m + math.log(sum(math.exp(v - m) for v in [logit] + others))
    return min(0.0, logit - z)


def save(path, net, vocab, categories, meta):
    torch.save({"state": net.state_dict(), "vocab": vocab.words, "categories": categories,
                "meta": meta}, path)


def load(path):
    ckpt = torch.load(path, map_location="cpu")
    vocab = Vocab(ckpt["vocab"])
    net = Net(len(vocab.words), len(ckpt["categories"]))
    net.load_state_dict(ckpt["state"])
    net.eval()
    return net, vocab, ckpt["categories"], ckpt["meta"]
