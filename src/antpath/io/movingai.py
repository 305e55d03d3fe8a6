"""Moving AI Lab 3D voxel benchmark formats: ``.3dmap`` maps and ``.3dscen`` scenarios.

``.3dmap``: a header ``voxel X Y Z`` then one ``x y z`` line per blocked voxel (0-based).
``.3dscen``: ``version 1``, the map's file name, then ``sx sy sz gx gy gz optimal ratio``
per scenario.  (Brewer & Sturtevant, "Benchmarks for Pathfinding in 3D Voxel Space", 2018.)
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from ..grid import VoxelGrid, check_grid_shape
from .atomic import write_text_atomic
from .text import read_text_file

__all__ = ["read_3dmap", "write_3dmap", "Scenario", "load_scenarios"]


def _ints(fields, path, lineno, what):
    try:
        return [int(f) for f in fields]
    except ValueError:
        raise MapFormatError(f"expected {what}, got {' '.join(fields)!r}", path=str(path),
                             line=lineno) from None


def read_3dmap(path) -> VoxelGrid:
    """Read a Moving AI ``.3dmap`` file."""
    path = Path(path)
    lines = read_text_file(path).splitlines()
    if not lines:
        raise MapFormatError("empty file; expected a 'voxel X Y Z' header", path=str(path),
                             line=1)
    head = lines[0].split()
    if len(head) != 4 or head[0] != "voxel":
        raise MapFormatError(f"expected a 'voxel X Y Z' header, got {lines[0]!r}",
                             path=str(path), line=1)
    shape = _ints(head[1:], path, 1, "three grid sizes")
    if min(shape) < 1:
        raise MapFormatError(f"grid sizes must be positive, got {shape}", path=str(path),
                             line=1)
    check_grid_shape(shape, path=str(path), line=1)
    body = [ln for ln in lines[1:]]
    try:
        arr = np.loadtxt(io.StringIO("\n".join(body)), dtype=np.int64, ndmin=2) \
            if any(ln.strip() for ln in body) else np.empty((0, 3), np.int64)
        ok = arr.shape[1] == 3 if arr.size else True
    except ValueError:
        ok = False
    if not ok:
        for i, ln in enumerate(body, start=2):
            f = ln.split()
            if f and len(f) != 3:
                raise MapFormatError(f"expected 'x y z', got {ln!r}", path=str(path), line=i)
            _ints(f, path, i, "three integers 'x y z'")
        raise MapFormatError("malformed voxel list", path=str(path))  # pragma: no cover
    arr = arr.reshape(-1, 3)
    outside = np.any((arr < 0) | (arr >= np.asarray(shape)), axis=1)
    if outside.any():
        bad = int(np.flatnonzero(outside)[0])
        # map the bad row back to its line number (blank lines are skipped by loadtxt)
        nonblank = [i for i, ln in enumerate(body, start=2)
                    if ln.strip() and not ln.lstrip().startswith("#")]
        raise MapFormatError(f"voxel {tuple(arr[bad].tolist())} is outside the "
                             f"{'x'.join(map(str, shape))} grid", path=str(path),
                             line=nonblank[bad])
    occ = np.zeros(shape, dtype=bool)
    occ[arr[:, 0], arr[:, 1], arr[:, 2]] = True
    return VoxelGrid(occ, name=path.name.split(".")[0])


def write_3dmap(grid: VoxelGrid, path) -> Path:
    """Write ``grid`` as a Moving AI ``.3dmap`` file (cell size and origin are not kept)."""
    cells = np.argwhere(grid.occupancy)
    buf = io.StringIO()
    buf.write("voxel {} {} {}\n".format(*grid.shape))
    np.savetxt(buf, cells, fmt="%d")
    return write_text_atomic(path, buf.getvalue())


@dataclass(frozen=True)
class Scenario:
    """One Moving AI scenario: 0-based start and goal, listed optimum length and ratio."""

    start: tuple[int, int, int]
    goal: tuple[int, int, int]
    optimal: float
    ratio: float


def load_scenarios(path) -> list[Scenario]:
    """Read a Moving AI ``.3dscen`` file."""
    path = Path(path)
    lines = read_text_file(path).splitlines()
    if not lines or lines[0].split()[:1] != ["version"]:
        raise MapFormatError("expected a 'version 1' header", path=str(path), line=1)
    out = []
    for i, ln in enumerate(lines[2:], start=3):
        f = ln.split()
        if not f:
            continue
        if len(f) != 8:
            raise MapFormatError(f"expected 'sx sy sz gx gy gz optimal ratio', got {ln!r}",
                                 path=str(path), line=i)
        c = _ints(f[:6], path, i, "six integer coordinates")
        try:
            opt, ratio = float(f[6]), float(f[7])
        except ValueError:
            raise MapFormatError(f"expected numbers for optimal and ratio, got {ln!r}",
                                 path=str(path), line=i) from None
        out.append(Scenario(tuple(c[:3]), tuple(c[3:]), opt, ratio))
    return out
