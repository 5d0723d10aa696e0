#!/usr/bin/env python3
"""The diff step of scripts/compare-outputs.sh: compares the old and the new side of each case.

usage: compare-report.py WORK CASES_TSV LINES [EXPECTED]

WORK holds old/ and new/, each with meta/NAME/{exit,stdout,stderr,files} and tree/cases/NAME/
(and tree/in, tree/tmp, tree/home: what was written outside the case folders). CASES_TSV has one
"NAME<TAB>COMMAND" line per case, in order. For each case that differs: its command and at most
LINES lines of diff (long lines shown around their first difference). Then the summary line
"N invocations, K differ". Exit 0 when nothing differs, 1 otherwise.

EXPECTED (optional) lists the cases a change means to alter, one "NAME  reason" per line (#
comments): they are still shown with their diff, marked expected, and do not fail the run; a
listed case that does not differ, or names no case, fails it (the list must stay true).
"""
import difflib
import os
import stat
import sys

CLIP = 160  # characters of a long line shown around its first difference


def entries(root):
    """path (relative) -> lstat of every file and folder under root ({} when root is absent)."""
    out = {}
    if not os.path.lexists(root):
        return out
    for here, dirs, files in os.walk(root):
        for name in dirs + files:
            full = os.path.join(here, name)
            out[os.path.relpath(full, root)] = os.lstat(full)
    return out


def read(path):
    with open(path, "rb") as f:
        return f.read()


