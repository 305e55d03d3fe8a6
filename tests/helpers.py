"""Small builders and runners shared by several test files (imported as ``from helpers
import ...``, like :mod:`graph_oracle`); the fixtures are in ``conftest.py``."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from antpath import MapFormatError, Problem, VoxelGrid
from antpath.io import load_map, load_scene

#: for tests of OctoMap files, which need the optional ``pyoctomap`` binding
needs_pyoctomap = pytest.mark.skipif(importlib.util.find_spec("pyoctomap") is None,
                                     reason="OctoMap files need the pyoctomap package")


# ------------------------------------------------------------------ problems and grids
def lab(case: str = "case1", cost=None) -> Problem:
    """The built-in lab scene's problem for one of its pairs."""
    scene = load_scene("lab")
    return Problem(scene.grid, *scene.pairs[case], cost=cost)


def grid(shape=(4, 4, 3), blocked=(), **kw) -> VoxelGrid:
    """An empty grid of ``shape`` with the ``blocked`` cells occupied."""
    occ = np.zeros(shape, bool)
    for c in blocked:
        occ[c] = True
    return VoxelGrid(occ, **kw)


def tiny() -> VoxelGrid:
    """A 4x3x2 room with a wall of four cells in the middle."""
    return grid((4, 3, 2), blocked=[(x, 1, z) for x in (1, 2) for z in (0, 1)], name="tiny")


def some_grid() -> VoxelGrid:
    """A 3x4x2 grid with two occupied cells, named ``some``."""
    return grid((3, 4, 2), blocked=[(0, 1, 1), (2, 3, 0)], name="some")


# ------------------------------------------------------------------ the command line
def without_compile_note(err: str) -> str:
    """``err`` without the line that says kernels are being compiled (only a cold numba
    cache prints it, whatever the machine's load; it is no error and no warning)."""
    return "".join(line for line in err.splitlines(keepends=True)
                   if not line.startswith("antpath: compiling"))


def run(capsys, *argv):
    """Run the CLI in-process: (exit code, stdout, stderr)."""
    from antpath import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------ map files
def write(path, data):
    """Write ``data`` (text as ASCII, or bytes) to ``path`` and return the path."""
    if isinstance(data, str):
        data = data.encode("ascii")
    path.write_bytes(data)
    return path


def err_line(exc) -> str:
    """The message of a caught error, checked to be one line."""
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def assert_refused(path, content: bytes, match: str, read=load_map) -> None:
    """Reading ``content`` from ``path`` fails with a one-line error naming the file."""
    write(path, content)
    with pytest.raises(MapFormatError, match=match) as exc:
        read(path)
    assert str(path) in err_line(exc)
