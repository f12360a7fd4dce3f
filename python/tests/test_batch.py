"""The batch recipe of docs/batch.md: `xargs -P` over a manifest with tools/batch/run_one.sh,
then tools/batch/summary.py; checked against each run's own JSON and `hantun verify`."""

import csv
import json
import os
import pathlib
import subprocess
import sys

from conftest import REPO, run


def test_xargs_recipe_over_three_shared_meshes_gives_the_summary_csv(cli, meshes, tmp_path):
    names = ["eight", "3holes", "dragon_vrip_res2_noisy"]
    manifest = tmp_path / "manifest.txt"
    manifest.write_text("".join(f"{meshes / n}.ply\n" for n in names))
    out = tmp_path / "out"
    env = dict(os.environ, HANTUN=str(cli))
    batch = subprocess.run(
        f"xargs -P 2 -I{{}} {REPO}/tools/batch/run_one.sh {{}} {out} --threads 1 < {manifest}",
        shell=True, env=env, capture_output=True, text=True,
    )
    # xargs reports that a command failed (dragon is refused) after running all of them.
    assert batch.returncode == 123, batch.stderr
    summary = subprocess.run(
        [sys.executable, REPO / "tools" / "batch" / "summary.py", out, "-o", out / "summary.csv"],
        capture_output=True, text=True,
    )
    assert summary.returncode == 1
    assert "dragon_vrip_res2_noisy.ply: exit 2" in summary.stderr
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [r["name"] for r in rows] == sorted(names)
    by = {r["name"]: r for r in rows}
    assert by["dragon_vrip_res2_noisy"]["exit_code"] == "2"
    assert by["dragon_vrip_res2_noisy"]["genus"] == ""
    log = pathlib.Path(by["dragon_vrip_res2_noisy"]["log"]).read_text()
    assert "non-manifold" in log or "more than two faces" in log, log
    for name, genus in [("eight", 2), ("3holes", 3)]:
        r = by[name]
        assert r["mesh"] == f"{meshes / name}.ply"
        assert (r["exit_code"], r["genus"], r["handles"], r["tunnels"]) == ("0", str(genus), str(genus), str(genus))
        doc = json.loads((out / f"{name}.json").read_text())
        assert float(r["handles_length"]) == sum(l["length"] for l in doc["handles"])
        assert float(r["tunnels_length"]) > 0
        assert 0 < float(r["seconds"]) < 600
        assert float(r["peak_resident_mib"]) > 1
        assert "hantun: stats:" in pathlib.Path(r["log"]).read_text()
        # The batch's loops are real loops: the independent checker passes them.
        check = run(cli, "verify", meshes / f"{name}.ply", out / f"{name}.json")
        assert "result: passed" in check.stdout


def test_summary_without_runs_is_a_usage_error(tmp_path):
    r = subprocess.run([sys.executable, REPO / "tools" / "batch" / "summary.py", tmp_path], capture_output=True, text=True)
    assert r.returncode == 2 and "no .exit files" in r.stderr
