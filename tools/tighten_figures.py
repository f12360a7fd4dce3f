#!/usr/bin/env python3
"""Figures of Step 6 (tightening) on the shared meshes, as the markdown tables of
docs/benchmarks.md ("Tightening").

    python3 tools/tighten_figures.py [--meshes DIR] [--runs N] [--exhaustive] [--perturb]

Builds nothing: run `cargo build --release --workspace` first. For each closed shared mesh
it runs `target/release/hantun loops --stats` N times (default 3) and reports the median
wall time of the `tighten` phase against the other phases together, the vertices its trees
settled (a measure of its work that does not drift with the host), and the family totals.
`--exhaustive` adds `--tighten exhaustive` (a tree per vertex: minutes per mesh) and the
default's gap to it; `--perturb` moves every coordinate by at most 1e-7 of the bounding-box
diagonal (three seeds) and reports the largest change of a family total.
"""

import argparse
import json
import os
import random
import re
import statistics
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
HANTUN = os.path.join(ROOT, "target", "release", "hantun")

# The original program's shortest valid run seen in 13 runs on the project machine
# (handles, tunnels), from issue 18.
ORIGINAL = {
    "eight": (2.2505, 3.5853),
    "3holes": (2.4099, 1.4805),
    "casting": (2.1729, 2.0116),
    "kitten": (0.5004, 1.5171),
    "rocker_arm": (0.7246, 0.8005),
    "fertility": (186.79, 706.40),
    "heptoroid": (33.362, 119.79),
    "boot": (0.1797, 0.3069),
    "botijo": (84.155, 303.66),
    "rolling_stage": (9.3819, 7.5105),
}

MESHES = ["eight", "3holes", "casting", "kitten", "rocker_arm", "fertility", "boot",
          "tray_bottom_cad", "heptoroid", "botijo", "rolling_stage"]


def run(mesh, extra=()):
    """One `hantun loops --stats` run: (tighten seconds, other seconds, (handle total,
    tunnel total), genus, vertices settled by the trees of Step 6)."""
    env = dict(os.environ, HANTUN_TIGHTEN_DEBUG="1")
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "loops.json")
        p = subprocess.run([HANTUN, "loops", mesh, "-o", out, "-q", "--stats", *extra],
                           check=True, stderr=subprocess.PIPE, text=True, env=env)
        with open(out) as f:
            doc = json.load(f)
    settled = sum(int(m.group(1)) for m in re.finditer(r"(\d+) settled", p.stderr))
    phases = {p["phase"]: p["seconds"] for p in doc["stats"]["phases"]}
    tighten = phases.pop("tighten", 0.0)
    totals = tuple(sum(l["length"] for l in doc[k]) for k in ("handles", "tunnels"))
    genus = sum(c["genus"] for c in doc["components"])
    return tighten, sum(phases.values()), totals, genus, settled


def read_ply(path):
    """A binary little-endian PLY of float x, y, z vertices: (header bytes, vertex count,
    offset of the vertex records, record size)."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    lines = header.splitlines()
    assert "format binary_little_endian 1.0" in lines, path
    n, props, in_vertex = 0, [], False
    for line in lines:
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            n, in_vertex = int(w[2]), True
        elif w and w[0] == "element":
            in_vertex = False
        elif in_vertex and w[0] == "property":
            props.append(w[1])
    size = sum({"float": 4, "double": 8, "uchar": 1, "int": 4}[t] for t in props)
    assert props[:3] == ["float"] * 3, path
    return data, n, end, size


def perturbed(path, seed, out):
    data, n, start, size = read_ply(path)
    xyz = [struct.unpack_from("<3f", data, start + i * size) for i in range(n)]
    lo = [min(p[k] for p in xyz) for k in range(3)]
    hi = [max(p[k] for p in xyz) for k in range(3)]
    eps = 1e-7 * sum((h - l) ** 2 for h, l in zip(hi, lo)) ** 0.5
    rng = random.Random(seed)
    body = bytearray(data)
    for i, p in enumerate(xyz):
        q = [c + rng.uniform(-eps, eps) for c in p]
        struct.pack_into("<3f", body, start + i * size, *q)
    with open(out, "wb") as f:
        f.write(body)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", default=os.environ.get(
        "HANTUN_SHARED_MESHES", os.path.join(ROOT, "..", "shared", "meshes")))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--exhaustive", action="store_true")
    ap.add_argument("--perturb", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(HANTUN):
        sys.exit("build first: cargo build --release --workspace")
    rows = []
    for name in MESHES:
        path = os.path.join(a.meshes, name + ".ply")
        if not os.path.isfile(path):
            print(f"SKIPPED: {path} is absent", file=sys.stderr)
            continue
        runs = [run(path) for _ in range(a.runs)]
        tighten = statistics.median(r[0] for r in runs)
        rest = statistics.median(r[1] for r in runs)
        totals, genus, settled = runs[0][2], runs[0][3], runs[0][4]
        row = {"name": name, "genus": genus, "tighten": tighten, "rest": rest,
               "totals": totals, "settled": settled}
        if a.exhaustive:
            row["exhaustive"] = run(path, ["--tighten", "exhaustive"])[2]
        if a.perturb:
            worst = 0.0
            with tempfile.TemporaryDirectory() as d:
                for seed in (1, 2, 3):
                    p = os.path.join(d, f"{name}-{seed}.ply")
                    perturbed(path, seed, p)
                    t = run(p)[2]
                    worst = max(worst, *(abs(x - y) / y for x, y in zip(t, totals)))
            row["perturb"] = worst
        rows.append(row)
        print(f"{name}: done", file=sys.stderr)

    print("| mesh | genus | settled (M) | tighten s | rest s | tighten / rest | handles |"
          " tunnels | original's best (h / t) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        o = ORIGINAL.get(r["name"])
        orig = f"{o[0]} / {o[1]}" if o else "-"
        h, t = r["totals"]
        print(f"| {r['name']} | {r['genus']} | {r['settled'] / 1e6:.3f} |"
              f" {r['tighten']:.3f} | {r['rest']:.3f} |"
              f" {r['tighten'] / r['rest']:.2f} | {h:.4f} | {t:.4f} | {orig} |")
    if a.exhaustive:
        print()
        print("| mesh | exhaustive handles | exhaustive tunnels | default's gap (h / t) |")
        print("|---|---|---|---|")
        for r in rows:
            (h, t), (eh, et) = r["totals"], r["exhaustive"]
            print(f"| {r['name']} | {eh:.4f} | {et:.4f} |"
                  f" {100 * (h / eh - 1):+.3f} % / {100 * (t / et - 1):+.3f} % |")
    if a.perturb:
        print()
        print("| mesh | largest change of a family total under 1e-7 moves (3 seeds) |")
        print("|---|---|")
        for r in rows:
            print(f"| {r['name']} | {100 * r['perturb']:.3f} % |")


if __name__ == "__main__":
    main()
