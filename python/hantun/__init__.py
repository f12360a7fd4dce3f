"""hantun: handle and tunnel loops of closed triangle surfaces.

The method of Dey, Fan and Wang, "An Efficient Computation of Handle and Tunnel Loops via
Reeb Graphs" (SIGGRAPH 2013), from the hantun Rust library::

    import hantun, trimesh
    result = hantun.loops(trimesh.load("heptoroid.ply", process=False))
    len(result.handles), len(result.tunnels)     # (22, 22)
    result.handles[0].vertices                   # a closed walk of input vertex ids
    open("loops.json", "w").write(result.to_json())

The computation runs without the GIL. Errors are the exceptions of :mod:`hantun.errors`;
bad input is a ``ValueError`` whose message is the command line's.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _hantun
from .errors import (
    HantunError,
    InputError,
    InternalError,
    LoopsError,
    OpenError,
    OptionsError,
    SelfIntersectingError,
    UnverifiableError,
    WorkDirError,
    WriteError,
)

__version__: str = _hantun.VERSION
FORMAT: str = _hantun.FORMAT

PathLike = Union[str, "os.PathLike[str]"]

#: The name that stands for the input in messages and in ``input.path`` of the JSON when a
#: mesh is given as arrays and no ``name`` is given.
ARRAYS_NAME = "<arrays>"


class Loop:
    """One handle or tunnel loop, in input vertex ids.

    Attributes:
        family: ``"handle"`` or ``"tunnel"``.
        index: its position in its family's list.
        component: the component it lies on.
        vertices: the closed walk (first vertex not repeated) as an int64 array, or
            ``None`` for a loop of several pieces.
        cycles: every piece's closed walk; ``[vertices]`` for a loop of one piece.
        length: Euclidean length in input units.
        simple: whether it is one walk that visits no vertex twice.
    """

    __slots__ = ("family", "index", "component", "vertices", "cycles", "length", "simple")

    def __init__(self, family: str, index: int, raw: Dict[str, Any]) -> None:
        self.family = family
        self.index = index
        self.component: int = raw["component"]
        if "vertices" in raw:
            walk = np.asarray(raw["vertices"], dtype=np.int64)
            self.vertices: Optional[np.ndarray] = walk
            self.cycles: List[np.ndarray] = [walk]
        else:
            self.vertices = None
            self.cycles = [np.asarray(c, dtype=np.int64) for c in raw["cycles"]]
        self.length: float = raw["length"]
        self.simple: bool = raw["simple"]

    def edges(self) -> np.ndarray:
        """The loop's edges as an (k, 2) int64 array: each walk's consecutive vertices,
        and its last back to its first."""
        return np.concatenate([np.stack([c, np.roll(c, -1)], axis=1) for c in self.cycles])

    def __repr__(self) -> str:
        size = sum(len(c) for c in self.cycles)
        return (
            f"Loop({self.family} {self.index}, component {self.component}, "
            f"{size} vertices, length {self.length:.6g})"
        )


class LoopsResult:
    """The result of :func:`loops`: the ``hantun-loops/1`` document.

    Attributes:
        handles, tunnels: lists of :class:`Loop`, ``genus`` of each per component, in
            component order.
        components: each component's report (``genus``, ``vertices``, ``faces``, Reeb
            graph size, ...), as in the JSON.
        warnings: what the user should know (re-oriented faces, self-intersections, ...).
        holes: the input's holes (boundary loops), each sealed; empty for a closed mesh.
        direction: the unit height direction of the Reeb graph.
        input: ``path``, ``vertices``, ``faces`` of the input.
        document: the whole document as parsed JSON.
    """

    def __init__(self, text: str) -> None:
        self._text = text
        doc = json.loads(text)
        self.document: Dict[str, Any] = doc
        self.handles: List[Loop] = [Loop("handle", i, l) for i, l in enumerate(doc["handles"])]
        self.tunnels: List[Loop] = [Loop("tunnel", i, l) for i, l in enumerate(doc["tunnels"])]
        self.components: List[Dict[str, Any]] = doc["components"]
        self.warnings: List[str] = doc["warnings"]
        self.holes: List[Dict[str, Any]] = doc.get("holes", [])
        self.direction: Tuple[float, float, float] = tuple(doc["direction"])  # type: ignore[assignment]
        self.input: Dict[str, Any] = doc["input"]

    @property
    def genus(self) -> int:
        """The sum of the components' genera."""
        return sum(c["genus"] for c in self.components)

    def to_json(self) -> str:
        """The ``hantun-loops/1`` JSON text, as ``hantun loops -o`` writes it."""
        return self._text

    def __repr__(self) -> str:
        return (
            f"LoopsResult({len(self.handles)} handles, {len(self.tunnels)} tunnels, "
            f"{len(self.components)} components, {len(self.warnings)} warnings)"
        )


