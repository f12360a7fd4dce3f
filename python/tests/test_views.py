"""The views of `hantun loops` (--vtk, --ply, --obj) read back by meshio and trimesh, and
checked edge by edge against the loops JSON."""

import json

import meshio
import numpy as np
import pytest
import trimesh

from conftest import run


def expected_edges(doc):
    """(family, loop, a, b) per loop edge, in the views' order: handles first."""
    rows = []
    for family, key in enumerate(["handles", "tunnels"]):
        for i, l in enumerate(doc[key]):
            for w in [l["vertices"]] if "vertices" in l else l["cycles"]:
                for k in range(len(w)):
                    rows.append((family, i, w[k], w[(k + 1) % len(w)]))
    return np.array(rows, dtype=np.int64).reshape(-1, 4)


@pytest.fixture(scope="module", params=["eight", "heptoroid"])
def views(request, cli, meshes, tmp_path_factory):
    d = tmp_path_factory.mktemp(request.param)
    mesh = meshes / f"{request.param}.ply"
    run(cli, "loops", mesh, "-o", d / "l.json", "--vtk", d / "l.vtk", "--ply", d / "l.ply", "--obj", d / "l.obj", "-q")
    doc = json.loads((d / "l.json").read_text())
    return mesh, d, doc, expected_edges(doc)


def test_meshio_reads_the_vtk_view_with_one_line_cell_per_loop_edge(views):
    mesh, d, doc, edges = views
    m = meshio.read(d / "l.vtk")
    source = trimesh.load(mesh, process=False)
    assert np.array_equal(m.points, np.asarray(source.vertices))
    assert [c.type for c in m.cells] == ["line"]
    assert len(edges) > 0 and len(edges) == len(m.cells[0].data)
    assert np.array_equal(m.cells[0].data, edges[:, 2:])
    assert np.array_equal(m.cell_data["family"][0].ravel(), edges[:, 0])
    assert np.array_equal(m.cell_data["loop"][0].ravel(), edges[:, 1])
    genus = sum(c["genus"] for c in doc["components"])
    assert set(m.cell_data["loop"][0].ravel()) == set(range(genus))


def test_trimesh_loads_the_ply_view_with_the_mesh_and_the_edges(views):
    mesh, d, doc, edges = views
    t = trimesh.load(d / "l.ply", process=False)
    source = trimesh.load(mesh, process=False)
    assert isinstance(t, trimesh.Trimesh)
    assert np.array_equal(t.faces, source.faces)
    assert np.allclose(t.vertices, source.vertices)
    raw = t.metadata["_ply_raw"]
    e = raw["edge"]["data"]
    assert np.array_equal(np.column_stack([e["vertex1"], e["vertex2"]]), edges[:, 2:])
    info = raw["loop_edge"]["data"]
    assert np.array_equal(info["family"], edges[:, 0])
    assert np.array_equal(info["loop"], edges[:, 1])
    handle = info["family"] == 0
    assert np.all(info["red"][handle] == 230) and np.all(info["blue"][~handle] == 178)


def test_the_obj_view_has_one_object_per_loop(views):
    _, d, doc, edges = views
    text = (d / "l.obj").read_text().splitlines()
    names = [l.split()[1] for l in text if l.startswith("o ")]
    assert names == [f"handle_{i}" for i in range(len(doc["handles"]))] + [f"tunnel_{i}" for i in range(len(doc["tunnels"]))]
    segments = [tuple(int(x) - 1 for x in l.split()[1:]) for l in text if l.startswith("l ")]
    assert segments == [tuple(r) for r in edges[:, 2:].tolist()]


def test_vtk_reads_the_vtk_view(views):
    """VTK's own legacy reader (ParaView's). pyvista brings VTK, a large wheel that CI does
    not install, so this runs only where pyvista is."""
    pv = pytest.importorskip("pyvista")
    _, d, doc, edges = views
    g = pv.read(d / "l.vtk")
    assert g.n_cells == len(edges)
    assert set(np.asarray(g.celltypes).tolist()) == {3}
    assert np.array_equal(np.asarray(g.cell_data["family"]), edges[:, 0])
    assert np.array_equal(np.asarray(g.cell_data["loop"]), edges[:, 1])
    assert np.array_equal(g.cell_connectivity.reshape(-1, 2), edges[:, 2:])