def clip_pair(a, b):
    """The two lines cut to a window around their first differing character."""
    if len(a) <= CLIP and len(b) <= CLIP:
        return a, b
    i = 0
    while i < min(len(a), len(b)) and a[i] == b[i]:
        i += 1
    start = max(0, i - CLIP // 3)

    def cut(s):
        piece = s[start:start + CLIP]
        return ("..." if start else "") + piece + ("..." if start + CLIP < len(s) else "") + \
            (f"  [{len(s)} chars, first difference at {i + 1}]" if len(s) > CLIP else "")
    return cut(a), cut(b)


def shown(line):
    """A line as printed: undecodable bytes and carriage returns made visible."""
    return line.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace").replace("\r", "\\r")


def text_diff(label, a, b):
    # Split on b"\n" only, so a final newline or a "\r" that differs is a line that differs.
    old = [shown(x) for x in a.decode("utf-8", "surrogateescape").split("\n")]
    new = [shown(x) for x in b.decode("utf-8", "surrogateescape").split("\n")]
    out = []
    if max(len(old), len(new)) > 5000:  # difflib is slow on long files: compare line by line
        bad = [k for k in range(max(len(old), len(new))) if k >= len(old) or k >= len(new) or old[k] != new[k]]
        out.append(f"@@ {label}: {len(bad)} of {len(old)} (old) / {len(new)} (new) lines differ at the same line number")
        for k in bad[:5]:
            x, y = (old[k] if k < len(old) else ""), (new[k] if k < len(new) else "")
            cx, cy = clip_pair(x, y)
            out += [f"- {k + 1}: {cx}", f"+ {k + 1}: {cy}"]
        return out
    for group in difflib.SequenceMatcher(None, old, new, autojunk=False).get_grouped_opcodes(1):
        out.append(f"@@ {label}: line {group[0][1] + 1} (old) / {group[0][3] + 1} (new)")
        for tag, i1, i2, j1, j2 in group:
            if tag == "equal":
                out += ["  " + clip_pair(x, x)[0] for x in old[i1:i2]]
                continue
            gone, came = old[i1:i2], new[j1:j2]
            for k in range(max(len(gone), len(came))):  # pair the lines so both clip at one place
                x = gone[k] if k < len(gone) else None
                y = came[k] if k < len(came) else None
                cx, cy = clip_pair(x, y) if x is not None and y is not None else (x, y)
                if x is not None:
                    out.append("- " + (cx if y is not None else clip_pair(x, x)[0]))
                if y is not None:
                    out.append("+ " + (cy if x is not None else clip_pair(y, y)[0]))
    if a.endswith(b"\n") != b.endswith(b"\n"):
        out.append(f"  ({label}: only the {'old' if a.endswith(bytes([10])) else 'new'} one ends with a newline)")
    return out or [f"{label}: differs ({len(a)} vs {len(b)} bytes)"]


def kind(st):
    if stat.S_ISDIR(st.st_mode):
        return "folder"
    if stat.S_ISLNK(st.st_mode):
        return "symlink"
    return "file" if stat.S_ISREG(st.st_mode) else "special file"


def tree_diff(old_root, new_root, label):
    """Diff lines for two trees (files compared byte for byte)."""
    a, b = entries(old_root), entries(new_root)
    out = []
    for rel in sorted(set(a) | set(b)):
        name = f"{label}/{rel}"
        if rel not in b:
            out.append(f"only in old: {name} ({kind(a[rel])})")
            continue
        if rel not in a:
            out.append(f"only in new: {name} ({kind(b[rel])})")
            continue
        sa, sb = a[rel], b[rel]
        if kind(sa) != kind(sb):
            out.append(f"{name}: a {kind(sa)} in old, a {kind(sb)} in new")
        elif stat.S_ISLNK(sa.st_mode):
            ta, tb = os.readlink(os.path.join(old_root, rel)), os.readlink(os.path.join(new_root, rel))
            if ta != tb:
                out.append(f"{name}: symlink to '{ta}' in old, to '{tb}' in new")
        elif stat.S_ISREG(sa.st_mode):
            da, db = read(os.path.join(old_root, rel)), read(os.path.join(new_root, rel))
            if da == db:
                continue
            if b"\0" in da[:8192] or b"\0" in db[:8192]:
                i = next((k for k in range(min(len(da), len(db))) if da[k] != db[k]), min(len(da), len(db)))
                out.append(f"{name}: binary files differ ({len(da)} vs {len(db)} bytes, first difference at byte {i + 1})")
            else:
                out += text_diff(name, da, db)
    return out


def read_expected(path):
    """NAME -> reason from an expectations file."""
    out = {}
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, _, reason = line.partition(" ")
        if not reason.strip():
            sys.exit(f"{path}:{number}: expected 'NAME  reason', got '{line}'")
        out[name] = reason.strip()
    return out


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__.strip().splitlines()[2])
    work, cases_tsv, limit = sys.argv[1], sys.argv[2], int(sys.argv[3])
    expected = read_expected(sys.argv[4]) if len(sys.argv) == 5 else {}
    cases = [line.rstrip("\n").split("\t", 1) for line in open(cases_tsv, encoding="utf-8") if line.strip()]
    old, new = os.path.join(work, "old"), os.path.join(work, "new")
    differ, as_expected, stale = 0, 0, []
    for name, command in cases:
        lines = []
        for what in ("exit", "stdout", "stderr", "files"):
            a, b = os.path.join(old, "meta", name, what), os.path.join(new, "meta", name, what)
            da, db = read(a), read(b)
            if da != db:
                lines += text_diff(what, da, db) if what != "exit" else \
                    [f"exit code: {da.decode().strip()} in old, {db.decode().strip()} in new"]
        lines += tree_diff(os.path.join(old, "tree", "cases", name), os.path.join(new, "tree", "cases", name), "$OUT")
        if not lines:
            if name in expected:
                stale.append(name)
            continue
        differ += 1
        if name in expected:
            as_expected += 1
            print(f"=== {name} differs, as expected ({expected[name]}): {command}")
        else:
            print(f"=== {name} differs: {command}")
        print("\n".join(lines[:limit]))
        if len(lines) > limit:
            print(f"... ({len(lines) - limit} more lines)")
    outside = []
    for sub, label in (("in", "$IN"), ("tmp", "$TMPDIR"), ("home", "$HOME")):
        outside += tree_diff(os.path.join(old, "tree", sub), os.path.join(new, "tree", sub), label)
    if outside:
        print("=== files outside the case folders differ (inputs, TMPDIR or HOME)")
        print("\n".join(outside[:limit]))
    names = {name for name, _ in cases}
    for name in sorted(set(expected) - names):
        print(f"=== {name} is listed as expected to differ, but no case has that name")
    for name in stale:
        print(f"=== {name} is listed as expected to differ, but it is identical")
    print(f"{len(cases)} invocations, {differ} differ" + (f" ({as_expected} of them as expected)" if expected else "")
          + (" (and files outside the case folders)" if outside else ""))
    # With --only, cases outside the selection are not stale; the caller passes only the chosen ones.
    unexpected = differ - as_expected
    return 1 if unexpected or outside or stale or (set(expected) - names) else 0


if __name__ == "__main__":
    sys.exit(main())
