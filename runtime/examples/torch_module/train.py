"""Train the example model on imdial's synthetic data (or any IM-Dial file with categories):

    python3 train.py SYNTH_DIR -o WEIGHTS.pt

reads SYNTH_DIR/train.imdial.jsonl and its images, prints the modules' accuracy on
SYNTH_DIR/val.imdial.jsonl and saves the weights, the vocabulary, the categories and Q-gen's
template in one file. Deterministic: the same data give the same bytes."""
import argparse
import collections
import json
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import model  # noqa: E402

EPOCHS = 300
PROPOSE_MASS = 0.9  # propose boxes until this much VG probability is covered
bce = torch.nn.functional.binary_cross_entropy_with_logits


def names_in(category, text):
    """Whether the text names the category (whole words, so 'pen' is not in 'pencil')."""
    return " %s " % " ".join(model.tokens(category)) in " %s " % " ".join(model.tokens(text))


def question_template(records):
    """Q-gen's template: the most frequent training question with the asked category cut out."""
    counts = collections.Counter()
    for r in records:
        for rd in r["rounds"]:
            cat = r["regions"][rd["ask"]].get("category")
            if cat and cat in rd["question"]:
                counts[rd["question"].replace(cat, "{category}")] += 1
    if not counts:
        sys.exit("train.py: no training question names its asked region's category")
    return min(counts.items(), key=lambda kv: (-kv[1], kv[0]))[0]


def load_split(path):
    records = [json.loads(line) for line in open(path, encoding="utf-8") if line.strip()]
    root = os.path.dirname(os.path.abspath(path))
    for r in records:
        image = model.read_image(os.path.join(root, r["image"]["file"]))
        r["feats"] = torch.from_numpy(np.stack([model.box_features(image, g["box"]) for g in r["regions"]]))
    return records


def tensors(records, vocab, cat_index):
    """Padded batch: N records x R regions x T turns. Texts are indices into one table (index 0
    the empty text), so each distinct text is encoded once per step."""
    texts = {"": 0}
    ix = lambda s: texts.setdefault(s, len(texts))  # noqa: E731
    n, rmax = len(records), max(len(r["regions"]) for r in records)
    tmax = max(len(r["rounds"]) for r in records)
    z = lambda *shape: torch.zeros(*shape)  # noqa: E731
    b = {"feats": z(n, rmax, model.FEATURES), "mask": torch.zeros(n, rmax, dtype=torch.bool),
         "cat": torch.full((n, rmax), -1, dtype=torch.long), "u": torch.zeros(n, dtype=torch.long),
         "q": torch.zeros(n, tmax, dtype=torch.long), "a": torch.zeros(n, tmax, dtype=torch.long),
         "qv": torch.zeros(n, tmax, rmax, dtype=torch.long), "av": torch.zeros(n, tmax, rmax, dtype=torch.long),
         "qv_mask": z(n, tmax, rmax), "av_mask": z(n, tmax, rmax), "tmask": z(n, tmax), "asked": z(n, tmax, rmax),
         "named": z(n, tmax, rmax), "yes": z(n, tmax), "any": z(n, tmax), "sets": z(n, tmax + 1, rmax)}
    for i, r in enumerate(records):
        k = len(r["regions"])
        b["feats"][i, :k], b["mask"][i, :k], b["u"][i] = r["feats"], True, ix(r["utterance"])
        b["cat"][i, :k] = torch.tensor([cat_index.get(g.get("category"), -1) for g in r["regions"]])
        b["sets"][i, 0, r["candidates"]] = 1.0
        for t, rd in enumerate(r["rounds"]):
            b["q"][i, t], b["a"][i, t], b["tmask"][i, t] = ix(rd["question"]), ix(rd["answer"]), 1.0
            b["asked"][i, t, rd["ask"]] = 1.0
            named = [names_in(g.get("category", ""), rd["answer"]) for g in r["regions"]]
            b["named"][i, t, :k] = torch.tensor(named, dtype=torch.float)
            b["yes"][i, t], b["any"][i, t] = float(rd["ask"] == r["target"]), float(any(named))
            b["sets"][i, t + 1, rd["candidates"]] = 1.0
            # the same question (answer) about every region of the scene, so that every category
            # word is learned, not only those of the objects that happened to be asked about
            for kind, text, about in (("qv", rd["question"], rd["ask"]), ("av", rd["answer"], r["target"])):
                cat = r["regions"][about].get("category")
                if cat and names_in(cat, text):
                    for j, g in enumerate(r["regions"]):
                        b[kind][i, t, j] = ix(text.replace(cat, g.get("category", cat)))
                        b[kind + "_mask"][i, t, j] = 1.0
    b["texts"] = torch.stack([vocab.bow(s) for s in texts])
    return b


