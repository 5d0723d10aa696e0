#!/usr/bin/python3
"""Every benchmark of bench/RESULTS.md, each beside its comparison in the same run, as one table.

usage: bench/run-all.sh BUILD [--quick]      (builds what it needs, then runs this)
       bench/run_all.py --build BUILD [--quick] [--work DIR] [--results bench/RESULTS.md]

Each row runs imdial and its comparison alternately, round by round, in both orders (ABBA...), so
both see the same machine, and quotes medians. Process times are wall time from start to exit; CPU
time is user + system of the process and its children (os.wait4). The table names how each side
ran (settings, threads) and the load average when the row started. --results rewrites the
table between the markers of that mode (full or quick) in RESULTS.md and leaves the rest alone.

The inputs are generated, seeded, under --work (default BUILD/bench-work) and kept for the next
run. --quick runs smaller inputs and fewer rounds, for a check in a few minutes; its rows say so.
"""
import argparse
import glob
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PY = "/usr/bin/python3"


def die(msg):
    sys.exit("bench/run_all.py: " + msg)


class Run:
    def __init__(self, wall, cpu, rss, out):
        self.wall, self.cpu, self.rss, self.out = wall, cpu, rss, out


def run(cmd, stdout=None, env=None, then_sync=False):
    """Runs cmd to completion and returns its wall time, CPU time and peak RSS (from wait4) and,
    when stdout is None, what it printed; else stdout is the file it writes to. A non-zero exit
    ends the whole run (a benchmark of a failure is no figure). then_sync: the time includes a
    `sync` after the process (for commands whose product must be on disk). Both streams go to
    files, so a chatty child never blocks on a full pipe."""
    with tempfile.TemporaryFile() as err, (open(stdout, "wb") if stdout else tempfile.TemporaryFile()) as out:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=out, stderr=err, env=env)
        _, status, ru = os.wait4(p.pid, 0)
        if then_sync:
            os.sync()
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            err.seek(0)
            die("failed (exit %d): %s\n%s" % (p.returncode, " ".join(cmd), err.read().decode(errors="replace")[-2000:]))
        text = ""
        if not stdout:
            out.seek(0)
            text = out.read().decode(errors="replace")
    return Run(wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss * 1024, text)


def interleave(sides, rounds, before=None):
    """sides: [(name, fn)] where fn() returns a Run or a number; alternates the order round by
    round. before(name) runs untimed before each side (e.g. removing its last output)."""
    got = {name: [] for name, _ in sides}
    for r in range(rounds):
        order = sides if r % 2 == 0 else list(reversed(sides))
        for name, fn in order:
            if before:
                before(name)
            got[name].append(fn())
    return got


def med(xs):
    return statistics.median(xs)


def load():
    return "%.2f" % os.getloadavg()[0]


