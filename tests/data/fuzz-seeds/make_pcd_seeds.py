#!/usr/bin/env python3
"""Writes the tiny PCD seeds of tests/fuzz/fuzz_pcd_reader.cc into fuzz_pcd_reader/ (a few hundred
bytes each: the real scenes are ~2 MB, far above the fuzzer's -max_len). Deterministic; re-run it
after changing a seed here."""
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz_pcd_reader")


def lzf(data: bytes) -> bytes:
    """Greedy LZF (liblzf's format, as PCL writes binary_compressed): literal runs of <= 32 bytes
    and back references of 3..264 bytes within 8192 bytes."""
    out, lit, i, last = bytearray(), bytearray(), 0, {}

    def flush():
        while lit:
            run = lit[:32]
            out.append(len(run) - 1)
            out.extend(run)
            del lit[:32]

    while i < len(data):
        key = data[i:i + 3]
        j = last.get(key)
        last[key] = i
        if j is not None and len(key) == 3 and i - j <= 8192:
            n = 3
            while i + n < len(data) and n < 264 and data[j + n] == data[i + n]:
                n += 1
            flush()
            off, ln = i - j - 1, n - 2
            if ln < 7:
                out += bytes([(ln << 5) | (off >> 8), off & 0xFF])
            else:
                out += bytes([(7 << 5) | (off >> 8), ln - 7, off & 0xFF])
            i += n
        else:
            lit.append(data[i])
            i += 1
    flush()
    return bytes(out)


def header(fields, sizes, types, counts, width, height, data, points=None):
    return (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
        f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\nTYPE {' '.join(types)}\n"
        f"COUNT {' '.join(map(str, counts))}\nWIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\n"
        f"POINTS {width * height if points is None else points}\nDATA {data}\n"
    ).encode()


def points(n):
    nan = float("nan")
    out = []
    for i in range(n):
        if i % 5 == 3:
            out.append((nan, nan, nan))
        else:
            out.append((0.01 * (i % 4) - 0.02, 0.015 * (i // 4) - 0.02, 0.6 + 0.001 * i))
    return out


def rgb(i):
    return ((40 * i) & 0xFF) << 16 | ((255 - 30 * i) & 0xFF) << 8 | ((7 * i) & 0xFF)


def write(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def main():
    os.makedirs(HERE, exist_ok=True)
    # ascii x y z, organized 2x2, one invalid point
    pts = points(4)
    body = "".join(" ".join("nan" if v != v else repr(v) for v in p) + "\n" for p in pts)
    write("ascii-xyz.pcd", header(["x", "y", "z"], [4, 4, 4], ["F"] * 3, [1] * 3, 2, 2, "ascii") + body.encode())
    # ascii x y z rgb(F) label(U) plus a skipped 3-count field, unorganized
    pts = points(3)
    rows = []
    for i, p in enumerate(pts):
        f = struct.unpack("<f", struct.pack("<I", rgb(i)))[0]
        rows.append(" ".join("nan" if v != v else repr(v) for v in p) + f" {f!r} {i + 1} 0.1 0.2 0.3")
    write("ascii-rgb-label-normal.pcd",
          header(["x", "y", "z", "rgb", "label", "normal"], [4, 4, 4, 4, 4, 4], ["F", "F", "F", "F", "U", "F"],
                 [1, 1, 1, 1, 1, 3], 3, 1, "ascii") + ("\n".join(rows) + "\n").encode())
    # binary x y z rgb label (the layout format_pcd writes), 3x2
    pts = points(6)
    data = b"".join(struct.pack("<fffII", *p, rgb(i), i % 3) for i, p in enumerate(pts))
    write("binary-xyz-rgb-label.pcd",
          header(["x", "y", "z", "rgb", "label"], [4] * 5, ["F", "F", "F", "F", "U"], [1] * 5, 3, 2, "binary") + data)
    # binary with a 2-byte signed label and a double field
    pts = points(2)
    data = b"".join(struct.pack("<fffhd", *p, -1 - i, 0.5) for i, p in enumerate(pts))
    write("binary-int16-label-double.pcd",
          header(["x", "y", "z", "label", "intensity"], [4, 4, 4, 2, 8], ["F", "F", "F", "I", "F"], [1] * 5, 2, 1,
                 "binary") + data)

    # binary_compressed in PCL's per-field planes, PCL's field order of the sample scenes
    def compressed(name, w, h):
        n = w * h
        pts = points(n)
        planes = b"".join(struct.pack("<I", i % 4) for i in range(n))
        for k in range(3):
            planes += b"".join(struct.pack("<f", p[k]) for p in pts)
        planes += b"".join(struct.pack("<I", 0xFF000000 | rgb(i % 2)) for i in range(n))
        packed = lzf(planes)
        write(name, header(["label", "x", "y", "z", "rgba"], [4] * 5, ["U", "F", "F", "F", "U"], [1] * 5, w, h,
                           "binary_compressed") + struct.pack("<II", len(packed), len(planes)) + packed)

    compressed("binary-compressed-label-rgba.pcd", 4, 3)
    compressed("binary-compressed-16x8.pcd", 16, 8)
    # a repeated field name (PCL pads with "_" fields): x, y, z are the first of their names
    data = b"".join(struct.pack("<fffB", *p, 9) for p in points(2))
    write("binary-repeated-field-name.pcd",
          header(["x", "y", "z", "x"], [4, 4, 4, 1], ["F", "F", "F", "U"], [1] * 4, 2, 1, "binary") + data)
    # an empty cloud
    write("empty-cloud.pcd", header(["x", "y", "z"], [4, 4, 4], ["F"] * 3, [1] * 3, 0, 0, "binary"))


if __name__ == "__main__":
    main()