def _arrays(vertices: Any, faces: Any) -> Tuple[bytes, bytes]:
    """Checks shapes and types and returns the raw bytes the native module takes."""
    v = np.asarray(vertices)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise InputError(f"{ARRAYS_NAME}: vertices: expected an (n, 3) array, got shape {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"{ARRAYS_NAME}: faces: expected an (m, 3) array of triangles, got shape {f.shape}")
    if v.dtype.kind not in "fiu":
        raise InputError(f"{ARRAYS_NAME}: vertices: expected numbers, got dtype {v.dtype}")
    if f.dtype.kind not in "iu" and not (f.size == 0):
        raise InputError(f"{ARRAYS_NAME}: faces: expected integer vertex ids, got dtype {f.dtype}")
    if f.dtype.kind == "u" and f.size and f.max() > np.iinfo(np.int64).max:
        raise InputError(f"{ARRAYS_NAME}: faces: a vertex id is out of range")
    v = np.ascontiguousarray(v, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.int64)
    return v.tobytes(), f.tobytes()


def _mesh_arrays(mesh: Any, faces: Any) -> Tuple[Any, Any]:
    if faces is not None:
        return mesh, faces
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return mesh.vertices, mesh.faces
    # Open3D's TriangleMesh names its faces `triangles`.
    if hasattr(mesh, "vertices") and hasattr(mesh, "triangles"):
        return mesh.vertices, mesh.triangles
    raise TypeError(
        "give vertices and faces arrays, or one object with .vertices and .faces "
        f"(a trimesh.Trimesh) or .triangles (an open3d TriangleMesh); got {type(mesh).__name__}"
    )


def _options(
    direction: Optional[Sequence[float]],
    threads: Optional[int],
    tighten: Union[str, bool],
    max_rounds: int,
    holes: str,
    weld: bool,
    self_intersections: str,
    memory_budget: Union[int, str, None],
    work_dir: Optional[PathLike],
) -> Tuple[Any, ...]:
    if direction is not None:
        d = [float(x) for x in direction]
        if len(d) != 3:
            raise OptionsError(f"invalid option: direction: expected three numbers, got {len(d)}")
        direction = tuple(d)
    if tighten is True:
        tighten = "fast"
    elif tighten is False or tighten is None:
        tighten = "none"
    if threads is not None:
        threads = int(threads)
        if threads < 1:
            raise OptionsError("invalid option: threads must be at least 1")
    if isinstance(memory_budget, bool):
        raise OptionsError("invalid option: memory_budget: expected a size, e.g. 768M or 2**30")
    if isinstance(memory_budget, int):
        memory_budget = str(memory_budget)
    return (
        direction,
        threads,
        str(tighten),
        int(max_rounds),
        str(holes),
        bool(weld),
        str(self_intersections),
        memory_budget,
        os.fspath(work_dir) if work_dir is not None else None,
    )


def loops(
    vertices: Any,
    faces: Any = None,
    *,
    name: Optional[str] = None,
    direction: Optional[Sequence[float]] = None,
    threads: Optional[int] = None,
    tighten: Union[str, bool] = "fast",
    max_rounds: int = 100,
    holes: str = "seal",
    weld: bool = False,
    self_intersections: str = "warn",
    memory_budget: Union[int, str, None] = None,
    work_dir: Optional[PathLike] = None,
) -> LoopsResult:
    """Finds g handle and g tunnel loops of every closed component of genus g.

    Args:
        vertices: an (n, 3) float array of positions, or a mesh object with ``.vertices``
            and ``.faces`` (a ``trimesh.Trimesh``; load it with ``process=False`` to keep
            the file's vertex ids) or ``.triangles`` (an ``open3d`` ``TriangleMesh``) when
            ``faces`` is not given.
        faces: an (m, 3) integer array of vertex ids (0-based).
        name: stands for the input in messages and in the JSON's ``input.path``
            (default ``"<arrays>"``).
        direction: the height direction of the Reeb graph, three numbers (default: a
            fixed generic direction).
        threads: worker threads (default: all cores); the result is the same for any.
        tighten: ``"fast"`` (default), ``"exhaustive"`` (every vertex a root; meshes up
            to about 50K vertices), or ``False`` / ``"none"`` for Step 5's loops.
        max_rounds: the most rounds of tightening after the first.
        holes: ``"seal"`` closes each boundary loop with a cone; ``"error"`` refuses it.
        weld: merge vertices at identical positions first.
        self_intersections: ``"warn"`` (a warning in ``warnings``), ``"error"`` (raise
            :class:`InputError`) or ``"ignore"`` (do not look).
        memory_budget: bytes (int) or a size such as ``"768M"``; beyond it arrays go to
            spill files in ``work_dir``. Default: as the command line's.
        work_dir: folder for spill files (default: a fresh temporary folder).

    Returns:
        A :class:`LoopsResult`; its :meth:`~LoopsResult.to_json` is what
        ``hantun loops -o`` writes for the same mesh and options, with ``input.path``
        being ``name``.

    Raises:
        InputError: (a ``ValueError``) for an out-of-range face index, a non-finite
            coordinate, a mesh that is not an orientable manifold, ...
        OptionsError: (a ``ValueError``) for a bad option.
    """
    v, f = _mesh_arrays(vertices, faces)
    vb, fb = _arrays(v, f)
    text = _hantun.loops_arrays(
        vb,
        fb,
        name if name is not None else ARRAYS_NAME,
        *_options(direction, threads, tighten, max_rounds, holes, weld, self_intersections, memory_budget, work_dir),
    )
    return LoopsResult(text)


def loops_file(
    path: PathLike,
    *,
    format: Optional[str] = None,
    direction: Optional[Sequence[float]] = None,
    threads: Optional[int] = None,
    tighten: Union[str, bool] = "fast",
    max_rounds: int = 100,
    holes: str = "seal",
    weld: bool = False,
    self_intersections: str = "warn",
    memory_budget: Union[int, str, None] = None,
    work_dir: Optional[PathLike] = None,
) -> LoopsResult:
    """:func:`loops` of a mesh file (PLY, OFF, OBJ, STL, optionally gzip-compressed), read by
    hantun's own memory-mapped readers; ``format`` names the format (``"ply"``, ``"off"``,
    ``"obj"``, ``"stl"``) when neither the first bytes nor the name tell. The JSON is the
    command line's byte for byte (``input.path`` is ``path`` as given)."""
    text = _hantun.loops_file(
        os.fspath(path),
        format,
        *_options(direction, threads, tighten, max_rounds, holes, weld, self_intersections, memory_budget, work_dir),
    )
    return LoopsResult(text)


def _mesh_source(mesh: Any, faces: Any, name: Optional[str]) -> Tuple[Optional[str], Optional[bytes], Optional[bytes], str]:
    if isinstance(mesh, (str, os.PathLike)) and faces is None:
        p = os.fspath(mesh)
        return p, None, None, p
    vb, fb = _arrays(*_mesh_arrays(mesh, faces))
    return None, vb, fb, name if name is not None else ARRAYS_NAME


def info(
    mesh: Any,
    faces: Any = None,
    *,
    name: Optional[str] = None,
    format: Optional[str] = None,
    intersections: bool = True,
) -> Dict[str, Any]:
    """``hantun info --json`` of a mesh: a path, arrays (``vertices, faces``) or an object
    with ``.vertices`` and ``.faces``. Returns the report as a dict (``genus``,
    ``components``, ``closed``, ``manifold``, ``self_intersections``, ...);
    ``intersections=False`` skips the search for self-intersections."""
    path, vb, fb, label = _mesh_source(mesh, faces, name)
    return json.loads(_hantun.info(path, vb, fb, label, format, bool(intersections)))


def verify(
    mesh: Any,
    loops: Union[LoopsResult, PathLike, Dict[str, Any]],
    faces: Any = None,
    *,
    name: Optional[str] = None,
    format: Optional[str] = None,
    weld: bool = False,
) -> Dict[str, Any]:
    """``hantun verify --json``: checks loops with hantun's independent checker (its own
    basis of H1 and exact linking numbers). ``mesh`` as for :func:`info`; ``loops`` a
    :class:`LoopsResult`, a path of a loops file, or the parsed document. Returns the
    report as a dict; ``report["passed"]`` is true when every component of genus g has g
    handles and g tunnels, each family a basis (the command line's exit 0)."""
    path, vb, fb, label = _mesh_source(mesh, faces, name)
    text: Optional[str]
    if isinstance(loops, LoopsResult):
        text, loops_name = loops.to_json(), "<result>"
    elif isinstance(loops, dict):
        text, loops_name = json.dumps(loops), "<document>"
    else:
        text, loops_name = None, os.fspath(loops)
    return json.loads(_hantun.verify(path, vb, fb, label, format, text, loops_name, bool(weld)))


__all__ = [
    "loops",
    "loops_file",
    "info",
    "verify",
    "Loop",
    "LoopsResult",
    "FORMAT",
    "ARRAYS_NAME",
    "HantunError",
    "InputError",
    "OpenError",
    "OptionsError",
    "WriteError",
    "LoopsError",
    "UnverifiableError",
    "InternalError",
    "SelfIntersectingError",
    "WorkDirError",
]
