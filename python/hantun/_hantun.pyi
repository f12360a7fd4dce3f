"""Type stubs of the native module; use the functions of :mod:`hantun` instead."""

from typing import Optional, Tuple

FORMAT: str
VERSION: str

def loops_arrays(
    vertices: bytes,
    faces: bytes,
    name: str,
    direction: Optional[Tuple[float, float, float]],
    threads: Optional[int],
    tighten: str,
    max_rounds: int,
    holes: str,
    weld: bool,
    self_intersections: str,
    memory_budget: Optional[str],
    work_dir: Optional[str],
) -> str: ...
def loops_file(
    path: str,
    format: Optional[str],
    direction: Optional[Tuple[float, float, float]],
    threads: Optional[int],
    tighten: str,
    max_rounds: int,
    holes: str,
    weld: bool,
    self_intersections: str,
    memory_budget: Optional[str],
    work_dir: Optional[str],
) -> str: ...
def info(
    path: Optional[str],
    vertices: Optional[bytes],
    faces: Optional[bytes],
    name: str,
    format: Optional[str],
    intersections: bool,
) -> str: ...
def verify(
    path: Optional[str],
    vertices: Optional[bytes],
    faces: Optional[bytes],
    name: str,
    format: Optional[str],
    loops_json: Optional[str],
    loops_name: str,
    weld: bool,
) -> str: ...
