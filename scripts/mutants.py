#!/usr/bin/env python3
"""A test of the tests: break one core property in the source, rebuild, run the whole suite,
record which tests failed, and restore the file. docs/RELIABILITY.md, "Tests of the tests".

    scripts/mutants.py [BUILD] NAME...     (NAME: hit-rule, tsv-layout, atomic-output)

BUILD (default build) must be a configured build tree of this checkout. The results are appended
to BUILD/mutants.md. The source file is restored even when the build or the tests fail.
"""
import os
import re
import subprocess
import sys

os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
M = {
 'hit-rule': ('eval/src/score.cc', 'return s.iou >= threshold && s.width > 0 && s.height > 0;', 'return s.iou > threshold && s.width > 0 && s.height > 0;'),
 'tsv-layout': ('converters/src/export.cc', 'e.columns = {idx, t.questions[n - 1], format_box_numbers(e.boxes, plain), t.answers[n - 1]};', 'e.columns = {idx, t.answers[n - 1], format_box_numbers(e.boxes, plain), t.questions[n - 1]};'),
 'atomic-output': ('formats/src/atomic_file.cc', '  temp_ = dir / ("." + target.filename().string() + ".tmp." + unique_suffix());', '  temp_ = target;  // MUTANT: write in place'),
}
args = sys.argv[1:]
build = 'build'
if args and args[0] not in M:
    build = args.pop(0)
if not args or any(a not in M for a in args):
    sys.exit('usage: scripts/mutants.py [BUILD] ' + ' '.join(M))
report = os.path.join(build, 'mutants.md')
for name in args:
    f, old, new = M[name]
    src = open(f).read()
    assert src.count(old) == 1, (name, f)
    open(f, 'w').write(src.replace(old, new))
    try:
        b = subprocess.run(['cmake', '--build', build, '-j2'], capture_output=True, text=True)
        if b.returncode != 0:
            print(name, 'BUILD FAILED', b.stdout[-2000:]); continue
        t = subprocess.run(['ctest', '--test-dir', build, '-j2'], capture_output=True, text=True)
        failed = re.findall(r'^\s*\d+ - (\S+) \(Failed\)', t.stdout, re.M)
        with open(report, 'a') as out:
            out.write(f'## {name}: {f}\n- `{old.strip()}` -> `{new.strip()}`\n- {len(failed)} tests failed:\n')
            for x in failed: out.write(f'  - {x}\n')
        print(name, len(failed))
    finally:
        open(f, 'w').write(src)
subprocess.run(['cmake', '--build', build, '-j2'], capture_output=True)
