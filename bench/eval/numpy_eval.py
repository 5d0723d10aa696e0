#!/usr/bin/python3
"""The computation of imdial::eval::evaluate in numpy, on the arrays bench_eval writes.

Per method: IoU (float32, as the reference) and hits at 0.5/0.9 (reference rule: IoU >= tau and positive overlap), upper bound
per round count, communicative efficiency (first round with IoU > 0.5, else T), totals and per split
with Wilson intervals and a percentile bootstrap (count-based: Binomial / Multinomial draws per
resample, the same shortcut the C++ uses), and the paired comparison of the first two methods
(exact McNemar via scipy, paired bootstrap). Usage: numpy_eval.py DIR [--bootstrap B] [--repeat R]
(R evaluations, 3 by default as bench_eval: the median is the figure)
"""
import json
import sys
import time

import numpy as np
from scipy.stats import binomtest

Z = 1.959963984540054
TAUS = (0.5, 0.9)


def iou_hit(a, b):
    """IoU in the reference's arithmetic (float32 tensors, each step rounded to float32), as
    imdial's default (eval/README.md, "Settings")."""
    a, b = a.astype(np.float32), b.astype(np.float32)
    ow = np.minimum(a[..., 2], b[..., 2]) - np.maximum(a[..., 0], b[..., 0])
    oh = np.minimum(a[..., 3], b[..., 3]) - np.maximum(a[..., 1], b[..., 1])
    inter = np.clip(ow, 0, None) * np.clip(oh, 0, None)
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    area_b = (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1])
    iou = inter / (area_a + area_b - inter + np.float32(1e-6))
    return iou, (ow > 0) & (oh > 0)


def wilson(k, n):
    p = k / n
    d = 1 + Z * Z / n
    c = (p + Z * Z / (2 * n)) / d
    h = Z * np.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / d
    return np.maximum(0, c - h), np.minimum(1, c + h)


def boot_prop(rng, k, n, B):
    v = rng.binomial(n, k / n, size=B) / n
    return np.percentile(v, [2.5, 97.5])


def compute(target, finals, rboxes, rcands, split, n, M, T, B):
    rng = np.random.default_rng(7)
    out = {"impl": "numpy", "predictions": int(M * n), "bootstrap": B}
    hits_by_method = []
    n_split = np.bincount(split, minlength=5)
    for m in range(M):
        iou, ov = iou_hit(finals[m], target)
        hits = np.stack([(iou >= np.float32(t)) & ov for t in TAUS])                      # (2, n)
        ciou, cov = iou_hit(rcands[m], target[:, None, None, :])            # (n, T, C)
        upper = np.stack([((ciou >= np.float32(t)) & cov).any(axis=2) for t in TAUS])     # (2, n, T)
        riou, _ = iou_hit(rboxes[m], target[:, None, :])                     # (n, T)
        ended = riou > np.float32(0.5)
        inter = np.where(ended.any(axis=1), ended.argmax(axis=1) + 1, T)     # 1..T
        hits_by_method.append(hits)
        # Groups: all + 5 splits. Counts, Wilson, bootstrap of each statistic.
        stats = []
        for g in range(6):
            mask = slice(None) if g == 0 else (split == g - 1)
            ng = n if g == 0 else int(n_split[g - 1])
            for i in range(len(TAUS)):
                k = int(hits[i][mask].sum())
                stats.append((k, ng, wilson(k, ng), boot_prop(rng, k, ng, B)))
                for t in range(T):
                    ku = int(upper[i][mask][:, t].sum())
                    stats.append((ku, ng, wilson(ku, ng), boot_prop(rng, ku, ng, B)))
            hist = np.bincount(inter[mask], minlength=T + 1)[1:]
            vals = np.arange(1, T + 1)
            draws = rng.multinomial(ng, hist / ng, size=B) @ vals / ng
            stats.append((float(hist @ vals / ng), ng, None, np.percentile(draws, [2.5, 97.5])))
        out[f"method{m}"] = {"acc05": stats[0][0], "acc09": stats[3][0], "ub2_09": stats[5][0],
                             "ce_mean": round(stats[6][0], 6),
                             "acc09_boot": [round(float(x), 6) for x in stats[3][3]]}
    if M >= 2:
        for g in range(6):
            mask = slice(None) if g == 0 else (split == g - 1)
            for i in range(len(TAUS)):
                a, b = hits_by_method[0][i][mask], hits_by_method[1][i][mask]
                bo, co = int((a & ~b).sum()), int((b & ~a).sum())
                ng = int(a.size)
                p = binomtest(bo, bo + co).pvalue if bo + co else 1.0
                dr = rng.multinomial(ng, [bo / ng, co / ng, 1 - (bo + co) / ng], size=B)
                diff = (dr[:, 0] - dr[:, 1]) / ng
                np.percentile(diff, [2.5, 97.5])
                if g == 0 and i == 1:
                    out["compare_09"] = {"a_only": bo, "b_only": co, "mcnemar_p": float(f"{p:.6g}")}
    return out


def main():
    d = sys.argv[1]
    B = int(sys.argv[sys.argv.index("--bootstrap") + 1]) if "--bootstrap" in sys.argv else 1000
    R = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    raw = open(f"{d}/arrays.bin", "rb").read()
    n, M, T, C = np.frombuffer(raw[:32], dtype=np.int64)
    off = 32

    def take(count, shape):
        nonlocal off
        a = np.frombuffer(raw, dtype=np.float64, count=count, offset=off).reshape(shape)
        off += count * 8
        return a

    target = take(n * 4, (n, 4))
    finals = take(M * n * 4, (M, n, 4))
    rboxes = take(M * n * T * 4, (M, n, T, 4))
    rcands = take(M * n * T * C * 4, (M, n, T, C, 4))
    split = np.frombuffer(raw, dtype=np.int8, count=n, offset=off).astype(np.int64)

    walls, cpus = [], []
    for _ in range(R):
        t0 = time.perf_counter()
        c0 = time.process_time()
        out = compute(target, finals, rboxes, rcands, split, n, M, T, B)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    out["repeat"] = R
    out["seconds"] = round(float(np.median(walls)), 4)
    out["best_seconds"] = round(min(walls), 4)
    out["cpu_seconds"] = round(float(np.median(cpus)), 4)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
