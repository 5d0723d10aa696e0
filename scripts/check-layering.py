#!/usr/bin/env python3
"""Checks that the library layering is what the code says (issue 17 point 8).

For every library folder (a top-level folder with include/imdial/<folder>/), three views of its
dependencies on the other imdial libraries must be the same set:
  - the includes: `#include "imdial/<other>/..."` in its src/ and include/ files;
  - the links: `imdial_<other>` in its CMakeLists.txt's target_link_libraries(imdial_<folder> ...)
    (for tools/, the binary, the links of every target in tools/CMakeLists.txt);
  - the README: the row of the table "| library | uses |" in README.md's "Layout and dependencies".
It also checks that the graph has no cycle, and prints the layers. Exit 0 when all agree, 1 with
one line per difference. Usage: scripts/check-layering.py [SOURCE_DIR] (default: this checkout).
"""
import pathlib
import re
import sys


TOP = "tools"  # the binary: its sources are the folder itself, its links those of every target in it


def libraries(root):
    libs = [p.name for p in root.iterdir()
            if (p / "include" / "imdial" / p.name).is_dir() and (p / "CMakeLists.txt").is_file()]
    return sorted(libs) + [TOP]


def sources(root, lib):
    if lib == TOP:
        return [f for f in (root / lib).iterdir() if f.is_file()]
    return [f for sub in ("src", "include") for f in (root / lib / sub).rglob("*") if f.is_file()]


def included(root, lib, libs):
    uses = set()
    for f in sources(root, lib):
        if f.suffix not in (".h", ".cc", ".hpp", ".cpp"):
            continue
        for m in re.finditer(r'#include\s+"imdial/([a-z_]+)/', f.read_text(encoding="utf-8")):
            if m.group(1) in libs and m.group(1) != lib:
                uses.add(m.group(1))
    return uses


def linked(root, lib, libs):
    text = (root / lib / "CMakeLists.txt").read_text(encoding="utf-8")
    uses = set()
    target = r"[A-Za-z0-9_]+" if lib == TOP else "imdial_" + re.escape(lib)
    for m in re.finditer(r"target_link_libraries\(\s*%s\b(.*?)\)" % target, text, re.S):
        for dep in re.findall(r"\bimdial_([a-z_]+)\b", m.group(1)):
            if dep in libs and dep != lib:
                uses.add(dep)
    return uses


def documented(root, libs):
    """The README's table: | `lib` | `a`, `b` | ... (the first two columns)."""
    text = (root / "README.md").read_text(encoding="utf-8")
    section = text.split("## Layout and dependencies", 1)[-1]
    table, inside = {}, False
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[:2] == ["library", "uses"]:
            inside = True
            continue
        if not inside or cells[0].startswith("---"):
            continue
        if not line.startswith("|"):
            break
        name = cells[0].strip("` /")
        table[name] = {d.strip("` /") for d in cells[1].split(",") if d.strip("` /") not in ("", "-")}
    return table


def layers(graph):
    """Longest-path layer of each library (0 = uses no other), or None on a cycle."""
    depth, state = {}, {}

    def visit(n):
        if state.get(n) == "open":
            return None
        if n in depth:
            return depth[n]
        state[n] = "open"
        d = 0
        for m in graph[n]:
            k = visit(m)
            if k is None:
                return None
            d = max(d, k + 1)
        state[n] = "done"
        depth[n] = d
        return d

    for n in graph:
        if visit(n) is None:
            return None
    return depth


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    libs = libraries(root)
    table = documented(root, set(libs))
    problems = [f"{name}: README.md's table of library dependencies names a folder that is not a library"
                for name in sorted(set(table) - set(libs))]
    graph = {}
    for lib in libs:
        inc, lnk = included(root, lib, set(libs)), linked(root, lib, set(libs))
        graph[lib] = inc
        for d in sorted(inc - lnk):
            problems.append(f"{lib}: includes imdial/{d}/ but {lib}/CMakeLists.txt does not link imdial_{d}")
        for d in sorted(lnk - inc):
            problems.append(f"{lib}: {lib}/CMakeLists.txt links imdial_{d} but nothing in {lib}/ includes imdial/{d}/")
        if lib not in table:
            problems.append(f"{lib}: no row in README.md's table of library dependencies")
        elif table[lib] != inc:
            problems.append(f"{lib}: README.md says it uses {sorted(table[lib]) or 'nothing'}, "
                            f"the code uses {sorted(inc) or 'nothing'}")
    depth = layers(graph)
    if depth is None:
        problems.append("the library dependencies have a cycle")
    for p in problems:
        print(p)
    if depth is not None:
        for d in sorted(set(depth.values())):
            print(f"layer {d}: " + ", ".join(sorted(n for n in depth if depth[n] == d)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
