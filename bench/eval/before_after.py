#!/usr/bin/python3
"""Times `imdial eval` end to end with two binaries, OLD (--base) and NEW (--imdial), alternating
run by run and swapping which goes first each round, on the files bench_eval --files writes (the
same data as bench/eval/run.sh: 1,000,000 prediction lines, 1,000 bootstrap resamples). Prints the
best and median wall time, the median CPU time (user + system) and peak RSS of each, the median
ratio new / old, and whether the two reports are byte-identical.

usage: bench/eval/before_after.py --base OLD --imdial NEW --data DIR [--repeat 7]
DIR holds bench.imdial.jsonl and bench.predictions.jsonl (build/bench/eval/bench_eval DIR --files).
Both binaries run the same command; `imdial eval` has no thread option and parses on every core.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time


def timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), err))
    return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss * 1024


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", required=True, help="the old imdial binary")
    ap.add_argument("--imdial", required=True, help="the new imdial binary")
    ap.add_argument("--data", required=True, help="folder with bench_eval --files output")
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    dataset = os.path.join(a.data, "bench.imdial.jsonl")
    preds = os.path.join(a.data, "bench.predictions.jsonl")
    for f in (dataset, preds, a.base, a.imdial):
        if not os.path.isfile(f):
            sys.exit(f"{f}: no such file")

    def command(binary, out):
        return [binary, "eval", preds, "--dataset", dataset, "--by", "split", "--bootstrap", "1000",
                "--format", "json", "-o", out]

    sides = {"before": a.base, "after": a.imdial}
    runs = {k: [] for k in sides}
    for name, binary in sides.items():  # warm the page cache and check both work
        timed(command(binary, os.path.join(a.data, f"report.{name}.json")))
    for i in range(a.repeat):
        order = ["before", "after"] if i % 2 == 0 else ["after", "before"]
        for name in order:
            runs[name].append(timed(command(sides[name], os.path.join(a.data, f"report.{name}.json"))))
    same = open(os.path.join(a.data, "report.before.json"), "rb").read() == \
        open(os.path.join(a.data, "report.after.json"), "rb").read()
    print(f"cores {os.cpu_count()}, load average at the end {os.getloadavg()[0]:.2f}, "
          f"the same command (parsing on every core) on both sides, {a.repeat} runs each, alternating")
    print("| binary | best wall s | median wall s | median CPU s | peak RSS |")
    print("|---|---|---|---|---|")
    med = {}
    for name in sides:
        walls = [r[0] for r in runs[name]]
        cpus = [r[1] for r in runs[name]]
        med[name] = (statistics.median(walls), statistics.median(cpus))
        print(f"| {name} | {min(walls):.3f} | {med[name][0]:.3f} | {med[name][1]:.3f} | "
              f"{max(r[2] for r in runs[name]) / 1e6:.0f} MB |")
    print(f"after / before, median wall {med['after'][0] / med['before'][0]:.3f}, "
          f"median CPU {med['after'][1] / med['before'][1]:.3f}; reports byte-identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
