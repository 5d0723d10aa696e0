#!/usr/bin/python3
"""Times `imdial ingest labelstudio` on a synthetic export (make_export.py), in one of two ways:

* beside the plain Python json-module conversion (convert_python.py), in the same run; prints wall
  time, MB/s and peak RSS of each, the speed-up, RSS / export size, and whether the two outputs are
  byte-identical;
* with --base OLD: two imdial binaries, OLD and --imdial, alternating run by run (and with --boxes
  also `imdial labelstudio boxes`); prints best and median wall time, MB/s and peak RSS of each,
  the median ratio new / old, and whether their outputs are byte-identical.

usage: bench/ingest/run.py --imdial build/tools/imdial [--work DIR] [--tasks 100000] [--repeat 3]
       bench/ingest/run.py --imdial NEW --base OLD [--boxes] [--work DIR] [--tasks 100000] [--repeat 5]
"""
import argparse
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from run_all import med as median, same_file  # noqa: E402  (bench/run_all.py: one copy of each)


def timed(cmd, stdout=None):
    t0 = time.perf_counter()
    out = open(stdout, "wb") if stdout else subprocess.DEVNULL
    p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    if stdout:
        out.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), err))
    return wall, ru.ru_maxrss * 1024, err, ru.ru_utime + ru.ru_stime


def against_python(a, export, images, size):
    mb = size / 1e6
    py_out = os.path.join(a.work, "python.imdial.jsonl")
    cc_out = os.path.join(a.work, "imdial.imdial.jsonl")
    runs = {"python": [], "imdial": []}
    for _ in range(a.repeat):  # interleaved, so both see the same machine load
        runs["python"].append(timed([sys.executable, os.path.join(HERE, "convert_python.py"), export, py_out, images]))
        runs["imdial"].append(timed([a.imdial, "ingest", "labelstudio", export, "-o", cc_out, "--images", images]))
    same = open(py_out, "rb").read() == open(cc_out, "rb").read()
    print("export: %s, %.1f MB, %d tasks; outputs byte-identical: %s" % (export, mb, a.tasks, same))
    print("| converter | best wall s | median wall s | MB/s (best) | peak RSS MB | RSS / export |")
    print("|---|---|---|---|---|---|")
    best = {}
    for name, rs in runs.items():
        walls = sorted(r[0] for r in rs)
        rss = max(r[1] for r in rs)
        best[name] = walls[0]
        print("| %s | %.3f | %.3f | %.0f | %.0f | %.2f |" % (name, walls[0], walls[len(walls) // 2], mb / walls[0],
                                                           rss / 1e6, rss / size))
    print("speed-up (best / best): %.1fx; median / median: %.1fx" % (
        best["python"] / best["imdial"],
        sorted(r[0] for r in runs["python"])[a.repeat // 2] / sorted(r[0] for r in runs["imdial"])[a.repeat // 2]))
    print("imdial stderr: " + runs["imdial"][-1][2].strip())


def against_base(a, export, images, size):
    mb = size / 1e6
    binaries = {"old": a.base, "new": a.imdial}
    jobs = ["ingest"] + (["boxes"] if a.boxes else [])
    runs = {(job, name): [] for job in jobs for name in binaries}
    outputs = {}

    def once(job, name):
        if job == "ingest":
            out = os.path.join(a.work, "ingest-%s.imdial.jsonl" % name)
            cmd = [binaries[name], "ingest", "labelstudio", export, "-o", out, "--images", images]
            runs[(job, name)].append(timed(cmd))
        else:
            out = os.path.join(a.work, "boxes-%s.jsonl" % name)
            runs[(job, name)].append(timed([binaries[name], "labelstudio", "boxes", export], stdout=out))
        outputs[(job, name)] = out

    for i in range(a.repeat):  # alternating, and in both orders, so both see the same machine load
        order = ["old", "new"] if i % 2 == 0 else ["new", "old"]
        for job in jobs:
            for name in order:
                once(job, name)
    print("export: %s, %.1f MB, %d tasks; %d runs each, alternating" % (export, mb, a.tasks, a.repeat))
    print("| command | binary | best wall s | median wall s | MB/s (median) | median CPU s | peak RSS MB |")
    print("|---|---|---|---|---|---|---|")
    for job in jobs:
        for name in binaries:
            walls = [r[0] for r in runs[(job, name)]]
            cpu = [r[3] for r in runs[(job, name)]]
            rss = max(r[1] for r in runs[(job, name)])
            print("| %s | %s | %.3f | %.3f | %.0f | %.3f | %.0f |" % (job, name, min(walls), median(walls),
                                                                    mb / median(walls), median(cpu), rss / 1e6))
    for job in jobs:
        ratio = {}
        for k, what in ((0, "wall"), (3, "CPU")):
            ratio[what] = median([r[k] for r in runs[(job, "new")]]) / median([r[k] for r in runs[(job, "old")]])
        same = same_file(outputs[(job, "old")], outputs[(job, "new")])
        print("%s: new / old median wall %.3f (%+.1f %%), CPU %.3f (%+.1f %%); outputs byte-identical: %s" % (
            job, ratio["wall"], 100 * (ratio["wall"] - 1), ratio["CPU"], 100 * (ratio["CPU"] - 1), same))
    for job in jobs:
        print("%s stderr (new): %s" % (job, runs[(job, "new")][-1][2].strip()))
    for name in binaries:
        for job in jobs:
            os.remove(outputs[(job, name)])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--imdial", required=True)
    ap.add_argument("--base", help="another imdial binary to time against, instead of the Python conversion")
    ap.add_argument("--boxes", action="store_true", help="with --base: time `imdial labelstudio boxes` too")
    ap.add_argument("--work", default="build/bench-ingest")
    ap.add_argument("--tasks", type=int, default=100000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    export = os.path.join(a.work, "export.json")
    images = os.path.join(a.work, "images")
    if not os.path.exists(export):
        subprocess.check_call([sys.executable, os.path.join(HERE, "make_export.py"), a.work, "--tasks", str(a.tasks)])
    size = os.path.getsize(export)
    if a.base:
        against_base(a, export, images, size)
    else:
        against_python(a, export, images, size)


if __name__ == "__main__":
    main()
