"""hantun.loops and friends against the command line on the same files."""

import json
import threading
import time

import numpy as np
import pytest
import trimesh

import hantun
from conftest import run


def cli_json(cli, tmp_path, mesh, *args):
    out = tmp_path / "cli.json"
    run(cli, "loops", mesh, "-o", out, "-q", *args)
    return out.read_bytes()


def test_heptoroid_from_trimesh_gives_the_cli_loops(cli, meshes, tmp_path):
    path = meshes / "heptoroid.ply"
    mesh = trimesh.load(path, process=False)
    result = hantun.loops(mesh)
    expected = json.loads(cli_json(cli, tmp_path, path))
    assert len(result.handles) == len(result.tunnels) == 22
    assert result.genus == 22
    for family in ("handles", "tunnels"):
        mine = getattr(result, family)
        assert [l.length for l in mine] == [l["length"] for l in expected[family]]
        for a, b in zip(mine, expected[family]):
            assert a.vertices is not None and a.vertices.dtype == np.int64
            assert a.vertices.tolist() == b["vertices"]
            assert a.edges().shape == (len(b["vertices"]), 2)
    assert result.input == {"path": hantun.ARRAYS_NAME, "vertices": 17878, "faces": 35840}


def test_to_json_is_the_cli_document_byte_for_byte(cli, meshes, tmp_path):
    path = meshes / "eight.ply"
    expected = cli_json(cli, tmp_path, path)
    mesh = trimesh.load(path, process=False)
    # From arrays the document differs only in input.path, which `name` sets.
    assert hantun.loops(mesh, name=str(path)).to_json().encode() == expected
    assert hantun.loops(mesh).to_json().encode() != expected
    assert hantun.loops_file(path).to_json().encode() == expected
    assert hantun.loops_file(str(path), threads=1).to_json().encode() == expected


def test_options_reach_the_computation(cli, meshes, tmp_path):
    path = meshes / "eight.ply"
    for py_opts, cli_opts in [
        ({"tighten": False}, ["--no-tighten"]),
        ({"direction": (0, 0, 1)}, ["--direction", "0,0,1"]),
        ({"memory_budget": "64M", "threads": 2}, ["--memory-budget", "64M", "--threads", "2"]),
    ]:
        mine = hantun.loops_file(path, **py_opts).to_json().encode()
        assert mine == cli_json(cli, tmp_path, path, *cli_opts), py_opts
    # Untightened loops are longer: the option is not ignored.
    loose = hantun.loops_file(path, tighten=False)
    tight = hantun.loops_file(path)
    assert sum(l.length for l in loose.handles) > sum(l.length for l in tight.handles)


def test_loops_pass_the_independent_checker(meshes):
    path = meshes / "3holes.ply"
    result = hantun.loops_file(path)
    report = hantun.verify(path, result)
    assert report["passed"] is True
    mesh = trimesh.load(path, process=False)
    assert hantun.verify(mesh, result)["passed"] is True
    # Handles given as tunnels do not pass.
    doc = json.loads(result.to_json())
    doc["handles"], doc["tunnels"] = doc["tunnels"], doc["handles"]
    assert hantun.verify(path, doc)["passed"] is False


def test_holes_are_sealed_and_reported(cli, meshes, tmp_path):
    path = meshes / "lionstatue_open.ply"
    result = hantun.loops_file(path)
    assert result.to_json().encode() == cli_json(cli, tmp_path, path)
    assert len(result.holes) == 1 and result.genus == 3
    with pytest.raises(hantun.InputError) as e:
        hantun.loops_file(path, holes="error")
    assert "boundary" in str(e.value)


def test_out_of_range_face_index_is_a_value_error():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 4], [0, 3, 2]])
    with pytest.raises(ValueError) as e:
        hantun.loops(v, f)
    assert isinstance(e.value, hantun.InputError)
    assert str(e.value) == "<arrays>: face 2: corner index 4 is out of range (the mesh has 4 vertices)"
    f[2, 2] = -1
    with pytest.raises(ValueError, match="face 2: corner index -1 is out of range"):
        hantun.loops(v, f, name="tetra")
    with pytest.raises(ValueError, match="tetra: face 2"):
        hantun.loops(v, f, name="tetra")
    v[1, 1] = np.nan
    with pytest.raises(ValueError, match="vertex 1: coordinate is not a finite number"):
        hantun.loops(v, f)


def test_bad_shapes_and_types_are_value_errors():
    v = np.zeros((4, 3))
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        hantun.loops(np.zeros((4, 2)), np.zeros((1, 3), dtype=int))
    with pytest.raises(ValueError, match=r"\(m, 3\)"):
        hantun.loops(v, np.zeros((2, 4), dtype=int))
    with pytest.raises(ValueError, match="integer"):
        hantun.loops(v, np.zeros((2, 3)))
    with pytest.raises(TypeError):
        hantun.loops(object())


def test_file_errors_carry_the_cli_message(cli, tmp_path):
    corpus = hantun_repo() / "tests" / "corpus"
    for name in ["face_index_out_of_range.ply", "non_manifold_edge.off", "moebius_band.off", "nan_coordinate.ply"]:
        r = run(cli, "loops", corpus / name, "-o", tmp_path / "x.json", "-q", check=False)
        assert r.returncode == 2, name
        with pytest.raises(hantun.InputError) as e:
            hantun.loops_file(corpus / name)
        assert isinstance(e.value, ValueError)
        assert r.stderr.strip() == f"hantun: {e.value}", name


