#!/usr/bin/env python3
"""The summary CSV of a batch of `hantun loops` runs made by tools/batch/run_one.sh.

    python3 tools/batch/summary.py OUT [-o summary.csv]

One row per mesh (each OUT/NAME.exit), sorted by name, with the columns

    mesh, name, exit_code, genus, components, handles, tunnels,
    handles_length, tunnels_length, seconds, peak_resident_mib, warnings, log

taken from OUT/NAME.json (written with --stats) for a mesh whose run exited 0; a failed
run has its exit code, its log and empty figures. `seconds` and `peak_resident_mib` are
the run's own (`stats.seconds`, `stats.peak_resident`). Exits 0 when every run exited 0,
1 when some did not (the CSV is written either way), 2 on bad usage. Standard library only.
"""

import argparse
import csv
import json
import pathlib
import sys

COLUMNS = [
    "mesh",
    "name",
    "exit_code",
    "genus",
    "components",
    "handles",
    "tunnels",
    "handles_length",
    "tunnels_length",
    "seconds",
    "peak_resident_mib",
    "warnings",
    "log",
]


def row(out: pathlib.Path, exit_file: pathlib.Path) -> dict:
    name = exit_file.name[: -len(".exit")]
    code_text, _, mesh = exit_file.read_text().rstrip("\n").partition("\t")
    r = {c: "" for c in COLUMNS}
    r.update(mesh=mesh, name=name, exit_code=int(code_text), log=str(out / "logs" / f"{name}.log"))
    if r["exit_code"] != 0:
        return r
    doc = json.loads((out / f"{name}.json").read_text())
    stats = doc.get("stats") or {}
    # Lengths are summed in file order, as hantun's own summary line sums them.
    r.update(
        genus=sum(c["genus"] for c in doc["components"]),
        components=len(doc["components"]),
        handles=len(doc["handles"]),
        tunnels=len(doc["tunnels"]),
        handles_length=repr(sum(l["length"] for l in doc["handles"])),
        tunnels_length=repr(sum(l["length"] for l in doc["tunnels"])),
        seconds=stats.get("seconds", ""),
        peak_resident_mib=(f"{stats['peak_resident'] / 2**20:.1f}" if "peak_resident" in stats else ""),
        warnings=len(doc["warnings"]),
    )
    return r


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=pathlib.Path, help="the batch's output folder")
    p.add_argument("-o", "--output", type=pathlib.Path, help="the CSV (default: stdout)")
    a = p.parse_args(argv)
    if not a.out.is_dir():
        print(f"summary: {a.out} is not a folder", file=sys.stderr)
        return 2
    rows = [row(a.out, f) for f in sorted(a.out.glob("*.exit"))]
    if not rows:
        print(f"summary: {a.out} has no .exit files (run tools/batch/run_one.sh first)", file=sys.stderr)
        return 2
    sink = open(a.output, "w", newline="") if a.output else sys.stdout
    try:
        w = csv.DictWriter(sink, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    finally:
        if a.output:
            sink.close()
    failed = [r for r in rows if r["exit_code"] != 0]
    for r in failed:
        print(f"summary: {r['mesh']}: exit {r['exit_code']} (see {r['log']})", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