def same_file(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        while True:
            x, y = fa.read(1 << 20), fb.read(1 << 20)
            if x != y:
                return False
            if not x:
                return True


# ------------------------------------------------------------------------------------------------
# The rows. Each function returns a list of dicts with the table's columns, and notes.


def row(work, imdial, imdial_how, comparison, comparison_how, ratio, cpu_ratio, target, met, started):
    return {"work": work, "imdial": imdial, "imdial_how": imdial_how, "comparison": comparison,
            "comparison_how": comparison_how, "ratio": ratio, "cpu_ratio": cpu_ratio, "target": target,
            "met": met, "load": started}


def fmt_s(x):
    return "%.3f s" % x if x < 10 else "%.1f s" % x


def ingest_rows(ctx, tasks):
    started = load()
    work = os.path.join(ctx.work, "ingest-%d" % tasks)
    export = os.path.join(work, "export.json")
    images = os.path.join(work, "images")
    if not os.path.exists(export):
        run([PY, os.path.join(HERE, "ingest", "make_export.py"), work, "--tasks", str(tasks)])
    py_out, cc_out, one_out = (os.path.join(work, n) for n in ("python.jsonl", "imdial.jsonl", "imdial-1.jsonl"))
    sides = [
        ("python", lambda: run([PY, os.path.join(HERE, "ingest", "convert_python.py"), export, py_out, images])),
        ("imdial", lambda: run([ctx.imdial, "ingest", "labelstudio", export, "-o", cc_out, "--images", images])),
        ("imdial-1", lambda: run([ctx.imdial, "ingest", "labelstudio", export, "-o", one_out, "--images", images,
                                        "--threads", "1"])),
    ]
    got = interleave(sides, ctx.rounds)
    if not (same_file(py_out, cc_out) and same_file(cc_out, one_out)):
        die("ingest: the Python and imdial outputs differ (%s, %s)" % (py_out, cc_out))
    mb = os.path.getsize(export) / 1e6
    p_wall, p_cpu = med([r.wall for r in got["python"]]), med([r.cpu for r in got["python"]])
    rows = []
    for name, how in (("imdial", "default threads: %d workers + reader + image decoder" % ctx.threads),
                      ("imdial-1", "`--threads 1`: 1 worker + reader + image decoder")):
        wall, cpu = med([r.wall for r in got[name]]), med([r.cpu for r in got[name]])
        default = name == "imdial"
        rows.append(row("ingest labelstudio, %d tasks (%.0f MB, 40 images), outputs byte-identical" % (tasks, mb),
                        "%s (%.2f CPU s)" % (fmt_s(wall), cpu), how,
                        "%s (%.2f CPU s)" % (fmt_s(p_wall), p_cpu),
                        "bench/ingest/convert_python.py: json module, 1 thread", "%.1f×" % (p_wall / wall),
                        "%.1f×" % (p_cpu / cpu), "≥ 20× at the default threads" if default else "(per thread; no target)",
                        ("yes" if p_wall / wall >= 20 else "**no**") if default else "", started))
    ctx.notes.append("ingest %d tasks: peak RSS imdial %.0f MB, Python %.0f MB; %d rounds" % (
        tasks, max(r.rss for r in got["imdial"]) / 1e6, max(r.rss for r in got["python"]) / 1e6, ctx.rounds))
    for f in (py_out, one_out):
        os.remove(f)
    return rows


def boxes_rows(ctx, tasks):
    started = load()
    work = os.path.join(ctx.work, "ingest-%d" % tasks)
    export = os.path.join(work, "export.json")
    if not os.path.exists(export):
        run([PY, os.path.join(HERE, "ingest", "make_export.py"), work, "--tasks", str(tasks)])
    py_out, cc_out = os.path.join(work, "boxes-python.jsonl"), os.path.join(work, "boxes-imdial.jsonl")
    got = interleave([
        ("python", lambda: run([PY, os.path.join(HERE, "ingest", "boxes_python.py"), export, py_out])),
        ("imdial", lambda: run([ctx.imdial, "labelstudio", "boxes", export], stdout=cc_out)),
    ], ctx.rounds)
    with open(py_out) as a, open(cc_out) as b:
        n = 0
        for x, y in zip(a, b):
            if json.loads(x) != json.loads(y):
                die("labelstudio boxes: line %d differs between Python and imdial:\n%s%s" % (n + 1, x, y))
            n += 1
        if a.readline() or b.readline():
            die("labelstudio boxes: Python and imdial list a different number of rectangles")
    p_wall, p_cpu = med([r.wall for r in got["python"]]), med([r.cpu for r in got["python"]])
    wall, cpu = med([r.wall for r in got["imdial"]]), med([r.cpu for r in got["imdial"]])
    os.remove(py_out)
    os.remove(cc_out)
    return [row("labelstudio boxes, %d tasks: %d rectangles, the same values" % (tasks, n),
                "%s (%.2f CPU s)" % (fmt_s(wall), cpu), "default threads: %d workers + reader" % ctx.threads,
                "%s (%.2f CPU s)" % (fmt_s(p_wall), p_cpu), "bench/ingest/boxes_python.py: json module, 1 thread",
                "%.1f×" % (p_wall / wall), "%.1f×" % (p_cpu / cpu), "≥ 20×", "yes" if p_wall / wall >= 20 else "**no**",
                started)]


def export_rows(ctx):
    started = load()
    dialogues, n_images = (300, 150) if ctx.quick else (2000, 1000)
    work = os.path.join(ctx.work, "export-%d" % dialogues)
    data = os.path.join(work, "data")
    dataset = os.path.join(data, "all.imdial.jsonl")
    if not os.path.exists(dataset):
        shutil.rmtree(work, ignore_errors=True)
        run([PY, os.path.join(HERE, "export", "gen_dataset.py"), data, "--dialogues", str(dialogues),
             "--images", str(n_images)])
        parts = []
        for s in ("train", "val"):
            out = os.path.join(data, s + ".imdial.jsonl")
            run([ctx.imdial, "convert", "--from", "prograsp", os.path.join(data, "prograsp_%s.json" % s), "--split", s,
                 "--images", os.path.join(data, "images"), "-o", out])
            parts.append(out)
        with open(dataset + ".tmp", "wb") as f:
            for p in parts:
                with open(p, "rb") as g:
                    shutil.copyfileobj(g, f)
        os.rename(dataset + ".tmp", dataset)
    outs = {"imdial": os.path.join(work, "out-imdial"), "python": os.path.join(work, "out-python"),
            "dd": os.path.join(work, "dd.bin")}
    size = {"bytes": 0}

    def clean(name):
        p = outs[name]
        if os.path.isdir(p):
            shutil.rmtree(p)
        elif os.path.exists(p):
            os.remove(p)
        if name == "python":
            os.makedirs(p)
        os.sync()

    def dd():
        mib = max(1, size["bytes"] >> 20)
        return run(["dd", "if=/dev/zero", "of=" + outs["dd"], "bs=1M", "count=%d" % mib, "conv=fdatasync",
                          "status=none"])

    def imdial_export():
        r = run([ctx.imdial, "export", "all", dataset, "-o", outs["imdial"], "--compat", "reference"], then_sync=True)
        size["bytes"] = sum(os.path.getsize(os.path.join(outs["imdial"], f)) for f in os.listdir(outs["imdial"]))
        return r

    imdial_export()  # the first run sizes dd's file; untimed
    clean("imdial")
    got = interleave([
        ("imdial", imdial_export),
        ("python", lambda: run([PY, os.path.join(HERE, "export", "fair_preprocess.py"), "--data", data, "--images",
                                      os.path.join(data, "images"), "--out", outs["python"], "--train", "train", "val",
                                      "--eval", "val"], then_sync=True)),
        ("dd", dd),
    ], ctx.rounds, before=clean)
    names = sorted(os.listdir(outs["python"]))
    # imdial also writes export.json, its manifest; the TSV files must be the same bytes.
    if names != sorted(n for n in os.listdir(outs["imdial"]) if n != "export.json") or not all(
            same_file(os.path.join(outs["python"], n), os.path.join(outs["imdial"], n)) for n in names):
        die("export: the fair Python baseline's files differ from imdial's (%s, %s)" % (outs["python"], outs["imdial"]))
    mb = size["bytes"] / 1e6
    wall, cpu = med([r.wall for r in got["imdial"]]), med([r.cpu for r in got["imdial"]])
    p_wall, p_cpu = med([r.wall for r in got["python"]]), med([r.cpu for r in got["python"]])
    d_wall = med([r.wall for r in got["dd"]])
    dd_mb = (max(1, size["bytes"] >> 20) << 20) / 1e6
    # The disk's rate drifts over a run (other tenants of the VM's storage): each round's export
    # is set against the dd of the same round, and the median of those ratios is the figure.
    paired = med([(mb / e.wall) / (dd_mb / d.wall) for e, d in zip(got["imdial"], got["dd"])])
    for n in ("imdial", "python", "dd"):
        clean(n)
    work_name = "export all --compat reference, %d dialogues over %d images: %.0f MB of TSV" % (dialogues, n_images, mb)
    return [
        row(work_name + ", files byte-identical", "%s (%.2f CPU s)" % (fmt_s(wall), cpu),
            "1 thread (export is sequential); time includes `sync`",
            "%s (%.2f CPU s)" % (fmt_s(p_wall), p_cpu),
            "bench/export/fair_preprocess.py: each image's bytes read once, as imdial does; 1 thread; time includes `sync`",
            "%.1f×" % (p_wall / wall), "%.1f×" % (p_cpu / cpu), "—", "", started),
        row(work_name + ": write bandwidth", "%.0f MB/s" % (mb / wall), "as above",
            "%.0f MB/s" % (dd_mb / d_wall), "`dd if=/dev/zero bs=1M conv=fdatasync`, the same size, same disk",
            "%.2f of the disk (median of the rounds' ratios)" % paired, "", "≥ 0.8 of the disk",
            "yes" if paired >= 0.8 else "**no**", started),
    ]


def eval_rows(ctx):
    started = load()
    n = 100000 if ctx.quick else 500000
    work = os.path.join(ctx.work, "eval-%d" % n)
    os.makedirs(work, exist_ok=True)
    bench_eval = os.path.join(ctx.build, "bench", "eval", "bench_eval")
    first = json.loads(run([bench_eval, work, "--n", str(n), "--files", "--repeat", "1"]).out)
    got = interleave([
        ("imdial", lambda: json.loads(run([bench_eval, work, "--n", str(n), "--repeat", "3"]).out)),
        ("numpy", lambda: json.loads(run([PY, os.path.join(HERE, "eval", "numpy_eval.py"), work, "--repeat", "3"]).out)),
    ], ctx.rounds)
    for k in ("method0", "method1"):
        a, b = got["imdial"][-1][k], got["numpy"][-1][k]
        if any(a[f] != b[f] for f in ("acc05", "acc09", "ub2_09")):
            die("eval: counts differ between C++ and numpy: %s vs %s" % (a, b))
    preds = first["predictions"]
    wall = med([r["seconds"] for r in got["imdial"]])
    p_wall = med([r["seconds"] for r in got["numpy"]])
    cpu, p_cpu = med([r["cpu_seconds"] for r in got["imdial"]]), med([r["cpu_seconds"] for r in got["numpy"]])
    rows = [row("eval in memory: %d predictions, 1,000 bootstrap resamples, by split; counts agree" % preds,
                "%s (%.2f CPU s)" % (fmt_s(wall), cpu), "`imdial::eval::evaluate`, 1 thread, median of 3 per process; "
                "the imdial binary's malloc (%s)" % got["imdial"][-1]["allocator"],
                "%s (%.2f CPU s)" % (fmt_s(p_wall), p_cpu), "bench/eval/numpy_eval.py: numpy %s, median of 3 per process" %
                numpy_version(), "%.1f×" % (p_wall / wall), "%.1f×" % (p_cpu / cpu), "—", "", started)]
    started = load()
    e2e = interleave([("imdial", lambda: run([
        ctx.imdial, "eval", os.path.join(work, "bench.predictions.jsonl"), "--dataset", os.path.join(work, "bench.imdial.jsonl"),
        "--by", "split", "--bootstrap", "1000", "--format", "json", "-o", os.path.join(work, "report.json")]))],
        max(3, ctx.rounds))
    e_wall, e_cpu = med([r.wall for r in e2e["imdial"]]), med([r.cpu for r in e2e["imdial"]])
    full = preds >= 1000000
    rows.append(row("`imdial eval` end to end from files: %d predictions (%.0f MB)" % (
        preds, os.path.getsize(os.path.join(work, "bench.predictions.jsonl")) / 1e6),
        "%s (%.2f CPU s)" % (fmt_s(e_wall), e_cpu), "default threads: %d parse workers" % ctx.threads, "—", "", "", "",
        "< 2 s at 1,000,000 predictions" if full else "(full run only)",
        ("yes" if e_wall < 2 else "**no**") if full else "", started))
    return rows


def numpy_version():
    return run([PY, "-c", "import numpy; print(numpy.__version__)"]).out.strip()


def dialogues_100k(ctx):
    """The seeded 100,000-dialogue file of the validate and Python rows."""
    work = os.path.join(ctx.work, "validate")
    os.makedirs(work, exist_ok=True)
    f = os.path.join(work, "bench.imdial.jsonl")
    if not os.path.exists(f):
        run([os.path.join(ctx.build, "bench", "validate", "imdial_gen_dataset"), "100000", f, "--seed", "1"])
    return f


def validate_rows(ctx):
    started = load()
    f = dialogues_100k(ctx)
    got = interleave([
        ("imdial", lambda: run([ctx.imdial, "validate", f])),
        ("python", lambda: run([PY, "-c", "import json, sys\nwith open(sys.argv[1]) as f:\n"
                                      "    n = sum(1 for line in f if json.loads(line))\n", f])),
    ], ctx.rounds)
    wall, cpu = med([r.wall for r in got["imdial"]]), med([r.cpu for r in got["imdial"]])
    p_wall, p_cpu = med([r.wall for r in got["python"]]), med([r.cpu for r in got["python"]])
    return [row("validate 100,000 dialogues (%.0f MB, 18 rules, no images)" % (os.path.getsize(f) / 1e6),
                "%s (%.2f CPU s)" % (fmt_s(wall), cpu), "default threads: %d parse workers" % ctx.threads,
                "%s (%.2f CPU s)" % (fmt_s(p_wall), p_cpu), "`json.loads` of every line, no rules (a floor), 1 thread",
                "%.2f×" % (p_wall / wall), "%.2f×" % (p_cpu / cpu), "< 5 s", "yes" if wall < 5 else "**no**", started)]


def python_rows(ctx):
    """The Python module (issue 21): reading a file, and the VG Dataset against decoding alone. Both
    sides of each row alternate in one process (bench/python/python_compare.py)."""
    started = load()
    site = [d for d in glob.glob(os.path.join(ctx.build, "lib", "python3*", "site-packages")) if os.path.isdir(d)]
    if not site:
        die("the Python module is not built in %s (python3-dev and pybind11-dev: scripts/install-deps.sh)" % ctx.build)
    env = dict(os.environ, PYTHONPATH=site[0])
    compare = os.path.join(HERE, "python", "python_compare.py")
    f = dialogues_100k(ctx)
    got = json.loads(run([PY, compare, "read", f, str(ctx.rounds)], env=env).out)["sides"]
    i, j = got["imdial"], got["json"]
    rows = [row("read 100,000 dialogues (%.0f MB) into Python objects" % (os.path.getsize(f) / 1e6),
                "%s (%.2f CPU s)" % (fmt_s(i["wall"]), i["cpu"]),
                "`imdial.read`: typed Records; %d parse workers, objects made on the calling thread meanwhile" % ctx.threads,
                "%s (%.2f CPU s)" % (fmt_s(j["wall"]), j["cpu"]), "`json.loads` of every line into dicts, 1 thread",
                "%.1f×" % (j["wall"] / i["wall"]), "%.1f×" % (j["cpu"] / i["cpu"]), "≥ 10×",
                "yes" if j["wall"] / i["wall"] >= 10 else "**no**", started)]
    started = load()
    sample = os.path.join(ctx.work, "python", "sample.imdial.jsonl")
    if not os.path.exists(sample):
        data = os.path.join(ROOT, "data", "sample")
        os.makedirs(os.path.dirname(sample), exist_ok=True)
        run([ctx.imdial, "ingest", "labelstudio", os.path.join(data, "labelstudio-export.json"), "--images",
             os.path.join(data, "images"), "-o", sample])
    got = json.loads(run([PY, compare, "vg", sample, str(ctx.rounds)], env=env).out)["sides"]
    d, dec, pil = got["dataset"], got["decode"], got["pil"]
    share = dec["wall"] / d["wall"]
    rows.append(row("iterate `imdial.torch.VGDataset` over the sample: %d items (640×480 PNG each)" % d["n"],
                    fmt_s(d["wall"]), "items in order, 1 process, no DataLoader workers",
                    fmt_s(dec["wall"]), "decoding alone: `imdial.read_image` of the same images (PIL: %s)" % fmt_s(pil["wall"]),
                    "decoding is %.0f %% of the time" % (100 * share), "", "limited by decoding (≥ 90 %)",
                    "yes" if share >= 0.9 else "**no**", started))
    return rows


def grasp_rows(ctx):
    started = load()
    work = os.path.join(ctx.work, "grasp")
    crops = os.path.join(work, "crops")
    bench_grasp = os.path.join(ctx.build, "bench", "grasp", "bench_grasp")

    def ours():
        out = run([bench_grasp, "--crops", crops, "--benchmark_filter=BM_OgFullFrame", "--benchmark_format=json",
                   "--benchmark_min_time=%s" % ("0.2" if ctx.quick else "1")]).out
        js = json.loads(out[:out.rindex("}") + 1])
        b = js["benchmarks"][0]
        return {"og_ms": b["real_time"], "og_cpu_ms": b["cpu_time"],
                "paper_ms": med([float(l.split()[7]) for l in open(os.path.join(crops, "index.txt"))])}

    def o3d():
        out = run([PY, os.path.join(HERE, "grasp", "open3d_compare.py"), crops]).out
        return {k: float(v) for k, v in re.findall(r"^(O3D_\w+) (\S+)$", out, re.M)}

    ours()  # writes the crops
    got = interleave([("imdial", ours), ("open3d", o3d)], ctx.rounds)
    og = med([r["og_ms"] for r in got["imdial"]])
    og_cpu = med([r["og_cpu_ms"] for r in got["imdial"]])
    paper = med([r["paper_ms"] for r in got["imdial"]])
    o_ms = med([r["O3D_MS"] for r in got["open3d"]])
    o_def = med([r["O3D_DEFAULT_MS"] for r in got["open3d"]])
    o_thr = med([r["O3D_THREADS"] for r in got["open3d"]])
    ctx.notes.append("Open3D at its default probability (0.99999999, all 1,000 iterations): %.2f ms per crop" % o_def)
    return [
        row("OG per frame: table fit + 100×100 px box → grasp, synthetic 640×480 clutter scene",
            "%.2f ms (%.2f CPU ms)" % (og, og_cpu), "Google Benchmark `BM_OgFullFrame`, 1 thread", "—", "", "", "",
            "< 10 ms", "yes" if og < 10 else "**no**", started),
        row("the paper's rule on 20 crops of 100×100 px: RANSAC plane (0.01 m, ≤ 1,000 iterations) + mean, median per crop",
            "%.2f ms" % paper, "PCL `SACSegmentation` (adaptive stop, p = 0.99), 1 thread, median of 3",
            "%.2f ms" % o_ms, "Open3D 0.16 `segment_plane(0.01, 3, 1000, probability=0.99)`, OpenMP: %.1f threads busy "
            "(CPU / wall), median of 3" % o_thr, "%.2f×" % (o_ms / paper), "%.2f×" % (o_ms * o_thr / paper), "—", "",
            started),
    ]


def fill_rows(ctx):
    started = load()
    work = os.path.join(ctx.work, "fill")
    reps = "5"

    def ours():
        out = run([os.path.join(ctx.build, "bench", "grasp", "bench_fill"), work, "--repeat", reps]).out
        return float(re.search(r"^CHOLMOD_MS (\S+)$", out, re.M).group(1)), out

    def scipy():
        out = run([PY, os.path.join(HERE, "grasp", "fill_compare.py"), work, "--repeat", reps]).out
        return float(re.search(r"^SCIPY_MS (\S+)$", out, re.M).group(1)), out

    ours()  # writes the system
    got = interleave([("imdial", ours), ("scipy", scipy)], ctx.rounds)
    c = med([r[0] for r in got["imdial"]])
    s = med([r[0] for r in got["scipy"]])
    best = re.search(r"^SCIPY_BEST (.+)$", got["scipy"][-1][1], re.M).group(1)
    n = re.search(r"(\d+) unknowns", got["imdial"][-1][1]).group(1)
    ctx.notes.append("fill, scipy solvers (last round): " + "; ".join(
        l[len("scipy "):] for l in got["scipy"][-1][1].splitlines() if l.startswith("scipy ")))
    return [row("depth hole filling: one %s-unknown SPD system (synthetic 640×480 frame), same matrix" % n,
                "%.1f ms" % c, "CHOLMOD analyse + factorise + solve, 1 thread (reference BLAS), median of 5 per process",
                "%.1f ms" % s, "scipy's fastest CHOLMOD-free solver: %s, of SuperLU ±MMD_AT_PLUS_A, splu, cg + Jacobi, "
                "cg + ILU; 1 thread, median of 5 per process" % best, "%.1f×" % (s / c), "", "≥ 5×",
                "yes" if s / c >= 5 else "**no**", started)]


TUNING_SCENES = "learn0.pcd,learn8.pcd,learn17.pcd,learn25.pcd,learn33.pcd,learn40.pcd"
HELD_OUT_SCENES = "learn3.pcd,learn12.pcd,learn20.pcd,learn28.pcd,learn36.pcd,learn44.pcd"


def replay_rows(ctx):
    """The real mOSD scenes, held-out and tuning sets apart (grasp/README.md, "Tuning and held-out
    scenes"): accuracy within 2 cm and the time per box of each rule."""
    scenes = os.path.join(ROOT, "data", "sample", "scenes")
    pat = re.compile(r"paper median ([\d.]+) ms, p90 ([\d.]+) ms; ours median ([\d.]+) ms, p90 ([\d.]+) ms")
    rows = []
    for label, names in (("held-out", HELD_OUT_SCENES), ("tuning", TUNING_SCENES)):
        started = load()
        runs = [run([ctx.imdial, "replay-bench", scenes, "--scenes", names]).out for _ in range(ctx.rounds)]
        vals = [tuple(map(float, pat.search(o).groups())) for o in runs]
        allrow = re.search(r"^\| \*\*all\*\* \| (\d+) \|.*?\| (\d+)/\d+ \|.*?\| (\d+)/\d+ \|", runs[-1], re.M)
        boxes, paper_ok, ours_ok = allrow.groups()
        rows.append(row("grasp replay, real mOSD scenes, %s set (%s): %s boxes; within 2 cm: ours %s/%s, paper's rule "
                        "%s/%s; time per box" % (label, names.replace(".pcd", "").replace(",", ", "), boxes, ours_ok,
                                                 boxes, paper_ok, boxes),
                        "median %.1f ms, p90 %.1f ms" % (med([v[2] for v in vals]), med([v[3] for v in vals])),
                        "`imdial replay-bench --scenes`, full OG, 1 thread (the frame's table fit apart)",
                        "median %.1f ms, p90 %.1f ms" % (med([v[0] for v in vals]), med([v[1] for v in vals])),
                        "the paper's rule (`--og paper`), same boxes, 1 thread",
                        "%.1f×" % (med([v[0] for v in vals]) / med([v[2] for v in vals])), "",
                        "all within 2 cm" if label == "held-out" else "(tuning: not a result)",
                        ("yes" if ours_ok == boxes else "**no**") if label == "held-out" else "", started))
    return rows


def runtime_rows(ctx):
    started = load()
    out = run([os.path.join(ctx.build, "bench", "runtime", "bench_runtime"), "--benchmark_filter=BM_RuntimeOverhead",
               "--benchmark_format=json", "--benchmark_min_time=%s" % ("0.1" if ctx.quick else "0.5"),
               "--benchmark_repetitions=%d" % ctx.rounds, "--benchmark_report_aggregates_only=true"]).out
    js = json.loads(out)
    medians = [b for b in js["benchmarks"] if b.get("aggregate_name") == "median"]
    worst = max(medians, key=lambda b: b["cpu_time"])
    trips = max(b["trips"] for b in medians)
    calls = max(b["ref_calls"] for b in medians)
    return [
        row("runtime per dialogue (T = 3, 5 proposals a round, canned modules), worst strategy (%s)" % worst["label"],
            "%.1f µs CPU" % worst["cpu_time"], "Google Benchmark, 1 thread, median of %d repetitions" % ctx.rounds,
            "—", "", "", "", "< 1 ms", "yes" if worst["cpu_time"] < 1000 else "**no**", started),
        row("module round trips per dialogue (T = 3)", "%d (%.2f a round)" % (trips, trips / 3), "as above",
            "%d module calls" % calls, "the reference notebook: 2·|R|+2 calls a round", "%.1f×" % (calls / trips), "",
            "≤ 3 a round", "yes" if trips / 3 <= 3 else "**no**", started),
    ]


# ------------------------------------------------------------------------------------------------

COLUMNS = [("work", "work"), ("imdial", "imdial"), ("imdial_how", "imdial ran as"), ("comparison", "comparison"),
           ("comparison_how", "comparison ran as"), ("ratio", "ratio (comparison / imdial, wall)"),
           ("cpu_ratio", "per CPU-second"), ("target", "target"), ("met", "met"), ("load", "load at start")]


def table(rows):
    lines = ["| " + " | ".join(t for _, t in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[k]).replace("|", "\\|") for k, _ in COLUMNS) + " |")
    return "\n".join(lines)


