"""binvox voxel models (Patrick Min's binvox; format by Michael Kazhdan).

A ``.binvox`` file is an ASCII header followed by run-length encoded bytes::

    #binvox 1
    dim D W H
    translate TX TY TZ
    scale S
    data
    <value byte><count byte> ...

Voxel ``(x, y, z)`` sits at index ``x·W·H + z·W + y`` (y runs fastest, then z, then x), so
``D``, ``W``, ``H`` are the sizes along x, y and z.  A voxel's centre in model units is
``translate + scale · (index + 0.5) / D`` for cubic grids: the cell size is ``scale / D``
and the grid's low corner is ``translate``.  The format says the three sizes should be
equal; this reader also accepts unequal sizes (cell size ``scale / max(D, W, H)``, the
convention our writer uses), so every grid round-trips.  Version 2 files (set voxels with
values 1-255) are read as occupied where nonzero.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from ..grid import VoxelGrid, check_grid_shape
from .atomic import write_bytes_atomic

__all__ = ["read_binvox", "write_binvox"]


def read_binvox(path) -> VoxelGrid:
    """Read a ``.binvox`` file as a grid with its cell size and origin in model units."""
    path = Path(path)
    if not path.is_file():
        raise MapFormatError("no such file", path=str(path))
    data = path.read_bytes()
    pos = 0
    header: dict[str, list[str]] = {}
    line_no = 0
    while True:
        nl = data.find(b"\n", pos)
        if nl < 0:
            raise MapFormatError("binvox header has no 'data' line", path=str(path))
        line_no += 1
        try:
            text = data[pos:nl].rstrip(b"\r").decode("ascii").strip()
        except UnicodeDecodeError:
            raise MapFormatError("binvox header is not ASCII text", path=str(path),
                                 line=line_no) from None
        pos = nl + 1
        if line_no == 1:
            if text not in ("#binvox 1", "#binvox 2"):
                raise MapFormatError(f"not a binvox file: first line {text[:40]!r}, expected "
                                     f"'#binvox 1'", path=str(path), line=1)
            continue
        if text == "data":
            break
        parts = text.split()
        if not parts:
            continue
        if parts[0] not in ("dim", "translate", "scale"):
            raise MapFormatError(f"unknown binvox header line {text[:40]!r}", path=str(path),
                                 line=line_no)
        want = {"dim": 3, "translate": 3, "scale": 1}[parts[0]]
        if len(parts) != want + 1:
            raise MapFormatError(f"'{parts[0]}' needs {want} number(s), got {text!r}",
                                 path=str(path), line=line_no)
        header[parts[0]] = parts[1:]
    if "dim" not in header:
        raise MapFormatError("binvox header has no 'dim' line", path=str(path))
    try:
        dims = tuple(int(v) for v in header["dim"])
        translate = tuple(float(v) for v in header.get("translate", ["0", "0", "0"]))
        scale = float(header.get("scale", ["1"])[0])
    except ValueError:
        raise MapFormatError("binvox dim, translate or scale is not a number",
                             path=str(path)) from None
    if min(dims) < 1 or not math.isfinite(scale) or scale <= 0 \
            or not all(math.isfinite(v) for v in translate):
        raise MapFormatError(f"binvox dim must be positive and scale positive, got dim "
                             f"{dims} scale {scale}", path=str(path))
    check_grid_shape(dims, path=str(path))
    n = dims[0] * dims[1] * dims[2]
    rle = np.frombuffer(data, dtype=np.uint8, offset=pos)
    if rle.size % 2:
        raise MapFormatError("binvox data has an odd number of bytes (value/count pairs)",
                             path=str(path))
    values, counts = rle[0::2], rle[1::2].astype(np.int64)
    if np.any(counts == 0):
        raise MapFormatError("binvox data has a run of length 0", path=str(path))
    total = int(counts.sum())
    if total != n:
        raise MapFormatError(f"binvox data holds {total} voxels, dim {dims[0]}x{dims[1]}x"
                             f"{dims[2]} needs {n}", path=str(path))
    flat = np.repeat(values != 0, counts)
    nx, ny, nz = dims
    occ = flat.reshape(nx, nz, ny).transpose(0, 2, 1)  # stored x, z, y (y fastest)
    cell = _cell_size(scale, max(dims))
    return VoxelGrid(occ, cell_size=cell, origin=translate, name=path.stem)


def _cell_size(scale: float, dim: int) -> float:
    """The cell size ``c`` a writer most plausibly meant when it wrote ``scale = c · dim``.

    ``scale / dim`` need not give back the writer's ``c`` (``0.1 · 3`` rounds up, so
    ``scale / 3`` is not ``0.1``).  Among the floats a few ulps around ``scale / dim`` whose
    product with ``dim`` rounds to exactly ``scale`` -- every cell size our writer could have
    started from -- take the one with the shortest decimal form (what a person or a config
    file writes), nearest ``scale / dim`` on a tie.  Rounding to a fixed number of digits
    instead would break cell sizes such as 1/3 that need all 17.
    """
    q = scale / dim
    candidates = [q]
    down = up = q
    for _ in range(8):
        down, up = math.nextafter(down, 0.0), math.nextafter(up, math.inf)
        candidates += [down, up]
    fits = [c for c in candidates if c > 0 and math.isfinite(c) and c * dim == scale]
    if not fits:  # not written as cell · dim by a float writer: take the quotient
        return q
    return min(fits, key=lambda c: (len(repr(c)), abs(c - q)))


def write_binvox(grid: VoxelGrid, path) -> Path:
    """Write ``grid`` as binvox version 1: translate = origin, scale = cell size · max dim."""
    nx, ny, nz = grid.shape
    flat = np.ascontiguousarray(grid.occupancy.transpose(0, 2, 1)).reshape(-1).astype(np.uint8)
    # run-length encode; a run longer than 255 is split into pieces of 255 and a remainder
    starts = np.concatenate([[0], np.flatnonzero(np.diff(flat)) + 1])
    lengths = np.diff(np.concatenate([starts, [flat.size]]))
    pieces = (lengths + 254) // 255
    counts = np.full(int(pieces.sum()), 255, dtype=np.int64)
    counts[np.cumsum(pieces) - 1] = lengths - 255 * (pieces - 1)
    out = np.empty(2 * counts.size, dtype=np.uint8)
    out[0::2] = np.repeat(flat[starts], pieces)
    out[1::2] = counts
    ox, oy, oz = (repr(float(v)) for v in grid.origin)
    head = (f"#binvox 1\ndim {nx} {ny} {nz}\ntranslate {ox} {oy} {oz}\n"
            f"scale {grid.cell_size * max(grid.shape)!r}\ndata\n").encode("ascii")
    return write_bytes_atomic(path, head + out.tobytes())
