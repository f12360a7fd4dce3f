"""Shared fixtures: the shared meshes and the hantun command line, the independent path
that the binding is checked against (its own file readers, its own process)."""

import os
import pathlib
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent


@pytest.fixture(scope="session")
def meshes() -> pathlib.Path:
    d = pathlib.Path(os.environ.get("HANTUN_SHARED_MESHES", REPO.parent / "shared" / "meshes"))
    assert (d / "MANIFEST.md").is_file(), (
        f"these tests need the shared meshes, and {d} has no MANIFEST.md: put them at "
        "../shared/meshes beside the checkout or set HANTUN_SHARED_MESHES"
    )
    return d


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The hantun binary: $HANTUN_BIN, else target/release or target/debug of the checkout."""
    env = os.environ.get("HANTUN_BIN")
    candidates = [pathlib.Path(env)] if env else [REPO / "target" / "release" / "hantun", REPO / "target" / "debug" / "hantun"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.fail(f"no hantun binary at {', '.join(map(str, candidates))}: build it (cargo build --release) or set HANTUN_BIN")


def run(cli, *args, check=True):
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    if check:
        assert r.returncode == 0, r.stderr
    return r