def git_commit():
    try:
        c = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True).stdout.strip()
        return c + (" (with uncommitted changes)" if dirty else "")
    except OSError:
        return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True)
    ap.add_argument("--quick", action="store_true", help="smaller inputs, fewer rounds: a check in a few minutes")
    ap.add_argument("--work", help="where inputs are generated and kept (default BUILD/bench-work)")
    ap.add_argument("--results", help="RESULTS.md to rewrite between this mode's markers")
    ap.add_argument("--only", help="comma-separated: ingest,boxes,export,eval,validate,python,grasp,fill,replay,runtime")
    a = ap.parse_args()

    class Ctx:
        pass

    ctx = Ctx()
    ctx.build = os.path.abspath(a.build)
    ctx.imdial = os.path.join(ctx.build, "tools", "imdial")
    ctx.quick = a.quick
    ctx.rounds = 3 if a.quick else 5
    ctx.work = os.path.abspath(a.work or os.path.join(ctx.build, "bench-work"))
    ctx.threads = min(max(os.cpu_count() or 1, 1), 8)
    ctx.notes = []
    os.makedirs(ctx.work, exist_ok=True)
    for exe in (ctx.imdial,):
        if not os.access(exe, os.X_OK):
            die("%s is not built (run bench/run-all.sh, which builds it)" % exe)

    t0 = time.time()
    load_before = os.getloadavg()
    sizes = [30000] if a.quick else [30000, 100000]
    plan = [("ingest", lambda: [r for t in sizes for r in ingest_rows(ctx, t)]),
            ("boxes", lambda: boxes_rows(ctx, 30000)),
            ("export", lambda: export_rows(ctx)),
            ("eval", lambda: eval_rows(ctx)),
            ("validate", lambda: validate_rows(ctx)),
            ("python", lambda: python_rows(ctx)),
            ("grasp", lambda: grasp_rows(ctx)),
            ("fill", lambda: fill_rows(ctx)),
            ("replay", lambda: replay_rows(ctx)),
            ("runtime", lambda: runtime_rows(ctx))]
    only = set(a.only.split(",")) if a.only else None
    rows = []
    for name, fn in plan:
        if only and name not in only:
            continue
        t = time.time()
        print("bench/run_all.py: %s ..." % name, file=sys.stderr, flush=True)
        rows.extend(fn())
        print("bench/run_all.py: %s done in %.0f s" % (name, time.time() - t), file=sys.stderr, flush=True)
    minutes = (time.time() - t0) / 60
    head = ("%s run, %s, commit %s: %d cores (%s), load average %.2f at the start and %.2f at the end; %d rounds per "
            "row, alternating sides; medians; %.1f min in all." % (
                "Quick" if a.quick else "Full", time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), git_commit(),
                os.cpu_count(), platform.processor() or platform.machine(), load_before[0], os.getloadavg()[0],
                ctx.rounds, minutes))
    text = head + "\n\n" + table(rows) + "\n" + "".join("\n- " + n for n in ctx.notes) + "\n"
    print(text)
    if a.results:
        mode = "quick" if a.quick else "full"
        begin, end = "<!-- run-all %s: begin -->" % mode, "<!-- run-all %s: end -->" % mode
        doc = open(a.results).read()
        if begin not in doc or end not in doc:
            die("%s has no %s ... %s markers" % (a.results, begin, end))
        doc = doc[:doc.index(begin) + len(begin)] + "\n" + text + doc[doc.index(end):]
        with open(a.results + ".tmp", "w") as f:
            f.write(doc)
        os.replace(a.results + ".tmp", a.results)


if __name__ == "__main__":
    main()