def hantun_repo():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[2]


def test_each_error_kind_has_its_exception(meshes, tmp_path):
    with pytest.raises(hantun.OpenError) as e:
        hantun.loops_file(tmp_path / "missing.ply")
    assert isinstance(e.value, OSError) and "cannot read" in str(e.value)
    with pytest.raises(hantun.OptionsError):
        hantun.loops_file(meshes / "eight.ply", tighten="sideways")
    with pytest.raises(hantun.OptionsError):
        hantun.loops_file(meshes / "eight.ply", threads=0)
    with pytest.raises(hantun.OptionsError):
        hantun.loops_file(meshes / "eight.ply", direction=(0, 0, 0))
    with pytest.raises(hantun.LoopsError) as e:
        hantun.verify(meshes / "eight.ply", {"handles": [{"component": 0}], "tunnels": []})
    assert isinstance(e.value, ValueError) and "handles[0]" in str(e.value)
    with pytest.raises(hantun.InputError):
        hantun.loops_file(meshes / "cup.ply", self_intersections="error")
    for cls in [hantun.InputError, hantun.OpenError, hantun.OptionsError, hantun.WriteError,
                hantun.LoopsError, hantun.UnverifiableError, hantun.InternalError]:
        assert issubclass(cls, hantun.HantunError)


def test_self_intersections_are_warned_as_the_cli_does(cli, meshes, tmp_path):
    path = meshes / "cup.ply"
    result = hantun.loops_file(path)
    assert any("not embedded" in w for w in result.warnings)
    assert result.to_json().encode() == cli_json(cli, tmp_path, path)


def test_info_is_the_cli_report(cli, meshes):
    path = meshes / "heptoroid.ply"
    expected = json.loads(run(cli, "info", path, "--json").stdout)
    assert hantun.info(path) == expected
    assert hantun.info(trimesh.load(path, process=False)) == expected
    assert hantun.info(path, intersections=False)["self_intersections"] is None
    assert expected["genus"] == 22


def test_the_gil_is_released_during_the_computation(meshes):
    mesh = trimesh.load(meshes / "heptoroid.ply", process=False)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    done = []
    worker = threading.Thread(target=lambda: done.append(hantun.loops(v, f, threads=1)))
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.005)
    elapsed = time.perf_counter() - start
    assert len(done[0].handles) == 22
    # Holding the GIL, the call would let this thread tick only before and after it.
    assert elapsed > 0.2
    assert ticks >= 0.25 * elapsed / 0.005, (ticks, elapsed)


def test_verify_reads_a_loops_file_as_the_cli_does(cli, meshes, tmp_path):
    path = meshes / "eight.ply"
    loops = tmp_path / "eight.json"
    run(cli, "loops", path, "-o", loops, "-q")
    expected = json.loads(run(cli, "verify", path, loops, "--json").stdout)
    assert hantun.verify(path, loops) == expected
    assert expected["passed"] is True
    missing = tmp_path / "missing.json"
    r = run(cli, "verify", path, missing, check=False)
    with pytest.raises(hantun.OpenError) as e:
        hantun.verify(path, missing)
    assert r.returncode == 2 and r.stderr.strip() == f"hantun: {e.value}"


def test_a_loop_of_several_pieces_has_cycles_and_no_vertices(cli, meshes, tmp_path):
    # Untightened, casting has loops of several closed walks ("cycles" in the JSON).
    path = meshes / "casting.ply"
    result = hantun.loops_file(path, tighten=False)
    expected = json.loads(cli_json(cli, tmp_path, path, "--no-tighten"))
    pieces = 0
    for family in ("handles", "tunnels"):
        for mine, theirs in zip(getattr(result, family), expected[family]):
            if "cycles" in theirs:
                pieces += 1
                assert mine.vertices is None
                assert [c.tolist() for c in mine.cycles] == theirs["cycles"]
                assert len(mine.edges()) == sum(len(c) for c in theirs["cycles"])
            else:
                assert [c.tolist() for c in mine.cycles] == [theirs["vertices"]]
    assert pieces >= 1
    assert hantun.verify(path, result)["passed"] is True


def test_any_object_with_vertices_and_faces_or_triangles_is_a_mesh(meshes):
    source = trimesh.load(meshes / "eight.ply", process=False)

    class Faces:
        vertices = source.vertices.tolist()
        faces = source.faces.tolist()

    class Triangles:  # as an open3d TriangleMesh names them
        vertices = np.asarray(source.vertices)
        triangles = np.asarray(source.faces, dtype=np.int32)

    expected = hantun.loops(source).to_json()
    assert hantun.loops(Faces()).to_json() == expected
    assert hantun.loops(Triangles()).to_json() == expected
    assert len(hantun.loops(Triangles()).handles) == 2


def test_new_error_kinds_have_their_own_exceptions():
    assert issubclass(hantun.SelfIntersectingError, hantun.InputError)
    assert issubclass(hantun.SelfIntersectingError, ValueError)
    assert issubclass(hantun.WorkDirError, hantun.WriteError)
    assert issubclass(hantun.WorkDirError, OSError)