def forward(net, b):
    """The regions' embeddings and every text's encoding, looked up per record."""
    e = net.encode(b["texts"])
    return net.embed(b["feats"]), {k: e[b[k]] for k in ("u", "q", "a", "qv", "av")}


def vg_prefix_logp(net, b, h, e, t):
    """log softmax over each scene's regions of VG given the utterance and the first t turns."""
    logit = net.vg_logits(h, e["u"], e["q"][:, :t], e["a"][:, :t], b["tmask"][:, :t])
    return logit.masked_fill(~b["mask"], float("-inf")).log_softmax(-1)


def variant_logits(net, h, ev):
    """Variant j of a text is about region j: [N, T, R variants, R regions]."""
    return net.match(ev[..., :model.DIM], h.unsqueeze(1).unsqueeze(1))


def losses(net, b):
    h, e = forward(net, b)
    m = b["mask"]
    out = {"category": torch.nn.functional.cross_entropy(net.category(h[m]), b["cat"][m], ignore_index=-1)}
    qm, am, pol, names = net.aint_parts(h.unsqueeze(1), e["q"], e["a"])  # [N, T, R], [N, T, 1]
    w = b["tmask"].unsqueeze(-1) * m.unsqueeze(1).float()
    mention = (bce(qm, b["asked"], weight=w, reduction="sum")
               + bce(am, b["named"], weight=w, reduction="sum")) / w.sum().clamp_min(1)
    eye = torch.eye(h.shape[1])
    for kind in ("qv", "av"):
        logit = variant_logits(net, h, e[kind])
        wv = b[kind + "_mask"].unsqueeze(-1) * m.unsqueeze(1).unsqueeze(1).float()
        mention = mention + bce(logit, eye.expand_as(logit), weight=wv, reduction="sum") / wv.sum().clamp_min(1)
    out["mention"] = mention
    out["polarity"] = bce(pol.squeeze(-1), b["yes"], weight=b["tmask"])
    out["names"] = bce(names.squeeze(-1), b["any"], weight=b["tmask"])
    # VG: uniform over the candidate set after each prefix (R_0 from the utterance alone, R_n after n turns)
    vg, count = 0.0, 0.0
    for t in range(b["sets"].shape[1]):
        live = b["sets"][:, t].sum(-1) > 0
        if t > 0:
            live &= b["tmask"][:, t - 1] > 0
        s = b["sets"][live, t]
        lp = vg_prefix_logp(net, b, h, e, t)[live].masked_fill(s == 0, 0.0)
        vg = vg - ((lp * s).sum(-1) / s.sum(-1)).sum()
        count += float(live.sum())
    out["vg"] = vg / count
    return out


def propose(logp, most):
    """Indices of the regions VG proposes (as modules.py): the most likely ones until PROPOSE_MASS
    is covered, at most `most`."""
    picked, mass = [], 0.0
    for i in sorted(range(len(logp)), key=lambda i: -logp[i])[:most]:
        picked.append(i)
        mass += float(torch.exp(logp[i]))
        if mass >= PROPOSE_MASS:
            break
    return picked


