#!/usr/bin/python3
"""Re-derive the OG segmentation parameters on the tuning scenes only, then report the figure on
the held-out scenes (grasp/README.md, "Tuning and held-out scenes").

The 12 labelled mOSD scenes of data/sample/scenes are split by kind, alternately within each kind,
before any parameter is looked at: boxes learn0/3/8/12, stacked learn17/20, occluded learn25/28,
cylinders learn33/36/40/44.

  tuning:   learn0 learn8 learn17 learn25 learn33 learn40   (16 objects)
  held-out: learn3 learn12 learn20 learn28 learn36 learn44  (14 objects)

The four parameters that were chosen by looking at mOSD results (concave_angle_deg, context_margin,
spill_weight, fragment_spill_max) are searched on a grid, on the tuning scenes only, with
`imdial replay-bench --scenes`. The others keep their physical reasons (grasp/README.md,
"Parameters"). The rule: the settings with the most objects within --success-mm (20 mm) of the
true centre form the plateau; each parameter takes the middle of its values on the plateau (the
lower median of the distinct values: the most margin on both sides), and the combination must be
on the plateau itself. The lowest mean error on the plateau is printed beside it: mean errors on
the plateau differ by tenths of a millimetre, too little to choose by. Then the choice runs once on
the held-out scenes, whose figure is reported and never fed back.

usage: bench/grasp/tune_og.py IMDIAL [--scenes DIR]   (prints the search's best rows, the choice,
       and the tuning and held-out figures of the choice and of the current defaults)
"""
import argparse
import itertools
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TUNING = ["learn0.pcd", "learn8.pcd", "learn17.pcd", "learn25.pcd", "learn33.pcd", "learn40.pcd"]
HELD_OUT = ["learn3.pcd", "learn12.pcd", "learn20.pcd", "learn28.pcd", "learn36.pcd", "learn44.pcd"]
GRID = {
    "--concave-angle": [0, 12, 16, 20, 25, 30],
    "--context-margin": [0, 0.15, 0.25, 0.4],
    "--spill-weight": [1, 2, 3],
    "--fragment-spill-max": [0.05, 0.1, 0.2],
}


def bench(imdial, scenes_dir, scenes, flags):
    cmd = [imdial, "replay-bench", scenes_dir, "--scenes", ",".join(scenes), "--format", "json"]
    for k, v in flags.items():
        cmd += [k, str(v)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("tune_og.py: %s failed (exit %d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    rows = json.loads(p.stdout)["rows"]
    ours = [r["ours"] for r in rows]
    paper = [r["paper"] for r in rows]
    errs = [o["centroid_error_mm"] if o["centroid_error_mm"] is not None else 1e3 for o in ours]
    return {"objects": len(rows), "ours": sum(o["success"] for o in ours), "paper": sum(q["success"] for q in paper),
            "mean_mm": sum(errs) / len(errs)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("imdial")
    ap.add_argument("--scenes", default=os.path.join(HERE, "..", "..", "data", "sample", "scenes"))
    a = ap.parse_args()
    names = list(GRID)
    results = []
    for values in itertools.product(*(GRID[n] for n in names)):
        flags = dict(zip(names, values))
        results.append((flags, bench(a.imdial, a.scenes, TUNING, flags)))
    order = sorted(range(len(results)), key=lambda i: (-results[i][1]["ours"], results[i][1]["mean_mm"], i))
    best_flags, best = results[order[0]]
    plateau = [results[i][0] for i in order if results[i][1]["ours"] == best["ours"]]
    print("grid: %d settings on the tuning scenes (%s); the best five:" % (len(results), " ".join(TUNING)))
    for i in order[:5]:
        f, r = results[i]
        print("  %s: %d/%d within 20 mm, mean %.1f mm" % (" ".join("%s %s" % kv for kv in f.items()), r["ours"],
                                                          r["objects"], r["mean_mm"]))
    print("settings with the best count (%d/%d): %d of %d; per parameter, the values among them:" % (
        best["ours"], best["objects"], len(plateau), len(results)))
    for n in names:
        print("  %s: %s" % (n, sorted({f[n] for f in plateau})))
    middle = {n: sorted({f[n] for f in plateau})[(len({f[n] for f in plateau}) - 1) // 2] for n in names}
    if middle not in plateau:
        sys.exit("tune_og.py: the plateau's middle %s is not on the plateau; choose by hand" % middle)
    print("choice (the plateau's middle): " + " ".join("%s %s" % kv for kv in middle.items()))
    print("lowest mean error on the plateau: " + " ".join("%s %s" % kv for kv in best_flags.items()))
    for label, flags in (("choice", middle), ("lowest mean error", best_flags), ("current defaults", {})):
        t = bench(a.imdial, a.scenes, TUNING, flags)
        h = bench(a.imdial, a.scenes, HELD_OUT, flags)
        print("%s: tuning ours %d/%d (paper's rule %d/%d), mean %.1f mm; held-out ours %d/%d (paper's rule %d/%d), "
              "mean %.1f mm" % (label, t["ours"], t["objects"], t["paper"], t["objects"], t["mean_mm"], h["ours"],
                                h["objects"], h["paper"], h["objects"], h["mean_mm"]))


if __name__ == "__main__":
    main()