@torch.no_grad()
def evaluate(net, b, records, most):
    net.eval()
    h, e = forward(net, b)
    m, n, t = b["mask"], len(records), b["tmask"] > 0
    full = vg_prefix_logp(net, b, h, e, b["q"].shape[1])
    alone = vg_prefix_logp(net, b, h, e, 0)
    hits = sum(int(full[i].argmax()) == r["target"] for i, r in enumerate(records))
    recall = sum(r["target"] in propose(alone[i, :len(r["regions"])], most) for i, r in enumerate(records))
    known = m & (b["cat"] >= 0)
    cat_acc = float((net.category(h[known]).argmax(-1) == b["cat"][known]).float().mean())
    _, _, pol, _ = net.aint_parts(h.unsqueeze(1), e["q"], e["a"])
    pol_acc = float(((pol.squeeze(-1)[t] > 0).float() == b["yes"][t]).float().mean())
    # A-int alone: the recorded first answer picks the target among R_0
    ev = net.aint_logp(h.unsqueeze(1), e["q"], e["a"])[:, 0].masked_fill(b["sets"][:, 0] == 0, float("-inf"))
    asked = [i for i, r in enumerate(records) if r["rounds"]]
    aint = sum(int(ev[i].argmax()) == records[i]["target"] for i in asked)
    # a question about region j (its variant) is about region j rather than another of the scene
    qm = variant_logits(net, h, e["qv"]).masked_fill(~m.unsqueeze(1).unsqueeze(1), float("-inf"))
    about = (qm.argmax(-1) == torch.arange(qm.shape[-1]))[b["qv_mask"] > 0]
    return {"VG top-1 given the recorded dialogue": hits / n,
            "VG proposals from the utterance hold r*": recall / n,
            "colour->category": cat_acc, "answer polarity": pol_acc,
            "A-int top-1 over R_0": aint / max(1, len(asked)),
            "question names its box": float(about.float().mean())}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("synth_dir")
    ap.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    torch.manual_seed(0)
    torch.set_num_threads(1)
    start = time.time()
    train = load_split(os.path.join(args.synth_dir, "train.imdial.jsonl"))
    val = load_split(os.path.join(args.synth_dir, "val.imdial.jsonl"))
    loaded = time.time()

    texts = [r["utterance"] for r in train] + [x for r in train for rd in r["rounds"]
                                                for x in (rd["question"], rd["answer"])]
    vocab = model.Vocab(w for s in texts for w in model.tokens(s))
    categories = sorted({g["category"] for r in train for g in r["regions"] if "category" in g})
    cat_index = {c: i for i, c in enumerate(categories)}
    template = question_template(train)

    net = model.Net(len(vocab.words), len(categories))
    bt, bv = tensors(train, vocab, cat_index), tensors(val, vocab, cat_index)
    opt = torch.optim.Adam(net.parameters(), lr=0.02)
    for epoch in range(EPOCHS):
        net.train()
        opt.zero_grad()
        parts = losses(net, bt)
        sum(parts.values()).backward()
        opt.step()
        if epoch % 100 == 0 or epoch == EPOCHS - 1:
            losses_text = " ".join("%s %.4f" % (k, float(v)) for k, v in parts.items())
            print("epoch %d: %s" % (epoch, losses_text), file=sys.stderr)
    trained = time.time()
    meta = {"template": template, "propose_mass": PROPOSE_MASS,
            "propose_max": max(len(r["candidates"]) for r in train), "epochs": EPOCHS}
    model.save(args.output, net, vocab, categories, meta)
    for name, b, recs in (("train", bt, train), ("val", bv, val)):
        acc = evaluate(net, b, recs, meta["propose_max"])
        text = "; ".join("%s %.1f %%" % (k, 100 * v) for k, v in acc.items())
        print("%s (%d records): %s" % (name, len(recs), text), flush=True)
    print("Q-gen template %r; %d words, %d categories" % (template, len(vocab.words), len(categories)))
    print("%.1f s loading images, %.1f s training; wrote %s" % (loaded - start, trained - loaded, args.output))


if __name__ == "__main__":
    main()
